"""The simulated world as recording columns: a ColumnSource for behgraph.runtime.recorder.

    recorder = Recorder(path, executor, sources=[WorldSampler(plant.sim)])

Per cycle (read right after the cycle's plant write, before physics advances: the state the
sensors read this cycle), world frame, z up, SI units:

- `world/trunk_position` vec3 (m): the trunk's origin;
- `world/trunk_orientation` float[4]: unit quaternion x, y, z, w (trunk -> world);
- `world/joint_positions` float[6][3] (rad): alpha, beta, gamma of L1, L2, L3, R1, R2, R3; with
  the trunk pose and the robot description they give every link's pose (robot.kinematics);
- `world/foot_force` vec3[6] (N): the ground's force on each foot;
- `world/foot_contact_point` vec3[6] (m): the mean of the foot's contact points, NaN when the
  foot touches nothing;
- `world/foot_in_contact` bool[6], `world/trunk_contact` bool.

Once, in the header's `sources.world`: the terrain (kind, parameters, seed and its boxes), the
robot description (RobotConfig, every field) and the leg and joint names.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import dartpy as dart
import numpy as np

from behgraph.compiler.schedule import PortType
from behgraph.robot.config import JOINT_NAMES, JOINTS_PER_LEG, LEG_COUNT, LEG_NAMES
from behgraph.runtime.recorder import ExtraColumn
from behgraph.sim.world import FloatArray, Simulation

WORLD_COLUMNS = (
    ExtraColumn("world/trunk_position", PortType(base="vec3", unit="m")),
    ExtraColumn("world/trunk_orientation", PortType(base="float", shape=(4,))),
    ExtraColumn(
        "world/joint_positions",
        PortType(base="float", shape=(LEG_COUNT, JOINTS_PER_LEG), unit="rad"),
    ),
    ExtraColumn("world/foot_force", PortType(base="vec3", shape=(LEG_COUNT,), unit="N")),
    ExtraColumn("world/foot_contact_point", PortType(base="vec3", shape=(LEG_COUNT,), unit="m")),
    ExtraColumn("world/foot_in_contact", PortType(base="bool", shape=(LEG_COUNT,))),
    ExtraColumn("world/trunk_contact", PortType(base="bool")),
)


class WorldSampler:
    """Reads the world's recorded state from a Simulation once per cycle."""

    name = "world"

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self._trunk = sim.model.trunk
        self._skeleton = sim.model.skeleton
        self._leg_dofs = sim.model.leg_dofs
        self._contacts = sim.sensors.contacts

    def columns(self) -> Sequence[ExtraColumn]:
        return WORLD_COLUMNS

    def description(self) -> dict[str, Any]:
        sim = self.sim
        boxes = [
            {"center": list(box.center), "size": list(box.size), "pitch": box.pitch}
            for box in sim.geometry.boxes
        ]
        return {
            "terrain": {**sim.terrain.model_dump(mode="json"), "seed": sim.seed, "boxes": boxes},
            "robot": sim.robot.model_dump(mode="json"),
            "legs": list(LEG_NAMES),
            "joints": list(JOINT_NAMES),
            "frame": "world, z up, SI units; quaternion x, y, z, w",
        }

    def sample(self) -> Sequence[object]:
        transform = self._trunk.getWorldTransform()
        quaternion = dart.math.Quaternion(transform.rotation())
        joints = self._skeleton.getPositions()[self._leg_dofs].reshape(LEG_COUNT, JOINTS_PER_LEG)
        by_foot: dict[int, list[FloatArray]] = {}
        for part, point, _ in self.sim.sensors.robot_contacts:
            if part < LEG_COUNT:
                by_foot.setdefault(part, []).append(point)
        points = np.full((LEG_COUNT, 3), np.nan)
        in_contact = np.zeros(LEG_COUNT, dtype=bool)
        for foot, touching in by_foot.items():
            points[foot] = sum(touching) / len(touching)
            in_contact[foot] = True
        return (
            transform.translation(),
            np.array((quaternion.x(), quaternion.y(), quaternion.z(), quaternion.w())),
            joints,
            self._contacts.foot_force,
            points,
            in_contact,
            bool(self._contacts.trunk_touch),
        )
