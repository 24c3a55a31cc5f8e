"""The robot stands still on flat ground: forces balance its weight, the trunk stays put."""

from __future__ import annotations

import numpy as np
import pytest

from behgraph.robot.config import RobotConfig
from behgraph.sim.world import Simulation

GRAVITY = 9.81


@pytest.fixture(scope="module")
def stood_five_seconds() -> tuple[Simulation, list]:
    sim = Simulation.create()
    snapshots = [sim.ground_truth()]
    forces = []
    for _ in range(50):
        sim.advance(0.1)
        snapshots.append(sim.ground_truth())
        forces.append(sim.read_sensors().foot_force[:, 2].sum())
    return sim, snapshots, forces


def test_summed_foot_force_equals_weight(stood_five_seconds) -> None:
    sim, _, forces = stood_five_seconds
    weight = sim.robot.total_mass * GRAVITY
    assert np.asarray(forces) == pytest.approx(weight, rel=0.02)


def test_trunk_moves_less_than_a_millimetre_in_five_seconds(stood_five_seconds) -> None:
    _, snapshots, _ = stood_five_seconds
    start = snapshots[0].trunk_position
    drift = max(np.linalg.norm(s.trunk_position - start) for s in snapshots)
    assert drift < 1e-3
    assert snapshots[-1].time == pytest.approx(5.0)


def test_stands_at_the_reference_height_on_six_loaded_feet(stood_five_seconds) -> None:
    sim, snapshots, _ = stood_five_seconds
    last = snapshots[-1]
    assert last.trunk_position[2] == pytest.approx(sim.robot.stance.height, abs=2e-3)
    assert not last.trunk_contact
    assert sim.read_sensors().ground_contact.all()


def test_starts_from_given_foot_positions() -> None:
    config = RobotConfig()
    feet = Simulation.create(settle_time=0.0).kinematics.reference_feet()
    feet[0, 0] += 0.06  # L1 forward
    feet[5, 0] -= 0.05  # R3 back
    sim = Simulation.create(robot=config, initial_feet=feet, settle_time=0.3)
    truth = sim.ground_truth()
    local = (truth.foot_positions - truth.trunk_position) @ truth.trunk_rotation
    assert local[:, :2] == pytest.approx(feet[:, :2], abs=2e-3)
    assert sim.read_sensors().ground_contact.sum() >= 5


def test_starts_from_given_joint_angles() -> None:
    base = Simulation.create(settle_time=0.0)
    q = base.kinematics.reference_joint_angles()
    q[1, 0] = 0.3  # L2 swung back
    sim = Simulation.create(initial_joint_angles=q, settle_time=0.3)
    assert sim.ground_truth().joint_angles[1, 0] == pytest.approx(0.3, abs=0.01)


def test_advance_keeps_time_at_periods_that_are_not_whole_steps() -> None:
    sim = Simulation.create(settle_time=0.0)
    for _ in range(30):
        sim.advance(1 / 30)  # 33.3 physics steps per call
    assert sim.time == pytest.approx(1.0, abs=1e-3)
    sim.advance(0.01)
    assert sim.time == pytest.approx(1.01, abs=1e-3)
