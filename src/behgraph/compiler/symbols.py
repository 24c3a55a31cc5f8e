"""The names of a program and where each is declared and used: the symbol table an editor asks
for definitions, references and renames.

Built from the ASTs the loader parsed (the root and its imports) with the scoping rules of
elaboration: types, groups and constants are global over the files; levels belong to the graph
file; instances and priority modules to the body (file or group) declaring them; ports to their
behaviour type, exports to their group, slots and `out` to their priority module; a name in a
group's expression is the group's parameter before it is a constant. Every occurrence carries
the span of the name alone (AST spans cover whole statements; the name is found in the text).
"""

from __future__ import annotations

import os
import re
from bisect import bisect_right
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Literal

from behgraph.compiler import ast
from behgraph.compiler.render import source_lines
from behgraph.compiler.span import Span

Kind = Literal[
    "type",
    "group",
    "const",
    "level",
    "instance",
    "priority",
    "port",
    "export",
    "param",
    "slot",
    "import",
]
_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_AFTER_KEYWORD = {
    "const": re.compile(rf"const\s+({_NAME})"),
    "param": re.compile(rf"param\s+({_NAME})"),
    "port": re.compile(rf"(?:optional\s+)?(?:sensor|control)\s+(?:in|out)\s+({_NAME})"),
    "priority": re.compile(rf"priority\s+({_NAME})"),
    "export": re.compile(rf"export\s+({_NAME})"),
}
_ENDPOINT = re.compile(rf"({_NAME})\s*(?:\[[^\]]*\])?\s*\.\s*({_NAME})")
_STRING = re.compile(r'"[^"\n]*"')


@dataclass(frozen=True, slots=True)
class Symbol:
    """What a name denotes; `key` identifies it across files (one per declaration)."""

    kind: Kind
    name: str
    key: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Occurrence:
    symbol: Symbol
    span: Span  # the name itself
    is_definition: bool
    node: object = None  # the declaring AST node (definitions only)
    owner: str = ""  # the port's type or group, the instance's type, the level's graph …


@dataclass
class SymbolIndex:
    occurrences: list[Occurrence] = field(default_factory=list)
    _by_file: dict[str, list[tuple[tuple[int, int], Occurrence]]] = field(default_factory=dict)

    def add(self, occurrence: Occurrence) -> None:
        self.occurrences.append(occurrence)
        span = occurrence.span
        self._by_file.setdefault(span.file, []).append(((span.line, span.col), occurrence))

    def at(self, file: str, line: int, col: int) -> Occurrence | None:
        """The occurrence whose name covers (line, col) (1-based; the end column included, so
        a cursor just after a name still finds it)."""
        entries = self._by_file.get(file)
        if not entries:
            return None
        entries.sort(key=lambda item: item[0])
        k = bisect_right([pos for pos, _ in entries], (line, col))
        for _, occurrence in reversed(entries[max(0, k - 3) : k]):
            span = occurrence.span
            if span.line == line and span.col <= col <= span.end_col:
                return occurrence
        return None

    def definition(self, symbol: Symbol) -> Occurrence | None:
        return next((o for o in self.occurrences if o.symbol == symbol and o.is_definition), None)

    def references(self, symbol: Symbol) -> list[Occurrence]:
        return [o for o in self.occurrences if o.symbol == symbol]

    def symbols(self, kind: Kind) -> Iterator[Occurrence]:
        return (o for o in self.occurrences if o.is_definition and o.symbol.kind == kind)


def build_index(modules: Iterable[ast.Module], sources: dict[str, str]) -> SymbolIndex:
    """The symbol table of a root module and its imports (`sources`: file -> text)."""
    modules = list(modules)
    return _Indexer(modules, sources).run()


def import_target(module: ast.Module, imp: ast.Import) -> str:
    """The path an import names, as the loader opens it (relative to the importing file)."""
    base = os.path.dirname(module.file) if not module.file.startswith("<") else ""
    return os.path.normpath(os.path.join(base, imp.path))


@dataclass
class _Member:
    symbol: Symbol
    type_name: str | None  # the instance's type or group; None for a priority module


class _Indexer:
    def __init__(self, modules: list[ast.Module], sources: dict[str, str]) -> None:
        self.modules = modules
        self.lines = {file: source_lines(text) for file, text in sources.items()}
        self.index = SymbolIndex()
        self.globals: dict[str, Symbol] = {}
        self.groups: dict[str, ast.GroupDecl] = {}
        self.types: dict[str, ast.BehaviourDecl] = {}

    def run(self) -> SymbolIndex:
        for module in self.modules:
            self._declarations(module)
        for module in self.modules:
            self._module(module)
        return self.index

    # ---- global declarations ------------------------------------------------------------
    def _declarations(self, module: ast.Module) -> None:
        for decl in module.behaviours:
            self.types.setdefault(decl.name, decl)
            symbol = self.globals.setdefault(
                decl.name, Symbol("type", decl.name, ("type", decl.name))
            )
            self._define(symbol, decl.name_span, decl)
        for group in module.groups:
            self.groups.setdefault(group.name, group)
            symbol = self.globals.setdefault(
                group.name, Symbol("group", group.name, ("type", group.name))
            )
            self._define(symbol, group.name_span, group)
        for const in module.consts:
            symbol = Symbol("const", const.name, ("const", const.name))
            self._define(symbol, self._after("const", const.span, const.name), const)
        if module is self.modules[0]:
            for stmt in module.levels[:1]:
                for level in stmt.levels:
                    symbol = Symbol("level", level.name, ("level", level.name))
                    self._define(symbol, self._name_at(level.span, level.name), level)

    def _module(self, module: ast.Module) -> None:
        for imp in module.imports:
            target = import_target(module, imp)
            symbol = Symbol("import", os.path.basename(target), ("import", target))
            string = self._string_in(imp.span)
            self.index.add(Occurrence(symbol, string, False, imp, owner=target))
        for const in module.consts:
            self._expr(const.value, set(), None)
        for decl in module.behaviours:
            self._type_members(decl)
        for group in module.groups:
            params = self._params(group.params, group.name)
            scope = f"group:{group.name}"
            members = self._body(group, scope, set(params), group)
            for export in group.exports:
                symbol = Symbol("export", export.name, ("port", group.name, export.name))
                self._define(
                    symbol, self._after("export", export.span, export.name), export, group.name
                )
                for endpoint in export.targets:
                    self._endpoint(endpoint, members)
        self._body(module, module.file, set(), None)

    def _type_members(self, decl: ast.BehaviourDecl) -> None:
        self._params(decl.params, decl.name)
        for port in decl.ports:
            symbol = Symbol("port", port.name, ("port", decl.name, port.name))
            self._define(symbol, self._after("port", port.span, port.name), port, decl.name)
            self._brackets([port.size, *port.type.dims])

    def _params(self, params: list[ast.ParamDecl], owner: str) -> list[str]:
        for param in params:
            symbol = Symbol("param", param.name, ("param", owner, param.name))
            self._define(symbol, self._after("param", param.span, param.name), param, owner)
            self._brackets(param.type.dims)
            if param.default is not None:
                self._expr(param.default, set(), None)
        return [param.name for param in params]

    # ---- bodies -----------------------------------------------------------------------------
    def _body(
        self, body: ast.Body, scope: str, group_params: set[str], group: ast.GroupDecl | None
    ) -> dict[str, _Member]:
        members: dict[str, _Member] = {}
        owner = group.name if group is not None else ""
        for stmt in body.instances:
            symbol = Symbol("instance", stmt.name, ("instance", scope, stmt.name))
            members.setdefault(stmt.name, _Member(symbol, stmt.type_name))
            self._define(symbol, self._name_at(stmt.span, stmt.name), stmt, owner)
            self._brackets([stmt.size])
            type_symbol = self.globals.get(stmt.type_name)
            if type_symbol is not None:
                self.index.add(Occurrence(type_symbol, stmt.type_span, False))
            for arg in stmt.args:
                param = Symbol("param", arg.name, ("param", stmt.type_name, arg.name))
                self.index.add(Occurrence(param, self._name_at(arg.span, arg.name), False))
                self._expr(arg.value, group_params, group)
            if stmt.level is not None and stmt.level_span is not None:
                level = Symbol("level", stmt.level, ("level", stmt.level))
                self.index.add(Occurrence(level, stmt.level_span, False))
        for decl in body.priorities:
            symbol = Symbol("priority", decl.name, ("instance", scope, decl.name))
            members.setdefault(decl.name, _Member(symbol, None))
            name_span = self._after("priority", decl.span, decl.name)
            self._define(symbol, name_span, decl, owner)
            ports = ("port", f"priority:{scope}:{decl.name}")
            for slot in decl.slots:
                self._define(Symbol("slot", slot.name, (*ports, slot.name)), slot.span, slot)
            self._brackets([decl.size, *decl.type.dims])
        for edge in body.edges:
            self._endpoint(edge.src, members)
            self._endpoint(edge.dst, members)
            for clause in edge.arbitrations:
                self._endpoint(clause.by, members)
        return members

    def _endpoint(self, ep: ast.Endpoint, members: dict[str, _Member]) -> None:
        member = members.get(ep.instance)
        found = self._match(_ENDPOINT, ep.span)
        if member is None or found is None:
            return
        instance_span, port_span = found
        self.index.add(Occurrence(member.symbol, instance_span, False))
        if member.type_name is None:
            scope = member.symbol.key[1]
            key = ("port", f"priority:{scope}:{ep.instance}", ep.port)
            self.index.add(Occurrence(Symbol("slot", ep.port, key), port_span, False))
            return
        kind: Kind = "export" if member.type_name in self.groups else "port"
        port = Symbol(kind, ep.port, ("port", member.type_name, ep.port))
        self.index.add(Occurrence(port, port_span, False, owner=member.type_name))

    # ---- expressions ------------------------------------------------------------------------
    def _expr(self, expr: ast.Expr, group_params: set[str], group: ast.GroupDecl | None) -> None:
        if isinstance(expr, ast.Ref):
            if expr.name in group_params and group is not None:
                symbol = Symbol("param", expr.name, ("param", group.name, expr.name))
            else:
                symbol = Symbol("const", expr.name, ("const", expr.name))
            self.index.add(Occurrence(symbol, expr.span, False))
        elif isinstance(expr, ast.ListExpr):
            for item in expr.items:
                self._expr(item, group_params, group)
        elif isinstance(expr, ast.BinOp):
            self._expr(expr.left, group_params, group)
            self._expr(expr.right, group_params, group)
        elif isinstance(expr, ast.Neg):
            self._expr(expr.operand, group_params, group)
        elif isinstance(expr, ast.Subscript):
            self._expr(expr.base, group_params, group)
            self._expr(expr.index, group_params, group)

    def _brackets(self, brackets: Iterable[ast.Bracket | None]) -> None:
        for bracket in brackets:
            if bracket is not None and isinstance(bracket.value, str) and not bracket.is_star:
                symbol = Symbol("const", bracket.value, ("const", bracket.value))
                span = self._word_in(bracket.span, bracket.value)
                if span is not None:
                    self.index.add(Occurrence(symbol, span, False))

    # ---- names in the text ------------------------------------------------------------------
    def _define(self, symbol: Symbol, span: Span, node: object, owner: str = "") -> None:
        self.index.add(Occurrence(symbol, span, True, node, owner))

    def _text_from(self, span: Span) -> str:
        lines = self.lines.get(span.file)
        if lines is None or span.line > len(lines):
            return ""
        if span.end_line == span.line:
            return lines[span.line - 1][span.col - 1 : span.end_col - 1]
        first = lines[span.line - 1][span.col - 1 :]
        return "\n".join([first, *lines[span.line : span.end_line]])

    def _offset_span(self, span: Span, start: int, length: int) -> Span:
        """The span `length` characters long `start` characters into `span`'s text."""
        text = self._text_from(span)
        line = span.line + text.count("\n", 0, start)
        newline = text.rfind("\n", 0, start)
        col = span.col + start if newline < 0 else start - newline
        return Span(file=span.file, line=line, col=col, end_line=line, end_col=col + length)

    def _name_at(self, span: Span, name: str) -> Span:
        return Span(
            file=span.file,
            line=span.line,
            col=span.col,
            end_line=span.line,
            end_col=span.col + len(name),
        )

    def _after(self, keyword: str, span: Span, name: str) -> Span:
        match = _AFTER_KEYWORD[keyword].search(self._text_from(span))
        if match is None:
            return self._name_at(span, name)
        return self._offset_span(span, match.start(1), len(name))

    def _word_in(self, span: Span, word: str) -> Span | None:
        match = re.search(rf"\b{re.escape(word)}\b", self._text_from(span))
        return None if match is None else self._offset_span(span, match.start(), len(word))

    def _string_in(self, span: Span) -> Span:
        match = _STRING.search(self._text_from(span))
        if match is None:
            return span
        return self._offset_span(span, match.start(), match.end() - match.start())

    def _match(self, pattern: re.Pattern[str], span: Span) -> tuple[Span, Span] | None:
        match = pattern.match(self._text_from(span))
        if match is None:
            return None
        first = self._offset_span(span, match.start(1), len(match.group(1)))
        second = self._offset_span(span, match.start(2), len(match.group(2)))
        return first, second
