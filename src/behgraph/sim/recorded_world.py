"""The simulated world as a recording holds it (sim/world_sampler.py's `world/...` columns),
read back into poses: for walk.gif after the fact, for the MCAP export's 3D scene.

    world = recorded_world(load_recording("results/walk/recording.arrows"))
    world.trunk_rotation(i)      # (3, 3) trunk -> world at cycle i
    world.joint_points(i)        # (6, 4, 3) world points: alpha axis, beta axis, knee, foot
    world.pose(i)                # a sim.render.RobotPose

The joint points come from the recorded joint positions through the robot's kinematics
(robot/kinematics.py): the robot file the run named (the header's `meta.robot`) when it is
still there, else the recorded robot description (`sources.world.robot`, the built-in LAURON
with those figures). tests/test_recorded_world.py checks them against the simulator's own.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from behgraph.robot.config import LEG_COUNT, RobotConfig
from behgraph.robot.description import RobotDescription, describe_config, load_robot
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.runtime.recording import Recording, RecordingError
from behgraph.sim.render import RobotPose
from behgraph.sim.terrain import GroundGeometry, TerrainBox
from behgraph.sim.world import FloatArray

WORLD_COLUMNS = (
    "world/trunk_position",
    "world/trunk_orientation",
    "world/joint_positions",
    "world/foot_force",
    "world/foot_in_contact",
    "world/trunk_contact",
)


@dataclass(frozen=True)
class RecordedWorld:
    """Per cycle the recorded world state; the robot and terrain it ran on."""

    time: FloatArray  # (n,) s
    trunk_position: FloatArray  # (n, 3)
    trunk_quaternion: FloatArray  # (n, 4) x, y, z, w
    joint_positions: FloatArray  # (n, 6, 3) rad
    foot_force: FloatArray  # (n, 6, 3) N
    foot_in_contact: np.ndarray  # (n, 6) bool
    trunk_contact: np.ndarray  # (n,) bool
    robot: RobotDescription
    geometry: GroundGeometry
    terrain: str  # its kind, e.g. flat
    seed: int

    @property
    def cycles(self) -> int:
        return len(self.time)

    @property
    def kinematics(self) -> HexapodKinematics:
        return HexapodKinematics(self.robot)

    def trunk_rotation(self, cycle: int) -> FloatArray:
        return quaternion_matrix(self.trunk_quaternion[cycle])

    def joint_points(self, cycle: int, kinematics: HexapodKinematics | None = None) -> FloatArray:
        """(6, 4, 3) world-frame points of each leg: alpha axis, beta axis, knee, foot."""
        kinematics = kinematics or self.kinematics
        local = kinematics.joint_points_all(self.joint_positions[cycle])
        return local @ self.trunk_rotation(cycle).T + self.trunk_position[cycle]

    def pose(self, cycle: int, kinematics: HexapodKinematics | None = None) -> RobotPose:
        """The renderer's pose at `cycle`; a foot is loaded above the contact threshold."""
        threshold = self.robot.config.sensors.contact_threshold
        return RobotPose(
            time=float(self.time[cycle]),
            trunk_position=self.trunk_position[cycle].copy(),
            trunk_rotation=self.trunk_rotation(cycle),
            joint_points=self.joint_points(cycle, kinematics),
            loaded=self.foot_force[cycle, :, 2] > threshold,
            trunk_contact=bool(self.trunk_contact[cycle]),
        )

    def poses(self, every: int = 1) -> list[RobotPose]:
        """Every `every`-th cycle's pose (the kinematics built once)."""
        kinematics = self.kinematics
        return [self.pose(i, kinematics) for i in range(0, self.cycles, max(1, every))]


def quaternion_matrix(q: FloatArray) -> FloatArray:
    """The rotation matrix of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in q)
    return np.array(
        (
            (1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
            (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
            (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
        )
    )


def recorded_world(recording: Recording) -> RecordedWorld:
    """The world columns of a recording; RecordingError if it holds none (a run recorded
    without a simulated world, or by an older behgraph)."""
    names = set(recording.column_names())
    missing = [name for name in WORLD_COLUMNS if name not in names]
    source = recording.header["sources"].get("world")
    if missing or not isinstance(source, dict):
        raise RecordingError(
            f"{recording.path}: the recording holds no world state "
            f"({', '.join(missing) or 'sources.world'} missing): record the run again with "
            "`beh run --record`"
        )
    try:
        robot = _robot(recording, source)
        terrain = source["terrain"]
        boxes = [
            TerrainBox(tuple(box["center"]), tuple(box["size"]), float(box.get("pitch", 0.0)))
            for box in terrain["boxes"]
        ]
        kind, seed = str(terrain.get("kind", "?")), int(terrain.get("seed", 0))
    except (KeyError, TypeError, ValueError) as exc:
        raise RecordingError(f"{recording.path}: unreadable world description: {exc}") from exc
    return RecordedWorld(
        time=recording.t.astype(float),
        trunk_position=recording.column("world/trunk_position").values,
        trunk_quaternion=recording.column("world/trunk_orientation").values,
        joint_positions=recording.column("world/joint_positions").values,
        foot_force=recording.column("world/foot_force").values,
        foot_in_contact=recording.column("world/foot_in_contact").values,
        trunk_contact=recording.column("world/trunk_contact").values,
        robot=robot,
        geometry=GroundGeometry(boxes),
        terrain=kind,
        seed=seed,
    )


def _robot(recording: Recording, source: dict[str, object]) -> RobotDescription:
    """The robot file the run named if it is still there, else the recorded description."""
    named = recording.header["meta"].get("robot")
    if isinstance(named, str) and Path(named).is_file():
        try:
            robot = load_robot(named)
            if robot.legs and len(robot.legs) == LEG_COUNT:
                return robot
        except (OSError, ValueError):
            pass  # fall back on the recorded figures
    return describe_config(RobotConfig.model_validate(source["robot"]))
