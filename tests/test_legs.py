"""Legs level: kinematics behaviour (FK up, IK down, held command, lag) and foot contact."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from behgraph.walking.legs import FootContact, LegKinematics, low_pass
from behgraph.walking.robot_model import kinematics
from walking_fixtures import bind, ports

ROOT = Path(__file__).resolve().parent.parent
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


@pytest.mark.parametrize(("robot", "threshold"), [("", 2.0), ("robots/arachne/arachne.toml", 1.0)])
def test_a_negative_contact_threshold_is_the_robots_own(robot: str, threshold: float) -> None:
    # Arachne's feet carry 3 N standing: LAURON's 2 N read its noisy feet as unloaded
    # (docs/controller.md, "Other robots: what else is in LAURON's units")
    inputs, outputs = ports(foot_force=None), ports(loaded=None)
    params = {"threshold": -1.0, "hold_ticks": 1, "robot": str(ROOT / robot) if robot else ""}
    contact = bind(FootContact(), params, inputs, outputs)
    seen = []
    for fz in (threshold - 0.05, threshold + 0.05):
        inputs.foot_force.value = np.array([0.0, 0.0, fz])
        contact.sense()
        seen.append(outputs.loaded.value)
    assert seen == [False, True]


def test_contact_filter_low_passes_the_force_with_its_time_constant() -> None:
    from behgraph.walking.legs import ContactFilter

    inputs, outputs = ports(foot_force=None), ports(filtered=None)
    filt = bind(ContactFilter(), {"tau": 0.04}, inputs, outputs, dt=0.01)
    inputs.foot_force.value = np.zeros(3)
    filt.sense()
    inputs.foot_force.value = np.array([0.0, 0.0, 10.0])
    for _ in range(4):  # one time constant of a step: 1 - (0.8)^4 = 59 % of the way
        filt.sense()
    assert outputs.filtered.value[2] == pytest.approx(10.0 * (1 - 0.8**4))
    passthrough = bind(ContactFilter(), {"tau": 0.0}, ports(foot_force=None), ports(filtered=None))
    passthrough.i.foot_force.value = np.array([1.0, 2.0, 3.0])
    passthrough.sense()
    np.testing.assert_allclose(passthrough.o.filtered.value, (1.0, 2.0, 3.0))


def test_a_noise_spike_does_not_load_a_swinging_foot_through_the_filter() -> None:
    from behgraph.walking.legs import ContactFilter

    force_in, filtered = ports(foot_force=None), ports(filtered=None)
    filt = bind(ContactFilter(), {"tau": 0.02}, force_in, filtered)
    loaded = ports(loaded=None)
    contact = bind(FootContact(), {"threshold": 2.0, "hold_ticks": 3}, filtered, loaded)
    filtered.foot_force = filtered.filtered  # the graph's edge filter.filtered -> contact
    seen = []
    for fz in (0.0, 0.0, 2.5, 0.0, 0.0):  # one 2.5 N spike (5 sigma of 0.5 N noise)
        force_in.foot_force.value = np.array([0.0, 0.0, fz])
        filt.sense()
        contact.sense()
        seen.append(loaded.loaded.value)
    assert seen == [False] * 5


def test_inclination_filter_smooths_roll_and_pitch() -> None:
    from behgraph.walking.legs import InclinationFilter

    inputs, outputs = ports(inclination=None), ports(filtered=None)
    filt = bind(InclinationFilter(), {"tau": 0.1}, inputs, outputs, dt=0.01)
    rng = np.random.default_rng(1)
    out = []
    for _ in range(400):
        inputs.inclination.value = np.array([0.05, -0.02]) + rng.normal(0.0, 0.01, 2)
        filt.sense()
        out.append(outputs.filtered.value.copy())
    tail = np.array(out[100:])
    np.testing.assert_allclose(tail.mean(axis=0), (0.05, -0.02), atol=0.002)
    assert tail.std(axis=0).max() < 0.004  # the noise cut to about a third


def test_low_pass_equals_the_numpy_expression_bit_for_bit() -> None:
    """Plain floats (a vec3 written out, other lengths element by element): the values of
    state + weight·(sample − state), new arrays, and a length mismatch is an error."""
    rng = np.random.default_rng(4)
    for size in (2, 3, 4):
        for _ in range(200):
            state, sample = rng.normal(0.0, 10.0, size), rng.normal(0.0, 10.0, size)
            weight = float(rng.uniform())
            filtered = low_pass(state, sample, weight)
            assert filtered.tobytes() == (state + weight * (sample - state)).tobytes()
            assert filtered is not state and filtered.dtype == np.float64
    assert low_pass(np.ones(3), [1, 2, 4], 0.5).tolist() == [1.0, 1.5, 2.5]
    with pytest.raises(ValueError, match="zip"):
        low_pass(np.zeros(3), np.zeros(2), 0.5)
