"""The executor: binding, message passing, aliasing, clearing, multi-rate steps, delayed edges."""

from __future__ import annotations

from types import SimpleNamespace
from unittest.mock import patch

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from behgraph.compiler.schedule import ArbitrateStep, CopyStep, Schedule
from behgraph.runtime.behaviour import Clock
from behgraph.runtime.behaviour import Port as RuntimePort
from behgraph.runtime.executor import BindError, Executor
from behgraph.runtime.runner import run
from runtime_fixtures import CI, CO, FLOAT, SI, SO, ScheduleBuilder, ScriptedPlant, make_registry


def chain(*, divisor: int = 1, delayed: bool = False) -> ScheduleBuilder:
    """plant.position -> src (script) ; src.out -> add.inp -> add.out -> probe.inp."""
    b = ScheduleBuilder()
    b.scripted_plant()
    b.script("src", "cycle")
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
    b.scripted_plant()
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


# ---- property: the executor equals a literal reading of the Schedule's cycle ---------------


class LiteralInterpreter:
    """Runs a schedule exactly as compiler/schedule.py's docstring says, with one Port object
    per port, every copy executed, the arbiter rules of docs/language.md written out, and a
    divisor test on every step: the reference the executor's shortcuts must match."""

    def __init__(self, schedule: Schedule) -> None:
        self.schedule = schedule
        self.ports = [RuntimePort(p.path) for p in schedule.ports]
        self.clock = Clock(1.0 / schedule.base_rate_hz)
        self.holds = [0] * len(schedule.arbiters)
        self.objects = []
        registry = make_registry()
        for inst in schedule.instances:
            obj = registry.resolve(inst.impl)()
            obj.path, obj.index, obj.clock = inst.path, inst.index, self.clock
            obj.params = SimpleNamespace(**inst.params)
            spec = {name: schedule.ports[pid] for name, pid in inst.ports.items()}
            obj.i = SimpleNamespace(
                **{n: self.ports[s.id] for n, s in spec.items() if s.port_class.is_input}
            )
            obj.o = SimpleNamespace(
                **{n: self.ports[s.id] for n, s in spec.items() if not s.port_class.is_input}
            )
            obj.setup()
            self.objects.append(obj)

    def cycle(self) -> None:
        c = self.clock.cycle
        steps = self.schedule.steps
        delayed = [s for s in steps if isinstance(s, CopyStep) and s.delayed]
        carried = {s.dst: self.ports[s.src].value if c % s.divisor == 0 else None for s in delayed}
        for port in self.ports:
            port.value = None
        for dst, value in carried.items():
            self.ports[dst].value = value
        for step in steps:
            if c % step.divisor != 0 or (isinstance(step, CopyStep) and step.delayed):
                continue
            if isinstance(step, CopyStep):
                self.ports[step.dst].value = self.ports[step.src].value
            elif isinstance(step, ArbitrateStep):
                self.arbitrate(step.arbiter)
            elif step.kind in ("sense", "plant_read"):
                self.objects[step.instance].sense()
            else:
                self.objects[step.instance].control()

    def arbitrate(self, index: int) -> None:
        arbiter = self.schedule.arbiters[index]
        inputs = [self.ports[i].value for i in arbiter.inputs]
        out = self.ports[arbiter.output]
        if arbiter.kind == "priority":
            out.value = next((v for v in inputs if v is not None), None)
            return
        timeout = int(arbiter.timeout.value) if arbiter.timeout else 0
        if inputs[0] is not None:
            out.value = inputs[0] if arbiter.kind == "suppress" else None
            self.holds[index] = timeout
        elif self.holds[index] > 0:
            self.holds[index] -= 1
        else:
            out.value = inputs[1]


@st.composite
def random_graphs(draw: st.DrawFn) -> Schedule:
    """Sources playing random messages, then nodes (out = inp + 1) on random divisors, each fed
    by a plain, delayed or arbitrated edge from random outputs."""
    b = ScheduleBuilder()
    outputs = []
    values = st.lists(st.sampled_from([-1.0, 0.0, 1.0, 2.0]), min_size=3, max_size=9)
    for k in range(draw(st.integers(1, 3))):
        b.instance(
            f"s{k}",
            "test.sequence",
            {"out": (CO, FLOAT)},
            level="high",
            params={"values": draw(values), "pass_": "control"},
        )
        b.control(f"s{k}")
        outputs.append(f"s{k}.out")
    n_nodes = draw(st.integers(1, 5))
    for k in range(n_nodes):
        b.instance(
            f"n{k}",
            "test.add_one",
            {"inp": (CI, FLOAT), "out": (CO, FLOAT)},
            divisor=draw(st.sampled_from([1, 1, 2, 3])),
        )
    for k in range(n_nodes):
        feed = draw(st.sampled_from(["copy", "delayed", "priority", "suppress", "inhibit"]))
        if feed == "delayed":
            every_output = outputs + [f"n{j}.out" for j in range(n_nodes)]
            b.copy(
                draw(st.sampled_from(every_output)),
                f"n{k}.inp",
                delayed=True,
                divisor=draw(st.sampled_from([1, 2])),
            )
            b.steps.insert(0, b.steps.pop())
        elif feed == "copy":
            b.copy(draw(st.sampled_from(outputs)), f"n{k}.inp")
        else:
            timeout = draw(st.integers(0, 3)) if feed != "priority" else 0
            b.arbiter(f"a{k}", feed, "control", 2, timeout=(timeout, "cycles") if timeout else None)
            for slot in range(2):
                b.copy(draw(st.sampled_from(outputs)), f"a{k}.in[{slot}]")
            b.arbitrate(f"a{k}").copy(f"a{k}.out", f"n{k}.inp")
        b.control(f"n{k}")
        outputs.append(f"n{k}.out")
    return b.build()


@settings(max_examples=150, deadline=None)
@given(schedule=random_graphs(), phase_tables=st.booleans())
def test_the_executor_matches_a_literal_interpreter_on_every_port(
    schedule: Schedule, phase_tables: bool
) -> None:
    limit = 200_000 if phase_tables else 0  # 0: the fallback, steps test their own divisor
    with patch("behgraph.runtime.executor._MAX_PHASE_TABLE", limit):
        executor = Executor(schedule, registry=make_registry())
    literal = LiteralInterpreter(schedule)
    for _ in range(9):
        executor.cycle()
        literal.cycle()
        assert executor.values() == [p.value for p in literal.ports]
        executor.clock.advance()
        literal.clock.advance()


def test_without_phase_tables_divisors_give_the_same_messages(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    with_tables, _ = run_chain(chain(divisor=3), 7)
    monkeypatch.setattr("behgraph.runtime.executor._MAX_PHASE_TABLE", 0)
    guarded, _ = run_chain(chain(divisor=3), 7)
    assert guarded._period == 1  # the fallback: one list, each step tests its divisor
    assert guarded.behaviours["probe"].seen == with_tables.behaviours["probe"].seen
    assert guarded.behaviours["probe"].seen == [1.0, None, None, 4.0, None, None, 7.0]


def test_without_phase_tables_delayed_edges_on_a_divisor_stay_exact(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    def delayed_every_2() -> ScheduleBuilder:
        b = chain()
        b.steps = [s for s in b.steps if not (s.kind == "copy" and s.dst == b.pid("add.inp"))]
        b.copy("src.out", "add.inp", delayed=True, divisor=2)
        b.steps.insert(0, b.steps.pop())
        return b

    monkeypatch.setattr("behgraph.runtime.executor._MAX_PHASE_TABLE", 0)
    executor, _ = run_chain(delayed_every_2(), 5)
    assert executor.behaviours["probe"].seen == [None, None, 2.0, None, 4.0]
