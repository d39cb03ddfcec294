-- Run as: RAYKIT_BIN=/path/to/raykit nvim --headless -u NONE -i NONE -n -l lsp_spec.lua scene.ray
-- Loads the plugin from editors/nvim, opens the scene and checks what a
-- user sees. Prints "ok: <check>" per check; exits non-zero on the first failure.
local here = vim.fs.dirname(vim.fs.abspath(debug.getinfo(1, "S").source:sub(2)))
local plugin = vim.fs.dirname(here)
vim.opt.runtimepath:prepend(plugin)
vim.cmd("filetype on")
vim.cmd("syntax on")

local binary = assert(os.getenv("RAYKIT_BIN"), "RAYKIT_BIN must name the raykit binary")
require("raykit").setup({ cmd = { binary, "lsp" } })

local function check(what, condition, detail)
  if not condition then
    io.stderr:write("FAILED: " .. what .. (detail and (": " .. vim.inspect(detail)) or "") .. "\n")
    os.exit(1)
  end
  io.stdout:write("ok: " .. what .. "\n")
end

vim.cmd.edit(arg[1])
check("filetype", vim.bo.filetype == "rayshade", vim.bo.filetype)
check("syntax file", vim.b.current_syntax == "rayshade")

check("client attached", vim.wait(10000, function()
  return #vim.lsp.get_clients({ bufnr = 0 }) > 0
end))
local client = vim.lsp.get_clients({ bufnr = 0 })[1]

local function line_of(pattern)
  for number, text in ipairs(vim.api.nvim_buf_get_lines(0, 0, -1, false)) do
    if text:find(pattern, 1, true) then
      return number - 1
    end
  end
end

check("diagnostics arrive", vim.wait(10000, function()
  return #vim.diagnostic.get(0) > 0
end))
local bad = line_of("sphere 1 2 3")
local found
for _, diagnostic in ipairs(vim.diagnostic.get(0)) do
  if diagnostic.lnum == bad then
    found = diagnostic
  end
end
check("diagnostic on the short sphere", found and found.col == 0 and found.end_col == 12, vim.diagnostic.get(0))

local function request(method, params)
  local response = client:request_sync(method, params, 10000, 0)
  check(method .. " answered", response and not response.err, response)
  return response.result
end

local function at(line, column)
  return {
    textDocument = vim.lsp.util.make_text_document_params(0),
    position = { line = line, character = column },
  }
end

local hover = request("textDocument/hover", at(line_of("fov"), 1))
check("hover on fov shows the derived vfov", hover.contents.value:find("33.75", 1, true), hover.contents)

local light = line_of("light 1")
local completion = request("textDocument/completion", at(light, 8))
local labels = {}
for _, item in ipairs(completion.items or completion) do
  labels[item.label] = true
end
check("completion after `light 1 ` offers light types", labels.point and labels.spot and not labels.sphere, labels)

local definition = request("textDocument/definition", at(line_of("sphere red"), 8))
local target = definition.range and definition or definition[1]
check("definition of a surface is its `surface` line", target.range.start.line == line_of("surface red"), definition)

local hints = request("textDocument/inlayHint", {
  textDocument = vim.lsp.util.make_text_document_params(0),
  range = { start = { line = 0, character = 0 }, ["end"] = { line = 99, character = 0 } },
})
local labelled = false
for _, hint in ipairs(hints) do
  labelled = labelled or hint.label == "radius:"
end
check("inlay hints name the arguments", labelled, hints)

local tokens = request("textDocument/semanticTokens/full", { textDocument = vim.lsp.util.make_text_document_params(0) })
check("semantic tokens arrive", #tokens.data > 0 and #tokens.data % 5 == 0)

local rename = request("textDocument/rename", {
  textDocument = vim.lsp.util.make_text_document_params(0),
  position = { line = line_of("sphere red"), character = 8 },
  newName = "crimson",
})
vim.lsp.util.apply_workspace_edit(rename, client.offset_encoding)
local text = table.concat(vim.api.nvim_buf_get_lines(0, 0, -1, false), "\n")
local _, uses = text:gsub("crimson", "")
check("rename changes every use", uses == 2 and not text:find("red", 1, true), text)

local before = table.concat(vim.api.nvim_buf_get_lines(0, 0, -1, false), "\n") .. "\n"
local expected = vim.system({ binary, "fmt", "-" }, { stdin = before, text = true }):wait().stdout
vim.lsp.buf.format({ bufnr = 0, async = false, timeout_ms = 10000 })
local after = table.concat(vim.api.nvim_buf_get_lines(0, 0, -1, false), "\n") .. "\n"
check("formatting applies the formatter's output", after == expected, { after = after, expected = expected })

-- A render of the broken buffer names the user's file, not a copy of it.
local notified = {}
local notify = vim.notify
vim.notify = function(message)
  table.insert(notified, message)
end
require("raykit").render(vim.fn.tempname() .. ".png")
vim.notify = notify
local message = table.concat(notified, "\n")
check(
  "render errors name the buffer's file",
  message:find(vim.fs.basename(arg[1]), 1, true) and message:find("4 numbers, found 3", 1, true),
  message
)

io.stdout:write("raykit nvim: all checks passed\n")
vim.cmd("qa!")
