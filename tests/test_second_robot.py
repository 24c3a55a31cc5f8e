"""The second shipped robot, Arachne (robots/arachne): a radial AX-12A hexapod walks with the
unchanged LAURON controller graph, in real dartpy physics (a few seconds; the 20 s acceptance
figures are measured by benchmarks/robots.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from behgraph.robot.description import load_robot
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, graph_overrides_of, run_session

ROOT = Path(__file__).parent.parent
ARACHNE = ROOT / "robots" / "arachne" / "arachne.toml"


def test_arachne_is_a_radial_hexapod_of_two_kilograms() -> None:
    robot = load_robot(ARACHNE)
    mounts = np.array([leg.origins[0][:3, 3] for leg in robot.legs])
    assert np.linalg.norm(mounts[:, :2], axis=1) == pytest.approx(np.full(6, 0.10))
    assert robot.effort_limits == pytest.approx(np.full((6, 3), 1.5))  # AX-12A stall torque
    femur, tibia = (np.linalg.norm(robot.legs[0].origins[2][:3, 3]), 0.13)
    assert tibia / femur == pytest.approx(2.0)  # LAURON's is 1.07


def test_arachne_walks_with_the_lauron_graph() -> None:
    options = RunOptions(robot=ARACHNE, seconds=4.0, snapshots=False)
    schedule = compile_graph(ROOT / "graphs" / "lauron.beh", graph_overrides_of(options))
    result = run_session(schedule, options)
    summary = result.summary
    assert not summary["fell"]
    assert summary["distance_m"] > 0.10  # ≈ 0.05 m/s once walking
    assert summary["max_stance_slip_m"] < 0.02
    assert result.sim.model.skeleton.getMass() == pytest.approx(1.92)
