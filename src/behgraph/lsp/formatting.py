"""Formatting: the `beh fmt` formatter, as one edit replacing the whole document. A text that
does not parse is left as it is (its syntax errors are already shown as diagnostics)."""

from __future__ import annotations

from lsprotocol import types

from behgraph.authoring.formatter import FormatError, FormatterBug, format_text
from behgraph.lsp.positions import text_lines


def format_document(text: str, path: str) -> list[types.TextEdit] | None:
    try:
        formatted = format_text(text, path)
    except (FormatError, FormatterBug):
        return None
    if formatted == text:
        return []
    lines = text_lines(text)
    end = types.Position(line=len(lines) - 1, character=len(lines[-1]))
    whole = types.Range(start=types.Position(line=0, character=0), end=end)
    return [types.TextEdit(range=whole, new_text=formatted)]
