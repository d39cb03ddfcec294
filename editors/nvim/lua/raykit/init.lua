-- raykit for Neovim: starts `raykit lsp` for Rayshade scenes and adds
-- :RaykitRender and :RaykitPreview. Everything language-aware comes from
-- the server; this file only wires it up.
local M = {}

M.config = {
  -- The command that runs the language server.
  cmd = { "raykit", "lsp" },
  -- Passed to `raykit render`.
  preview_size = "256x256",
}

local function raykit_binary()
  return M.config.cmd[1]
end

local function root_dir(buffer)
  return vim.fs.root(buffer, { "raykit.toml", ".git" }) or vim.fs.dirname(vim.api.nvim_buf_get_name(buffer))
end

function M.start(buffer)
  buffer = buffer or vim.api.nvim_get_current_buf()
  if vim.fn.executable(raykit_binary()) ~= 1 then
    vim.notify("raykit: `" .. raykit_binary() .. "` was not found; set cmd in require('raykit').setup{}", vim.log.levels.ERROR)
    return nil
  end
  return vim.lsp.start({
    name = "raykit",
    cmd = M.config.cmd,
    root_dir = root_dir(buffer),
  }, { bufnr = buffer })
end

-- Renders the buffer's scene (saved or not) to `output` with `raykit render`.
-- The text goes on standard input, named as the buffer's file, so that its
-- includes, textures and raykit.toml are found beside it and messages name
-- the user's file.
local function render(buffer, output, extra)
  local scene = vim.api.nvim_buf_get_name(buffer)
  local text = table.concat(vim.api.nvim_buf_get_lines(buffer, 0, -1, false), "\n") .. "\n"
  local args = { raykit_binary(), "render", "-", "-o", output }
  if scene ~= "" then
    vim.list_extend(args, { "--stdin-filename", scene })
  end
  vim.list_extend(args, extra or {})
  local result = vim.system(args, { text = true, stdin = text }):wait()
  if result.code ~= 0 then
    vim.notify("raykit render failed:\n" .. (result.stderr or ""), vim.log.levels.ERROR)
    return false
  end
  return true
end

function M.render(output)
  local buffer = vim.api.nvim_get_current_buf()
  output = output ~= "" and output or (vim.fn.fnamemodify(vim.api.nvim_buf_get_name(buffer), ":r") .. ".png")
  if render(buffer, output) then
    vim.notify("raykit: wrote " .. output)
  end
end

function M.preview()
  local buffer = vim.api.nvim_get_current_buf()
  local output = vim.fn.tempname() .. ".png"
  if not render(buffer, output, { "--preview", "--size", M.config.preview_size }) then
    return
  end
  local opener = vim.fn.has("mac") == 1 and "open" or "xdg-open"
  if vim.fn.executable(opener) == 1 then
    vim.system({ opener, output }, { detach = true })
  else
    vim.notify("raykit: preview written to " .. output)
  end
end

function M.setup(options)
  M.config = vim.tbl_deep_extend("force", M.config, options or {})
  local group = vim.api.nvim_create_augroup("raykit", { clear = true })
  vim.api.nvim_create_autocmd("FileType", {
    group = group,
    pattern = "rayshade",
    callback = function(event)
      M.start(event.buf)
    end,
  })
  vim.api.nvim_create_user_command("RaykitRender", function(command)
    M.render(command.args)
  end, { nargs = "?", complete = "file", desc = "Render the scene to a PNG" })
  vim.api.nvim_create_user_command("RaykitPreview", M.preview, { desc = "Render a quick preview and open it" })
  -- Buffers opened before setup() get the server too.
  for _, buffer in ipairs(vim.api.nvim_list_bufs()) do
    if vim.bo[buffer].filetype == "rayshade" then
      M.start(buffer)
    end
  end
end

return M
