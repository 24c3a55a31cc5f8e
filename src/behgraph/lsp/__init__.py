"""`beh lsp`: the language server for .beh files, built on the compiler as a library.

One concept per module: `server` (the pygls server and its feature table), `documents` (open
files, their analyses, the parse cache), `positions` (spans <-> LSP ranges, paths <-> URIs),
`diagnostics`, `hover`, `navigation` (definition, references, rename), `completion`,
`outline` (document symbols, semantic tokens), `formatting` and `quickfix`.
"""
