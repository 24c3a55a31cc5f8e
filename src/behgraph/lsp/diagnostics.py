"""Compiler diagnostics -> LSP diagnostics: code, severity, the hint, and related information
(the labels: the other writer of an E304, the edges of an E303 cycle, the first declaration of
an E106; the notes' locations: every edge of a cycle, the chain of imports). A diagnostic in an
imported file is shown on the import statement that brought the file in."""

from __future__ import annotations

import os
import re

from lsprotocol import types

from behgraph.compiler.diagnostics import Diagnostic, Severity
from behgraph.compiler.span import Span
from behgraph.lsp.documents import Analysis
from behgraph.lsp.positions import location, span_range

SOURCE = "beh"
_IMPORTED_FROM = re.compile(r"^imported from (.+):(\d+)$")
_NOTE_AT = re.compile(r"^(.*?)\s+\((.+):(\d+):(\d+)\)$")  # an E303 note: `wire   (file:l:c)`
_SEVERITY = {Severity.ERROR: types.DiagnosticSeverity.Error}


def diagnostics_for(analysis: Analysis) -> list[types.Diagnostic]:
    """The diagnostics to show in the analysed file itself."""
    shown: list[types.Diagnostic] = []
    for diag in analysis.result.diagnostics:
        span = diag.span
        if span is None or span.file == analysis.path:
            shown.append(convert(diag, span))
        elif diag.is_error:
            via = _import_in(diag, analysis)
            if via is not None:
                shown.append(convert(diag, via, imported=span))
    return shown


def convert(diag: Diagnostic, where: Span | None, imported: Span | None = None) -> types.Diagnostic:
    message = diag.message
    if diag.label:
        message += f" ({diag.label})"
    if imported is not None:
        message = f"in `{os.path.basename(imported.file)}`:{imported.line}: {message}"
    if diag.hint:
        message += f"\nhint: {diag.hint}"
    related = _related(diag)
    if imported is not None:
        related.insert(0, types.DiagnosticRelatedInformation(location(imported), diag.message))
    zero = types.Range(start=types.Position(0, 0), end=types.Position(0, 1))
    return types.Diagnostic(
        range=span_range(where) if where is not None else zero,
        message=message,
        severity=_SEVERITY.get(diag.severity, types.DiagnosticSeverity.Warning),
        code=diag.code,
        source=SOURCE,
        related_information=related or None,
        data={"hint": diag.hint or "", "message": diag.message},
    )


def _related(diag: Diagnostic) -> list[types.DiagnosticRelatedInformation]:
    related = [
        types.DiagnosticRelatedInformation(location(label.span), label.message or "here")
        for label in diag.labels
    ]
    seen = {(r.location.uri, r.location.range.start.line) for r in related}
    for note in diag.notes:
        match = _NOTE_AT.match(note)
        if match is None:
            continue
        wire, file, line, col = (
            match.group(1),
            match.group(2),
            int(match.group(3)),
            int(match.group(4)),
        )
        span = Span(file=file, line=line, col=col, end_line=line, end_col=col + 1)
        info = types.DiagnosticRelatedInformation(location(span), wire)
        if (info.location.uri, line - 1) not in seen:
            related.append(info)
    for note in diag.notes:
        match = _IMPORTED_FROM.match(note)
        if match is not None:
            line = int(match.group(2))
            span = Span(file=match.group(1), line=line, col=1, end_line=line, end_col=1)
            related.append(types.DiagnosticRelatedInformation(location(span), note))
    return related


def _import_in(diag: Diagnostic, analysis: Analysis) -> Span | None:
    """The import statement of the analysed file through which `diag`'s file was read."""
    root = analysis.result.module
    for note in diag.notes:
        match = _IMPORTED_FROM.match(note)
        if match is None or os.path.normpath(match.group(1)) != analysis.path:
            continue
        line = int(match.group(2))
        if root is not None:
            for imp in root.imports:
                if imp.span.line == line:
                    return imp.span
        return Span(file=analysis.path, line=line, col=1, end_line=line, end_col=200)
    return None
