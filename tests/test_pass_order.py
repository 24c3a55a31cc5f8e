"""Pass order: behaviours run exactly in the order `beh plan` prints, sense bottom-up, control
top-down, with steps on a divisor only on their cycles."""

from __future__ import annotations

import pytest

from behgraph.cli.plan import plan_text
from behgraph.compiler.pipeline import compile_text
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.executor import Executor
from behgraph.runtime.runner import run
from runtime_fixtures import CALL_LOG, LoggingPlant, make_registry

GRAPH = """
rate 100 Hz;
levels low, mid, high;

plant P {
    impl "test.plant";
    sensor out position: float;
    control in command: float;
}

behaviour Log {
    impl "test.logger";
    optional sensor in s_in: float;
    optional sensor in s_in2: float;
    sensor out s_out: float;
    optional control in c_in: float;
    control out c_out: float;
}

plant = P();
c = Log() at high;          // declared first, runs last in the sense pass
b = Log() at mid;
d = Log() at mid every 2;
a = Log() at low;
e = Log() at low every 3;

plant.position -> a.s_in;
a.s_out -> b.s_in;
b.s_out -> c.s_in;
a.s_out -> d.s_in;
e.s_out -> a.s_in2;
c.c_out -> b.c_in;
d.c_out -> a.c_in;
b.c_out -> plant.command suppressed by a.c_out for 2 cycles;
"""


def compiled() -> Schedule:
    result = compile_text(GRAPH, "pass_order.beh")
    assert result.ok, [d.message for d in result.diagnostics if d.is_error]
    assert result.schedule is not None
    return result.schedule


def planned_calls(schedule: Schedule, cycle: int) -> list[tuple[str, str]]:
    """The behaviour calls of one cycle, read off `beh plan`'s text."""
    calls = []
    for line in plan_text(schedule).splitlines():
        fields = line.split()
        if line.startswith("#") or len(fields) < 5 or not fields[0].isdigit():
            continue
        pass_, kind, what = fields[1], fields[3], fields[4]
        divisor = int(fields[-1].rstrip(")")) if "(every" in line else 1
        if kind in ("sense", "control", "plant_read", "plant_write") and cycle % divisor == 0:
            calls.append((what, kind if kind.startswith("plant") else pass_))
    return calls


def logged_calls(schedule: Schedule, cycles: int) -> list[list[tuple[str, str]]]:
    plant = LoggingPlant()
    executor = Executor(schedule, plant, registry=make_registry())
    per_cycle: list[list[tuple[str, str]]] = []
    CALL_LOG.clear()

    def cut(_: Executor) -> None:
        per_cycle.append(list(CALL_LOG))
        CALL_LOG.clear()

    run(executor, plant, cycles, on_cycle=cut)
    return per_cycle


@pytest.mark.parametrize("cycle", range(6))
def test_calls_follow_beh_plan_cycle_by_cycle(cycle: int) -> None:
    schedule = compiled()
    assert logged_calls(schedule, 6)[cycle] == planned_calls(schedule, cycle)


def test_sense_runs_bottom_up_and_control_top_down() -> None:
    schedule = compiled()
    level_of = {
        inst.path: schedule.levels.index(inst.level) if not inst.is_plant else 0
        for inst in schedule.instances
    }
    calls = logged_calls(schedule, 1)[0]
    assert calls[0] == ("plant", "plant_read") and calls[-1] == ("plant", "plant_write")
    sense = [level_of[path] for path, pass_ in calls if pass_ == "sense"]
    control = [level_of[path] for path, pass_ in calls if pass_ == "control"]
    assert sense == sorted(sense) and control == sorted(control, reverse=True)
    assert calls.index(("c", "sense")) < calls.index(("c", "control"))
    last_sense = max(i for i, (_, p) in enumerate(calls) if p == "sense")
    first_control = min(i for i, (_, p) in enumerate(calls) if p == "control")
    assert last_sense < first_control


def test_steps_on_a_divisor_run_only_on_their_cycles() -> None:
    runs = [{path for path, _ in calls} for calls in logged_calls(compiled(), 7)]
    assert [("d" in r, "e" in r) for r in runs] == [
        (True, True),
        (False, False),
        (True, False),
        (False, True),
        (True, False),
        (False, False),
        (True, True),
    ]
