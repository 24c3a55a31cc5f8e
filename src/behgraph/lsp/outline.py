"""The outline (document symbols: the levels bottom to top with their instances, then the
plant, group instances, priority modules, types, groups and constants) and semantic tokens
(the token classes of the `.beh` Pygments lexer, the one highlighter of the project)."""

from __future__ import annotations

from collections.abc import Callable

from lsprotocol import types
from pygments.token import (
    Comment,
    Keyword,
    Name,
    Number,
    Operator,
    String,
    _TokenType,
    is_token_subtype,
)

from behgraph.authoring.lexer import BehLexer
from behgraph.compiler.span import Span
from behgraph.compiler.symbols import Occurrence
from behgraph.lsp.documents import Analysis
from behgraph.lsp.positions import span_range, text_lines

TOKEN_TYPES = [
    "keyword", "type", "class", "property", "variable", "number", "string", "comment",
    "operator", "enumMember", "macro", "parameter",
]  # fmt: skip
_TOKEN_OF: list[tuple[_TokenType, str]] = [  # most specific first
    (Keyword.Type, "type"),
    (Keyword.Constant, "enumMember"),
    (Keyword, "keyword"),
    (Name.Class, "class"),
    (Name.Attribute, "property"),
    (Name.Variable, "variable"),
    (Name.Builtin, "macro"),
    (Name.Label, "parameter"),
    (Name.Constant, "enumMember"),
    (Number, "number"),
    (String, "string"),
    (Comment, "comment"),
    (Operator, "operator"),
]
LEGEND = types.SemanticTokensLegend(token_types=TOKEN_TYPES, token_modifiers=[])


def document_symbols(analysis: Analysis) -> list[types.DocumentSymbol]:
    root = analysis.module_of(analysis.path)
    if root is None:
        return []
    names = {
        (o.span.line, o.span.col): o
        for o in analysis.index.occurrences
        if o.is_definition and o.span.file == analysis.path
    }
    levels = [level for stmt in root.levels[:1] for level in stmt.levels]
    by_level: dict[str, list[types.DocumentSymbol]] = {level.name: [] for level in levels}
    outline: list[types.DocumentSymbol] = []
    for stmt in root.instances:
        symbol = _symbol(stmt.name, types.SymbolKind.Object, stmt.span, stmt.span, stmt.type_name)
        if stmt.level in by_level:
            by_level[stmt.level].append(symbol)
        else:
            outline.append(symbol)
    level_symbols = [
        _symbol(level.name, types.SymbolKind.Namespace, level.span, level.span, "level",
                children=by_level[level.name])
        for level in levels
    ]  # fmt: skip
    outline = [*level_symbols, *outline]
    for decl in root.priorities:
        outline.append(_named(names, decl.name, types.SymbolKind.Operator, decl.span, "priority"))
    for type_decl in root.behaviours:
        kind = "plant" if type_decl.is_plant else "behaviour"
        outline.append(_symbol(type_decl.name, types.SymbolKind.Class, type_decl.span,
                               type_decl.name_span, kind))  # fmt: skip
    for group in root.groups:
        outline.append(_symbol(group.name, types.SymbolKind.Module, group.span,
                               group.name_span, "group"))  # fmt: skip
    for const in root.consts:
        outline.append(_named(names, const.name, types.SymbolKind.Constant, const.span, "const"))
    return outline


def _named(
    names: dict[tuple[int, int], Occurrence], name: str, kind: types.SymbolKind, span: Span,
    detail: str,
) -> types.DocumentSymbol:  # fmt: skip
    selection = next(
        (o.span for o in names.values() if o.symbol.name == name and _within(o.span, span)), span
    )
    return _symbol(name, kind, span, selection, detail)


def _within(inner: Span, outer: Span) -> bool:
    return (outer.line, outer.col) <= (inner.line, inner.col) <= (outer.end_line, outer.end_col)


def _symbol(
    name: str, kind: types.SymbolKind, span: Span, selection: Span, detail: str,
    children: list[types.DocumentSymbol] | None = None,
) -> types.DocumentSymbol:  # fmt: skip
    return types.DocumentSymbol(
        name=name,
        kind=kind,
        range=span_range(span),
        selection_range=span_range(selection),
        detail=detail,
        children=children or None,
    )


def semantic_tokens(text: str, units: Callable[[str], int] = len) -> list[int]:
    """The LSP encoding: per token (line delta, start delta, length, type, modifiers), columns
    and lengths in `units` (the client's code units; code points by default)."""
    data: list[int] = []
    previous_line = previous_start = 0
    line = col = 0
    for _, token_type, value in BehLexer().get_tokens_unprocessed(text):
        kind = _kind(token_type)
        for k, part in enumerate(text_lines(value)):
            if k > 0:
                line, col = line + 1, 0
            if kind is not None and part.strip():
                delta_line = line - previous_line
                delta_start = col - previous_start if delta_line == 0 else col
                data += [delta_line, delta_start, units(part), TOKEN_TYPES.index(kind), 0]
                previous_line, previous_start = line, col
            col += units(part)
    return data


def _kind(token_type: _TokenType) -> str | None:
    for parent, kind in _TOKEN_OF:
        if is_token_subtype(token_type, parent):
            return kind
    return None
