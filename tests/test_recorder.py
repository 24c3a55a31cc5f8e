"""The recorder: every port, every arbiter's winner and extra columns, per cycle, in one Arrow
IPC stream that any Arrow reader opens, appended chunk by chunk and never rewritten."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pytest

from behgraph.compiler.schedule import PortType, Schedule
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import ExtraColumn, Recorder
from behgraph.runtime.recording import HEADER_KEY, RecordingError, load_recording
from behgraph.runtime.runner import run
from runtime_fixtures import CI, CO, FLOAT, VEC3, ScheduleBuilder, ScriptedPlant, make_registry


def recorded_graph() -> Schedule:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.script("src", "even")
    b.instance("add", "test.add_one", {"inp": (CI, FLOAT), "out": (CO, FLOAT)})
    b.instance("vec", "test.reused_vector", {"out": (CO, VEC3)})
    b.plant_read().control("src").copy("src.out", "add.inp").control("add").control("vec")
    b.copy("add.out", "plant.command").plant_write()
    return b.build()


def record_run(path: Path, cycles: int, chunk_cycles: int = 4, **kwargs: Any) -> Executor:
    plant = ScriptedPlant(lambda c: 0.5 * c)
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    with Recorder(path, executor, chunk_cycles=chunk_cycles, meta={"seed": 7}, **kwargs) as rec:
        run(executor, plant, cycles, recorder=rec)
    return executor


def test_pyarrow_alone_reads_every_port_every_cycle(tmp_path: Path) -> None:
    path = tmp_path / "run.arrows"
    record_run(path, 10)
    table = pa.ipc.open_stream(path).read_all()
    header = json.loads(table.schema.metadata[HEADER_KEY])
    assert header["meta"] == {"seed": 7}
    assert table.column_names == [
        "cycle",
        "t",
        "plant.position",
        "plant.command",
        "src.out",
        "add.inp",
        "add.out",
        "vec.out",
    ]
    assert table.num_rows == 10
    assert table["cycle"].to_pylist() == list(range(10))
    assert table["t"].to_pylist() == pytest.approx(np.arange(10) * 0.01)
    assert table["plant.position"].to_pylist() == [0.5 * c for c in range(10)]
    assert table["src.out"].to_pylist() == [0.0, None, 2.0, None, 4.0, None, 6.0, None, 8.0, None]
    # add.inp is fed by an aliased edge: recorded under its own name, same messages
    assert table["add.inp"].to_pylist() == table["src.out"].to_pylist()
    assert [v for v in table["plant.command"].to_pylist() if v is not None] == [1, 3, 5, 7, 9]
    assert table.schema.field("vec.out").type == pa.list_(pa.float64(), 3)


def test_array_messages_are_copied_when_recorded(tmp_path: Path) -> None:
    path = tmp_path / "run.arrows"
    record_run(path, 5)
    table = pa.ipc.open_stream(path).read_all()
    assert table["vec.out"].to_pylist() == [[0, 0.5, 0], None, [2, 2.5, -2], None, [4, 4.5, -4]]


def test_chunk_size_does_not_change_what_is_read(tmp_path: Path) -> None:
    record_run(tmp_path / "a.arrows", 11, chunk_cycles=3)
    record_run(tmp_path / "b.arrows", 11, chunk_cycles=100)
    a = pa.ipc.open_stream(tmp_path / "a.arrows").read_all()
    b = pa.ipc.open_stream(tmp_path / "b.arrows").read_all()
    assert a.equals(b) and a.schema.metadata == b.schema.metadata


def test_a_run_still_going_leaves_a_readable_file(tmp_path: Path) -> None:
    path = tmp_path / "live.arrows"
    plant = ScriptedPlant()
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles=4)
    run(executor, plant, 10, recorder=recorder)  # not closed: as if the process were killed
    live = load_recording(path)
    assert live.cycles == 8  # two full chunks flushed; the last 2 cycles were still in memory
    assert live.status == "cut short" and live.fault is None
    assert live.messages("src.out")[:4] == [0.0, None, 2.0, None]
    recorder.close()
    closed = load_recording(path)
    assert (closed.cycles, closed.status) == (10, "complete")


def test_appending_never_rewrites_what_was_written(tmp_path: Path) -> None:
    path = tmp_path / "live.arrows"
    plant = ScriptedPlant()
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles=3)
    sizes = []
    for _ in range(4):
        run(executor, plant, 3, recorder=recorder)
        sizes.append(path.read_bytes())
    recorder.close()
    final = path.read_bytes()
    for earlier in sizes:
        assert final.startswith(earlier)
    assert len(set(map(len, sizes))) == 4


def test_messages_come_back_as_behaviours_saw_them(tmp_path: Path) -> None:
    path = tmp_path / "run.arrows"
    record_run(path, 4)
    recording = load_recording(path)
    assert recording.messages("add.out") == [1.0, None, 3.0, None]
    assert type(recording.messages("add.out")[0]) is float
    vectors = recording.messages("vec.out")
    assert vectors[1] is None and vectors[2].tolist() == [2, 2.5, -2]


def test_arbiter_winners_and_holds_are_recorded(tmp_path: Path) -> None:
    """A suppressor with a 2-cycle hold over a subsumed input, and a priority of two."""
    b = ScheduleBuilder()
    b.scripted_plant()
    b.script("a", "at2and8")
    b.script("b", "even")
    b.arbiter("sup", "suppress", "control", 2, timeout=(2, "cycles"))
    b.arbiter("prio", "priority", "control", 2)
    b.plant_read().control("a").control("b")
    b.copy("a.out", "sup.in[0]").copy("b.out", "sup.in[1]").arbitrate("sup")
    b.copy("b.out", "prio.in[0]").copy("a.out", "prio.in[1]").arbitrate("prio")
    b.copy("sup.out", "plant.command").plant_write()
    plant = ScriptedPlant()
    executor = Executor(b.build(), plant, registry=make_registry())
    path = tmp_path / "arb.arrows"
    with Recorder(path, executor, chunk_cycles=5) as recorder:
        run(executor, plant, 12, recorder=recorder)
    recording = load_recording(path)
    sup_in = [recording.messages(f"sup.in[{k}]") for k in range(2)]
    expected_sup: list[str | None] = []
    hold = 0
    for suppressor, subsumed in zip(*sup_in, strict=True):
        if suppressor is not None or hold > 0:
            expected_sup.append("in[0]")
            hold = 2 if suppressor is not None else hold - 1
        else:
            expected_sup.append("in[1]" if subsumed is not None else None)
    assert recording.winners("sup") == expected_sup
    assert "in[0]" in expected_sup and "in[1]" in expected_sup and None in expected_sup
    holds = recording.column("arbiter/sup/hold").values.tolist()
    assert holds[2:5] == [2, 1, 0]  # the suppressor wrote at cycle 2
    prio = recording.winners("prio")
    assert prio == [
        "in[0]" if b_ is not None else ("in[1]" if a_ is not None else None)
        for b_, a_ in zip(
            recording.messages("prio.in[0]"), recording.messages("prio.in[1]"), strict=True
        )
    ]


class Counter:
    """An extra column source: a scalar and a vector per cycle."""

    name = "probe"

    def __init__(self) -> None:
        self.n = 0

    def columns(self) -> Sequence[ExtraColumn]:
        return [
            ExtraColumn("probe/count", PortType(base="int")),
            ExtraColumn("probe/where", PortType(base="vec3", unit="m")),
        ]

    def description(self) -> dict[str, Any]:
        return {"what": "a counter"}

    def sample(self) -> Sequence[object]:
        self.n += 1
        return [self.n, np.array([self.n, 0.0, -self.n])]


def test_extra_sources_add_columns_and_describe_themselves_once(tmp_path: Path) -> None:
    path = tmp_path / "run.arrows"
    record_run(path, 6, sources=[Counter()])
    recording = load_recording(path)
    assert recording.header["sources"] == {"probe": {"what": "a counter"}}
    assert recording.column("probe/count").values.tolist() == [1, 2, 3, 4, 5, 6]
    assert recording.column("probe/where").values[:, 2].tolist() == [-1, -2, -3, -4, -5, -6]
    assert recording.header["columns"][1] == {
        "path": "probe/where",
        "base": "vec3",
        "shape": (),
        "unit": "m",
    }


def test_an_unrecordable_message_is_a_recording_error(tmp_path: Path) -> None:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.plant_read().plant_write()
    plant = ScriptedPlant(lambda c: 0.0)
    executor = Executor(b.build(), plant, registry=make_registry(), validate=False)
    executor.port("plant.position").value = "text"
    recorder = Recorder(tmp_path / "x.arrows", executor, chunk_cycles=1)
    with pytest.raises(RecordingError, match="cannot be recorded"):
        recorder.record()


def test_ctrl_c_is_recorded_as_an_interruption_with_a_message(tmp_path: Path) -> None:
    path = tmp_path / "run.arrows"
    plant = ScriptedPlant()
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles=4)

    def interrupt(ex: Executor) -> None:
        if ex.clock.cycle == 6:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(executor, plant, 20, recorder=recorder, on_cycle=interrupt)
    recording = load_recording(path)
    assert recording.status == "interrupted"
    assert recording.fault is not None
    assert recording.fault["type"] == "KeyboardInterrupt"
    assert "interrupted (Ctrl-C)" in recording.fault["message"]
    assert recording.cycles == 7 and recording.complete_cycles == 7  # cycle 6 was recorded


def test_a_fault_without_a_message_still_says_what_it_was(tmp_path: Path) -> None:
    path = tmp_path / "run.arrows"
    plant = ScriptedPlant()
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles=4)

    def stop(ex: Executor) -> None:
        if ex.clock.cycle == 2:
            raise RuntimeError

    with pytest.raises(RuntimeError):
        run(executor, plant, 20, recorder=recorder, on_cycle=stop)
    fault = load_recording(path).fault
    assert fault is not None and fault["message"] == "RuntimeError (no message)"
