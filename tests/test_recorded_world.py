"""Poses from a recording's world columns (sim/recorded_world.py) and walk.gif drawn from them:
by `beh run --record` itself and after the fact by `beh export LOG --to gif`."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from behgraph.cli import main
from behgraph.runs.walk_gif import gif_title
from behgraph.runtime.recording import RECORDING_NAME, Recording, RecordingError, load_recording
from behgraph.sim.recorded_world import quaternion_matrix, recorded_world
from recorded_walk import record_walk
from test_recorder import record_run

SECONDS = 0.6


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return record_walk(tmp_path_factory.mktemp("walk"), SECONDS)


@pytest.fixture(scope="module")
def recording(run_dir: Path) -> Recording:
    return load_recording(run_dir / RECORDING_NAME)


def test_the_quaternion_matrix_is_the_rotation_it_stands_for() -> None:
    half = np.pi / 4  # 90 degrees about z: x -> y
    rotation = quaternion_matrix(np.array((0.0, 0.0, np.sin(half), np.cos(half))))
    assert np.allclose(rotation @ (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    assert np.allclose(rotation @ rotation.T, np.eye(3))


def test_recorded_feet_touch_the_ground_where_the_physics_saw_the_contact(
    recording: Recording,
) -> None:
    """The feet through the kinematics from the recorded joints and trunk pose lie one foot
    radius above the contact points DART reported (an independent measurement)."""
    world = recorded_world(recording)
    radius = world.robot.foot_radius
    contact = recording.column("world/foot_contact_point").values
    checked = 0
    for cycle in range(0, world.cycles, 5):
        feet = world.joint_points(cycle)[:, -1, :]
        for leg in np.flatnonzero(world.foot_in_contact[cycle]):
            distance = np.linalg.norm(feet[leg] - contact[cycle, leg])
            assert abs(distance - radius) < 0.004, (cycle, leg, distance)
            checked += 1
    assert checked > 30  # feet on the ground, cycles 0, 5, 10, ...
    pose = world.pose(world.cycles - 1)
    assert np.allclose(pose.trunk_position, recording.column("world/trunk_position").values[-1])
    assert pose.loaded.any() and pose.time == pytest.approx(recording.t[-1])


def test_run_draws_walk_gif_from_its_recording(run_dir: Path, tmp_path: Path) -> None:
    """`beh run --record` draws walk.gif from the recording: `beh export --to gif` of that
    recording makes the same picture, frame for frame."""
    after = tmp_path / "after.gif"
    result = CliRunner().invoke(
        main, ["export", str(run_dir / RECORDING_NAME), "--to", "gif", "-o", str(after)]
    )
    assert result.exit_code == 0, result.output
    during, later = Image.open(run_dir / "walk.gif"), Image.open(after)
    cycles = round(SECONDS * 100)
    assert during.n_frames == later.n_frames == min(80, cycles)
    for frame in (0, later.n_frames - 1):
        during.seek(frame)
        later.seek(frame)
        assert np.array_equal(np.asarray(during.convert("RGB")), np.asarray(later.convert("RGB")))


def test_the_gif_is_headed_by_graph_terrain_and_seed(run_dir: Path, recording: Recording) -> None:
    assert gif_title(recording) == "graphs/lauron.beh · flat terrain · seed 0"
    gif = Image.open(run_dir / "walk.gif")
    pixels = np.asarray(gif.convert("L")).astype(int)
    title = pixels[: pixels.shape[0] // 20]  # the title line across the top
    assert (title < 100).sum() > 30
    gif.seek(gif.n_frames - 1)
    moved = np.asarray(gif.convert("L")).astype(int)
    assert (moved != pixels).any()  # the robot moves between first and last frame


def test_a_recording_without_the_world_cannot_be_drawn(tmp_path: Path) -> None:
    log = tmp_path / "no_world.arrows"
    record_run(log, 6)
    with pytest.raises(RecordingError, match="no world state"):
        recorded_world(load_recording(log))
    out = tmp_path / "x.gif"
    result = CliRunner().invoke(main, ["export", str(log), "--to", "gif", "-o", str(out)])
    assert result.exit_code == 2 and "no world state" in result.output
    assert "Traceback" not in result.output and not out.exists()
