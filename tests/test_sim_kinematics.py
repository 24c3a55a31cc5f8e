"""The analytic kinematics and the DART model agree exactly."""

from __future__ import annotations

import numpy as np
import pytest

from behgraph.robot.config import RobotConfig
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.sim.model import build_hexapod
from behgraph.sim.world import Simulation


@pytest.mark.parametrize(
    "config",
    [
        RobotConfig(),
        RobotConfig().with_overrides({"leg": {"femur_length": 0.2}, "mount": {"y": 0.12}}),
    ],
    ids=["default", "modified"],
)
def test_forward_kinematics_matches_dart(config: RobotConfig) -> None:
    kin = HexapodKinematics(config)
    model = build_hexapod(config)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q = rng.uniform(kin.limits[..., 0], kin.limits[..., 1], size=(6, 3))
        positions = np.zeros(model.skeleton.getNumDofs())
        positions[model.leg_dofs] = q.ravel()
        model.skeleton.setPositions(positions)
        for leg, bodies in enumerate(model.legs):
            tibia = bodies.tibia.getWorldTransform()
            foot = tibia.rotation() @ model.foot_offset + tibia.translation()
            assert foot == pytest.approx(kin.foot_position(leg, q[leg]), abs=1e-12)
            points = kin.joint_points(leg, q[leg])
            assert bodies.femur.getWorldTransform().translation() == pytest.approx(points[1])
            assert bodies.tibia.getWorldTransform().translation() == pytest.approx(points[2])


def test_model_mass_and_joint_limits_come_from_the_config() -> None:
    config = RobotConfig()
    model = build_hexapod(config)
    assert model.skeleton.getMass() == pytest.approx(config.total_mass)
    limits = np.array(config.limits.radians())
    for bodies in model.legs:
        for j, joint in enumerate(bodies.joints):
            assert joint.areLimitsEnforced()
            assert joint.getPositionLowerLimit(0) == pytest.approx(limits[j, 0])
            assert joint.getPositionUpperLimit(0) == pytest.approx(limits[j, 1])
        # Every body's centre of mass is set, not left at its joint.
        assert np.linalg.norm(bodies.femur.getLocalCOM()) > 0.05


def test_leg_collisions_can_be_switched_off() -> None:
    def colliding(config: RobotConfig) -> set[str]:
        model = build_hexapod(config)
        names = set()
        for body in (
            model.trunk,
            *(b for leg in model.legs for b in (leg.coxa, leg.femur, leg.tibia)),
        ):
            for index in range(body.getNumShapeNodes()):
                node = body.getShapeNode(index)
                if node.hasCollisionAspect():
                    names.add(node.getName())
        return names

    full = colliding(RobotConfig())
    feet_only = colliding(RobotConfig().with_overrides({"contact": {"leg_collisions": False}}))
    assert {"L1_femur", "L1_tibia", "L1_foot", "trunk_box"} <= full
    assert feet_only == {
        "trunk_box",
        *(f"{leg}_foot" for leg in ("L1", "L2", "L3", "R1", "R2", "R3")),
    }


def test_ground_truth_foot_velocities_match_dart() -> None:
    sim = Simulation.create(settle_time=0.1)
    q = sim.kinematics.reference_joint_angles()
    q[:3, 0] += 0.3  # left legs swing: the trunk turns and moves
    q[0, 1] += 0.3
    sim.set_joint_targets(q)
    sim.advance(0.03)
    truth = sim.ground_truth()
    dart_velocities = np.array(
        [leg.tibia.getLinearVelocity(sim.model.foot_offset) for leg in sim.model.legs]
    )
    assert np.abs(dart_velocities).max() > 0.05  # really moving
    assert truth.foot_velocities == pytest.approx(dart_velocities, abs=1e-9)


@pytest.mark.parametrize("robot", [None, "robots/arachne/arachne.urdf"], ids=["lauron", "arachne"])
def test_trunk_poses_from_positions_are_dart_s_world_transforms_bit_for_bit(
    robot: str | None,
) -> None:
    """The ground-truth sampler stores positions only and rebuilds the trunk's pose from them
    (Simulation.trunk_poses): it must be exactly what getWorldTransform() reported each step."""
    from pathlib import Path

    from behgraph.robot.description import load_robot
    from behgraph.sim.terrain import RoughTerrain

    root = Path(__file__).resolve().parent.parent
    description = None if robot is None else load_robot(root / robot)
    sim = Simulation.create(terrain=RoughTerrain(), robot=description, seed=2, settle_time=0.1)
    q = sim.kinematics.reference_joint_angles()
    q[:3, 0] += 0.3  # left legs swing: the trunk turns, tilts and moves
    q[0, 1] += 0.3
    sim.set_joint_targets(q)
    positions, transforms = [], []
    for _ in range(40):
        sim.step()
        positions.append(sim.model.skeleton.getPositions())
        transforms.append(sim.model.trunk.getWorldTransform().matrix())
    poses = sim.trunk_poses(np.array(positions))
    assert np.abs(np.array(positions)[:, :3]).max() > 1e-3  # really rotated
    assert poses.tobytes() == np.array(transforms).tobytes()
