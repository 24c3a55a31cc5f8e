"""The pass rules (docs/language.md, Pass rules): direction per pass, cycles, `delayed`."""

from __future__ import annotations

from behgraph.compiler import compile_text

PRELUDE = """\
rate 100 Hz;
levels low, mid, high;
plant P { impl "t.plant"; sensor out s: float (m); optional control in c: float (m); }
behaviour OS { impl "t.os"; optional sensor in i: float (m); optional sensor in j: float (m);
               sensor out o: float (m); }
behaviour OC { impl "t.oc"; optional control in i: float (m); optional control in j: float (m);
               control out o: float (m); }
plant = P();
"""


def errors(body: str) -> list[tuple[str, int]]:
    offset = PRELUDE.count("\n")
    result = compile_text(PRELUDE + body, "t.beh")
    return [(d.code, d.span.line - offset) for d in result.diagnostics if d.is_error]


def test_sensor_edges_rise_and_may_stay_within_a_level() -> None:
    assert errors("a = OS() at low;\nb = OS() at high;\nc = OS() at high;\n"
                  "a.o -> b.i;\nb.o -> c.i;\n") == []


def test_sensor_edge_downwards_is_a_pass_direction_error() -> None:
    assert errors("a = OS() at low;\nb = OS() at high;\nb.o -> a.i;\n") == [("E302", 3)]


def test_control_edges_descend_and_may_stay_within_a_level() -> None:
    assert errors("a = OC() at low;\nb = OC() at high;\nc = OC() at high;\n"
                  "b.o -> a.i;\nb.o -> c.i;\n") == []


def test_control_edge_upwards_is_a_pass_direction_error() -> None:
    assert errors("a = OC() at low;\nb = OC() at high;\na.o -> b.i;\n") == [("E302", 3)]


def test_plant_edges_are_always_in_the_natural_direction() -> None:
    assert errors("a = OS() at high;\nb = OC() at high;\nplant.s -> a.i;\nb.o -> plant.c;\n") == []


def test_direction_is_checked_through_arbiters() -> None:
    body = ("a = OC() at low;\nb = OC() at high;\nt = OC() at mid;\n"
            "b.o -> t.i suppressed by a.o;\n")
    assert errors(body) == [("E302", 4)]


def test_cycle_within_a_pass_is_reported_with_its_whole_path() -> None:
    body = ("a = OS() at low;\nb = OS() at low;\nc = OS() at low;\n"
            "a.o -> b.i;\nb.o -> c.i;\nc.o -> a.i;\n")
    result = compile_text(PRELUDE + body, "t.beh")
    (cycle,) = [d for d in result.diagnostics if d.code == "E303"]
    assert cycle.message == "cycle in the sense pass: `a` -> `b` -> `c` -> `a`"
    assert [n.split()[0:3] for n in cycle.notes] == [["a.o", "->", "b.i"], ["b.o", "->", "c.i"],
                                                      ["c.o", "->", "a.i"]]
    assert "delayed" in (cycle.hint or "")


def test_self_loop_is_a_cycle() -> None:
    assert errors("a = OC() at low;\na.o -> a.i;\n") == [("E303", 2)]


def test_delayed_edge_breaks_a_cycle_and_may_go_against_the_pass() -> None:
    assert errors("a = OS() at low;\nb = OS() at low;\na.o -> b.i;\nb.o -> a.i delayed;\n") == []
    assert errors("a = OS() at low;\nb = OS() at high;\nb.o -> a.i delayed;\n") == []


def test_cycle_through_an_arbiter() -> None:
    body = ("a = OC() at mid;\nb = OC() at mid;\nz = OC() at high;\n"
            "a.o -> b.i suppressed by z.o;\nb.o -> a.i;\n")
    assert ("E303", 4) in errors(body)


def test_control_may_read_own_sensor_inputs_sense_and_control_are_separate_passes() -> None:
    body = ("behaviour Both { impl \"t\"; optional sensor in s: float (m);"
            " sensor out so: float (m);"
            " optional control in c: float (m); control out co: float (m); }\n"
            "a = Both() at low;\nb = Both() at low;\na.so -> b.s;\nb.co -> a.c;\n")
    assert errors(body) == []
