"""The headless renderer writes a GIF and PNG stills of recorded ground truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from behgraph.sim.render import render_animation, render_still
from behgraph.sim.terrain import ObstacleTerrain
from behgraph.sim.world import Simulation


@pytest.fixture(scope="module")
def recorded() -> tuple[Simulation, list]:
    sim = Simulation.create(terrain=ObstacleTerrain(distance=0.3), settle_time=0.1)
    q = sim.kinematics.reference_joint_angles()
    snapshots = []
    for cycle in range(12):
        q[3, 1] = q[0, 1] + 0.03 * cycle  # lift R1 gradually
        sim.set_joint_targets(q)
        sim.advance(0.02)
        snapshots.append(sim.ground_truth())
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
    with pytest.raises(ValueError, match="no snapshots"):
        render_animation([], sim.geometry, tmp_path / "empty.gif")
