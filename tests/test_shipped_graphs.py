"""The shipped graphs compose groups: no wiring statement is written twice.

Every `.beh` file under graphs/ is parsed; each edge, table edge, priority module and behaviour
instance statement is normalised (comments dropped, whitespace collapsed) and must appear once
across all of them. Two kinds of statement are how a graph file composes and connects, and may
repeat: a group instance (`lower = FourLevels(...);` — the composition itself) and a statement
naming the plant instance (`plant = Lauron();`, `plant.foot_force[*] -> ...`): the plant cannot
sit inside a group, its path `plant` is what recordings and the run side address.
"""

from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path

from behgraph.compiler import ast
from behgraph.compiler.parse import parse_text
from behgraph.compiler.span import Span

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
SHIPPED = sorted(GRAPHS.rglob("*.beh"))
PLANT = "plant"


def _modules() -> list[tuple[Path, str, ast.Module]]:
    parsed = []
    for path in SHIPPED:
        text = path.read_text(encoding="utf-8")
        module, diagnostics = parse_text(text, str(path))
        assert module is not None, diagnostics
        parsed.append((path, text, module))
    return parsed


def _text(source: str, span: Span) -> str:
    lines = source.splitlines()[span.line - 1 : span.end_line]
    lines[-1] = lines[-1][: span.end_col - 1]
    lines[0] = lines[0][span.col - 1 :]
    code = re.sub(r"//[^\n]*|/\*.*?\*/", " ", "\n".join(lines), flags=re.S)
    return re.sub(r"\s+", " ", code).strip()


def _names_the_plant(stmt: object) -> bool:
    if isinstance(stmt, ast.InstanceStmt):
        return stmt.name == PLANT
    if isinstance(stmt, ast.TableEdge):
        stmt = stmt.edge
    if isinstance(stmt, ast.EdgeStmt):
        ends = [stmt.src, stmt.dst, *(a.by for a in stmt.arbitrations)]
        return any(end.instance == PLANT for end in ends)
    return False


def _wiring_statements() -> dict[str, list[str]]:
    """Normalised statement -> where it is written (file:line), for every counted statement."""
    modules = _modules()
    groups = {group.name for _, _, module in modules for group in module.groups}
    where: dict[str, list[str]] = defaultdict(list)
    for path, text, module in modules:
        for body in [module, *module.groups]:
            statements: list[object] = [
                *(i for i in body.instances if i.type_name not in groups),
                *body.edges,
                *body.table_edges,
                *body.priorities,
            ]
            for stmt in statements:
                if _names_the_plant(stmt):
                    continue
                span: Span = stmt.span  # type: ignore[attr-defined]
                rel = path.relative_to(GRAPHS.parent)
                where[_text(text, span)].append(f"{rel}:{span.line}")
    return where


def test_every_shipped_graph_file_is_checked() -> None:
    names = {path.relative_to(GRAPHS).as_posix() for path in SHIPPED}
    assert {"lauron.beh", "four_levels.beh", "balance_only.beh", "rotation.beh"} <= names
    assert {f"levels/{level}.beh" for level in ("legs", "balance", "walk", "drive")} <= names


def test_no_wiring_statement_is_written_twice() -> None:
    twice = {stmt: places for stmt, places in _wiring_statements().items() if len(places) > 1}
    assert twice == {}


def test_the_check_finds_a_copied_statement(tmp_path: Path) -> None:
    """The normalisation sees through layout and comments: a copied edge is found."""
    text = "a.x -> b.y;   // one\n a.x   ->\n   b.y; /* two */\n"
    module, _ = parse_text(text, "t.beh")
    assert module is not None
    assert {_text(text, edge.span) for edge in module.edges} == {"a.x -> b.y;"}


def test_each_level_file_exports_a_group() -> None:
    for path, _, module in _modules():
        if path.parent.name == "levels":
            assert module.groups and all(group.exports for group in module.groups), path
