"""Determinism: the same schedule and plant script give byte-identical recordings."""

from __future__ import annotations

import hashlib
from pathlib import Path

from behgraph.compiler.pipeline import compile_file
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.runner import run
from runtime_fixtures import CI, CO, FLOAT, VEC3, ScheduleBuilder, ScriptedPlant, make_registry


def busy_graph() -> Schedule:
    """Arbiters with timeouts, a delayed edge, a divisor, array messages."""
    b = ScheduleBuilder()
    b.scripted_plant()
    b.script("a", "at2and8")
    b.script("b", "even")
    b.instance("slow", "test.add_one", {"inp": (CI, FLOAT), "out": (CO, FLOAT)}, divisor=3)
    b.instance("vec", "test.reused_vector", {"out": (CO, VEC3)})
    b.arbiter("sup", "suppress", "control", 2, timeout=(0.02, "s"))
    b.arbiter("prio", "priority", "control", 2)
    b.copy("slow.out", "prio.in[1]", delayed=True)
    b.plant_read().control("a").control("b").control("vec")
    b.copy("a.out", "sup.in[0]").copy("b.out", "sup.in[1]").arbitrate("sup")
    b.copy("sup.out", "slow.inp").control("slow")
    b.copy("a.out", "prio.in[0]").arbitrate("prio").copy("prio.out", "plant.command")
    return b.plant_write().build()


def recorded_bytes(path: Path) -> bytes:
    plant = ScriptedPlant(lambda c: (c * 0.37) % 1.0)
    executor = Executor(busy_graph(), plant, registry=make_registry())
    with Recorder(path, executor, chunk_cycles=16) as recorder:
        run(executor, plant, 60, recorder=recorder)
    return path.read_bytes()


def test_two_runs_give_byte_identical_recordings(tmp_path: Path) -> None:
    first = recorded_bytes(tmp_path / "one.arrows")
    second = recorded_bytes(tmp_path / "two.arrows")
    assert hashlib.sha256(first).hexdigest() == hashlib.sha256(second).hexdigest()


def message_trace(cycles: int) -> list[list[object]]:
    plant = ScriptedPlant(lambda c: float(c % 5))
    executor = Executor(busy_graph(), plant, registry=make_registry())
    trace: list[list[object]] = []

    def keep(ex: Executor) -> None:
        trace.append([v.tolist() if hasattr(v, "tolist") else v for v in ex.values()])

    run(executor, plant, cycles, on_cycle=keep)
    return trace


def test_binding_twice_gives_the_same_messages_every_cycle() -> None:
    first, second = message_trace(30), message_trace(30)
    assert first == second
    assert any(v is not None for row in first for v in row)


GRAPHS = Path(__file__).resolve().parents[1] / "graphs"


def lauron_recording(path: Path, cycles: int) -> bytes:
    """A short run of the shipped LAURON controller on the DART plant, recorded."""
    from behgraph.sim.plant import LauronPlant

    result = compile_file(str(GRAPHS / "lauron.beh"))
    assert result.ok and result.schedule is not None
    plant = LauronPlant()
    executor = Executor(result.schedule, plant)
    with Recorder(path, executor) as recorder:
        run(executor, plant, cycles, recorder=recorder)
    return path.read_bytes()


def test_the_lauron_controller_on_dart_records_identically_twice(tmp_path: Path) -> None:
    first = lauron_recording(tmp_path / "one.arrows", 15)
    second = lauron_recording(tmp_path / "two.arrows", 15)
    assert first == second
