# Hooks for pre-commit (https://pre-commit.com), shaped as ruff-pre-commit's:
#
#   repos:
#     - repo: <this repository>
#       rev: <a tag or commit>
#       hooks:
#         - id: raykit-check
#         - id: raykit-format
#
# Installing them builds raykit from source (Rust and cargo needed).
- id: raykit-check
  name: raykit check
  description: "Lint Rayshade scene files with raykit."
  entry: raykit check
  language: python
  files: '\.ray$'
  types: [file]
  args: []
  # raykit checks many files at once on all cores itself.
  require_serial: true
  minimum_pre_commit_version: "2.9.2"
- id: raykit-format
  name: raykit format
  description: "Format Rayshade scene files with raykit."
  entry: raykit fmt
  language: python
  files: '\.ray$'
  types: [file]
  args: []
  require_serial: true
  minimum_pre_commit_version: "2.9.2"
