"""The headless renderer writes a GIF and PNG stills of robot poses (from ground truth here)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from behgraph.robot.description import default_robot, load_robot
from behgraph.sim.render import (
    RobotPose,
    pose_of,
    render_animation,
    render_still,
    view_half_width,
    view_z_limits,
)
from behgraph.sim.terrain import ObstacleTerrain
from behgraph.sim.world import Simulation

ROOT = Path(__file__).parent.parent


@pytest.fixture(scope="module")
def recorded() -> tuple[Simulation, list[RobotPose]]:
    sim = Simulation.create(terrain=ObstacleTerrain(distance=0.3), settle_time=0.1)
    q = sim.kinematics.reference_joint_angles()
    snapshots = []
    for cycle in range(12):
        q[3, 1] = q[0, 1] + 0.03 * cycle  # lift R1 gradually
        sim.set_joint_targets(q)
        sim.advance(0.02)
        snapshots.append(pose_of(sim.ground_truth(), sim.robot))
    return sim, snapshots


def test_gif_has_the_subsampled_frames(recorded, tmp_path: Path) -> None:
    sim, snapshots = recorded
    path = render_animation(snapshots, sim.geometry, tmp_path / "run.gif", max_frames=5, dpi=40)
    with Image.open(path) as image:
        assert image.format == "GIF"
        assert image.n_frames == 5


def test_still_shows_the_robot(recorded, tmp_path: Path) -> None:
    sim, snapshots = recorded
    path = render_still(snapshots[-1], sim.geometry, tmp_path / "end.png", trail=snapshots, dpi=50)
    pixels = np.asarray(Image.open(path).convert("RGB")).astype(int)
    red = (pixels[..., 0] > 150) & (pixels[..., 1] < 80) & (pixels[..., 2] < 80)  # right legs
    blue = (pixels[..., 2] > 150) & (pixels[..., 0] < 80)  # left legs
    assert red.sum() > 20 and blue.sum() > 20


def test_no_snapshots_is_an_error(recorded, tmp_path: Path) -> None:
    sim, _ = recorded
    with pytest.raises(ValueError, match="no poses"):
        render_animation([], sim.geometry, tmp_path / "empty.gif")


def test_the_view_is_sized_to_the_robot(recorded) -> None:
    _, poses = recorded
    half = view_half_width(poses)
    reach = max(np.abs(p.joint_points[..., :2] - p.trunk_position[:2]).max() for p in poses)
    assert reach < half < reach + 0.1  # the robot fills the frame, with a small margin
    assert all(p.loaded.shape == (6,) for p in poses) and poses[0].loaded.any()


def test_the_title_heads_the_frame(recorded, tmp_path: Path) -> None:
    sim, poses = recorded

    def top_strip(title: str) -> int:
        path = render_still(poses[-1], sim.geometry, tmp_path / "t.png", title=title, dpi=50)
        pixels = np.asarray(Image.open(path).convert("L")).astype(int)
        return int((pixels[: pixels.shape[0] // 20] < 100).sum())  # dark pixels along the top

    assert top_strip("graphs/lauron.beh · flat terrain · seed 0") > 30 + top_strip("")


@pytest.mark.parametrize("robot", [None, ROOT / "robots" / "arachne" / "arachne.toml"])
def test_the_view_starts_just_under_the_ground_the_robot_stands_on(robot) -> None:
    description = default_robot() if robot is None else load_robot(robot)
    sim = Simulation.create(robot=description, settle_time=0.3)
    pose = pose_of(sim.ground_truth(), description.config)
    low, high = view_z_limits(pose, description, view_half_width([pose]))
    # flat ground is z = 0; the description's stance height (Arachne: 0.12 m, not LAURON's)
    assert low == pytest.approx(-0.05, abs=0.01)
    assert high - low > description.stance_height + 0.1
