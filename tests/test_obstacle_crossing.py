"""Crossing a box of half the stance height: the adaptation level's climbing shift is held while
the robot straddles the box (real dartpy, a few simulated seconds; the full crossing is
`beh experiment obstacle`)."""

from __future__ import annotations

import numpy as np

import behgraph
from behgraph.experiments.obstacle import BEYOND_M, DISTANCE_M
from behgraph.robot.config import RobotConfig

HEIGHT = RobotConfig().stance.height / 2  # 10 cm
# the experiment's seed-0 box
NEAR = DISTANCE_M
# the nearest box of the experiment's range: the front feet meet its face in their first step
NEAREST = 0.28
DEPTH = 0.2
OFFSET = "lower.adaptation.posture.offset"


def _box_run(near: float, seconds: float, probes: tuple[str, ...] = ()) -> behgraph.Run:
    """LAURON walking at the 10 cm box whose near face is `near` ahead."""
    return behgraph.run(
        "graphs/lauron.beh",
        terrain="obstacle",
        terrain_params={"height": HEIGHT, "distance": near, "depth": DEPTH},
        seconds=seconds,
        probes=probes,
    )


def _assert_crossed_without_falling(run: behgraph.Run, near: float) -> None:
    trunk = run.result.trace.trunk[: run.result.trace.count]
    assert not run.summary["fell"]
    assert trunk[-1, 0] > near + DEPTH + BEYOND_M  # the experiment's "crossed"


def test_front_feet_climb_a_10_cm_box_and_the_forward_shift_outlasts_the_nose_up_pitch() -> None:
    run = _box_run(NEAR, 7.0, probes=(OFFSET,))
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


def test_a_robot_starting_0_28_m_from_a_10_cm_box_crosses_it_without_falling() -> None:
    # Before the front corners climbed without waiting for their diagonal at an obstacle the
    # ranger sees (stacks.beh FourLevels), the robot tipped over backwards on the face at ~4 s
    # (docs/controller.md, "Front corners at a box face").
    _assert_crossed_without_falling(_box_run(NEAREST, 14.0), NEAREST)


def test_a_robot_whose_rear_feet_hang_behind_a_10_cm_box_steps_them_and_crosses_it() -> None:
    # Standing on the box, the trunk pitched nose down and the rear feet hung unloaded behind
    # it at full reach. A leg that is not supporting published -1 and never stepped; its
    # neighbours and diagonal waited for it for good (docs/controller.md, "A hanging leg
    # steps"): with 1 ms physics seed 208's box at 0.49 m; with 2 ms physics a box at 0.46 m,
    # where the trunk stopped at 0.81 m with `hang_time` out of reach (1000 s).
    near = 0.46
    _assert_crossed_without_falling(_box_run(near, 15.0), near)
