"""Quick fixes for the diagnostics with an obvious one: a misspelt name whose hint says "did you
mean `X`?" (E101 … E110) becomes X; an E303 cycle is broken by marking one of its edges
`delayed`; an unconnected required input (E305) is declared `optional`."""

from __future__ import annotations

import re

from lsprotocol import types

from behgraph.compiler import ast
from behgraph.lsp.documents import Analysis
from behgraph.lsp.positions import line_col, path_uri, span_range, text_lines

_MEANT = re.compile(r"did you mean `([^`]+)`\?")
_BACKTICKED = re.compile(r"`([^`]+)`")
_INPUT = re.compile(r"^required input `([^`]+)` is not connected")


def quick_fixes(
    analysis: Analysis, text: str, diagnostics: list[types.Diagnostic]
) -> list[types.CodeAction]:
    actions: list[types.CodeAction] = []
    for diag in diagnostics:
        data = diag.data if isinstance(diag.data, dict) else {}
        hint = str(data.get("hint", "")) or diag.message
        message = str(data.get("message", "")) or diag.message.split("\n")[0]
        meant = _MEANT.search(hint)
        if meant is not None and diag.code not in ("E301",):
            action = _replace_misspelling(analysis, text, diag, message, meant.group(1))
            if action is not None:
                actions.append(action)
        if diag.code == "E303":
            actions += _delay_an_edge(analysis, text, diag)
        if diag.code == "E305":
            action = _mark_optional(analysis, diag, message)
            if action is not None:
                actions.append(action)
    return actions


def _replace_misspelling(
    analysis: Analysis, text: str, diag: types.Diagnostic, message: str, meant: str
) -> types.CodeAction | None:
    written = _BACKTICKED.findall(message)
    if not written:
        return None
    wrong = written[-1]
    found = _last_word_in(text, diag.range, wrong)
    if found is None:
        return None
    edit = types.TextEdit(range=found, new_text=meant)
    return _action(f"change `{wrong}` to `{meant}`", diag, {path_uri(analysis.path): [edit]})


def _delay_an_edge(analysis: Analysis, text: str, diag: types.Diagnostic) -> list[types.CodeAction]:
    """One action per edge of the cycle that is in this file and has no arbitration clause
    (a delayed edge cannot be suppressed or inhibited)."""
    root = analysis.module_of(analysis.path)
    if root is None:
        return []
    ranges = [diag.range] + [
        info.location.range
        for info in diag.related_information or []
        if info.location.uri == path_uri(analysis.path)
    ]
    edges = [edge for body in [root, *root.groups] for edge in body.edges]
    actions = []
    done: set[int] = set()
    for target in ranges:
        line, col = line_col(target.start)
        edge = next((e for e in edges if (e.span.line, e.span.col) == (line, col)), None)
        if edge is None or edge.delayed or edge.arbitrations or edge.span.line in done:
            continue
        done.add(edge.span.line)
        end = span_range(edge.span).end
        semicolon = types.Position(line=end.line, character=max(end.character - 1, 0))
        if _char_at(text, semicolon) != ";":
            continue
        edit = types.TextEdit(
            range=types.Range(start=semicolon, end=semicolon), new_text=" delayed"
        )
        title = f"mark `{edge.src} -> {edge.dst}` `delayed` (it reads the previous cycle)"
        actions.append(_action(title, diag, {path_uri(analysis.path): [edit]}))
    return actions


def _mark_optional(
    analysis: Analysis, diag: types.Diagnostic, message: str
) -> types.CodeAction | None:
    match = _INPUT.match(message)
    root = analysis.module_of(analysis.path)
    if match is None or root is None:
        return None
    line, col = line_col(diag.range.start)
    bodies: list[ast.Body] = [root, *root.groups]
    stmt = next(
        (s for b in bodies for s in b.instances if (s.span.line, s.span.col) == (line, col)), None
    )
    if stmt is None:
        return None
    decl = next(
        (d for m in analysis.modules for d in m.behaviours if d.name == stmt.type_name), None
    )
    port = next((p for p in decl.ports if p.name == match.group(1)), None) if decl else None
    if port is None or port.optional:
        return None
    start = span_range(port.span).start
    edit = types.TextEdit(range=types.Range(start=start, end=start), new_text="optional ")
    title = f"declare `{stmt.type_name}.{port.name}` `optional`"
    return _action(title, diag, {path_uri(port.span.file): [edit]})


def _action(
    title: str, diag: types.Diagnostic, changes: dict[str, list[types.TextEdit]]
) -> types.CodeAction:
    return types.CodeAction(
        title=title,
        kind=types.CodeActionKind.QuickFix,
        diagnostics=[diag],
        edit=types.WorkspaceEdit(changes=changes),
        is_preferred=True,
    )


def _last_word_in(text: str, where: types.Range, word: str) -> types.Range | None:
    lines = text_lines(text)
    if where.start.line != where.end.line or where.start.line >= len(lines):
        return None
    line = lines[where.start.line]
    segment = line[where.start.character : where.end.character]
    hits = [
        m.start()
        for m in re.finditer(rf"(?<![A-Za-z0-9_]){re.escape(word)}(?![A-Za-z0-9_])", segment)
    ]
    if not hits:
        return None
    start = where.start.character + hits[-1]
    return types.Range(
        start=types.Position(line=where.start.line, character=start),
        end=types.Position(line=where.start.line, character=start + len(word)),
    )


def _char_at(text: str, position: types.Position) -> str:
    lines = text_lines(text)
    if position.line >= len(lines):
        return ""
    return lines[position.line][position.character : position.character + 1]
