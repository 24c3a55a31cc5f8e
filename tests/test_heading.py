"""Heading feedback in the drive level: the steering law, the behaviours (TurnCentre, Odometry,
HeadingHold, Drive with a centre input) and the closed loop on the simulated robot."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import behgraph
from behgraph.compiler.overrides import Overrides
from behgraph.walking.drive import Drive, anterior_extreme_positions
from behgraph.walking.heading import (
    MAX_RADIUS,
    HeadingHold,
    Odometry,
    TurnCentre,
    inside_turning_circle,
    steering_centre,
)
from behgraph.walking.robot_model import kinematics
from walking_fixtures import bind, ports

LAURON = Path(__file__).resolve().parent.parent / "graphs" / "lauron.beh"
KIN = kinematics()
HOLD = {
    "hold": True,
    "heading_deg": 0.0,
    "to_waypoint": False,
    "waypoint": [0.0, 0.0],
    "reach": 0.1,
    "stride": 0.12,
    "gain": 0.3,
    "max_angle": 0.1,
}


def test_steering_centre_turns_towards_the_error_and_is_far_when_on_course() -> None:
    left = steering_centre(0.1, stride=0.12, gain=0.3, max_angle=0.1)
    right = steering_centre(-0.1, stride=0.12, gain=0.3, max_angle=0.1)
    assert left == pytest.approx((0.0, 0.06 / 0.03)) and right == pytest.approx((0.0, -2.0))
    assert steering_centre(0.0, 0.12, 0.3, 0.1) == (0.0, MAX_RADIUS)
    assert steering_centre(2.0, 0.12, 0.3, 0.1) == pytest.approx((0.0, 0.6))  # clamped


def test_turn_centre_speaks_only_when_turning() -> None:
    silent = bind(
        TurnCentre(),
        {"turning": False, "turn_x": 0.0, "turn_y": 1.0},
        ports(),
        ports(turn_centre=None),
    )
    silent.control()
    assert silent.o.turn_centre.value is None
    loud = bind(
        TurnCentre(),
        {"turning": True, "turn_x": 0.2, "turn_y": 1.0},
        ports(),
        ports(turn_centre=None),
    )
    loud.control()
    np.testing.assert_allclose(loud.o.turn_centre.value, (0.2, 1.0))


def _hold(**params: object) -> HeadingHold:
    inputs, outputs = ports(heading=None, position=None), ports(turn_centre=None)
    return bind(HeadingHold(), {**HOLD, **params}, inputs, outputs)  # type: ignore[return-value]


def test_heading_hold_steers_back_to_the_commanded_heading() -> None:
    hold = _hold(heading_deg=10.0)
    hold.i.heading.value = 0.0  # 10 deg right of the command: turn left (+y centre)
    hold.control()
    assert hold.o.turn_centre.value[1] > 0
    hold.i.heading.value = math.radians(20.0)
    hold.control()
    assert hold.o.turn_centre.value[1] < 0
    hold.i.heading.value = math.radians(10.0) + math.tau  # a full turn later: on course
    hold.control()
    assert hold.o.turn_centre.value[1] == MAX_RADIUS


def test_heading_hold_is_silent_when_off_or_without_a_heading() -> None:
    off = _hold(hold=False)
    off.i.heading.value = 1.0
    off.control()
    assert off.o.turn_centre.value is None
    blind = _hold()
    blind.control()
    assert blind.o.turn_centre.value is None


def test_heading_hold_aims_at_the_waypoint_until_it_is_reached() -> None:
    hold = _hold(to_waypoint=True, waypoint=[1.0, 1.0])
    hold.i.heading.value = 0.0
    hold.i.position.value = np.array((0.0, 0.0))
    hold.control()
    assert hold.target == pytest.approx(math.pi / 4)
    assert hold.o.turn_centre.value[1] > 0
    hold.i.position.value = np.array((0.95, 0.97))  # within reach: keep the last bearing
    hold.control()
    hold.i.position.value = np.array((2.0, 0.0))
    hold.control()
    assert hold.target == pytest.approx(math.pi / 4, abs=0.05)


def test_a_waypoint_inside_the_sharpest_turn_is_walked_away_from_then_turned_to() -> None:
    """90 deg left at 1 m is inside the 0.6 m circle of the sharpest turn (0.4 m from its
    centre): turning to it would circle it. The hold walks straight on until it is outside the
    1.5 times larger circle, then turns to it."""
    assert inside_turning_circle(0.0, 1.0, 0.6) and not inside_turning_circle(-1.0, 0.0, 0.6)
    assert inside_turning_circle(-0.2, -0.5, 0.6)  # behind to the right, as close
    hold = _hold(to_waypoint=True, waypoint=[0.0, 1.0])
    hold.i.heading.value = 0.0
    hold.i.position.value = np.array((0.0, 0.0))
    hold.control()
    assert hold.o.turn_centre.value[1] == MAX_RADIUS  # straight on
    hold.i.position.value = np.array((0.6, 0.0))  # outside the 0.6 m circle, not yet the 0.9 m
    hold.control()
    assert hold.o.turn_centre.value[1] == MAX_RADIUS
    hold.i.position.value = np.array((1.0, 0.0))  # outside the 0.9 m circle: turn left to it
    hold.control()
    assert hold.target == pytest.approx(math.radians(135))
    assert 0 < hold.o.turn_centre.value[1] < 1.0


def test_odometry_integrates_the_stance_feet_backwards_motion() -> None:
    inputs = ports(joint_angles=6, ground_contact=6, heading=None)
    odometry = bind(Odometry(), {"robot": ""}, inputs, ports(position=None))
    q = KIN.reference_joint_angles()
    inputs.heading.value = math.pi / 2  # facing +y of the start frame
    for leg in range(6):
        inputs.ground_contact[leg].value = True
        inputs.joint_angles[leg].value = q[leg]
    odometry.sense()
    # every foot 1 cm further back in the trunk frame: the trunk moved 1 cm forward
    for leg in range(6):
        foot = KIN.reference_feet()[leg] - (0.01, 0.0, 0.0)
        inputs.joint_angles[leg].value = KIN.solve(leg, foot)[0]
    odometry.sense()
    np.testing.assert_allclose(odometry.o.position.value, (0.0, 0.01), atol=1e-6)


def test_drive_follows_the_centre_it_is_given_and_walks_straight_without() -> None:
    inputs, outputs = ports(turn_centre=None), ports(aep=6)
    drive = bind(Drive(), {"stride": 0.12, "robot": ""}, inputs, outputs)
    references = KIN.reference_feet()
    drive.control()
    straight = anterior_extreme_positions(references, 0.12, None)
    np.testing.assert_allclose(np.array([p.value for p in outputs.aep]), straight)
    inputs.turn_centre.value = np.array((0.0, 1.0))
    drive.control()
    turning = anterior_extreme_positions(references, 0.12, (0.0, 1.0))
    np.testing.assert_allclose(np.array([p.value for p in outputs.aep]), turning)


def test_the_closed_loop_reaches_a_waypoint_behind_it() -> None:
    """Real physics, 36 s: a waypoint behind on the left, 0.3 m back and 0.5 m left, inside the
    circle of the sharpest left turn. The hold walks on until it is outside, then turns round
    and reaches it (within the 0.1 m reach, at about 34.6 s); turning at once circled it (the
    closest in 45 s: 0.28 m)."""
    waypoint = (-0.3, 0.5)
    run = behgraph.run(LAURON, waypoint=waypoint, seconds=36.0)
    trunk = np.column_stack([run.trace.trunk_x, run.trace.trunk_y])
    trunk -= trunk[0]
    closest = np.hypot(trunk[:, 0] - waypoint[0], trunk[:, 1] - waypoint[1]).min()
    assert not run.summary["fell"]
    assert closest < 0.1


def _heading_change(seconds: float, **defines: object) -> float:
    schedule = behgraph.compile(LAURON, overrides=Overrides.of(defines=defines))
    run = behgraph.run(schedule, seconds=seconds)
    return float(run.summary["heading_change_deg"])


def test_the_closed_loop_turns_to_a_commanded_heading() -> None:
    """Real physics, 4 s: commanded 15 deg left, the robot turns left most of the way, where
    the open loop (no hold) does not turn left at all."""
    held = _heading_change(4.0, HEADING_DEG=15.0)
    open_loop = _heading_change(4.0, HEADING_HOLD=False)
    assert held > 8.0
    assert open_loop < 1.0


def test_a_compiled_schedule_refuses_heading_sugar() -> None:
    schedule = behgraph.compile(LAURON, heading_deg=5.0)
    (hold,) = [inst for inst in schedule.instances if inst.path == "drive.hold"]
    assert hold.params["heading_deg"] == 5.0
    with pytest.raises(ValueError, match="heading_deg"):
        behgraph.run(schedule, heading_deg=5.0, seconds=0.1)
