"""A recorded run as a Rerun recording, read back with rerun's own reader (rerun.chunk.RrdReader).

One real 0.5 s LAURON run (`beh run --record --rerun`) feeds every test: the `.rrd` it writes is
checked against the recording it made, entity by entity.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.runtime.recording import HEADER_KEY, Recording, load_recording

rr = pytest.importorskip("rerun", reason="rerun-sdk (the `viewer` extra) is not installed")

from behgraph.robot.config import LEG_COUNT  # noqa: E402
from behgraph.viewers.rerun_log import (  # noqa: E402
    FORCE_SCALE_M_PER_N,
    NO_WINNER,
    arbiter_entity,
    gait_entity,
    port_entity,
)

GRAPH = Path(__file__).resolve().parent.parent / "graphs" / "lauron.beh"
SECONDS = "0.5"


class Rrd:
    """An .rrd read with rerun's reader: per entity, its rows (sorted by cycle) as Arrow."""

    def __init__(self, path: Path) -> None:
        batches: dict[str, list[pa.RecordBatch]] = defaultdict(list)
        for chunk in rr.chunk.RrdReader(path).stream().collect().stream():
            batches[chunk.entity_path.lstrip("/")].append(chunk.to_record_batch())
        self.tables = {
            entity: pa.concat_tables(
                [pa.Table.from_batches([part]) for part in parts], promote_options="default"
            ).combine_chunks()
            for entity, parts in batches.items()
        }
        for entity, table in self.tables.items():
            if "cycle" in table.column_names:
                self.tables[entity] = table.sort_by("cycle")

    def rows(self) -> dict[str, int]:
        return {entity: table.num_rows for entity, table in self.tables.items()}

    def column(self, entity: str, component: str) -> list[object]:
        return self.tables[entity].column(component).to_pylist()

    def cycles(self, entity: str) -> list[int]:
        return self.tables[entity].column("cycle").to_pylist()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("rerun_run")
    arguments = ["run", str(GRAPH), "--seconds", SECONDS, "--record", "--out", str(out / "d")]
    arguments += ["--no-animation", "--rerun", str(out / "run.rrd")]
    result = CliRunner().invoke(main, arguments)
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def recording(run_dir: Path) -> Recording:
    return load_recording(run_dir / "d" / "recording.arrows")


@pytest.fixture(scope="module")
def rrd(run_dir: Path) -> Rrd:
    return Rrd(run_dir / "run.rrd")


def test_every_port_with_a_message_is_a_series_with_a_row_per_message(
    recording: Recording, rrd: Rrd
) -> None:
    rows = rrd.rows()
    for port in recording.header_model.ports:
        present = int(recording.present(port.path).sum())
        entity = port_entity(port.path)
        assert rows.get(entity, 0) == present, port.path


def test_port_values_are_the_recorded_ones_component_by_component(
    recording: Recording, rrd: Rrd
) -> None:
    checked = 0
    for port in recording.header_model.ports:
        present = recording.present(port.path)
        if not present.any():
            continue
        expected = np.asarray(recording.values(port.path)[present], dtype=float)
        got = np.array(rrd.column(port_entity(port.path), "Scalars:scalars"), dtype=float)
        assert got.shape == (len(expected), max(1, int(np.prod(expected.shape[1:])))), port.path
        np.testing.assert_allclose(got, expected.reshape(len(expected), -1), err_msg=port.path)
        cycles = recording.cycle[present].tolist()
        assert rrd.cycles(port_entity(port.path)) == cycles, port.path
        checked += 1
    assert checked > 300  # LAURON's graph has ~370 ports; nearly all carry messages


def test_the_sim_time_timeline_is_the_recorded_time(recording: Recording, rrd: Rrd) -> None:
    table = rrd.tables["world/robot"]
    seconds = table.column("sim_time").cast(pa.int64()).to_numpy() / 1e9
    np.testing.assert_allclose(seconds, recording.t, atol=1e-9)


def test_each_arbiter_is_a_state_timeline_of_its_winners(recording: Recording, rrd: Rrd) -> None:
    arbiters = recording.header_model.arbiters
    assert arbiters
    for arbiter in arbiters:
        entity = arbiter_entity(arbiter.path)
        states = [s[0] for s in rrd.column(entity, "StateChange:state")]
        changes = dict(zip(rrd.cycles(entity), states, strict=True))
        replayed, current = [], None
        for cycle in range(recording.cycles):
            current = changes.get(cycle, current)
            replayed.append(current)
        expected = [NO_WINNER if w is None else w for w in recording.winners(arbiter.path)]
        assert replayed == expected, arbiter.path


def test_the_gait_is_a_stance_series_per_leg(recording: Recording, rrd: Rrd) -> None:
    contact = recording.column("world/foot_in_contact").values
    for leg in range(LEG_COUNT):
        got = [v[0] for v in rrd.column(gait_entity(leg), "Scalars:scalars")]
        assert got == contact[:, leg].astype(float).tolist()
    assert contact.any()


def test_the_trunk_moves_as_recorded_and_its_path_is_drawn(recording: Recording, rrd: Rrd) -> None:
    position = recording.column("world/trunk_position").values
    quaternion = recording.column("world/trunk_orientation").values
    translation = np.array(rrd.column("world/robot", "Transform3D:translation"))[:, 0]
    rotation = np.array(rrd.column("world/robot", "Transform3D:quaternion"))[:, 0]
    np.testing.assert_allclose(translation, position)
    np.testing.assert_allclose(rotation, quaternion)
    (path,) = [e for e in rrd.tables if e.startswith("world/trunk_path/")]
    (strip,) = rrd.column(path, "LineStrips3D:strips")[0]
    np.testing.assert_allclose(np.array(strip), position)


def test_the_legs_end_at_the_feet_the_ground_touches(recording: Recording, rrd: Rrd) -> None:
    """Legs are drawn in the trunk frame from the joints; moved by the trunk's pose, each foot
    in contact is within its sphere's radius of the recorded contact point."""
    strips = rrd.column("world/robot/legs", "LineStrips3D:strips")
    assert len(strips) == recording.cycles and all(len(s) == LEG_COUNT for s in strips)
    position = recording.column("world/trunk_position").values
    quaternion = recording.column("world/trunk_orientation").values
    contact = recording.column("world/foot_contact_point").values
    touching = recording.column("world/foot_in_contact").values
    radius = recording.header["sources"]["world"]["robot"]["leg"]["foot_radius"]
    checked = 0
    for k in range(recording.cycles):
        rotation = _rotation(quaternion[k])
        for leg in range(LEG_COUNT):
            foot = rotation @ np.array(strips[k][leg][-1]) + position[k]
            if touching[k, leg] and np.isfinite(contact[k, leg]).all():
                assert np.linalg.norm(foot - contact[k, leg]) <= radius * 1.2
                checked += 1
    assert checked > recording.cycles  # more than one foot per cycle on average


def test_foot_forces_are_arrows_from_the_contact_points(recording: Recording, rrd: Rrd) -> None:
    touching = recording.column("world/foot_in_contact").values
    forces = recording.column("world/foot_force").values
    vectors = rrd.column("world/foot_forces", "Arrows3D:vectors")
    assert [len(v) for v in vectors] == touching.sum(axis=1).tolist()
    k = int(np.argmax(touching.sum(axis=1)))
    np.testing.assert_allclose(np.array(vectors[k]), forces[k][touching[k]] * FORCE_SCALE_M_PER_N)


def test_the_terrain_and_the_trunk_are_static_boxes(recording: Recording, rrd: Rrd) -> None:
    boxes = recording.header["sources"]["world"]["terrain"]["boxes"]
    (half_sizes,) = rrd.column("world/terrain", "Boxes3D:half_sizes")
    np.testing.assert_allclose(np.array(half_sizes), np.array([b["size"] for b in boxes]) / 2)
    trunk = recording.header["sources"]["world"]["robot"]["trunk"]
    (trunk_half,) = rrd.column("world/robot/trunk", "Boxes3D:half_sizes")
    np.testing.assert_allclose(
        trunk_half[0], [trunk["length"] / 2, trunk["width"] / 2, trunk["height"] / 2]
    )


def test_the_recording_is_named_after_graph_terrain_and_seed(rrd: Rrd) -> None:
    names = [n for n in rrd.column("__properties", "RecordingInfo:name") if n is not None]
    assert names == [["lauron.beh on flat (seed 0)"]]


def test_beh_view_of_the_recording_gives_the_same_rrd(run_dir: Path, rrd: Rrd) -> None:
    out = run_dir / "view.rrd"
    log = run_dir / "d" / "recording.arrows"
    result = CliRunner().invoke(main, ["view", str(log), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert Rrd(out).rows() == rrd.rows()


def test_rerun_without_record_keeps_no_recording(tmp_path: Path) -> None:
    out = tmp_path / "only.rrd"
    arguments = ["run", str(GRAPH), "--seconds", "0.05", "--rerun", str(out)]
    result = CliRunner().invoke(main, arguments, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert Rrd(out).rows()["world/robot"] == 5
    assert list(tmp_path.iterdir()) == [out]


def test_a_recording_without_the_world_gives_its_ports_only(tmp_path: Path) -> None:
    from test_recorder import record_run

    log, out = tmp_path / "scripted.arrows", tmp_path / "scripted.rrd"
    record_run(log, 10)
    recording = load_recording(log)
    result = CliRunner().invoke(main, ["view", str(log), "-o", str(out)])
    assert result.exit_code == 0, result.output
    rows = Rrd(out).rows()
    assert not any(e.startswith(("world/", "gait/")) for e in rows)
    for port in recording.header_model.ports:
        assert rows.get(port_entity(port.path), 0) == int(recording.present(port.path).sum())


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "no such file"), (b"not arrow", "not a readable recording")],
)
def test_beh_view_of_a_bad_log_is_exit_2_and_writes_nothing(
    tmp_path: Path, content: bytes | None, message: str
) -> None:
    log, out = tmp_path / "log.arrows", tmp_path / "x.rrd"
    if content is not None:
        log.write_bytes(content)
    result = CliRunner().invoke(main, ["view", str(log), "-o", str(out)])
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output
    assert not out.exists()


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--rerun", "no/such/dir/x.rrd"], "no directory"),
        (["--rerun", "."], "is a directory"),
        (["--rerun-connect", "127.0.0.1:1"], "no Rerun viewer listens"),
    ],
)
def test_beh_run_with_a_bad_rerun_option_is_exit_2_before_running(
    option: list[str], message: str
) -> None:
    result = CliRunner().invoke(main, ["run", str(GRAPH), "--seconds", "0.05", *option])
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
    assert "real-time factor" not in result.output  # it did not run


@pytest.mark.parametrize(
    "world",
    [{"terrain": {"boxes": [{"center": [0, 0], "size": "big"}]}}, {"robot": {"leg": 3}}],
)
def test_beh_view_of_an_unreadable_world_description_is_exit_2(
    run_dir: Path, tmp_path: Path, world: dict[str, object]
) -> None:
    log, out = tmp_path / "edited.arrows", tmp_path / "x.rrd"
    _with_world_description(run_dir / "d" / "recording.arrows", log, world)
    result = CliRunner().invoke(main, ["view", str(log), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert "world description" in result.output and "Traceback" not in result.output
    assert not out.exists()


def _with_world_description(source: Path, target: Path, world: dict[str, object]) -> None:
    """A copy of a recording whose header's `sources.world` is updated with `world`."""
    reader = pa.ipc.open_stream(source)
    metadata = dict(reader.schema.metadata)
    header = json.loads(metadata[HEADER_KEY])
    header["sources"]["world"].update(world)
    metadata[HEADER_KEY] = json.dumps(header).encode()
    schema = reader.schema.with_metadata(metadata)
    with pa.ipc.new_stream(target, schema) as writer:
        while True:
            try:
                batch, custom = reader.read_next_batch_with_custom_metadata()
            except StopIteration:
                break
            writer.write_batch(batch, custom_metadata=custom)


def test_without_rerun_sdk_view_and_run_say_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "rerun", None)  # `import rerun` raises ImportError
    log = tmp_path / "log.arrows"
    view = CliRunner().invoke(main, ["view", str(log), "-o", str(tmp_path / "x.rrd")])
    run = CliRunner().invoke(
        main, ["run", str(GRAPH), "--seconds", "0.05", "--rerun", str(tmp_path / "y.rrd")]
    )
    for result in (view, run):
        assert result.exit_code == 2
        assert "pip install 'behgraph[viewer]'" in result.output
        assert "Traceback" not in result.output


def _rotation(quaternion: np.ndarray) -> np.ndarray:
    x, y, z, w = quaternion
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
