"""Crossing a box of half the stance height: the adaptation level's climbing shift is held while
the robot straddles the box (real dartpy, a few simulated seconds; the full crossing is
`beh experiment obstacle`)."""

from __future__ import annotations

import numpy as np

import behgraph
from behgraph.experiments.obstacle import DISTANCE_M
from behgraph.robot.config import RobotConfig

HEIGHT = RobotConfig().stance.height / 2  # 10 cm
# the experiment's seed-0 box: a box nearer than ~0.3 m meets the front feet in their first step
# and tips the robot (docs/controller.md, "Boxes of half the stance height")
NEAR = DISTANCE_M
DEPTH = 0.2
OFFSET = "lower.adaptation.posture.offset"


def test_front_feet_climb_a_10_cm_box_and_the_forward_shift_outlasts_the_nose_up_pitch() -> None:
    run = behgraph.run(
        "graphs/lauron.beh",
        terrain="obstacle",
        terrain_params={"height": HEIGHT, "distance": NEAR, "depth": DEPTH},
        seconds=7.0,
        probes=[OFFSET],
    )
    trace = run.result.trace
    n = trace.count
    assert not run.summary["fell"]
    feet = trace.feet[:n]
    radius = RobotConfig().leg.foot_radius
    on_top = (np.abs(feet[:, :, 2] - radius - HEIGHT) < 0.01) & (feet[:, :, 0] >= NEAR)
    assert on_top[:, [0, 3]].all(axis=1).any()  # both front feet stood on the box together
    shift = np.array([o[0] for o in run.result.probes[OFFSET][:n]])
    pitch = trace.tilt[:n, 1]
    climbing = np.flatnonzero(shift > 0.02)
    assert len(climbing) > 0
    after = slice(int(climbing[0]), n)
    assert (pitch[after] > -0.02).any()  # the nose came down again: no slope to shift for ...
    assert (shift[after] > 0.0).all()  # ... yet the shift held
