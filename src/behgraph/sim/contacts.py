"""Contact forces of the last physics step, attributed to the robot's parts.

Each contact of DART's last collision result is matched to the robot part it touches through a
cache keyed by DART's collision-object wrappers themselves (they hash by identity, and the same
C++ object always comes back as the same Python object while a reference is held): no
per-contact string lookups. Both object orders are handled — detectors differ in which side
comes first.
"""

from __future__ import annotations

from typing import Any

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import LEG_COUNT

FloatArray = NDArray[np.float64]

OTHER = -1  # not a robot shape (the ground)
TRUNK = 6  # part index of the trunk; 0..5 the feet, 7..12 the tibias, 13..18 the femurs


RobotContact = tuple[int, FloatArray, tuple[float, float, float]]
"""A contact on the robot: part index, world point, force on the robot (world, N; plain floats:
the sensors' Jᵀf takes it apart into floats anyway)."""


class PartsByObject(dict[Any, int]):
    """DART collision object -> robot part (OTHER if not the robot's), its shape's name looked
    up on first sight. Holding each object as a key keeps DART handing back the same wrapper."""

    def __init__(self, shape_parts: dict[str, int]) -> None:
        super().__init__()
        self._part_of_name = dict(shape_parts)

    def __missing__(self, collision_object: Any) -> int:  # a dartpy CollisionObject (untyped)
        name = collision_object.getShapeFrame().getName()
        part = self[collision_object] = self._part_of_name.get(name, OTHER)
        return part


class ContactReader:
    """Reads DART's last collision result into per-foot forces and robot-contact flags.

    Robot shapes are recognised by name: `shape_parts` (the model's, behgraph.sim.model) maps
    each robot shape name to its part.
    """

    def __init__(self, world: dart.simulation.World, shape_parts: dict[str, int]) -> None:
        self._world = world
        self._parts = PartsByObject(shape_parts)
        self.foot_force: FloatArray = np.zeros((LEG_COUNT, 3))  # world frame, on the foot
        self._leg_touch = [False] * LEG_COUNT
        self.trunk_touch = False

    @property
    def leg_touch(self) -> NDArray[np.bool_]:
        """(6,) femur or tibia (not foot) touching, a new array (built when asked for: the
        controller's sensors do not need it)."""
        return np.array(self._leg_touch)

    def update(self, robot_contacts: list[RobotContact] | None = None) -> None:
        """Recompute the readings; if a list is given, append every contact on the robot.

        The foot forces are summed in plain floats, contact by contact in DART's order: the
        same additions (starting from 0.0) as numpy's row by row, without its per-call cost.
        """
        sums = [0.0] * (3 * LEG_COUNT)  # row by row: foot 0 x, y, z, foot 1 x, ...
        leg_touch = [False] * LEG_COUNT
        trunk_touch = False
        parts = self._parts
        for contact in self._world.getLastCollisionResult().getContacts():
            part1, part2 = parts[contact.collisionObject1], parts[contact.collisionObject2]
            if part1 == OTHER and part2 == OTHER:
                continue
            fx, fy, fz = contact.force.tolist()  # on object 1; object 2 receives the opposite
            for part, force in ((part1, (fx, fy, fz)), (part2, (-fx, -fy, -fz))):
                if part == OTHER:
                    continue
                if part < LEG_COUNT:
                    first = 3 * part
                    sums[first] += force[0]
                    sums[first + 1] += force[1]
                    sums[first + 2] += force[2]
                elif part == TRUNK:
                    trunk_touch = True
                else:
                    leg_touch[part_leg(part)[0]] = True
                if robot_contacts is not None:
                    robot_contacts.append((part, contact.point, force))
        self.foot_force = np.array(sums).reshape(LEG_COUNT, 3)
        self._leg_touch = leg_touch
        self.trunk_touch = trunk_touch


def foot_part(leg: int) -> int:
    return leg


def tibia_part(leg: int) -> int:
    return TRUNK + 1 + leg


def femur_part(leg: int) -> int:
    return TRUNK + 1 + LEG_COUNT + leg


def part_leg(part: int) -> tuple[int, int]:
    """The leg of a foot, tibia or femur part, and how many of its joints (from alpha) it loads."""
    if part < LEG_COUNT:
        return part, 3
    if part < femur_part(0):
        return part - tibia_part(0), 3
    return part - femur_part(0), 2
