"""Hover: what a name is, as the compiler knows it. A port's class, type, unit and comment; an
instance's type, level, rate and parameter values; a constant's value; a priority module's slots
in order; a suppression or inhibition clause with its timeout in base cycles."""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any

from behgraph.compiler import ast
from behgraph.compiler.graph import FlatInstance, Graph
from behgraph.compiler.symbols import Occurrence
from behgraph.compiler.wording import number_text, type_ref_text
from behgraph.lsp.documents import Analysis
from behgraph.lsp.navigation import definition_of
from behgraph.lsp.positions import text_lines

_COMMENT = re.compile(r"^\s*//\s?(.*)$")
_TRAILING = re.compile(r"//\s?(.*)$")


def hover_text(analysis: Analysis, line: int, col: int) -> str | None:
    """Markdown for the thing at (line, col) of the analysed file, if it is a name or a
    suppression / inhibition clause."""
    occurrence = analysis.index.at(analysis.path, line, col)
    if occurrence is not None:
        definition = definition_of(analysis, occurrence)
        node = definition.node if definition is not None else None
        return _describe(analysis, occurrence, definition, node)
    clause = _clause_at(analysis, line, col)
    return _clause_text(analysis, *clause) if clause is not None else None


def _describe(
    analysis: Analysis, occurrence: Occurrence, definition: Occurrence | None, node: object
) -> str | None:
    owner = definition.owner if definition is not None else ""
    describe = _TEXT_OF.get(type(node))
    if describe is not None:
        text = describe(analysis, node, owner)
    elif occurrence.symbol.kind == "import":
        text = f"imports `{occurrence.owner}`"
    else:
        return None
    comment = _comment(analysis, definition)
    return text + (f"\n\n{comment}" if comment else "")


def _const_text(analysis: Analysis, const: ast.ConstDecl, owner: str) -> str:
    value = analysis.result.constants.get(const.name)
    shown = "could not be evaluated" if value is None else f"`{_value_text(value)}`"
    return f"```beh\nconst {const.name}\n```\nvalue: {shown}"


def _group_text(analysis: Analysis, group: ast.GroupDecl, owner: str) -> str:
    exports = ", ".join(f"`{e.name}`" for e in group.exports) or "nothing"
    params = ", ".join(f"`{p.name}`" for p in group.params) or "none"
    return f"```beh\ngroup {group.name}\n```\nparameters: {params}; exports: {exports}"


def _export_text(analysis: Analysis, export: ast.ExportStmt, owner: str) -> str:
    targets = ", ".join(f"`{t}`" for t in export.targets)
    return f"```beh\nexport {export.name}\n```\nof group `{owner}`: aliases {targets}"


def _param_text(analysis: Analysis, param: ast.ParamDecl, owner: str) -> str:
    default = f" = {_expr_text(analysis, param.default)}" if param.default is not None else ""
    return f"```beh\nparam {param.name}: {_type_text_of(param.type)}{default}\n```\nof `{owner}`"


def _port_text(analysis: Analysis, port: ast.PortDecl, owner: str) -> str:
    optional = "optional " if port.optional else ""
    size = f"[{port.size.value}]" if port.size is not None else ""
    port_class = port.port_class.value.replace("_", " ")
    unit = f"unit: {port.type.unit}" if port.type.unit else "no unit"
    required = (
        ("optional input" if port.optional else "required input")
        if port.port_class.is_input
        else "output"
    )
    return (
        f"```beh\n{optional}{port_class} {port.name}{size}: {_type_text_of(port.type)}\n```\n"
        f"port of `{owner}`: {port_class}, type `{type_ref_text(port.type)}`, {unit}; {required}"
        + (f"; a port array of {port.size.value}" if port.size is not None else "")
    )


def _instance_text(analysis: Analysis, stmt: ast.InstanceStmt, owner: str) -> str:
    size = f"[{stmt.size.value}]" if stmt.size is not None else ""
    head = f"```beh\n{stmt.name}{size} = {stmt.type_name}(…)\n```\n"
    graph = analysis.result.graph
    flats = [i for i in graph.instances if i.span == stmt.span] if graph is not None else []
    if not flats:
        if stmt.type_name in {g.name for m in analysis.modules for g in m.groups}:
            return head + f"instance of group `{stmt.type_name}`"
        return head + f"instance of `{stmt.type_name}`"
    assert graph is not None
    first = flats[0]
    lines = [f"type `{first.type_name}` (implementation `{first.impl}`)"]
    if first.is_plant:
        lines.append("the plant: below every level")
    else:
        rate = graph.base_rate_hz / first.divisor
        lines.append(
            f"level `{graph.level_name(first.level)}`, {number_text(rate)} Hz"
            + (f" (every {first.divisor} base cycles)" if first.divisor > 1 else "")
        )
    if len(flats) > 1:
        lines.append(f"{len(flats)} instances: `{flats[0].path}` … `{flats[-1].path}`")
    lines.extend(_param_lines(flats))
    return head + "\n\n".join(lines)


def _param_lines(flats: list[FlatInstance]) -> list[str]:
    if not flats[0].params:
        return []
    rows = ["| parameter | value |", "|---|---|"]
    for name, value in flats[0].params.items():
        values = [flat.params.get(name) for flat in flats]
        if all(v == value for v in values):
            shown = f"`{_value_text(value)}`"
        else:
            shown = ", ".join(f"`{_value_text(v)}`" for v in values[:6])
            shown += " …" if len(values) > 6 else ""
        rows.append(f"| `{name}` | {shown} |")
    return ["\n".join(rows)]


def _priority_text(analysis: Analysis, decl: ast.PriorityDecl, owner: str) -> str:
    order = " > ".join(f"`{slot.name}`" for slot in decl.slots)
    size = f"[{decl.size.value}]" if decl.size is not None else ""
    return (
        f"```beh\npriority {decl.name}{size}: {decl.port_class} {_type_text_of(decl.type)}\n```\n"
        f"slots, highest priority first: {order}\n\n"
        "each cycle `out` carries the message of the highest-priority slot that holds one "
        "(nothing if none does)"
    )


def _type_text(analysis: Analysis, decl: ast.BehaviourDecl, owner: str) -> str:
    keyword = "plant" if decl.is_plant else "behaviour"
    impl = decl.impls[0].name if decl.impls else "(none)"
    ports = "\n".join(
        f"- {p.port_class.value.replace('_', ' ')} `{p.name}`: `{_type_text_of(p.type)}`"
        for p in decl.ports
    )
    params = ", ".join(f"`{p.name}`" for p in decl.params) or "none"
    head = f"```beh\n{keyword} {decl.name}\n```\n"
    return head + f"implementation `{impl}`; parameters: {params}\n\n{ports}"


def _level_text(analysis: Analysis, level: ast.LevelDecl, owner: str) -> str:
    graph = analysis.result.graph
    base = graph.base_rate_hz if graph is not None else 100.0
    rate = base
    if level.rate is not None:
        rate = base / level.rate.value if level.rate.kind == "every" else level.rate.value
    position = ""
    if graph is not None and level.name in graph.levels:
        position = (
            f" (level {graph.levels.index(level.name) + 1} of {len(graph.levels)}, bottom up)"
        )
    return f"level `{level.name}`{position}: {number_text(rate)} Hz"


def _slot_text(analysis: Analysis, slot: ast.Slot, owner: str) -> str:
    return f"slot `{slot.name}`"


_TEXT_OF: dict[type, Callable[[Analysis, Any, str], str]] = {
    ast.PortDecl: _port_text,
    ast.InstanceStmt: _instance_text,
    ast.ConstDecl: _const_text,
    ast.PriorityDecl: _priority_text,
    ast.BehaviourDecl: _type_text,
    ast.GroupDecl: _group_text,
    ast.ExportStmt: _export_text,
    ast.ParamDecl: _param_text,
    ast.LevelDecl: _level_text,
    ast.Slot: _slot_text,
}


def _clause_at(
    analysis: Analysis, line: int, col: int
) -> tuple[ast.EdgeStmt, ast.Arbitration] | None:
    root = analysis.module_of(analysis.path)
    if root is None:
        return None
    bodies: list[ast.Body] = [root, *root.groups]
    for body in bodies:
        for edge in body.edges:
            for clause in edge.arbitrations:
                span = clause.span
                inside = (span.line, span.col) <= (line, col) <= (span.end_line, span.end_col)
                if inside:
                    return edge, clause
    return None


def _clause_text(analysis: Analysis, edge: ast.EdgeStmt, clause: ast.Arbitration) -> str:
    cycles = _timeout_cycles(analysis.result.graph, clause)
    by, src, dst = f"`{clause.by}`", f"`{edge.src}`", f"`{edge.dst}`"
    if clause.kind == "suppress":
        what = (
            f"**suppression**: in a cycle when {by} holds a message, {dst} receives that message "
            f"instead of {src}'s"
        )
    else:
        what = (
            f"**inhibition**: in a cycle when {by} holds a message (any value), {dst} receives "
            f"nothing from {src}"
        )
    if cycles:
        hold = (
            f"; for {cycles} base cycle{'s' if cycles != 1 else ''} after {by}'s last message "
            f"{src}'s messages stay blocked"
        )
    else:
        hold = f"; without a timeout {src}'s message passes again in the next cycle"
    return what + hold + f".\n\nlater clauses wrap earlier ones: the last sits nearest {dst}"


def _timeout_cycles(graph: Graph | None, clause: ast.Arbitration) -> int:
    if graph is not None:
        for arbiter in graph.arbiters:
            if arbiter.span == clause.span and arbiter.timeout is not None:
                return arbiter.timeout.cycles or 0
    spec = clause.timeout
    if spec is None:
        return 0
    rate = graph.base_rate_hz if graph is not None else 100.0
    return int(spec.value) if spec.unit == "cycles" else math.ceil(spec.value * rate - 1e-9)


def _comment(analysis: Analysis, definition: Occurrence | None) -> str:
    """The `//` comment lines right above a declaration, or the one trailing it."""
    if definition is None:
        return ""
    text = analysis.result.sources.get(definition.span.file)
    if text is None:
        return ""
    lines = text_lines(text)
    k = definition.span.line - 1
    trailing = _TRAILING.search(lines[k]) if k < len(lines) else None
    above: list[str] = []
    j = k - 1
    while j >= 0 and (match := _COMMENT.match(lines[j])) is not None:
        above.insert(0, match.group(1))
        j -= 1
    if trailing is not None:
        return trailing.group(1).strip()
    return "\n".join(above).strip()


def _type_text_of(ref: ast.TypeRef) -> str:
    unit = f" ({ref.unit})" if ref.unit else ""
    return type_ref_text(ref) + unit


def _expr_text(analysis: Analysis, expr: ast.Expr) -> str:
    text = analysis.result.sources.get(expr.span.file, "")
    lines = text_lines(text)
    span = expr.span
    if span.line == span.end_line and span.line <= len(lines):
        return lines[span.line - 1][span.col - 1 : span.end_col - 1]
    return "…"


def _value_text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return number_text(value)
    if isinstance(value, list):
        return "[" + ", ".join(_value_text(v) for v in value) + "]"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)
