"""The centralised baseline: its clock, its support motion, its leg trajectories, and a walk."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behgraph.centralised.cycle import CentralCycle, support_body_step
from behgraph.centralised.trajectory import SUPPORT, TRANSFER, LegTrajectory
from behgraph.walking.drive import anterior_extreme_positions
from behgraph.walking.rigid import feet_after_body_step
from behgraph.walking.robot_model import kinematics
from walking_fixtures import bind, ports

REFERENCES = kinematics().reference_feet()
STRIDE = 0.12


def test_straight_support_stroke_moves_the_body_one_stride() -> None:
    aeps = anterior_extreme_positions(REFERENCES, STRIDE, None)
    step = support_body_step(REFERENCES, aeps, 1.0)
    assert step == pytest.approx([STRIDE, 0, 0, 0, 0, 0], abs=1e-12)
    # every foot goes from its AEP to its PEP (the reference moved back half a stride)
    pep = feet_after_body_step(aeps, step)
    assert pep[:, 0] == pytest.approx(REFERENCES[:, 0] - STRIDE / 2)


def test_turning_support_stroke_rotates_about_the_turning_centre() -> None:
    centre = (0.0, 1.0)
    aeps = anterior_extreme_positions(REFERENCES, STRIDE, centre)
    step = support_body_step(REFERENCES, aeps, 1.0)
    assert step[5] == pytest.approx(STRIDE / math.hypot(*centre))  # left turn: +yaw
    pivot = np.array([[centre[0], centre[1], -0.2]])
    assert feet_after_body_step(pivot, step)[0, :2] == pytest.approx(centre, abs=1e-9)
    # the AEPs map onto the references rotated the other way: a rigid stroke for all feet
    pep = feet_after_body_step(aeps, step)
    distances = np.linalg.norm(pep[:, None, :2] - pep[None, :, :2], axis=2)
    original = np.linalg.norm(aeps[:, None, :2] - aeps[None, :, :2], axis=2)
    assert distances == pytest.approx(original, abs=1e-9)


def _cycle(period: float = 1.0, duty: float = 0.5) -> CentralCycle:
    inputs = ports(aep=6)
    outputs = ports(phase=None, support_step=None)
    params = {"period": period, "duty": duty, "stride": STRIDE, "robot": ""}
    return bind(CentralCycle(), params, inputs, outputs, dt=0.1)


def test_cycle_phase_starts_mid_support_and_wraps() -> None:
    cycle = _cycle()
    seen = []
    for _ in range(12):
        cycle.control()
        seen.append(cycle.o.phase.value)
        cycle.clock.advance()
    assert seen[0] == pytest.approx(0.25)
    assert seen[1] - seen[0] == pytest.approx(0.1)
    assert all(0.0 <= p < 1.0 for p in seen)
    assert min(seen[8:]) < 0.2  # wrapped past 1


def _leg(duty: float = 0.5) -> LegTrajectory:
    inputs = ports(
        loaded=None, foot_force=None, foot_command=None, phase=None, support_step=None, aep=None
    )
    outputs = ports(foot_target=None, state=None)
    params = {
        "leg": 0,
        "offset": 0.0,
        "duty": duty,
        "lift": 0.03,
        "search_depth": 0.04,
        "max_depth": 0.1,
        "descent_speed": 0.15,
        "support_speed": 0.01,
        "unloaded_ticks": 3,
        "force_threshold": 8.0,
        "raise_by": 0.03,
        "max_raise": 0.09,
        "stride": STRIDE,
        "robot": "",
    }
    leg = bind(LegTrajectory(), params, inputs, outputs)
    leg.i.foot_command.value = REFERENCES[0].copy()
    leg.i.foot_force.value = np.zeros(3)
    return leg


def test_supporting_leg_follows_the_central_motion_without_waiting() -> None:
    leg = _leg()
    leg.i.phase.value = 0.1
    leg.i.loaded.value = True
    leg.i.support_step.value = np.array([0.001, 0, 0, 0, 0, 0])
    for _ in range(10):
        leg.control()
    assert leg.state == SUPPORT
    assert leg.o.foot_target.value[0] == pytest.approx(REFERENCES[0, 0] - 0.01)


def test_transfer_lifts_swings_to_the_aep_and_a_collision_raises_it() -> None:
    leg = _leg()
    aep = REFERENCES[0] + np.array([STRIDE / 2, 0, 0])
    leg.i.aep.value = aep
    leg.i.loaded.value = False
    heights = []
    for k in range(50):  # transfer share 0 .. 1
        leg.i.phase.value = 0.5 + 0.5 * k / 50
        if k == 20:
            leg.i.foot_force.value = np.array([20.0, 0.0, 0.0])  # hits something mid-swing
        if k == 21:
            leg.i.foot_force.value = np.zeros(3)
        leg.control()
        heights.append(leg.o.foot_target.value[2])
    assert leg.state == TRANSFER
    top = REFERENCES[0, 2] + 0.03
    assert heights[15] == pytest.approx(top)
    assert heights[30] == pytest.approx(top + 0.03)  # raised once by the reflex
    assert leg.o.foot_target.value[:2] == pytest.approx(aep[:2])
    assert heights[-1] < REFERENCES[0, 2]  # descending below the reference to find ground


def test_the_centralised_graph_walks_a_tripod_on_flat_ground() -> None:
    from behgraph.experiments.base import CENTRALISED
    from behgraph.experiments.runs import Job, run_job
    from behgraph.runs.session import RunOptions

    outcome = run_job(Job(graph=CENTRALISED, options=RunOptions(seconds=7.0)))
    summary = outcome.summary
    assert not summary["fell"]
    assert summary["distance_m"] > 0.4  # about 0.1 m/s after the first half cycle
    # the tripods alternate on the clock from the first step on
    from behgraph.experiments.tripod import convergence

    assert convergence(outcome.trace)["cycles_to_tripod"] == 0


def test_the_centralised_graph_holds_the_heading_with_the_drive_levels_hold() -> None:
    """The same drive level as lauron.beh, heading hold on by default: `--heading` compiles
    into its `drive.hold`, and real physics (4 s) turns the robot towards 15° left, where the
    open loop (-D HEADING_HOLD=false) does not turn left."""
    import behgraph
    from behgraph.compiler.overrides import Overrides
    from behgraph.experiments.base import CENTRALISED

    schedule = behgraph.compile(CENTRALISED, heading_deg=15.0)
    (hold,) = [inst for inst in schedule.instances if inst.path == "drive.hold"]
    assert hold.params["hold"] is True and hold.params["heading_deg"] == 15.0
    held = behgraph.run(schedule, seconds=4.0).summary["heading_change_deg"]
    open_loop = behgraph.compile(
        CENTRALISED, overrides=Overrides.of(defines={"HEADING_HOLD": False})
    )
    unheld = behgraph.run(open_loop, seconds=4.0).summary["heading_change_deg"]
    assert held > 8.0
    assert unheld < 1.0
