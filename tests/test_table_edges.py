"""Table edges: `for (row, col, entry) in TABLE: EDGE;` (docs/language.md, "Table edges")."""

from __future__ import annotations

from pathlib import Path

import pytest

from behgraph.authoring.formatter import format_text
from behgraph.compiler import ast, compile_file, compile_text
from behgraph.compiler.parse import parse_text
from behgraph.compiler.schedule import Schedule

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"

HEAD = """
rate 100 Hz;
levels low, high;
plant Rig {
    impl "t.rig";
    sensor out reading: float (m);
    control in command[3]: float (m);
}
behaviour Filter {
    impl "t.filter";
    sensor in raw: float (m);
    optional sensor in peer[2]: float (m);
    optional sensor in veto: float (m);
    sensor out smooth: float (m);
    control out command: float (m);
}
plant = Rig();
f[3] = Filter() at low;
plant.reading -> f[*].raw;
f[*].command -> plant.command[*];
"""


def _copies(schedule: Schedule) -> list[tuple[str, str, bool]]:
    ports = schedule.ports
    return [
        (ports[s.src].path, ports[s.dst].path, s.delayed)
        for s in schedule.steps
        if s.kind == "copy" and ports[s.dst].owner != "plant" and ports[s.src].owner != "plant"
    ]


def _compile(body: str) -> Schedule:
    result = compile_text(HEAD + body, "t.beh")
    assert result.schedule is not None, [f"{d.code} {d.message}" for d in result.diagnostics]
    return result.schedule


def _codes(body: str) -> list[tuple[str, int]]:
    result = compile_text(HEAD + body, "t.beh")
    return [(d.code, d.span.line - HEAD.count("\n")) for d in result.diagnostics if d.span]


def test_a_table_edge_is_the_plain_edges_of_its_entries_in_row_major_order() -> None:
    table = _compile(
        "const PEERS = [[1, 2], [0, 2], [0, 1]];\n"
        "for (k, slot, other) in PEERS:\n"
        "    f[other].smooth -> f[k].peer[slot] delayed;\n"
    )
    plain = _compile(
        "".join(
            f"f[{other}].smooth -> f[{k}].peer[{slot}] delayed;\n"
            for k, row in enumerate([[1, 2], [0, 2], [0, 1]])
            for slot, other in enumerate(row)
        )
    )
    assert _copies(table) == _copies(plain)
    assert _copies(table)[0] == ("f[1].smooth", "f[0].peer[0]", True)


def test_an_entry_of_minus_one_is_a_hole() -> None:
    schedule = _compile(
        "const PEERS = [[1, -1], [-1, -1], [0, 1]];\n"
        "for (k, slot, other) in PEERS: f[other].smooth -> f[k].peer[slot] delayed;\n"
    )
    assert _copies(schedule) == [
        ("f[1].smooth", "f[0].peer[0]", True),
        ("f[0].smooth", "f[2].peer[0]", True),
        ("f[1].smooth", "f[2].peer[1]", True),
    ]


def test_a_flat_list_binds_one_index_and_the_entry() -> None:
    schedule = _compile(
        "const T = [2, 0, 1]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;\n"
    )
    assert _copies(schedule) == [
        ("f[2].smooth", "f[0].veto", True),
        ("f[0].smooth", "f[1].veto", True),
        ("f[1].smooth", "f[2].veto", True),
    ]


def test_a_table_edge_may_carry_arbitration_and_stars() -> None:
    schedule = _compile(
        "g[2] = Filter() at low;\n"
        "plant.reading -> g[*].raw;\n"
        "const T = [1, 0]; for (k, j) in T:\n"
        "    f[j].smooth -> g[k].veto suppressed by f[2].smooth;\n"
        "const U = [0, 1]; for (k, j) in U: f[j].smooth -> g[*].peer[k] delayed;\n"
    )
    suppressions = sorted(a.path for a in schedule.arbiters if a.kind == "suppress")
    assert suppressions == ["g[0].veto:suppress1", "g[1].veto:suppress1"]
    stars = [c for c in _copies(schedule) if ".peer[" in c[1]]
    assert stars == [
        ("f[0].smooth", "g[0].peer[0]", True),
        ("f[0].smooth", "g[1].peer[0]", True),
        ("f[1].smooth", "g[0].peer[1]", True),
        ("f[1].smooth", "g[1].peer[1]", True),
    ]


def test_a_table_edge_inside_a_group_may_use_the_groups_parameter_as_table() -> None:
    schedule = _compile(
        "group Ring {\n"
        "    param order: int[3];\n"
        "    r[3] = Filter() at low;\n"
        "    for (k, j) in order: r[j].smooth -> r[k].veto delayed;\n"
        "    export raw = r[*].raw;\n"
        "    export command = r[*].command;\n"
        "}\n"
        "ring = Ring(order = [1, 2, 0]);\n"
        "plant.reading -> ring.raw[*];\n"
    )
    assert ("ring.r[1].smooth", "ring.r[0].veto", True) in _copies(schedule)


@pytest.mark.parametrize(
    ("body", "code"),
    [
        # E213: the nesting does not fit the names, or rows differ in length
        (
            "const T = [1, 2]; for (k, s, o) in T: f[o].smooth -> f[k].peer[s] delayed;",
            "E213",
        ),
        (
            "const T = [[1], [0, 2]]; for (k, s, o) in T: f[o].smooth -> f[k].peer[s];",
            "E213",
        ),
        # E214: entries are integers (or -1), not lists, strings or booleans
        (
            "const T = [[1], [0]]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;",
            "E214",
        ),
        (
            'const T = [1, "a", 0]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;',
            "E214",
        ),
        (
            "const T = [1, true, 0]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;",
            "E214",
        ),
        (
            "const T = [1, -2, 0]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;",
            "E214",
        ),
        # E215: an entry or an index outside the array it indexes
        ("const T = [1, 3, 0]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;", "E215"),
        (
            "const T = [1, 0, 2]; for (s, o) in T: f[o].smooth -> f[0].peer[s] delayed;",
            "E215",
        ),
        # E216: a name bound twice, or bound and unused
        ("const T = [1, 2, 0]; for (k, k) in T: f[k].smooth -> f[k].veto delayed;", "E216"),
        ("const T = [1, 2, 0]; for (k, other) in T: f[other].smooth -> f[0].veto delayed;", "E216"),
        # the table is a name like any other: unknown names are E107
        ("for (k, other) in PERS: f[other].smooth -> f[k].veto delayed;", "E107"),
    ],
)
def test_each_mistake_gives_its_code_once_on_the_table_edges_line(body: str, code: str) -> None:
    errors = [(c, line) for c, line in _codes(body + "\n") if c.startswith("E")]
    assert errors == [(code, 1)]


def test_a_rejected_table_edge_leaves_its_ports_unreported() -> None:
    found = _codes(
        "const T = [1, 2.5, 0]; for (k, other) in T: f[other].smooth -> f[k].veto delayed;\n"
    )
    assert [c for c, _ in found] == ["E214"]  # no W301 for the `smooth` outputs


def test_the_walk_level_states_the_neighbour_relation_once() -> None:
    """The neighbour edges of lauron.beh are exactly NEIGHBOURS, slot by slot, the diagonal
    edges exactly DIAGONALS, and walk.beh writes each relation as one table edge over the table
    that also gives each step its neighbours (its diagonal)."""
    schedule = compile_file(str(GRAPHS / "lauron.beh")).schedule
    assert schedule is not None
    step = next(i for i in schedule.instances if i.path.endswith("step[0]")).path[: -len("[0]")]
    table = [
        next(i for i in schedule.instances if i.path == f"{step}[{leg}]").params["neighbours"]
        for leg in range(6)
    ]
    expected = [
        (f"{step}[{other}].support_progress", f"{step}[{leg}].neighbour[{slot}]", True)
        for leg, row in enumerate(table)
        for slot, other in enumerate(row)
        if other != -1
    ]
    assert len(expected) == 14
    neighbour_copies = [c for c in _copies(schedule) if ".neighbour[" in c[1]]
    assert neighbour_copies == expected
    diagonals = [
        next(i for i in schedule.instances if i.path == f"{step}[{leg}]").params["diagonal"]
        for leg in range(6)
    ]
    expected_diagonals = [
        (f"{step}[{other}].support_progress", f"{step}[{leg}].diagonal_progress", True)
        for leg, other in enumerate(diagonals)
        if other != -1
    ]
    assert len(expected_diagonals) == 4
    assert [c for c in _copies(schedule) if ".diagonal_progress" in c[1]] == expected_diagonals
    module, _ = parse_text((GRAPHS / "levels" / "walk.beh").read_text(), "walk.beh")
    assert module is not None
    (walk,) = module.groups
    # its plain edges (the support polygon's, support.py) carry no neighbour or diagonal
    assert {e.dst.port for e in walk.edges} == {"progress", "lift_margin"}
    assert [t.table for t in walk.table_edges] == ["NEIGHBOURS", "DIAGONALS"]


def test_the_ast_round_trips_through_json() -> None:
    module, _ = parse_text("for (a, b, c) in T: x[c].o -> y[a].i[b] delayed;\n", "t.beh")
    assert module is not None
    (stmt,) = module.table_edges
    assert stmt.names == ["a", "b", "c"] and stmt.table == "T" and stmt.edge.delayed
    assert ast.Module.model_validate_json(module.model_dump_json()) == module


def test_fmt_puts_the_edge_on_its_own_line_and_round_trips() -> None:
    text = "for(a,b ,c)in T :x[c].o->y[a].i[b]suppressed by z.q for 2 cycles inhibited by w.e;\n"
    formatted = format_text(text)
    assert formatted == (
        "for (a, b, c) in T:\n"
        "    x[c].o -> y[a].i[b]\n"
        "        suppressed by z.q for 2 cycles\n"
        "        inhibited by w.e;\n"
    )
    assert format_text(formatted) == formatted
    assert format_text("for (a, b) in T: x[b].o -> y[a].i;\n") == (
        "for (a, b) in T:\n    x[b].o -> y[a].i;\n"
    )


def test_for_starts_a_table_edge_so_it_is_no_instance_name_there() -> None:
    result = compile_text(HEAD + "for = Filter() at low;\n", "t.beh")
    assert [d.code for d in result.diagnostics] == ["E001"]


def test_the_drawing_shows_the_expanded_neighbour_edges() -> None:
    from behgraph.authoring.drawing import build_drawing

    schedule = compile_file(str(GRAPHS / "lauron.beh")).schedule
    assert schedule is not None
    folded = [e for e in build_drawing(schedule).edges if e.src[1] == "support_progress"]
    assert [(e.dst[1], e.delayed, e.count) for e in folded] == [
        ("progress[*]", True, 6),  # the support polygon's (support.py)
        ("neighbour[*]", True, 14),
        ("diagonal_progress", True, 4),
    ]
    expanded = build_drawing(schedule, expand=True).edges
    pairs = {(e.src[0], e.dst) for e in expanded if e.src[1] == "support_progress"}
    assert ("lower.walk.step[3]", ("lower.walk.step[0]", "neighbour[1]")) in pairs
    assert ("lower.walk.step[5]", ("lower.walk.step[0]", "diagonal_progress")) in pairs
    assert len(pairs) == 24  # 14 neighbour, 4 diagonal, 6 to the support polygon
