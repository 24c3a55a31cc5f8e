"""Table edges: `for (row, col, entry) in TABLE: EDGE;` written once, wired once per table entry.

A table is a constant (or group parameter) holding integers nested `n - 1` lists deep for the
`n` names the `for` binds: the first `n - 1` names take the indices of an entry, the last its
value. Entries are visited in row-major order; an entry of -1 is a hole (no edge), as in the
walk level's neighbour table. The edge's brackets may use the bound names wherever an integer
index may stand; each visit gives a plain edge with those brackets replaced by integers, which
the ordinary wiring then checks and wires. docs/language.md, "Table edges".
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostics, Label
from behgraph.compiler.expressions import Env, EvalError, Value
from behgraph.compiler.graph import Graph
from behgraph.compiler.scope import PortInfo, PortSel, Scope
from behgraph.compiler.wiring import Wiring

HOLE = -1


@dataclass(frozen=True)
class TableEntry:
    """One visit of a table edge: the bound names' values and where the entry sits."""

    values: dict[str, int]
    cell: str  # e.g. "[2][1]"


def check_names(stmt: ast.TableEdge) -> EvalError | None:
    """E216: a name bound twice, or bound but used in no bracket of the edge."""
    used = {b.value for _, _, b in bound_brackets(stmt.edge, set(stmt.names))}
    for k, bound in enumerate(stmt.bound):
        name, span = bound.name, bound.span
        if name in stmt.names[:k]:
            return EvalError(
                "E216",
                f"`{name}` is bound twice by this `for`",
                span,
                hint="give each index and the entry its own name",
            )
        if name not in used:
            return EvalError(
                "E216",
                f"`{name}` is bound but no index of the edge uses it",
                span,
                hint=f"use `[{name}]` in an endpoint, or write a plain edge",
            )
    return None


def entries(stmt: ast.TableEdge, table: Value) -> list[TableEntry]:
    """Every non-hole entry of `table`, row-major; E213 (shape) or E214 (entry) otherwise."""
    depth = len(stmt.names) - 1
    found: list[TableEntry] = []
    _walk(stmt, table, depth, [], found)
    return found


def _walk(
    stmt: ast.TableEdge, value: Value, depth: int, at: list[int], found: list[TableEntry]
) -> None:
    cell = "".join(f"[{k}]" for k in at)
    if depth == 0:
        if isinstance(value, bool) or not isinstance(value, int) or value < HOLE:
            raise EvalError(
                "E214",
                f"`{stmt.table}{cell}` is {value!r}: a table entry must be an integer index "
                f"or {HOLE} (no edge)",
                stmt.table_span,
                hint="write integer indices; -1 marks a hole",
            )
        if value != HOLE:
            found.append(TableEntry(dict(zip(stmt.names, [*at, value], strict=True)), cell))
        return
    if not isinstance(value, list):
        raise _shape(stmt, f"`{stmt.table}{cell}` is {value!r}, not a list")
    lengths = {len(item) for item in value if isinstance(item, list)}
    if depth > 1 and len(lengths) > 1:
        raise _shape(stmt, f"the rows of `{stmt.table}{cell}` differ in length")
    for k, item in enumerate(value):
        _walk(stmt, item, depth - 1, [*at, k], found)


def _shape(stmt: ast.TableEdge, what: str) -> EvalError:
    depth = len(stmt.names) - 1
    nesting = (
        "a list of integers" if depth == 1 else f"lists nested {depth} deep, rows of one length"
    )
    return EvalError(
        "E213",
        f"{what}: `for ({', '.join(stmt.names)})` needs {nesting}",
        stmt.table_span,
        hint=f"{len(stmt.names)} names bind {depth} indices and the entry",
    )


def bound_brackets(
    edge: ast.EdgeStmt, names: set[str]
) -> list[tuple[ast.Endpoint, str, ast.Bracket]]:
    """The brackets of the edge that use a bound name: (endpoint, "instance"|"port", bracket)."""
    found = []
    for ep in endpoints(edge):
        for part, bracket in (("instance", ep.instance_index), ("port", ep.port_index)):
            if bracket is not None and isinstance(bracket.value, str) and bracket.value in names:
                found.append((ep, part, bracket))
    return found


def endpoints(edge: ast.EdgeStmt) -> list[ast.Endpoint]:
    return [edge.src, edge.dst, *(clause.by for clause in edge.arbitrations)]


def substituted(edge: ast.EdgeStmt, values: dict[str, int]) -> ast.EdgeStmt:
    """The edge with every bracket naming a bound name replaced by its integer (spans kept)."""

    def bracket(b: ast.Bracket | None) -> ast.Bracket | None:
        if b is None or not isinstance(b.value, str) or b.value not in values:
            return b
        return b.model_copy(update={"value": values[b.value]})

    def endpoint(ep: ast.Endpoint) -> ast.Endpoint:
        return ep.model_copy(
            update={
                "instance_index": bracket(ep.instance_index),
                "port_index": bracket(ep.port_index),
            }
        )

    clauses = [c.model_copy(update={"by": endpoint(c.by)}) for c in edge.arbitrations]
    return edge.model_copy(
        update={"src": endpoint(edge.src), "dst": endpoint(edge.dst), "arbitrations": clauses}
    )


class TableElaboration(Protocol):
    """What wiring a table edge needs from the elaborator."""

    diags: Diagnostics
    graph: Graph
    port_infos: dict[str, dict[str, PortInfo] | None]
    consts: dict[str, ast.ConstDecl]
    wiring: Wiring

    def report(self, exc: EvalError) -> None: ...


def wire_table_edge(
    elaboration: TableElaboration, stmt: ast.TableEdge, scope: Scope, env: Env
) -> None:
    """Check the names and the table, then wire one plain edge per entry. An entry that indexes
    outside its array is E215 (that entry is not wired); the first entry whose edge the wiring
    rejects ends the expansion, since every later entry would repeat the same error."""
    try:
        table = env.lookup(stmt.table, stmt.table_span)
        problem = check_names(stmt)
        if problem is not None:
            raise problem
        found = entries(stmt, table)
    except EvalError as exc:
        elaboration.report(exc)
        _excuse(elaboration, stmt.edge, scope)
        return
    for entry in found:
        if not _in_range(elaboration, stmt, entry, scope):
            continue
        before = len(elaboration.diags.items)
        elaboration.wiring.edge(substituted(stmt.edge, entry.values), scope)
        if any(d.is_error for d in elaboration.diags.items[before:]):
            return


def _excuse(elaboration: TableElaboration, edge: ast.EdgeStmt, scope: Scope) -> None:
    """A rejected table edge: the ports it names are not reported unconnected (W301, E305);
    their being unconnected follows from the error already reported."""
    for ep in endpoints(edge):
        member = scope.members.get(ep.instance)
        if member is None or member.kind != "behaviour":
            continue
        for element in member.elements:
            assert isinstance(element, int)  # a behaviour member's elements: instance indices
            ports = elaboration.graph.instances[element].ports
            elaboration.graph.excused.update(
                port_id
                for name, port_id in ports.items()
                if name == ep.port or name.startswith(ep.port + "[")
            )


def _in_range(
    elaboration: TableElaboration, stmt: ast.TableEdge, entry: TableEntry, scope: Scope
) -> bool:
    for ep, part, bracket in bound_brackets(stmt.edge, set(stmt.names)):
        size = _bound_size(elaboration, ep, part, scope)
        value = entry.values[str(bracket.value)]
        if size is None or 0 <= value < size:
            continue  # not an array: the wiring reports it
        name = ep.instance if part == "instance" else ep.port
        decl = elaboration.consts.get(stmt.table)
        elaboration.diags.error(
            "E215",
            f"`{bracket.value}` = {value} (from `{stmt.table}{entry.cell}`) is out of range "
            f"for `{name}` of {size}",
            bracket.span,
            labels=[Label(span=decl.span, message="the table")] if decl is not None else [],
            hint=f"entries indexing `{name}` lie between 0 and {size - 1} (-1: no edge)",
        )
        return False
    return True


def _bound_size(
    elaboration: TableElaboration, ep: ast.Endpoint, part: str, scope: Scope
) -> int | None:
    """The size of the array that a bound bracket indexes (None: not an array, or unknown)."""
    member = scope.members.get(ep.instance)
    if member is None or member.kind == "error" or not member.elements:
        return None
    if part == "instance":
        return len(member.elements) if member.is_array else None
    element = member.elements[0]
    if member.kind == "behaviour":
        assert isinstance(element, int)
        type_name = elaboration.graph.instances[element].type_name
        info = (elaboration.port_infos.get(type_name) or {}).get(ep.port)
        return info.size if info is not None else None
    if member.kind == "group":
        exports: dict[str, PortSel | None] = element  # type: ignore[assignment]
        sel = exports.get(ep.port)
        return len(sel.elements) if sel is not None and sel.is_array else None
    return None
