"""Sensors against hand calculations: motor torques, foot forces, inclinometer, infrared."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behgraph.robot.config import RobotConfig
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.sim.terrain import ObstacleTerrain, RampTerrain
from behgraph.sim.world import Simulation

GRAVITY = 9.81


@pytest.fixture(scope="module")
def standing() -> Simulation:
    sim = Simulation.create()
    sim.advance(0.5)
    return sim


def leg_potential_gradient(kin: HexapodKinematics, config: RobotConfig, leg: int, q) -> np.ndarray:
    """∂V/∂q of the leg's segments in a level trunk (V = Σ m·g·z of the segment centres)."""
    masses = (config.leg.coxa_mass, config.leg.femur_mass, config.leg.tibia_mass)

    def potential(angles: np.ndarray) -> float:
        points = kin.joint_points(leg, angles)
        centres = (points[:-1] + points[1:]) / 2
        return GRAVITY * sum(m * c[2] for m, c in zip(masses, centres, strict=True))

    eps = 1e-6
    return np.array(
        [(potential(q + eps * e) - potential(q - eps * e)) / (2 * eps) for e in np.eye(3)]
    )


def test_motor_torques_match_hand_statics(standing: Simulation) -> None:
    readings = standing.read_sensors()
    kin, config = standing.kinematics, standing.robot
    for leg in range(6):
        q = readings.joint_angles[leg]
        force = readings.foot_force[leg]  # on the foot, trunk frame (level trunk)
        # Static balance of the leg: τ_motor + Jᵀ·f_ground = ∂V/∂q.
        expected = leg_potential_gradient(kin, config, leg, q) - kin.jacobian(leg, q).T @ force
        assert readings.joint_torques[leg] == pytest.approx(expected, abs=0.02), leg
    assert np.abs(readings.joint_torques[:, 1]).max() > 0.5  # the femur joints really work


def test_foot_forces_are_the_ground_truth_in_the_trunk_frame(standing: Simulation) -> None:
    readings = standing.read_sensors()
    truth = standing.ground_truth()
    assert readings.foot_force == pytest.approx(truth.foot_forces @ truth.trunk_rotation, abs=1e-9)
    assert (readings.foot_force[:, 2] > 0).all()  # the ground pushes the feet up


def test_lifted_foot_has_no_ground_contact() -> None:
    sim = Simulation.create()
    q = sim.kinematics.reference_joint_angles()
    q[3, 1] += 0.4  # lift R1
    sim.set_joint_targets(q)
    sim.advance(0.5)
    readings = sim.read_sensors()
    assert readings.ground_contact.tolist() == [True, True, True, False, True, True]
    assert readings.foot_force[3] == pytest.approx(np.zeros(3))
    assert readings.foot_force[:, 2].sum() == pytest.approx(
        sim.robot.total_mass * GRAVITY, rel=0.02
    )


def test_inclinometer_reads_the_trunk_tilt() -> None:
    sim = Simulation.create()
    q = sim.kinematics.reference_joint_angles()
    feet = sim.kinematics.reference_feet()
    feet[:3, 2] -= 0.03  # left feet pushed down: the left side rises
    tilted, reachable = sim.kinematics.joint_angles_all(feet)
    assert reachable.all()
    sim.set_joint_targets(tilted)
    sim.advance(1.0)
    roll, pitch = sim.read_sensors().inclination
    truth = sim.ground_truth()
    assert roll == pytest.approx(math.atan2(0.03, 2 * 0.243), abs=0.02)
    assert roll > 0.03
    assert (roll, pitch) == pytest.approx(tuple(truth.trunk_rpy[:2]), abs=1e-9)
    assert q.shape == (6, 3)


def test_ir_down_measures_the_height_of_its_origin(standing: Simulation) -> None:
    readings = standing.read_sensors()
    truth = standing.ground_truth()
    origin_z = truth.trunk_position[2] + standing.robot.sensors.ir_down_origin[2]
    assert readings.ir_down == pytest.approx(origin_z, abs=1e-4)
    assert readings.ir_forward == standing.robot.sensors.ir_forward_range  # nothing ahead


def test_ir_forward_sees_an_obstacle_ahead() -> None:
    sim = Simulation.create(terrain=ObstacleTerrain(height=0.3, distance=0.6), settle_time=0.2)
    origin_x = sim.robot.sensors.ir_forward_origin[0]
    assert sim.read_sensors().ir_forward == pytest.approx(0.6 - origin_x, abs=2e-3)


def test_ir_down_sees_the_ramp_below() -> None:
    terrain = RampTerrain(angle_deg=10.0, start=0.0)
    sim = Simulation.create(terrain=terrain, settle_time=0.2)
    truth = sim.ground_truth()
    origin = truth.trunk_rotation @ np.array(sim.robot.sensors.ir_down_origin)
    origin += truth.trunk_position
    below = terrain.height_at(origin[0], origin[1], 0)
    assert sim.read_sensors().ir_down == pytest.approx(origin[2] - below, abs=3e-3)


def test_ir_rays_never_see_the_robot() -> None:
    # A ray starting inside the trunk box would hit the trunk first if the robot were visible.
    config = RobotConfig().with_overrides({"sensors": {"ir_forward_origin": [0.0, 0.0, 0.0]}})
    sim = Simulation.create(robot=config, settle_time=0.1)
    assert sim.read_sensors().ir_forward == config.sensors.ir_forward_range


def test_noise_is_seeded_and_of_the_configured_size() -> None:
    noisy = RobotConfig().with_overrides(
        {"sensors": {"joint_angle_noise": 0.01, "foot_force_noise": 0.5, "noise_seed": 4}}
    )
    first = Simulation.create(robot=noisy, settle_time=0.1)
    second = Simulation.create(robot=noisy, settle_time=0.1)
    clean = Simulation.create(settle_time=0.1)
    a, b, c = first.read_sensors(), second.read_sensors(), clean.read_sensors()
    assert a.joint_angles == pytest.approx(b.joint_angles, abs=0)
    deviation = a.joint_angles - c.joint_angles
    assert 0.003 < deviation.std() < 0.03
    assert not np.allclose(a.foot_force, c.foot_force)


def _knee_against_a_wall() -> Simulation:
    """L1 lifted, tibia tucked in, swung forward: its knee runs into a wall, not its foot."""
    wall = ObstacleTerrain(distance=0.3, height=0.4, depth=0.1, width=1.0)
    sim = Simulation.create(terrain=wall)
    q = sim.kinematics.reference_joint_angles()
    q[0, 1] += 0.6
    q[0, 2] -= 0.9
    sim.set_joint_targets(q)
    sim.advance(0.3)
    q[0, 0] = -0.65
    sim.set_joint_targets(q)
    sim.advance(0.5)
    return sim


def test_ground_truth_reports_leg_and_trunk_contacts() -> None:
    sim = _knee_against_a_wall()
    truth = sim.ground_truth()
    assert truth.leg_contact.tolist() == [True, False, False, False, False, False]
    assert truth.joint_angles[0, 0] > -0.6  # held up by the wall
    assert not truth.trunk_contact

    # All feet pulled up to the trunk: it sits down on the ground.
    flat = Simulation.create()
    feet = flat.kinematics.reference_feet()
    feet[:, 2] += 0.17
    flat.set_joint_targets(flat.kinematics.joint_angles_all(feet)[0])
    flat.advance(1.0)
    sitting = flat.ground_truth()
    assert sitting.trunk_contact
    assert sitting.trunk_position[2] == pytest.approx(flat.robot.trunk.height / 2, abs=1e-3)


def test_gyro_and_heading_follow_a_turn_of_the_trunk() -> None:
    """Stance feet fixed, every alpha joint turned by +0.1 rad: the trunk yaws right; the gyro
    sees the rate with the right sign and the heading matches the ground truth's yaw change."""
    sim = Simulation.create(settle_time=0.3)
    start = sim.read_sensors()
    yaw0 = sim.ground_truth().trunk_rpy[2]
    assert start.heading == 0.0
    q = sim.kinematics.reference_joint_angles() + np.array([0.1, 0.0, 0.0])
    sim.set_joint_targets(q)
    rates = []
    for _ in range(30):
        sim.advance(0.02)
        rates.append(sim.read_sensors().yaw_rate)
    end = sim.read_sensors()
    turned = sim.ground_truth().trunk_rpy[2] - yaw0
    assert turned < -0.03
    assert end.heading == pytest.approx(turned, abs=1e-9)
    assert min(rates) < -0.05 and max(rates) < 0.02
    assert sum(rates) * 0.02 == pytest.approx(turned, rel=0.3)


def test_heading_drift_and_encoder_quantisation() -> None:
    config = RobotConfig().with_overrides(
        {"sensors": {"heading_drift": 0.01, "joint_angle_resolution": 0.002}}
    )
    sim = Simulation.create(robot=config, settle_time=0.1)
    first = sim.read_sensors()
    sim.advance(1.0)
    later = sim.read_sensors()
    assert later.heading == pytest.approx(0.01, abs=0.002)  # standing still: drift only
    steps = first.joint_angles / 0.002
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-9)


def test_realistic_noise_is_deterministic_per_seed_and_differs_between_seeds() -> None:
    from behgraph.robot.config import preset

    realistic = preset("realistic")
    a = Simulation.create(robot=realistic, settle_time=0.1, seed=1).read_sensors()
    b = Simulation.create(robot=realistic, settle_time=0.1, seed=1).read_sensors()
    c = Simulation.create(robot=realistic, settle_time=0.1, seed=2).read_sensors()
    assert a.foot_force == pytest.approx(b.foot_force, abs=0) and a.yaw_rate == b.yaw_rate
    assert not np.allclose(a.foot_force, c.foot_force)
    clean = Simulation.create(settle_time=0.1, seed=1).read_sensors()
    assert 0.1 < np.std(a.foot_force - clean.foot_force) < 1.5  # 0.5 N configured


def test_contact_sums_and_torques_in_plain_floats_equal_the_numpy_computation() -> None:
    """The contact reader sums the foot forces, and the sensors take the contacts' Jᵀf off the
    joint torques, in plain floats for speed: the sums must be numpy's row additions bit for
    bit, the torques numpy's cross and dot products (to rounding). A knee against a wall and
    feet on the ground: contacts on feet and on a tibia or femur."""
    from behgraph.sim.contacts import OTHER, TRUNK, part_leg

    sim = _knee_against_a_wall()
    sensors, parts = sim.sensors, sim.model.shape_parts
    robot_contacts: list = []
    sensors.contacts.update(robot_contacts)
    expected = np.zeros((6, 3))
    for contact in sim.world.getLastCollisionResult().getContacts():
        for obj, sign in ((contact.collisionObject1, 1.0), (contact.collisionObject2, -1.0)):
            part = parts.get(obj.getShapeFrame().getName(), OTHER)
            if part != OTHER and part < 6:
                expected[part] += sign * contact.force
    assert np.array_equal(sensors.contacts.foot_force, expected)
    assert any(part > TRUNK for part, _, _ in robot_contacts)  # the knee on the wall

    transform = sim.model.trunk.getWorldTransform()
    rotation, translation = transform.rotation(), transform.translation()
    angles = sim.model.skeleton.getPositions()[sim.model.leg_dofs]
    sensors.robot_contacts[:] = robot_contacts
    torques = sensors._contact_torques(rotation.tolist(), translation.tolist(), angles)
    reference = np.zeros((6, 3))
    for part, point, force in robot_contacts:
        if part == TRUNK:
            continue
        leg, joints = part_leg(part)
        origins, axes = sim.kinematics.joint_axes(leg, angles.reshape(6, 3)[leg])
        p, f = rotation.T @ (point - translation), rotation.T @ force
        for j in range(joints):
            reference[leg, j] += axes[j] @ np.cross(p - origins[j], f)
    assert torques == pytest.approx(reference, rel=1e-9, abs=1e-12)
    assert np.abs(reference).max() > 0.01
