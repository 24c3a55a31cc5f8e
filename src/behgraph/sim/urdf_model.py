"""A URDF robot as a DART skeleton: the file loaded by DART's own URDF loader, then fitted.

The description (behgraph.robot.description) has already read and checked the file and found
its legs; DART loads the same file (meshes by relative path or `package://`, the packages the
description resolved). Then:

- the root joint is a free joint (the floating base); position limits are enforced; DART's
  velocity limits are lifted (the servos clip the speed, behgraph.sim.actuators);
- a link without <inertial> gets a negligible mass (1 g) instead of DART's default 1 kg;
- mesh collision geometry is replaced by its bounding box (`mesh_collision = "box"`, the
  default) or bounding sphere (`"sphere"`), or kept (`"mesh"`, slower contacts); visuals stay;
- each foot collides by a sphere: the foot link's own, or one of the description's foot radius
  added at the foot point;
- a cylinder capped by two spheres of its radius (the URDF capsule convention of
  `behgraph.robot.urdf.capsule_caps`) collides as one DART capsule, as the built-in model's
  segments do; the cap spheres stop colliding;
- collision shapes get the configured friction and restitution, and the names the contact
  sensors know (`L1_foot`, `L1_tibia`, `L1_femur`, `trunk_box`, with `#k` for more than one).
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from collections.abc import Iterator

import dartpy as dart
import numpy as np

from behgraph.robot.config import JOINT_NAMES, LEG_NAMES
from behgraph.robot.description import RobotDescription, RobotDescriptionError, UrdfSource
from behgraph.robot.urdf import Geometry, capsule_caps
from behgraph.sim.contacts import OTHER, TRUNK, femur_part, foot_part, tibia_part
from behgraph.sim.model import HexapodModel, LegBodies

MISSING_INERTIAL_MASS = 1e-3  # kg


@contextlib.contextmanager
def _captured_stderr() -> Iterator[list[str]]:
    """DART reports parse problems on the C++ stderr: collect them for our one message."""
    lines: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as sink:
        saved = os.dup(2)
        os.dup2(sink.fileno(), 2)
        try:
            yield lines
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            lines.extend(sink.read().decode("utf-8", "replace").splitlines())


def _load_skeleton(source: UrdfSource) -> dart.dynamics.Skeleton:
    loader = dart.utils.DartLoader()
    options = loader.getOptions()
    options.mDefaultRootJointType = dart.utils.DartLoader.RootJointType.FLOATING
    options.mDefaultInertia = dart.dynamics.Inertia(
        MISSING_INERTIAL_MASS, np.zeros(3), np.eye(3) * 1e-8
    )
    loader.setOptions(options)
    for name, directory in source.packages.items():
        loader.addPackageDirectory(name, str(directory))
    with _captured_stderr() as messages:
        skeleton = loader.parseSkeleton(str(source.path.resolve()))
    if skeleton is None:
        detail = "; ".join(m.strip() for m in messages if m.strip())[:400]
        raise RobotDescriptionError(f"{source.path}: DART could not load the URDF: {detail}")
    return skeleton


def load_urdf_model(robot: RobotDescription) -> HexapodModel:
    source = robot.urdf
    assert source is not None
    skeleton = _load_skeleton(source)
    for body in skeleton.getBodyNodes():
        _restore_capsules(body)
    config = robot.config
    contact = config.contact
    parts: dict[str, int] = {}
    legs = []
    trunk = skeleton.getBodyNode(source.base_links[0])
    dofs: list[int] = []
    for leg, (chain, links) in enumerate(zip(robot.legs, source.legs, strict=True)):
        joints = []
        for j, name in enumerate(chain.joint_names):
            joint = skeleton.getJoint(name)
            joint.setLimitEnforcement(True)
            # The servo bank clips the speed itself: DART's velocity limits (the loader sets the
            # URDF's) would keep a SERVO joint that reached them at full speed (DART 6.20).
            joint.setVelocityLowerLimit(0, -math.inf)
            joint.setVelocityUpperLimit(0, math.inf)
            joint.setDofName(0, f"{LEG_NAMES[leg]}_{JOINT_NAMES[j]}", False)
            dofs.append(joint.getIndexInSkeleton(0))
            joints.append(joint)
        bodies = [skeleton.getBodyNode(segment[0]) for segment in links.segments]
        foot_body = skeleton.getBodyNode(links.foot_link)
        foot_shape = _foot_shape(foot_body, links.foot_point, chain.foot_radius, links.foot_shape)
        tibia = bodies[2]
        foot_in_tibia = (foot_body.getTransform(tibia).matrix() @ np.append(links.foot_point, 1.0))[
            :3
        ]
        legs.append(
            LegBodies(
                coxa=bodies[0],
                femur=bodies[1],
                tibia=tibia,
                joints=tuple(joints),
                foot_shape=foot_shape,
                foot_offset=foot_in_tibia,
            )
        )
        segment_parts = (OTHER, femur_part(leg), tibia_part(leg))
        labels = ("coxa", "femur", "tibia")
        for segment, part, label in zip(links.segments, segment_parts, labels, strict=True):
            for link in segment:
                body = skeleton.getBodyNode(link)
                collides = contact.leg_collisions or body.getName() == foot_body.getName()
                _name_shapes(
                    body,
                    f"{LEG_NAMES[leg]}_{label}",
                    part,
                    parts,
                    foot_shape,
                    foot_part(leg),
                    collides,
                    source.mesh_collision,
                )
    for link in source.base_links:
        _name_shapes(
            skeleton.getBodyNode(link),
            "trunk_box",
            TRUNK,
            parts,
            None,
            TRUNK,
            True,
            source.mesh_collision,
        )
    for node in _collision_nodes(skeleton):
        dynamics = node.getDynamicsAspect() or node.createDynamicsAspect()
        dynamics.setFrictionCoeff(contact.friction)
        dynamics.setRestitutionCoeff(contact.restitution)
    return HexapodModel(
        skeleton=skeleton,
        trunk=trunk,
        legs=tuple(legs),
        foot_offset=legs[0].foot_offset,
        leg_dofs=np.array(dofs, dtype=np.intp),
        shape_parts=parts,
    )


def _geometry(node: dart.dynamics.ShapeNode) -> Geometry:
    """A DART collision shape as the URDF reader's plain data (for capsule_caps)."""
    shape = node.getShape()
    origin = node.getRelativeTransform().matrix()
    if isinstance(shape, dart.dynamics.CylinderShape):
        return Geometry("cylinder", origin, (shape.getRadius(), shape.getHeight()))
    if isinstance(shape, dart.dynamics.SphereShape):
        return Geometry("sphere", origin, (shape.getRadius(),))
    return Geometry(shape.getType(), origin)


def _restore_capsules(body: dart.dynamics.BodyNode) -> None:
    """Each capped cylinder becomes one capsule; its cap spheres no longer collide."""
    nodes = [node for node in body.getShapeNodes() if node.hasCollisionAspect()]
    for cylinder, caps in capsule_caps([_geometry(node) for node in nodes]).items():
        radius, height = _geometry(nodes[cylinder]).size
        nodes[cylinder].setShape(dart.dynamics.CapsuleShape(radius, height))
        for cap in caps:
            nodes[cap].removeCollisionAspect()
            nodes[cap].removeDynamicsAspect()


def _collision_nodes(skeleton: dart.dynamics.Skeleton) -> list[dart.dynamics.ShapeNode]:
    return [
        node
        for body in skeleton.getBodyNodes()
        for node in body.getShapeNodes()
        if node.hasCollisionAspect()
    ]


def _foot_shape(
    body: dart.dynamics.BodyNode, point: np.ndarray, radius: float, exists: bool
) -> dart.dynamics.ShapeNode:
    if exists:
        for node in body.getShapeNodes():
            shape = node.getShape()
            at = node.getRelativeTransform().translation()
            if (
                node.hasCollisionAspect()
                and shape.getType() == "SphereShape"
                and np.allclose(at, point, atol=1e-9)
            ):
                return node
    node = body.createShapeNode(dart.dynamics.SphereShape(radius))
    placement = dart.math.Isometry3()
    placement.set_translation(np.asarray(point, dtype=float))
    node.setRelativeTransform(placement)
    node.createVisualAspect()
    node.createCollisionAspect()
    node.createDynamicsAspect()
    return node


def _name_shapes(
    body: dart.dynamics.BodyNode,
    label: str,
    part: int,
    parts: dict[str, int],
    foot: dart.dynamics.ShapeNode | None,
    foot_part_index: int,
    collides: bool,
    mesh_collision: str,
) -> None:
    """Name the body's collision shapes for the contact sensors; simplify mesh colliders."""
    for node in body.getShapeNodes():
        if not node.hasCollisionAspect():
            continue
        is_foot = foot is not None and node.getName() == foot.getName()
        if not is_foot and not collides:
            node.removeCollisionAspect()
            continue
        if node.getShape().getType() == "MeshShape" and mesh_collision != "mesh":
            _simplify(node, mesh_collision)
        base = f"{label.rsplit('_', 1)[0]}_foot" if is_foot else label
        name = base
        count = 1
        while name in parts:
            name = f"{base}#{count}"
            count += 1
        node.setName(name)
        parts[node.getName()] = foot_part_index if is_foot else part


def _simplify(node: dart.dynamics.ShapeNode, kind: str) -> None:
    """Replace a mesh collider by its bounding box or bounding sphere (visual becomes the same)."""
    box = node.getShape().getBoundingBox()
    extents = np.asarray(box.computeFullExtents(), dtype=float)
    centre = np.asarray(box.computeCenter(), dtype=float)
    shape: dart.dynamics.Shape
    if kind == "sphere":
        shape = dart.dynamics.SphereShape(float(np.linalg.norm(extents)) / 2)
    else:
        shape = dart.dynamics.BoxShape(np.maximum(extents, 1e-4))
    placement = node.getRelativeTransform()
    offset = placement.rotation() @ centre
    moved = dart.math.Isometry3()
    moved.set_rotation(placement.rotation())
    moved.set_translation(placement.translation() + offset)
    node.setShape(shape)
    node.setRelativeTransform(moved)
