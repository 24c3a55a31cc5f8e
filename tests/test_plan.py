"""The planner (docs/schedule.md): step order, arbiters, delays, divisors, determinism."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from behgraph.cli.plan import plan_text
from behgraph.compiler import compile_file, compile_text
from behgraph.compiler import schedule as s

ROOT = Path(__file__).parent.parent

GRAPH = """\
rate 100 Hz;
levels low, mid every 2, high;
plant P { impl "t.plant"; sensor out s: float; control in c: float; }
behaviour Sn { impl "t.sn"; optional sensor in i: float; optional sensor in j: float;
              sensor out o: float; }
behaviour Ct { impl "t.ct"; optional control in i: float; control out o: float; }
plant = P();
top = Ct() at high;
b = Sn() at mid;
a = Sn() at low;
low_ctl = Ct() at low;
late = Ct() at high every 5;
plant.s -> a.i;
a.o -> b.i;
top.o -> low_ctl.i suppressed by late.o for 0.05 s;
low_ctl.o -> plant.c;
b.o -> a.j delayed;
"""

GOLDEN = """\
    0  sense    low          copy        b.o -> a.j  (previous cycle)
    1  sense    plant        plant_read  plant
    2  sense    low          copy        plant.s -> a.i
    3  sense    low          sense       a
    4  sense    low          sense       low_ctl
    5  sense    mid          copy        a.o -> b.i
    6  sense    mid          sense       b  (every 2)
    7  sense    high         sense       top
    8  sense    high         sense       late  (every 5)
    9  control  high         control     top
   10  control  high         control     late  (every 5)
   11  control  mid          control     b  (every 2)
   12  control  low          control     a
   13  control  low          copy        late.o -> low_ctl.i:suppress1.suppressor
   14  control  low          copy        top.o -> low_ctl.i:suppress1.subsumed
   15  control  low          arbitrate   {ARBITRATE}
   16  control  low          copy        low_ctl.i:suppress1.out -> low_ctl.i
   17  control  low          control     low_ctl
   18  control  plant        copy        low_ctl.o -> plant.c
   19  control  plant        plant_write plant
""".format(ARBITRATE="low_ctl.i:suppress1  suppress(suppressor, subsumed) for 0.05 s")


def compiled(text: str = GRAPH) -> s.Schedule:
    result = compile_text(text, "t.beh")
    assert result.ok, result.diagnostics
    assert result.schedule is not None
    return result.schedule


def test_golden_plan() -> None:
    lines = plan_text(compiled()).splitlines()[3:]
    assert "\n".join(lines) + "\n" == GOLDEN


def test_sense_bottom_up_control_top_down_plant_at_both_ends() -> None:
    schedule = compiled()
    order = schedule.levels
    kinds = [st.kind for st in schedule.steps if not (st.kind == "copy" and st.delayed)]
    assert kinds[0] == "plant_read" and kinds[-1] == "plant_write"
    sense = [order.index(st.level) for st in schedule.steps if st.kind == "sense"]
    control = [order.index(st.level) for st in schedule.steps if st.kind == "control"]
    assert sense == sorted(sense) and control == sorted(control, reverse=True)


def test_ties_are_broken_by_declaration_order() -> None:
    schedule = compiled()
    paths = [schedule.instances[st.instance].path for st in schedule.steps if st.kind == "sense"]
    assert paths.index("top") < paths.index("late")
    assert paths.index("a") < paths.index("low_ctl")


def test_dependencies_within_a_level_order_the_steps() -> None:
    text = GRAPH.replace("b = Sn() at mid;", "b = Sn() at low;").replace(
        "a = Sn() at low;", "a = Sn() at low;\nfirst = Sn() at low;")
    schedule = compiled(text)
    paths = [schedule.instances[st.instance].path for st in schedule.steps if st.kind == "sense"]
    # b is declared before a but reads a's output in the same level: a runs first
    assert paths.index("a") < paths.index("b")


def test_copies_and_arbiters_come_right_before_their_consumer() -> None:
    schedule = compiled()
    steps = schedule.steps
    (arbitrate,) = [k for k, st in enumerate(steps) if st.kind == "arbitrate"]
    arbiter = schedule.arbiters[steps[arbitrate].arbiter]
    assert [steps[arbitrate - 2].dst, steps[arbitrate - 1].dst] == arbiter.inputs
    assert steps[arbitrate + 1].src == arbiter.output
    assert steps[arbitrate + 2].kind == "control"
    assert schedule.instances[steps[arbitrate + 2].instance].path == "low_ctl"
    assert arbiter.level == "low"


NESTED = """\
rate 100 Hz;
levels low, high;
plant P { impl "t.plant"; sensor out s: float; control in c: float; }
behaviour Ct { impl "t.ct"; optional control in i: float; optional control in j: float;
               control out o: float; control out busy: bool; }
plant = P();
top = Ct() at high;
late = Ct() at high;
low_ctl = Ct() at low;
priority p: control float = first > second;
top.o -> p.first inhibited by late.busy;
late.o -> p.second suppressed by top.o;
p.out -> low_ctl.i;
late.o -> low_ctl.j inhibited by top.busy;
low_ctl.o -> plant.c;
"""


def _consumer_inputs(schedule: s.Schedule, position: int) -> set[int]:
    step = schedule.steps[position]
    if isinstance(step, s.ArbitrateStep):
        return set(schedule.arbiters[step.arbiter].inputs)
    assert isinstance(step, s.ControlStep)
    return set(schedule.instances[step.instance].ports.values())


def test_input_copies_come_right_before_their_consumer_even_behind_nested_arbiters() -> None:
    schedule = compiled(NESTED)
    steps = schedule.steps
    consumers = [k for k, st in enumerate(steps) if st.kind in ("arbitrate", "control")]
    assert len([k for k in consumers if steps[k].kind == "arbitrate"]) == 4
    for position in consumers:
        inputs = _consumer_inputs(schedule, position)
        feeding = [
            k for k, st in enumerate(steps)
            if isinstance(st, s.CopyStep) and not st.delayed and st.dst in inputs
        ]
        # the copies into this step's inputs are the steps right before it, nothing between
        assert feeding == list(range(position - len(feeding), position)), steps[position]


def test_an_inhibitor_port_has_its_writers_type() -> None:
    schedule = compiled(NESTED)
    types = {p.path: p.type for p in schedule.ports}
    assert types["p.first:inhibit1.inhibitor"] == s.PortType(base="bool")
    assert types["p.first:inhibit1.subsumed"] == s.PortType(base="float")
    assert types["p.first:inhibit1.out"] == s.PortType(base="float")
    assert types["p.second:suppress1.suppressor"] == s.PortType(base="float")


def test_suppression_arbiter_form() -> None:
    (arbiter,) = compiled().arbiters
    ports = compiled().ports
    assert arbiter.kind == "suppress" and arbiter.port_class == "control"
    assert [ports[i].name for i in arbiter.inputs] == ["suppressor", "subsumed"]
    assert arbiter.timeout == s.Timeout(value=0.05, unit="s", cycles=5)


def test_priority_slots_are_inputs_in_priority_order() -> None:
    text = GRAPH.replace(
        "top.o -> low_ctl.i suppressed by late.o for 0.05 s;",
        "priority p: control float = first > second;\nlate.o -> p.first;\ntop.o -> p.second;\n"
        "p.out -> low_ctl.i;")
    schedule = compiled(text)
    (arbiter,) = schedule.arbiters
    assert arbiter.kind == "priority" and arbiter.timeout is None
    assert [schedule.ports[i].name for i in arbiter.inputs] == ["first", "second"]
    assert schedule.ports[arbiter.output].name == "out"


def test_delayed_copies_come_first() -> None:
    steps = compiled().steps
    assert steps[0].kind == "copy" and steps[0].delayed
    assert not any(st.kind == "copy" and st.delayed for st in steps[1:])


def test_divisors_mark_multirate_steps() -> None:
    schedule = compiled()
    divisors = {schedule.instances[st.instance].path: st.divisor for st in schedule.steps
                if st.kind in ("sense", "control")}
    assert divisors == {"a": 1, "low_ctl": 1, "b": 2, "top": 1, "late": 5}
    assert all(st.divisor == 1 for st in schedule.steps if st.kind in ("copy", "arbitrate"))


def test_port_arrays_expand_to_indexed_ports() -> None:
    result = compile_file(str(ROOT / "examples" / "hello.beh"))
    plant = next(i for i in result.schedule.instances if i.is_plant)
    assert [f"joint_targets[{k}]" in plant.ports for k in range(6)] == [True] * 6


def test_schedule_round_trips_through_json() -> None:
    schedule = compiled()
    assert s.Schedule.from_json(schedule.to_json()) == schedule
    assert s.Schedule.from_json(schedule.to_json()).to_json() == schedule.to_json()


def test_same_source_gives_byte_identical_json_across_processes() -> None:
    code = ("import sys; from behgraph.compiler import compile_file; "
            "sys.stdout.write(compile_file('examples/suppression.beh').schedule.to_json())")
    outputs = set()
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, check=True,
                             capture_output=True, text=True)
        outputs.add(run.stdout)
    assert len(outputs) == 1


def test_errors_give_no_schedule() -> None:
    result = compile_text(GRAPH + "nope.o -> a.i;\n", "t.beh")
    assert not result.ok and result.schedule is None
