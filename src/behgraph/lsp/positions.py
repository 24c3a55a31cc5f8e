"""Compiler spans (1-based lines and columns, end exclusive) <-> LSP ranges (0-based), and
file paths <-> URIs."""

from __future__ import annotations

import os

from lsprotocol import types
from pygls.uris import from_fs_path, to_fs_path

from behgraph.compiler.span import Span


def span_range(span: Span) -> types.Range:
    return types.Range(
        start=types.Position(line=max(span.line - 1, 0), character=max(span.col - 1, 0)),
        end=types.Position(line=max(span.end_line - 1, 0), character=max(span.end_col - 1, 0)),
    )


def location(span: Span) -> types.Location:
    return types.Location(uri=path_uri(span.file), range=span_range(span))


def path_uri(path: str) -> str:
    return from_fs_path(os.path.abspath(path)) or path


def uri_path(uri: str) -> str:
    path = to_fs_path(uri)
    return os.path.normpath(path) if path else uri


def line_col(position: types.Position) -> tuple[int, int]:
    """The compiler's (line, column) of an LSP position."""
    return position.line + 1, position.character + 1


def start_of(path: str) -> types.Location:
    point = types.Position(line=0, character=0)
    return types.Location(uri=path_uri(path), range=types.Range(start=point, end=point))
