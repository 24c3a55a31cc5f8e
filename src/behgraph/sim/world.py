"""The simulated world: terrain, hexapod, servos and sensors, stepped at the physics rate.

    from behgraph.sim.world import Simulation
    from behgraph.sim.terrain import RoughTerrain

    sim = Simulation.create(terrain=RoughTerrain(height_range=0.05), seed=3)
    sim.set_leg_target(0, q)          # (3,) rad; the servos track it from the next step
    sim.advance(0.01)                 # five 2 ms physics steps, servo command every step
    readings = sim.read_sensors()     # the controller's view (behgraph.sim.sensors)
    truth = sim.ground_truth()        # the metrics' view (GroundTruth), kept apart

The robot starts at the origin facing +x in the reference stance (or given joint angles / foot
positions), dropped from 1 mm onto the terrain and settled for `settle_time` with the servos
holding that pose; `time` counts from the end of settling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import JOINTS_PER_LEG, LEG_COUNT, LEG_NAMES, RobotConfig
from behgraph.robot.description import RobotDescription, describe_config
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.sim.actuators import ServoBank
from behgraph.sim.culling import CULL_MIN_BOXES, GroundCulling, TerrainBoxes, update_every
from behgraph.sim.model import FREE_DOFS, HexapodModel, build_model
from behgraph.sim.sensors import SensorReadings, SensorSuite, roll_pitch
from behgraph.sim.terrain import FlatTerrain, GroundGeometry, Terrain, build_ground
from behgraph.sim.time_step import PHYSICS_TIME_STEP

FloatArray = NDArray[np.float64]

DETECTORS = {
    "dart": dart.simulation.CollisionDetectorType.DART,
    "bullet": dart.simulation.CollisionDetectorType.BULLET,
}
DROP_HEIGHT = 0.001  # m, gap between the lowest foot and the ground at placement
# the trunk's free joint's FREE_DOFS positions: rotation vector, then translation x, y, z
FREE_Z_DOF = 5  # its translation z


@dataclass(frozen=True)
class GroundTruth:
    """The simulator's exact state, for metrics and rendering (never for the controller).

    World frame, SI units. Contact forces are the ground's force on each foot.
    """

    time: float
    trunk_position: FloatArray  # (3,)
    trunk_rotation: FloatArray  # (3, 3), trunk frame -> world
    trunk_rpy: FloatArray  # (3,) roll, pitch, yaw (Z-Y-X Euler)
    trunk_linear_velocity: FloatArray  # (3,)
    trunk_angular_velocity: FloatArray  # (3,)
    com: FloatArray  # (3,) whole-robot centre of mass
    foot_positions: FloatArray  # (6, 3) foot sphere centres
    foot_velocities: FloatArray  # (6, 3)
    foot_forces: FloatArray  # (6, 3)
    joint_points: FloatArray  # (6, 4, 3): alpha axis, beta axis, knee, foot of each leg
    joint_angles: FloatArray  # (6, 3)
    joint_targets: FloatArray  # (6, 3) the servo targets in force
    trunk_contact: bool  # the trunk box touches something
    leg_contact: NDArray[np.bool_]  # (6,) femur or tibia (not the foot) touches something


class Simulation:
    """One hexapod on one terrain. Build with `Simulation.create`."""

    trunk_dofs: ClassVar[slice] = slice(0, FREE_DOFS)  # the trunk's free joint's positions

    def __init__(
        self,
        world: dart.simulation.World,
        model: HexapodModel,
        robot: RobotDescription,
        terrain: Terrain,
        seed: int,
        geometry: GroundGeometry,
        environment: dart.collision.CollisionGroup,
        culling: GroundCulling | None = None,
        boxes: TerrainBoxes | None = None,
    ) -> None:
        self.world = world
        self.model = model
        self.description = robot
        self.robot = robot.config
        self.terrain = terrain
        self.seed = seed
        self.geometry = geometry
        self.kinematics = HexapodKinematics(robot)
        self.servos = ServoBank(
            model, self.robot.actuators, robot.effort_limits, robot.velocity_limits
        )
        self.sensors = SensorSuite(
            world,
            model,
            environment,
            self.kinematics,
            self.robot.sensors,
            ray_boxes=boxes,
            run_seed=seed,
        )
        self.time_step = world.getTimeStep()
        self._time_origin = 0.0
        self._owed = 0.0  # simulated seconds asked for but not yet stepped
        self.culling = culling
        self._steps = 0  # physics steps taken (the culling updates every `_cull_every`)
        self._cull_every = update_every(self.time_step)

    @classmethod
    def create(
        cls,
        terrain: Terrain | None = None,
        robot: RobotDescription | RobotConfig | None = None,
        seed: int = 0,
        *,
        time_step: float = PHYSICS_TIME_STEP,
        detector: str = "auto",
        initial_joint_angles: FloatArray | None = None,
        initial_feet: FloatArray | None = None,
        settle_time: float = 0.5,
        cull_terrain: bool = True,
    ) -> Simulation:
        """Build the world, place the robot standing and let it settle.

        terrain: FlatTerrain() by default; seed: the terrain's seed and, with `robot`'s
        noise_seed, the sensor noise's (the actuator spread has its own seed in `robot`).
        time_step: the physics step (s), PHYSICS_TIME_STEP (2 ms) by default
        (behgraph.sim.time_step; 0.001, the former default, doubles the physics' cost).
        detector: "auto" (the terrain's preferred one),
        "dart" or "bullet" (both support the IR ray casts). initial_joint_angles (6, 3) rad, or
        initial_feet (6, 3) trunk-frame foot positions whose z is replaced by the ground below
        them; default the reference stance. cull_terrain: with the DART detector, keep terrain
        boxes far from the robot out of collision detection and ray casts (behgraph.sim.culling;
        bit-identical results, faster).
        """
        terrain = terrain or FlatTerrain()
        description = _description(robot)
        contact = description.config.contact
        if detector == "auto":
            detector = terrain.preferred_detector
        world = _make_world(time_step, detector)
        geometry = terrain.geometry(seed)
        ground = build_ground(geometry, contact.friction, contact.restitution)
        model = build_model(description)
        world.addSkeleton(ground)
        world.addSkeleton(model.skeleton)
        environment = world.getCollisionDetector().createCollisionGroup()
        environment.addShapeFramesOf(ground.getBodyNode(0))
        culling = boxes = None
        # DART's detector tests every pair of its group; Bullet has a broad phase of its own.
        if cull_terrain and detector == "dart" and len(geometry.boxes) >= CULL_MIN_BOXES:
            boxes = TerrainBoxes(ground, geometry)
            culling = GroundCulling(world, ground, model.skeleton, boxes)
        sim = cls(world, model, description, terrain, seed, geometry, environment, culling, boxes)
        sim.place(initial_joint_angles, initial_feet)
        sim.settle(settle_time)
        return sim

    # ------------------------------------------------------------------ placement

    def place(self, joint_angles: FloatArray | None = None, feet: FloatArray | None = None) -> None:
        """Put the trunk at the origin, level, in the given pose, the lowest foot 1 mm up.

        With foot positions (default: the reference stance), the trunk stands at the stance
        height above the mean ground under the feet, and each foot is put on its ground.
        """
        radius = self.description.foot_radius
        if joint_angles is None:
            feet = self.kinematics.reference_feet() if feet is None else _pose_array(feet, "feet")
            rest = np.array([self._rest_height(x, y) for x, y, _ in feet])
            trunk_z = float(rest.mean()) - radius + self.description.stance_height
            feet = feet.copy()
            feet[:, 2] = rest - trunk_z
            joint_angles, reachable = self.kinematics.joint_angles_all(feet)
            if not reachable.all():
                legs = ", ".join(LEG_NAMES[i] for i in np.flatnonzero(~reachable))
                raise ValueError(f"initial foot positions unreachable for legs {legs}")
        joint_angles = _pose_array(joint_angles, "joint angles")
        feet_trunk = self.kinematics.foot_positions(joint_angles)
        clearance = [self._rest_height(x, y) - z for x, y, z in feet_trunk]
        positions = np.zeros(self.model.skeleton.getNumDofs())
        positions[FREE_Z_DOF] = max(clearance) + DROP_HEIGHT
        positions[self.model.leg_dofs] = joint_angles.ravel()
        self.model.skeleton.setPositions(positions)
        self.model.skeleton.setVelocities(np.zeros_like(positions))
        self.servos.hold(joint_angles)
        if self.culling is not None:
            self.culling.update()  # the robot jumped: the near set follows now

    def _rest_height(self, x: float, y: float) -> float:
        """Height of a foot centre resting on the ground at (x, y), world frame."""
        return self.terrain.foot_rest_height(x, y, self.description.foot_radius, self.seed)

    def settle(self, seconds: float) -> None:
        """Step with the servos holding their targets, then restart the clock at zero."""
        self.advance(seconds)
        self._time_origin = self.world.getTime()

    # ------------------------------------------------------------------ stepping

    @property
    def time(self) -> float:
        """Simulated seconds since the end of settling."""
        return self.world.getTime() - self._time_origin

    def step(self) -> None:
        self.advance_steps(1)

    def advance(self, seconds: float) -> None:
        """Step physics for `seconds`, servo command every step.

        Whole steps only; the remainder carries over to the next call, so a controller period
        that is not a multiple of the physics step (30 Hz on 500 Hz) keeps time on average.
        """
        self._owed += seconds
        steps = math.floor(self._owed / self.time_step + 1e-6)
        self._owed -= steps * self.time_step
        self.advance_steps(steps)

    def advance_steps(self, steps: int) -> None:
        """`steps` physics steps, servo command every step."""
        apply, step, now = self.servos.apply, self.world.step, self.world.getTime
        origin, culling = self._time_origin, self.culling
        for _ in range(steps):
            if culling is not None and self._steps % self._cull_every == 0:
                culling.update()
            apply(now() - origin)
            step()
            self._steps += 1

    # ------------------------------------------------------------------ commands

    def set_leg_target(self, leg: int, q: FloatArray) -> None:
        """New joint targets (alpha, beta, gamma) rad for one leg, from now on."""
        self.servos.set_leg_target(leg, q, self.time)

    def set_joint_targets(self, q: FloatArray) -> None:
        """New targets for all legs, (6, 3) rad."""
        for leg in range(LEG_COUNT):
            self.servos.set_leg_target(leg, q[leg], self.time)

    # ------------------------------------------------------------------ reading

    def read_sensors(self) -> SensorReadings:
        return self.sensors.read()

    @staticmethod
    def trunk_poses(positions: FloatArray) -> FloatArray:
        """(n, 4, 4) trunk world transforms of n stored rows of skeleton positions.

        The trunk hangs from the world by a free joint without offsets (behgraph.sim.model,
        urdf_model), so its world transform is the joint's: DART's conversion of the first six
        positions (rotation vector, translation) gives getWorldTransform()'s matrix bit for bit.
        """
        convert = dart.dynamics.FreeJoint.convertToTransform
        trunk = Simulation.trunk_dofs
        return np.array([convert(row[trunk]).matrix() for row in positions]).reshape(-1, 4, 4)

    def ground_truth(self) -> GroundTruth:
        """One snapshot of the exact state (a few tens of microseconds)."""
        skeleton, model = self.model.skeleton, self.model
        transform = model.trunk.getWorldTransform()
        rotation, translation = transform.rotation(), transform.translation()
        contacts = self.sensors.contacts
        contacts.update()
        joint_angles = skeleton.getPositions()[model.leg_dofs].reshape(LEG_COUNT, JOINTS_PER_LEG)
        joint_points = self.kinematics.joint_points_all(joint_angles) @ rotation.T + translation
        joint_speeds = skeleton.getVelocities()[model.leg_dofs].reshape(LEG_COUNT, JOINTS_PER_LEG)
        trunk_velocity = np.asarray(model.trunk.getLinearVelocity())
        trunk_spin = np.asarray(model.trunk.getAngularVelocity())
        # v_foot = v_trunk + ω × (p_foot − p_trunk) + R·(J_leg·q̇)
        lever = joint_points[:, 3, :] - translation
        foot_velocities = (
            trunk_velocity
            + _spin_cross(trunk_spin, lever)
            + self.kinematics.foot_velocities(joint_angles, joint_speeds) @ rotation.T
        )
        roll, pitch = roll_pitch(rotation)
        yaw = float(np.arctan2(rotation[1, 0], rotation[0, 0]))
        return GroundTruth(
            time=self.time,
            trunk_position=np.array(translation),
            trunk_rotation=np.array(rotation),
            trunk_rpy=np.array((roll, pitch, yaw)),
            trunk_linear_velocity=trunk_velocity,
            trunk_angular_velocity=trunk_spin,
            com=np.array(skeleton.getCOM()),
            foot_positions=joint_points[:, 3, :].copy(),
            foot_velocities=foot_velocities,
            foot_forces=contacts.foot_force.copy(),
            joint_points=joint_points,
            joint_angles=joint_angles,
            joint_targets=self.servos.targets.reshape(LEG_COUNT, JOINTS_PER_LEG).copy(),
            trunk_contact=contacts.trunk_touch,
            leg_contact=contacts.leg_touch.copy(),
        )

    # ------------------------------------------------------------------ state

    def state(self) -> FloatArray:
        """Positions and velocities of the robot, one vector (for determinism checks)."""
        skeleton = self.model.skeleton
        return np.concatenate((skeleton.getPositions(), skeleton.getVelocities()))


def _spin_cross(spin: FloatArray, levers: FloatArray) -> FloatArray:
    """ω × r for each row r of `levers` (np.cross costs ~40 µs on a (6, 3) array)."""
    wx, wy, wz = spin
    out = np.empty_like(levers)
    out[:, 0] = wy * levers[:, 2] - wz * levers[:, 1]
    out[:, 1] = wz * levers[:, 0] - wx * levers[:, 2]
    out[:, 2] = wx * levers[:, 1] - wy * levers[:, 0]
    return out


def _pose_array(values: FloatArray, what: str) -> FloatArray:
    array = np.asarray(values, dtype=float)
    if array.shape != (LEG_COUNT, JOINTS_PER_LEG) or not np.isfinite(array).all():
        raise ValueError(f"initial {what}: expected a finite (6, 3) array, got shape {array.shape}")
    return array


def _description(robot: RobotDescription | RobotConfig | None) -> RobotDescription:
    if robot is None:
        return describe_config(RobotConfig())
    if isinstance(robot, RobotConfig):
        return describe_config(robot)
    return robot


def _make_world(time_step: float, detector: str) -> dart.simulation.World:
    if detector not in DETECTORS:
        raise ValueError(f"unknown collision detector {detector!r}; choose dart or bullet")
    world = dart.simulation.World()
    world.setTimeStep(time_step)
    world.setGravity(np.array((0.0, 0.0, -9.81)))
    # Before addSkeleton, or the default detector's objects get created first.
    world.setCollisionDetector(DETECTORS[detector])
    # Resting-skeleton bookkeeping costs ~4 % of a step; a servo-driven robot never rests.
    deactivation = world.getDeactivationOptions()
    deactivation.mEnabled = False
    world.setDeactivationOptions(deactivation)
    return world
