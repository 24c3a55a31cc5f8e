"""Legs level: kinematics behaviour (FK up, IK down, held command, lag) and foot contact."""

from __future__ import annotations

import numpy as np

from behgraph.walking.legs import FootContact, LegKinematics
from behgraph.walking.robot_model import kinematics
from walking_fixtures import bind, ports

KIN = kinematics()
REFERENCES = KIN.reference_feet()


def _leg(leg: int = 1):
    inputs = ports(joint_angles=None, foot_target=None)
    outputs = ports(foot_position=None, foot_command=None, lag=None, joint_targets=None)
    return bind(LegKinematics(), {"leg": leg}, inputs, outputs), inputs, outputs


def test_sense_reports_the_foot_and_the_held_command() -> None:
    leg, inputs, outputs = _leg()
    q = KIN.reference_joint_angles()[1]
    inputs.joint_angles.value = q
    leg.sense()
    np.testing.assert_allclose(outputs.foot_position.value, REFERENCES[1], atol=1e-12)
    np.testing.assert_allclose(outputs.foot_command.value, REFERENCES[1], atol=1e-12)
    assert outputs.lag.value < 1e-12
    target = REFERENCES[1] + (0.02, 0.0, 0.01)
    inputs.foot_target.value = target
    leg.control()
    np.testing.assert_allclose(KIN.foot_position(1, outputs.joint_targets.value), target, atol=1e-9)
    inputs.foot_target.value = None  # no message: hold the last command
    outputs.joint_targets.value = None
    leg.control()
    np.testing.assert_allclose(KIN.foot_position(1, outputs.joint_targets.value), target, atol=1e-9)
    leg.sense()  # the joints have not moved yet: the leg lags its command by 2.2 cm
    assert abs(outputs.lag.value - np.hypot(0.02, 0.01)) < 1e-9


def test_an_unreachable_target_is_held_as_the_nearest_reachable_place() -> None:
    leg, inputs, outputs = _leg()
    inputs.joint_angles.value = KIN.reference_joint_angles()[1]
    leg.sense()
    inputs.foot_target.value = REFERENCES[1] + (0.0, 0.5, 0.0)  # far out of reach
    leg.control()
    leg.sense()
    held = outputs.foot_command.value
    reached = KIN.foot_position(1, outputs.joint_targets.value)
    np.testing.assert_allclose(held, reached, atol=1e-12)
    assert KIN.solve(1, held)[1] is None


def test_foot_contact_holds_loaded_for_a_few_ticks() -> None:
    inputs, outputs = ports(foot_force=None), ports(loaded=None)
    contact = bind(FootContact(), {"threshold": 2.0, "hold_ticks": 3}, inputs, outputs)
    seen = []
    for fz in (0.0, 5.0, 0.0, 0.0, 0.0, 0.0, 1.9):
        inputs.foot_force.value = np.array([0.0, 0.0, fz])
        contact.sense()
        seen.append(outputs.loaded.value)
    assert seen == [False, True, True, True, False, False, False]
