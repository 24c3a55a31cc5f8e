"""The executor: binding, message passing, aliasing, clearing, multi-rate steps, delayed edges."""

from __future__ import annotations

import pytest

from behgraph.runtime.behaviour import Clock
from behgraph.runtime.executor import BindError, Executor
from behgraph.runtime.runner import run
from runtime_fixtures import CI, CO, FLOAT, SI, SO, ScheduleBuilder, ScriptedPlant, make_registry


def chain(*, divisor: int = 1, delayed: bool = False) -> ScheduleBuilder:
    """plant.position -> src (script) ; src.out -> add.inp -> add.out -> probe.inp."""
    b = ScheduleBuilder()
    b.instance(
        "plant",
        "test.plant",
        {"position": (SO, FLOAT), "command": (CI, FLOAT)},
        level="plant",
        is_plant=True,
    )
    b.instance(
        "src",
        "test.script",
        {"out": (CO, FLOAT)},
        params={"script": "cycle", "pass_": "control"},
        level="high",
    )
    b.instance("add", "test.add_one", {"inp": (CI, FLOAT), "out": (CO, FLOAT)}, divisor=divisor)
    b.instance("probe", "test.probe", {"inp": (CI, FLOAT)}, params={"pass_": "control"})
    b.plant_read()
    b.control("src").copy("src.out", "add.inp", delayed=delayed)
    b.control("add").copy("add.out", "probe.inp").copy("add.out", "plant.command")
    b.control("probe").plant_write()
    return b


def run_chain(builder: ScheduleBuilder, cycles: int) -> tuple[Executor, ScriptedPlant]:
    plant = ScriptedPlant()
    executor = Executor(builder.build(), plant, registry=make_registry())
    run(executor, plant, cycles)
    return executor, plant


def test_messages_flow_through_copies_within_one_cycle() -> None:
    executor, plant = run_chain(chain(), 4)
    assert executor.behaviours["probe"].seen == [1.0, 2.0, 3.0, 4.0]
    assert plant.commands == [1.0, 2.0, 3.0, 4.0]


def test_single_writer_copies_alias_the_source_port() -> None:
    executor, _ = run_chain(chain(), 1)
    assert executor.port("add.inp") is executor.port("src.out")
    assert executor.port("probe.inp") is executor.port("add.out")


def test_behaviours_see_params_path_clock_and_index() -> None:
    executor, _ = run_chain(chain(), 3)
    src = executor.behaviours["src"]
    assert src.path == "src"
    assert src.params.script == "cycle"
    assert src.clock is executor.clock
    assert executor.clock.cycle == 3
    assert executor.clock.t == pytest.approx(0.03)


def test_runner_advances_the_plant_by_one_period_per_cycle() -> None:
    _, plant = run_chain(chain(), 5)
    assert plant.advanced == pytest.approx(5 * 0.01)


def test_a_step_on_a_divisor_runs_only_on_its_cycles_and_leaves_outputs_empty() -> None:
    executor, _ = run_chain(chain(divisor=3), 7)
    assert executor.behaviours["probe"].seen == [1.0, None, None, 4.0, None, None, 7.0]


def test_delayed_edge_delivers_the_previous_cycles_message() -> None:
    executor, _ = run_chain(chain(delayed=True), 4)
    # cycle 0: nothing was sent before; cycle k: src sent k-1 in cycle k-1
    assert executor.behaviours["probe"].seen == [None, 1.0, 2.0, 3.0]


def test_delayed_edge_on_a_divisor_is_empty_on_skipped_cycles() -> None:
    b = chain()
    b.steps = [s for s in b.steps if not (s.kind == "copy" and s.dst == b.pid("add.inp"))]
    b.copy("src.out", "add.inp", delayed=True, divisor=2)
    b.steps.insert(0, b.steps.pop())  # delayed copies come first in a cycle
    executor, _ = run_chain(b, 5)
    # the copy runs on even cycles, carrying what src sent in the odd cycle before
    assert executor.behaviours["probe"].seen == [None, None, 2.0, None, 4.0]


def test_outputs_are_cleared_every_cycle() -> None:
    b = ScheduleBuilder()
    b.instance(
        "src", "test.script", {"out": (CO, FLOAT)}, params={"script": "even", "pass_": "control"}
    )
    b.instance("probe", "test.probe", {"inp": (CI, FLOAT)}, params={"pass_": "control"})
    b.control("src").copy("src.out", "probe.inp").control("probe")
    executor = Executor(b.build(), registry=make_registry())
    run(executor, None, 4)
    assert executor.behaviours["probe"].seen == [0.0, None, 2.0, None]


def test_port_arrays_bind_as_lists_in_index_order() -> None:
    b = ScheduleBuilder()
    b.instance(
        "probe",
        "test.probe",
        {
            "inp": (SI, FLOAT),
            "force[1]": (SI, FLOAT),
            "force[0]": (SI, FLOAT),
            "force[2]": (SI, FLOAT),
        },
        params={"pass_": "sense"},
    )
    b.sense("probe")
    executor = Executor(b.build(), registry=make_registry())
    forces = executor.behaviours["probe"].i.force
    assert [p.name for p in forces] == ["probe.force[0]", "probe.force[1]", "probe.force[2]"]


def test_port_array_with_a_gap_is_a_bind_error() -> None:
    b = ScheduleBuilder()
    b.instance(
        "probe",
        "test.probe",
        {"inp": (SI, FLOAT), "f[0]": (SI, FLOAT), "f[2]": (SI, FLOAT)},
        params={"pass_": "sense"},
    )
    with pytest.raises(BindError, match=r"port array f has indices \[0, 2\]"):
        Executor(b.build(), registry=make_registry())


def test_unknown_implementation_is_a_bind_error_naming_the_instance() -> None:
    b = ScheduleBuilder()
    b.instance("leg[2].gc", "walking.no_such_thing", {"out": (CO, FLOAT)})
    with pytest.raises(BindError, match=r"leg\[2\]\.gc: unknown implementation"):
        Executor(b.build(), registry=make_registry())


def test_a_plant_instance_needs_a_plant_object() -> None:
    with pytest.raises(BindError, match="needs a Plant object"):
        Executor(chain().build(), registry=make_registry())


def test_sensor_data_rises_in_the_sense_pass_before_the_control_pass() -> None:
    b = ScheduleBuilder()
    b.instance(
        "plant",
        "test.plant",
        {"position": (SO, FLOAT), "command": (CI, FLOAT)},
        level="plant",
        is_plant=True,
    )
    b.instance("filter", "test.sense_add_one", {"inp": (SI, FLOAT), "out": (SO, FLOAT)})
    b.instance(
        "probe", "test.probe", {"inp": (SI, FLOAT)}, params={"pass_": "control"}, level="high"
    )
    b.plant_read().copy("plant.position", "filter.inp").sense("filter")
    b.copy("filter.out", "probe.inp").control("probe").plant_write()
    plant = ScriptedPlant(lambda c: float(c))
    executor = Executor(b.build(), plant, registry=make_registry())
    run(executor, plant, 3)
    assert executor.behaviours["probe"].seen == [1.0, 2.0, 3.0]
    assert plant.commands == [None, None, None]  # nobody commands: nothing reaches the plant


def test_on_cycle_hook_can_stop_the_run() -> None:
    plant = ScriptedPlant()
    executor = Executor(chain().build(), plant, registry=make_registry())
    result = run(executor, plant, 100, on_cycle=lambda ex: ex.clock.cycle == 4)
    assert result.cycles == 5 and result.stopped_early
    assert executor.clock.cycle == 5


def test_run_rejects_a_plant_other_than_the_bound_one() -> None:
    executor = Executor(chain().build(), ScriptedPlant(), registry=make_registry())
    with pytest.raises(ValueError, match="bound to"):
        run(executor, ScriptedPlant(), 1)


def test_an_injected_clock_is_the_one_behaviours_see() -> None:
    clock = Clock(0.01)
    plant = ScriptedPlant()
    executor = Executor(chain().build(), plant, registry=make_registry(), clock=clock)
    run(executor, plant, 3)
    assert executor.behaviours["src"].clock is clock and clock.cycle == 3


def test_a_clock_with_another_period_is_a_bind_error() -> None:
    with pytest.raises(BindError, match=r"period 0\.005 s is not the schedule's base period"):
        Executor(chain().build(), ScriptedPlant(), registry=make_registry(), clock=Clock(0.005))


def test_a_schedule_of_another_format_is_a_bind_error() -> None:
    schedule = chain().build()
    schedule.format = 99
    with pytest.raises(BindError, match="schedule format 99 is not supported"):
        Executor(schedule, ScriptedPlant(), registry=make_registry())


def test_a_malformed_arbiter_is_a_bind_error() -> None:
    b = ScheduleBuilder()
    b.arbiter("sup", "suppress", "control", 3)
    with pytest.raises(BindError, match="arbiter sup: suppress arbiter sup needs exactly 2"):
        Executor(b.build(), registry=make_registry())
