"""Faults stop the run with instance path, pass, cycle and simulated time; the log survives."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from behgraph.compiler.schedule import PortType, Schedule
from behgraph.runtime.behaviour import Behaviour
from behgraph.runtime.executor import Executor
from behgraph.runtime.faults import BehaviourFault, NonFiniteWarning
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.recording import load_recording
from behgraph.runtime.registry import Registry
from behgraph.runtime.runner import run
from runtime_fixtures import CI, CO, FLOAT, VEC3, ScheduleBuilder, ScriptedPlant, make_registry


def faulty_graph(how: str, at: int = 3, out_type: PortType = FLOAT) -> Schedule:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.instance(
        "leg[2].gc", "test.faulty", {"out": (CO, out_type)}, params={"how": how, "at": at}, index=2
    )
    b.plant_read().control("leg[2].gc").plant_write()
    return b.build()


def run_until_fault(schedule: Schedule, cycles: int = 10, **options: object) -> BehaviourFault:
    plant = ScriptedPlant()
    executor = Executor(schedule, plant, registry=make_registry(), **options)  # type: ignore[arg-type]
    with pytest.raises(BehaviourFault) as caught:
        run(executor, plant, cycles)
    return caught.value


def test_a_raising_behaviour_names_path_pass_cycle_and_time() -> None:
    fault = run_until_fault(faulty_graph("raise", at=3))
    assert (fault.path, fault.pass_, fault.cycle, fault.t) == ("leg[2].gc", "control", 3, 0.03)
    assert str(fault) == (
        "behaviour fault in leg[2].gc (control pass) at cycle 3, t = 0.03 s: "
        "raised ZeroDivisionError: the leg is confused"
    )
    assert isinstance(fault.__cause__, ZeroDivisionError)


@pytest.mark.parametrize(
    ("how", "got"),
    [
        ("string", "got str 'fast'"),
        ("bool", "got bool True"),
        ("array", "got ndarray of shape (2,), dtype float64"),
    ],
)
def test_a_message_of_the_wrong_type_stops_the_run(how: str, got: str) -> None:
    fault = run_until_fault(faulty_graph(how, at=2))
    assert (fault.path, fault.pass_, fault.cycle, fault.port) == (
        "leg[2].gc",
        "control",
        2,
        "leg[2].gc.out",
    )
    assert fault.reason == (
        f"wrote a value of the wrong type to leg[2].gc.out (declared float): {got}"
    )


def test_a_vector_of_the_wrong_shape_stops_the_run() -> None:
    fault = run_until_fault(faulty_graph("array", at=0, out_type=VEC3))
    assert fault.cycle == 0 and "declared vec3" in fault.reason and "(2,)" in fault.reason


@pytest.mark.parametrize("how", ["nan", "inf"])
def test_non_finite_messages_stop_the_run_by_default(how: str) -> None:
    fault = run_until_fault(faulty_graph(how, at=4))
    assert fault.cycle == 4 and "non-finite value" in fault.reason


def test_a_non_finite_vector_stops_the_run() -> None:
    fault = run_until_fault(faulty_graph("vec_nan", at=0, out_type=VEC3))
    assert fault.cycle == 0 and fault.reason == (
        "wrote a non-finite value (NaN or infinity) to leg[2].gc.out"
    )


def test_a_non_finite_array_of_vectors_stops_the_run() -> None:
    """The check concatenates 1-D arrays as they are and ravels 2-D ones: both are checked."""
    fault = run_until_fault(
        faulty_graph("vec2_inf", at=0, out_type=PortType(base="vec3", shape=[2]))
    )
    assert fault.cycle == 0 and "non-finite value" in fault.reason


INT2 = PortType(base="int", shape=[2])


@pytest.mark.parametrize(
    ("how", "out_type", "dtype"),
    [
        ("vec_float32", VEC3, "float32"),
        ("vec_float16", VEC3, "float16"),
        ("vec_int", VEC3, "int64"),
        ("int2_int32", INT2, "int32"),
    ],
)
def test_an_array_of_another_dtype_stops_the_run(how: str, out_type: PortType, dtype: str) -> None:
    # docs/runtime.md: arrays are float64, int64 or bool, of the exact shape
    fault = run_until_fault(faulty_graph(how, at=0, out_type=out_type))
    assert f"declared {out_type}" in fault.reason and f"dtype {dtype}" in fault.reason


@pytest.mark.parametrize(
    ("how", "out_type"),
    [("vec_float64", VEC3), ("int2_int64", INT2), ("float_numpy", FLOAT), ("float_int", FLOAT)],
)
def test_the_documented_value_forms_are_valid_messages(how: str, out_type: PortType) -> None:
    plant = ScriptedPlant()
    executor = Executor(faulty_graph(how, at=0, out_type=out_type), plant, registry=make_registry())
    assert run(executor, plant, 3).cycles == 3


def test_non_finite_messages_can_warn_once_per_port_instead() -> None:
    plant = ScriptedPlant()
    executor = Executor(
        faulty_graph("nan", at=4), plant, registry=make_registry(), nonfinite="warn"
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run(executor, plant, 8)
    assert result.cycles == 8
    messages = [str(w.message) for w in caught if issubclass(w.category, NonFiniteWarning)]
    assert messages == ["non-finite value on leg[2].gc.out (control pass) at cycle 4, t = 0.04 s"]


def test_non_finite_checks_can_be_switched_off() -> None:
    plant = ScriptedPlant()
    executor = Executor(
        faulty_graph("nan", at=4), plant, registry=make_registry(), nonfinite="ignore"
    )
    assert run(executor, plant, 6).cycles == 6


@pytest.mark.parametrize("how", ["string", "bool"])
def test_without_finiteness_checks_a_wrong_type_still_stops_the_run(how: str) -> None:
    fault = run_until_fault(faulty_graph(how), nonfinite="ignore")
    assert fault.cycle == 3 and "wrote a value of the wrong type" in fault.reason


def test_the_plant_is_checked_like_a_behaviour() -> None:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.plant_read().plant_write()
    plant = ScriptedPlant(lambda c: np.zeros(3) if c == 1 else 0.0)
    executor = Executor(b.build(), plant, registry=make_registry())
    with pytest.raises(BehaviourFault) as caught:
        run(executor, plant, 3)
    assert (caught.value.path, caught.value.pass_, caught.value.cycle) == ("plant", "sense", 1)


def test_the_recording_up_to_the_fault_is_flushed_and_readable(tmp_path: Path) -> None:
    path = tmp_path / "fault.arrows"
    plant = ScriptedPlant()
    executor = Executor(faulty_graph("string", at=5), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles=100)  # nothing flushed before the fault
    with pytest.raises(BehaviourFault):
        run(executor, plant, 10, recorder=recorder)
    recording = load_recording(path)
    assert recording.cycles == 6  # cycles 0..4 complete, cycle 5 as far as it got
    assert recording.fault is not None
    assert (recording.fault["path"], recording.fault["cycle"]) == ("leg[2].gc", 5)
    # the malformed message is recorded as absent; the plant's reading of cycle 5 is there
    assert recording.messages("leg[2].gc.out") == [0.0, 1.0, 2.0, 3.0, 4.0, None]
    assert recording.messages("plant.position")[5] == pytest.approx(0.5)


class BrokenSetup(Behaviour):
    def setup(self) -> None:
        raise KeyError("calibration")


def test_a_failing_setup_names_the_instance() -> None:
    b = ScheduleBuilder()
    b.instance("walk.leg", "test.broken", {"out": (CO, FLOAT)})
    b.control("walk.leg")
    with pytest.raises(BehaviourFault, match=r"walk\.leg \(setup pass\) at cycle 0.*KeyError"):
        Executor(b.build(), registry=Registry({"test.broken": BrokenSetup}, use_catalogs=False))


def test_validation_can_be_switched_off() -> None:
    plant = ScriptedPlant()
    executor = Executor(
        faulty_graph("string", at=1), plant, registry=make_registry(), validate=False
    )
    assert run(executor, plant, 3).cycles == 3


def consumer_graph(how: str) -> Schedule:
    """leg.gc writes (maybe bad) -> user.add adds one -> plant.command."""
    b = ScheduleBuilder()
    b.scripted_plant()
    b.instance(
        "gc", "test.faulty", {"out": (CO, FLOAT)}, params={"how": how, "at": 2}, level="high"
    )
    b.instance("add", "test.add_one", {"inp": (CI, FLOAT), "out": (CO, FLOAT)})
    b.plant_read().control("gc").copy("gc.out", "add.inp").control("add")
    b.copy("add.out", "plant.command").plant_write()
    return b.build()


def test_a_consumer_crashing_on_a_bad_message_blames_the_writer() -> None:
    plant = ScriptedPlant()
    executor = Executor(consumer_graph("string"), plant, registry=make_registry())
    with pytest.raises(BehaviourFault) as caught:
        run(executor, plant, 5)
    fault = caught.value
    assert (fault.path, fault.cycle, fault.port) == ("gc", 2, "gc.out")
    assert fault.reason.endswith(
        '; then add (control pass) raised TypeError: can only concatenate str (not "float") to str'
    )


def test_the_plant_never_receives_a_bad_command() -> None:
    plant = ScriptedPlant()
    executor = Executor(consumer_graph("nan"), plant, registry=make_registry())
    with pytest.raises(BehaviourFault) as caught:
        run(executor, plant, 5)
    assert caught.value.path == "gc"  # the first writer of a NaN, not `add` that passed it on
    assert plant.commands == [1.0, 2.0]
