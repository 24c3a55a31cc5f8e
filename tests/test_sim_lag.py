"""The servos lag fast commands, more under load and with weak or uneven actuators.

This is the coordination problem of the paper's section 4: commanded and real leg positions
differ, differently for each leg.
"""

from __future__ import annotations

import numpy as np
import pytest

from behgraph.robot.config import RobotConfig
from behgraph.sim.actuators import actuator_spread
from behgraph.sim.world import Simulation


def actuators(**fields: object) -> RobotConfig:
    return RobotConfig().with_overrides({"actuators": fields})


def raise_body_command(sim: Simulation, lift: float) -> np.ndarray:
    feet = sim.kinematics.reference_feet()
    feet[:, 2] -= lift  # all feet pushed down = trunk up
    q, reachable = sim.kinematics.joint_angles_all(feet)
    assert reachable.all()
    return q


def loaded_error(robot: RobotConfig, after: float) -> np.ndarray:
    """Joint errors (6, 3) rad, `after` seconds into a 3 cm body raise commanded at once."""
    sim = Simulation.create(robot=robot)
    sim.set_joint_targets(raise_body_command(sim, 0.03))
    sim.advance(after)
    truth = sim.ground_truth()
    return np.abs(truth.joint_targets - truth.joint_angles)


def unloaded_error(robot: RobotConfig, after: float) -> np.ndarray:
    """The same joint step for L1 lifted in the air: (3,) errors, `after` seconds in."""
    sim = Simulation.create(robot=robot)
    reference = sim.kinematics.reference_joint_angles()
    step = raise_body_command(sim, 0.03)[0] - reference[0]
    lifted = reference.copy()
    lifted[0, 1] += 0.4
    sim.set_joint_targets(lifted)
    sim.advance(0.5)
    lifted[0] += step
    sim.set_joint_targets(lifted)
    sim.advance(after)
    truth = sim.ground_truth()
    return np.abs(truth.joint_targets[0] - truth.joint_angles[0])


def test_a_fast_command_lags_then_converges() -> None:
    sim = Simulation.create()
    start = sim.ground_truth().trunk_position[2]
    sim.set_joint_targets(raise_body_command(sim, 0.03))
    sim.advance(0.05)
    early = sim.ground_truth()
    assert np.degrees(np.abs(early.joint_targets - early.joint_angles).max()) > 3.0
    assert early.trunk_position[2] - start < 0.025
    sim.advance(0.45)
    late = sim.ground_truth()
    assert np.degrees(np.abs(late.joint_targets - late.joint_angles).max()) < 0.5
    assert late.trunk_position[2] - start == pytest.approx(0.03, abs=2e-3)


def test_load_and_weak_motors_increase_the_lag() -> None:
    weak = actuators(force_limit=(5.0, 5.0, 5.0), gain=20.0)
    strong = actuators(force_limit=(40.0, 40.0, 40.0), gain=20.0)
    weak_loaded = loaded_error(weak, 0.05)[0].max()
    weak_free = unloaded_error(weak, 0.05).max()
    strong_loaded = loaded_error(strong, 0.05)[0].max()
    assert weak_loaded > weak_free + np.radians(1.0)
    assert weak_loaded > strong_loaded + np.radians(0.5)


def test_uneven_actuators_lag_unevenly() -> None:
    even = loaded_error(actuators(), 0.05)[:, 1]
    uneven = loaded_error(actuators(gain_spread=0.5, seed=3), 0.05)[:, 1]
    assert np.ptp(even) < np.radians(0.2)  # identical motors: identical femur lag
    assert np.ptp(uneven) > np.radians(1.0)


def test_spread_is_seeded_and_bounded() -> None:
    config = actuators(gain_spread=0.5, strength_spread=0.2, seed=9).actuators
    gain_a, strength_a = actuator_spread(config)
    gain_b, strength_b = actuator_spread(config)
    assert np.array_equal(gain_a, gain_b) and np.array_equal(strength_a, strength_b)
    assert gain_a.min() >= 0.5 and gain_a.max() <= 1.5
    assert strength_a.min() >= 0.8 and strength_a.max() <= 1.2
    other, _ = actuator_spread(actuators(gain_spread=0.5, seed=10).actuators)
    assert not np.array_equal(gain_a, other)


def test_dead_band_ignores_small_errors() -> None:
    banded = Simulation.create(robot=actuators(dead_band_deg=1.0))
    q = banded.kinematics.reference_joint_angles()
    q[0, 0] += np.radians(0.6)  # inside the dead band: the joint does not move
    banded.set_joint_targets(q)
    banded.advance(0.3)
    assert abs(banded.ground_truth().joint_angles[0, 0] - q[0, 0]) > np.radians(0.5)
    q[0, 0] += np.radians(1.0)  # now outside: it moves to within the band
    banded.set_joint_targets(q)
    banded.advance(0.3)
    assert abs(banded.ground_truth().joint_angles[0, 0] - q[0, 0]) < np.radians(1.0)


def track_ramp(robot: RobotConfig, command_every: int) -> float:
    """Max joint error (rad) of L1 swinging alpha at 1 rad/s in the air, commanded every
    `command_every` 10 ms cycles and silent in between."""
    sim = Simulation.create(robot=robot)
    q = sim.kinematics.reference_joint_angles()
    q[0, 1] += 0.4
    sim.set_joint_targets(q)
    sim.advance(0.3)
    worst = 0.0
    for cycle in range(30):
        if cycle % command_every == 0:
            q[0, 0] = 0.01 * cycle
            sim.set_leg_target(0, q[0])
        sim.advance(0.01)
        truth = sim.ground_truth()
        if cycle > 10:
            worst = max(worst, abs(truth.joint_targets[0, 0] - truth.joint_angles[0, 0]))
    return worst


def test_velocity_feedforward_cuts_the_tracking_lag_also_at_a_lower_command_rate() -> None:
    for every in (1, 2):
        with_ff = track_ramp(actuators(velocity_feedforward=True), every)
        without = track_ramp(actuators(velocity_feedforward=False), every)
        assert with_ff < 0.5 * without, every


def test_a_single_command_is_reached_exactly() -> None:
    # The feed-forward of a one-off jump must end by itself, or the joint settles off target.
    sim = Simulation.create()
    q = sim.kinematics.reference_joint_angles()
    q[0, 1] += 0.4
    sim.set_joint_targets(q)
    sim.advance(0.3)
    q[0, 0] = 0.5
    sim.set_joint_targets(q)
    sim.advance(1.0)
    assert sim.ground_truth().joint_angles[0, 0] == pytest.approx(0.5, abs=1e-3)
