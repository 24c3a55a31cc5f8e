"""Compiler spans (1-based lines and columns, end exclusive) <-> LSP ranges (0-based), and
file paths <-> URIs. Inside the server columns are code points, as the compiler counts them;
ClientColumns converts at the boundary to the client's position encoding."""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from typing import Any, TypeVar, cast

import attrs
from lsprotocol import types
from pygls.uris import from_fs_path, to_fs_path
from pygls.workspace.position_codec import PositionCodec

from behgraph.compiler.render import source_lines
from behgraph.compiler.span import Span

T = TypeVar("T")
URI_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.-]+:")


def span_range(span: Span) -> types.Range:
    return types.Range(
        start=types.Position(line=max(span.line - 1, 0), character=max(span.col - 1, 0)),
        end=types.Position(line=max(span.end_line - 1, 0), character=max(span.end_col - 1, 0)),
    )


def location(span: Span) -> types.Location:
    return types.Location(uri=path_uri(span.file), range=span_range(span))


def path_uri(path: str) -> str:
    if _is_uri(path):  # a buffer the client named by a URI that is no file (`untitled:1`)
        return path
    return from_fs_path(os.path.abspath(path)) or path


def uri_path(uri: str) -> str:
    """The file a `file:` URI names; any other URI (`untitled:1`) stands for itself."""
    path = to_fs_path(uri)
    return os.path.normpath(path) if path else uri


def _is_uri(path: str) -> bool:
    """A URI with a scheme of two letters or more (so that `C:` stays a drive)."""
    return not os.path.isabs(path) and URI_SCHEME.match(path) is not None


def line_col(position: types.Position) -> tuple[int, int]:
    """The compiler's (line, column) of an LSP position."""
    return position.line + 1, position.character + 1


def start_of(path: str) -> types.Location:
    point = types.Position(line=0, character=0)
    return types.Location(uri=path_uri(path), range=types.Range(start=point, end=point))


def text_lines(text: str) -> list[str]:
    """`text`'s lines, split where the compiler splits them (`\n`, `\r\n`, a lone `\r`)."""
    return source_lines(text)


class ClientColumns:
    """The server counts columns as the compiler does, in code points; the client counts in the
    position encoding negotiated at `initialize` (UTF-16 unless it offered UTF-8 or UTF-32;
    pygls chooses). Every position crosses the boundary here: requests' positions `inward`,
    answers (ranges, locations, diagnostics, edits, symbols) `outward`, line by line against the
    text the compiler read (`text_of`)."""

    def __init__(self, codec: PositionCodec, text_of: Callable[[str], str | None]) -> None:
        self.codec = codec
        self.text_of = text_of
        self._lines: dict[str, list[str]] = {}

    def units(self, text: str) -> int:
        """The length of `text` in the client's code units."""
        return int(self.codec.client_num_units(text))

    def inward(self, uri: str, position: types.Position) -> types.Position:
        """A client position as the compiler's (0-based) line and code-point column."""
        line = self._line(uri, position.line)
        units = 0
        for column, char in enumerate(line):
            if units >= position.character:
                return types.Position(line=position.line, character=column)
            units += self.units(char)
        return types.Position(
            line=position.line, character=len(line) if line else position.character
        )

    def outward(self, answer: T, uri: str) -> T:
        """`answer` with every Range in it counted in client units; a Location's range against its
        own file, a WorkspaceEdit's edits against theirs, anything else against `uri`'s."""
        return self._convert(answer, uri, self._range_out)

    def inward_all(self, request: T, uri: str) -> T:
        """Every Range in `request` (e.g. a code action's diagnostics) in code points."""
        return self._convert(request, uri, self._range_in)

    def _convert(self, value: T, uri: str, convert: Callable[[types.Range, str], types.Range]) -> T:
        found: Any = value
        if isinstance(found, types.Range):
            return cast(T, convert(found, uri))
        if isinstance(found, types.Location):
            found.range = convert(found.range, found.uri)
        elif isinstance(found, types.WorkspaceEdit) and found.changes:
            found.changes = {
                target: [self._convert(edit, target, convert) for edit in edits]
                for target, edits in found.changes.items()
            }
        elif isinstance(found, list):
            return cast(T, [self._convert(item, uri, convert) for item in found])
        elif attrs.has(type(found)):
            for field in attrs.fields(type(found)):
                inner = getattr(found, field.name)
                if inner is not None and not isinstance(inner, str | int | float | bool):
                    setattr(found, field.name, self._convert(inner, uri, convert))
        return value

    def _range_out(self, span: types.Range, uri: str) -> types.Range:
        return types.Range(start=self._out(uri, span.start), end=self._out(uri, span.end))

    def _range_in(self, span: types.Range, uri: str) -> types.Range:
        return types.Range(start=self.inward(uri, span.start), end=self.inward(uri, span.end))

    def _out(self, uri: str, position: types.Position) -> types.Position:
        line = self._line(uri, position.line)
        return (
            types.Position(line=position.line, character=self.units(line[: position.character]))
            if line
            else position
        )

    def _line(self, uri: str, number: int) -> str:
        lines = self._lines.get(uri)
        if lines is None:
            text = self.text_of(uri_path(uri))
            lines = self._lines[uri] = text_lines(text) if text is not None else []
        return lines[number] if 0 <= number < len(lines) else ""
