"""The recorder: every port every cycle, one .npz that numpy reads alone, chunked while running."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from behgraph.compiler.schedule import Schedule
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import Recorder, RecordingError, load_recording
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


def record_run(path: Path, cycles: int, chunk_cycles: int = 4) -> Executor:
    plant = ScriptedPlant(lambda c: 0.5 * c)
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    with Recorder(path, executor, chunk_cycles=chunk_cycles, meta={"seed": 7}) as recorder:
        run(executor, plant, cycles, recorder=recorder)
    return executor


def test_numpy_alone_reads_every_port_every_cycle(tmp_path: Path) -> None:
    path = tmp_path / "run.npz"
    record_run(path, 10)
    data = np.load(path)
    header = json.loads(str(data["header"]))
    assert header["cycles"] == 10 and header["meta"] == {"seed": 7} and header["fault"] is None
    assert [p["path"] for p in header["ports"]] == [
        "plant.position",
        "plant.command",
        "src.out",
        "add.inp",
        "add.out",
        "vec.out",
    ]
    assert data["cycle"].tolist() == list(range(10))
    assert data["t"] == pytest.approx(np.arange(10) * 0.01)
    assert data["value/plant.position"].tolist() == [0.5 * c for c in range(10)]
    assert data["present/src.out"].tolist() == [c % 2 == 0 for c in range(10)]
    # add.inp is fed by an aliased edge: recorded under its own name, same messages
    assert data["present/add.inp"].tolist() == data["present/src.out"].tolist()
    assert data["value/add.inp"].tolist() == data["value/src.out"].tolist()
    assert data["value/plant.command"][data["present/plant.command"]].tolist() == [1, 3, 5, 7, 9]


def test_array_messages_are_copied_when_recorded(tmp_path: Path) -> None:
    path = tmp_path / "run.npz"
    record_run(path, 5)
    data = np.load(path)
    assert data["value/vec.out"].tolist() == [
        [0, 0.5, 0],
        [0, 0, 0],
        [2, 2.5, -2],
        [0, 0, 0],
        [4, 4.5, -4],
    ]
    assert data["present/vec.out"].tolist() == [True, False, True, False, True]


def test_chunk_size_does_not_change_the_recording(tmp_path: Path) -> None:
    record_run(tmp_path / "a.npz", 11, chunk_cycles=3)
    record_run(tmp_path / "b.npz", 11, chunk_cycles=100)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_a_run_still_going_leaves_a_readable_file(tmp_path: Path) -> None:
    path = tmp_path / "live.npz"
    plant = ScriptedPlant()
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles=4)
    run(executor, plant, 10, recorder=recorder)  # not closed: as if the process were killed
    live = load_recording(path)
    assert live.cycles == 8  # two full chunks flushed; the last 2 cycles were still in memory
    assert live.messages("src.out")[:4] == [0.0, None, 2.0, None]
    recorder.close()
    assert load_recording(path).cycles == 10


def test_messages_come_back_as_behaviours_saw_them(tmp_path: Path) -> None:
    path = tmp_path / "run.npz"
    record_run(path, 4)
    recording = load_recording(path)
    assert recording.messages("add.out") == [1.0, None, 3.0, None]
    assert type(recording.messages("add.out")[0]) is float
    vectors = recording.messages("vec.out")
    assert vectors[1] is None and vectors[2].tolist() == [2, 2.5, -2]


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"not a zip at all", "not a readable recording"),
        (None, "no header array"),
    ],
)
def test_bad_files_give_a_clear_error(tmp_path: Path, content: bytes | None, message: str) -> None:
    path = tmp_path / "bad.npz"
    if content is None:
        np.savez(path, something=np.zeros(3))
    else:
        path.write_bytes(content)
    with pytest.raises(RecordingError, match=message):
        load_recording(path)


def test_a_foreign_header_is_rejected(tmp_path: Path) -> None:
    path = tmp_path / "foreign.npz"
    np.savez(path, header=np.array(json.dumps({"format": "something-else"})))
    with pytest.raises(RecordingError, match="header format is 'something-else'"):
        load_recording(path)


def test_a_truncated_file_is_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "run.npz"
    record_run(path, 6)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    with pytest.raises(RecordingError, match="not a readable recording"):
        load_recording(path)


def test_a_missing_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(RecordingError, match="no such file"):
        load_recording(tmp_path / "nothing.npz")


def test_the_final_file_is_a_plain_npz(tmp_path: Path) -> None:
    path = tmp_path / "run.npz"
    record_run(path, 3)
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
    assert not any(name.startswith("chunk/") for name in names)
    assert names[:3] == ["header.npy", "cycle.npy", "t.npy"]
