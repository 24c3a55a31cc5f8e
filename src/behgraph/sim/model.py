"""The hexapod as a DART skeleton, built from a `RobotConfig` (or loaded from a URDF file).

`build_model(description)` is the entry point: the built-in LAURON is built here, a URDF robot
is loaded by `behgraph.sim.urdf_model` from the file its description was read from.

Bodies: the trunk (free joint), and per leg a coxa, femur and tibia (revolute joints alpha, beta,
gamma with the axes and zero pose of behgraph.robot.kinematics). Collision shapes: the trunk box,
femur and tibia capsules, and the foot sphere (a shape of the tibia body, centred at the tibia's
end). Every body has its mass, centre of mass and inertia set (the default COM at the joint
would make the reflected inertias far too small and the servos unstable).

DOF layout of the skeleton: 0..5 the trunk's free joint (rotation vector, then translation),
then `6 + 3 * leg + j` for joint j of leg `leg` (legs L1 L2 L3 R1 R2 R3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import JOINT_NAMES, LEG_COUNT, LEG_NAMES, RobotConfig
from behgraph.robot.description import RobotDescription
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.robot.urdf import rpy_rotation
from behgraph.sim.contacts import TRUNK, femur_part, foot_part, tibia_part

FloatArray = NDArray[np.float64]

FREE_DOFS = 6
LEG_DOF_OFFSET = FREE_DOFS
BETA_GAMMA_AXIS = np.array((0.0, -1.0, 0.0))  # w = u x z, with u = the body's local +x


@dataclass(frozen=True)
class LegBodies:
    coxa: dart.dynamics.BodyNode
    femur: dart.dynamics.BodyNode
    tibia: dart.dynamics.BodyNode
    joints: tuple[dart.dynamics.RevoluteJoint, ...]
    foot_shape: dart.dynamics.ShapeNode
    foot_offset: FloatArray  # foot centre in the tibia body's frame


def part_names() -> dict[str, int]:
    """Contact part of each robot shape name (behgraph.sim.contacts): feet, tibias, femurs."""
    parts = {"trunk_box": TRUNK}
    for leg, name in enumerate(LEG_NAMES):
        parts[f"{name}_foot"] = foot_part(leg)
        parts[f"{name}_tibia"] = tibia_part(leg)
        parts[f"{name}_femur"] = femur_part(leg)
    return parts


@dataclass(frozen=True)
class HexapodModel:
    """The built skeleton and handles to the parts the simulation needs every step.

    `leg_dofs` indexes the 18 leg DOFs (legs L1..R3, joints from the trunk outwards) in the
    skeleton's DOF vector: a slice for the built-in model, an index array for a URDF model.
    `shape_parts` maps the robot's collision shape names to contact parts.
    """

    skeleton: dart.dynamics.Skeleton
    trunk: dart.dynamics.BodyNode
    legs: tuple[LegBodies, ...]
    foot_offset: FloatArray  # foot centre in the tibia body's frame (leg L1's)
    leg_dofs: slice | NDArray[np.intp] = field(
        default_factory=lambda: slice(LEG_DOF_OFFSET, LEG_DOF_OFFSET + 3 * LEG_COUNT)
    )
    shape_parts: dict[str, int] = field(default_factory=part_names)


def build_model(robot: RobotDescription) -> HexapodModel:
    """The DART model of a robot description: the built-in LAURON, or its URDF file loaded."""
    if robot.urdf is None:
        return build_hexapod(robot.config)
    from behgraph.sim.urdf_model import load_urdf_model

    return load_urdf_model(robot)


def _translation(x: float, y: float, z: float) -> dart.math.Isometry3:
    transform = dart.math.Isometry3()
    transform.set_translation(np.array((x, y, z)))
    return transform


def _rotation_z(angle: float, translation: FloatArray) -> dart.math.Isometry3:
    transform = dart.math.Isometry3()
    transform.set_rotation(rpy_rotation(0.0, 0.0, angle))
    transform.set_translation(np.asarray(translation, dtype=float))
    return transform


_CAPSULE_ALONG_X = rpy_rotation(0.0, math.pi / 2, 0.0)  # z -> x, rounded as the URDF's loads


def _rod_inertia(
    mass: float, length: float, radius: float, axis: int, com: FloatArray
) -> dart.dynamics.Inertia:
    """Inertia of a solid cylinder along `axis` (0 = x, 2 = z) with its centre at `com`."""
    across = mass * (3 * radius**2 + length**2) / 12
    moment = np.diag([across, across, across])
    moment[axis, axis] = mass * radius**2 / 2
    inertia = dart.dynamics.Inertia()
    inertia.setMass(mass)
    inertia.setLocalCOM(np.asarray(com, dtype=float))
    inertia.setMoment(moment)
    return inertia


def _add_shape(
    body: dart.dynamics.BodyNode,
    shape: dart.dynamics.Shape,
    transform: dart.math.Isometry3,
    *,
    collides: bool,
    friction: float,
    restitution: float,
    name: str,
) -> dart.dynamics.ShapeNode:
    node = body.createShapeNode(shape)
    node.setName(name)
    node.setRelativeTransform(transform)
    node.createVisualAspect()
    if collides:
        node.createCollisionAspect()
        dynamics = node.createDynamicsAspect()
        dynamics.setFrictionCoeff(friction)
        dynamics.setRestitutionCoeff(restitution)
    return node


def _capsule(length: float, radius: float) -> dart.dynamics.CapsuleShape:
    return dart.dynamics.CapsuleShape(radius, max(length - 2 * radius, 1e-3))


def _along_x(start: float, length: float) -> dart.math.Isometry3:
    transform = _translation(start + length / 2, 0.0, 0.0)
    transform.set_rotation(_CAPSULE_ALONG_X)
    return transform


def build_hexapod(config: RobotConfig, name: str = "lauron") -> HexapodModel:
    """The hexapod skeleton in its zero pose, trunk at the world origin (place it afterwards)."""
    skeleton = dart.dynamics.Skeleton(name)
    trunk = _build_trunk(skeleton, config)
    kinematics = HexapodKinematics(config)
    legs = tuple(_build_leg(skeleton, trunk, config, kinematics, leg) for leg in range(LEG_COUNT))
    foot_offset = np.array((0.0, 0.0, -config.leg.tibia_length))
    return HexapodModel(skeleton=skeleton, trunk=trunk, legs=legs, foot_offset=foot_offset)


def _build_trunk(skeleton: dart.dynamics.Skeleton, config: RobotConfig) -> dart.dynamics.BodyNode:
    _, trunk = skeleton.createFreeJointAndBodyNodePair()
    trunk.setName("trunk")
    size = (config.trunk.length, config.trunk.width, config.trunk.height)
    box = dart.dynamics.BoxShape(np.array(size))
    inertia = dart.dynamics.Inertia()
    inertia.setMass(config.trunk.mass)
    inertia.setLocalCOM(np.zeros(3))
    inertia.setMoment(box.computeInertia(config.trunk.mass))
    trunk.setInertia(inertia)
    _add_shape(
        trunk,
        box,
        dart.math.Isometry3.Identity(),
        collides=True,
        friction=config.contact.friction,
        restitution=config.contact.restitution,
        name="trunk_box",
    )
    return trunk


def _revolute(
    skeleton: dart.dynamics.Skeleton,
    parent: dart.dynamics.BodyNode,
    name: str,
    parent_to_joint: dart.math.Isometry3,
    axis: FloatArray,
    limits: tuple[float, float],
) -> tuple[dart.dynamics.RevoluteJoint, dart.dynamics.BodyNode]:
    properties = dart.dynamics.RevoluteJointProperties()
    properties.mName = name
    properties.mAxis = np.asarray(axis, dtype=float)
    properties.mT_ParentBodyToJoint = parent_to_joint
    joint, body = skeleton.createRevoluteJointAndBodyNodePair(parent, properties)
    body.setName(name.replace("_joint", ""))
    joint.setPositionLowerLimit(0, limits[0])
    joint.setPositionUpperLimit(0, limits[1])
    joint.setLimitEnforcement(True)
    return joint, body


@dataclass(frozen=True)
class _Segment:
    """One leg segment: its joint, length, mass, and whether it collides."""

    name: str
    parent_to_joint: dart.math.Isometry3
    axis: FloatArray
    limits: tuple[float, float]
    length: float
    mass: float
    along_z: bool  # the tibia hangs along −z; coxa and femur point along +x
    collides: bool


def _build_segment(
    skeleton: dart.dynamics.Skeleton,
    parent: dart.dynamics.BodyNode,
    segment: _Segment,
    config: RobotConfig,
) -> tuple[dart.dynamics.RevoluteJoint, dart.dynamics.BodyNode]:
    joint, body = _revolute(
        skeleton,
        parent,
        f"{segment.name}_joint",
        segment.parent_to_joint,
        segment.axis,
        segment.limits,
    )
    radius = config.leg.segment_radius
    half = segment.length / 2
    com = np.array((0.0, 0.0, -half)) if segment.along_z else np.array((half, 0.0, 0.0))
    body.setInertia(
        _rod_inertia(segment.mass, segment.length, radius, 2 if segment.along_z else 0, com)
    )
    # The tibia's capsule stops at the foot sphere's centre; the sphere is the foot.
    shank = segment.length - (config.leg.foot_radius if segment.along_z else 0.0)
    placement = (
        _translation(0.0, 0.0, -shank / 2) if segment.along_z else _along_x(0.0, segment.length)
    )
    _add_shape(
        body,
        _capsule(shank, radius),
        placement,
        collides=segment.collides,
        name=segment.name,
        friction=config.contact.friction,
        restitution=config.contact.restitution,
    )
    return joint, body


def _leg_segments(
    config: RobotConfig, kinematics: HexapodKinematics, leg: int
) -> tuple[_Segment, ...]:
    """Coxa, femur and tibia of one leg, each placed on the previous one's end."""
    geometry = config.leg
    placements = (
        _rotation_z(kinematics.base_heading[leg], kinematics.mounts[leg]),
        _translation(geometry.coxa_length, 0.0, 0.0),
        _translation(geometry.femur_length, 0.0, 0.0),
    )
    axes = (np.array((0.0, 0.0, 1.0)), BETA_GAMMA_AXIS, BETA_GAMMA_AXIS)
    lengths = (geometry.coxa_length, geometry.femur_length, geometry.tibia_length)
    masses = (geometry.coxa_mass, geometry.femur_mass, geometry.tibia_mass)
    return tuple(
        _Segment(
            f"{LEG_NAMES[leg]}_{name}",
            placement,
            axis,
            limits,
            length,
            mass,
            along_z=name == "tibia",
            collides=name != "coxa" and config.contact.leg_collisions,  # coxa: by the trunk
        )
        for name, placement, axis, limits, length, mass in zip(
            ("coxa", "femur", "tibia"),
            placements,
            axes,
            config.limits.radians(),
            lengths,
            masses,
            strict=True,
        )
    )


def _add_foot(
    tibia: dart.dynamics.BodyNode, config: RobotConfig, leg: int
) -> dart.dynamics.ShapeNode:
    """The foot sphere at the tibia's end: the leg's contact with the ground."""
    return _add_shape(
        tibia,
        dart.dynamics.SphereShape(config.leg.foot_radius),
        _translation(0.0, 0.0, -config.leg.tibia_length),
        collides=True,
        name=f"{LEG_NAMES[leg]}_foot",
        friction=config.contact.friction,
        restitution=config.contact.restitution,
    )


def _build_leg(
    skeleton: dart.dynamics.Skeleton,
    trunk: dart.dynamics.BodyNode,
    config: RobotConfig,
    kinematics: HexapodKinematics,
    leg: int,
) -> LegBodies:
    parent = trunk
    joints, bodies = [], []
    for segment in _leg_segments(config, kinematics, leg):
        joint, parent = _build_segment(skeleton, parent, segment, config)
        joints.append(joint)
        bodies.append(parent)
    foot = _add_foot(bodies[2], config, leg)
    for joint, joint_name in zip(joints, JOINT_NAMES, strict=True):
        joint.setDofName(0, f"{LEG_NAMES[leg]}_{joint_name}", False)
    return LegBodies(
        coxa=bodies[0],
        femur=bodies[1],
        tibia=bodies[2],
        joints=tuple(joints),
        foot_shape=foot,
        foot_offset=np.array((0.0, 0.0, -config.leg.tibia_length)),
    )
