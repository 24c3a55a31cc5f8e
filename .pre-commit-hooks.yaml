# pre-commit hooks for projects that write behgraph graphs (.beh files).
# In your .pre-commit-config.yaml:
#
#   repos:
#     - repo: https://github.com/<owner>/behgraph
#       rev: v0.1.0
#       hooks:
#         - id: beh-fmt-check   # or beh-fmt, which rewrites the files instead
#         - id: beh-lint
#
# See docs/authoring.md.

- id: beh-lint
  name: beh lint
  description: Check .beh graphs (syntax, names, types, pass rules, lints) in one pass.
  entry: beh lint
  language: python
  files: \.beh$
  require_serial: false

- id: beh-fmt-check
  name: beh fmt --check
  description: Fail, listing them, if .beh files are not in beh fmt's canonical layout.
  entry: beh fmt --check
  language: python
  files: \.beh$

- id: beh-fmt
  name: beh fmt
  description: Rewrite .beh files in beh fmt's canonical layout (the commit then fails once).
  entry: beh fmt
  language: python
  files: \.beh$
