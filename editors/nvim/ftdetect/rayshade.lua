vim.filetype.add({ extension = { ray = "rayshade" } })
