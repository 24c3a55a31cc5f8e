"""The robot's sensors, read at the controller rate from the state after the last physics step.

| sensor | value | frame, unit |
|---|---|---|
| joint angles | (6, 3) | rad, the conventions of behgraph.robot.kinematics |
| joint torques | (6, 3) | N·m, the servo's generalised force on each joint (motor current) |
| foot force | (6, 3) | N, force of the ground on each foot sphere, trunk frame (+z pushes up) |
| ground contact | (6,) bool | foot force z > `sensors.contact_threshold` |
| inclination | (2,) | rad: roll, pitch of the trunk (Z-Y-X Euler angles, yaw-free) |
| IR forward / down | float | m, range along trunk +x / −z to the environment, max range if none |
| yaw rate | float | rad/s, the gyro: trunk angular velocity about the trunk's z axis (+ = left) |
| heading | float | rad, integrated yaw since the first reading (continuous, not wrapped) |

Joint torques: in SERVO mode DART realises the motor as a constraint, so the skeleton's
constraint forces hold motor and contact terms together; the contact term Jᵀf of every contact on
the robot is subtracted (docs/simulation-notes.md: verified against hand statics). Foot forces
and torques are instantaneous values of the last physics step. The IR rays see only the ground
(a collision group of the environment), never the robot itself.

The heading is what an attitude unit integrating its gyro reports: the true yaw change since the
first reading plus the gyro's errors integrated — a constant drift (`heading_drift`, rad/s, the
bias left after calibration) and an angle random walk (`heading_walk`, rad/√s). Noise, if
configured, is Gaussian and seeded (`noise_seed` and the run's seed): the same seeds give the
same readings. Joint encoders are also quantised to `joint_angle_resolution` (a 12-bit
encoder: 2π/4096).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import JOINTS_PER_LEG, LEG_COUNT, SensorConfig
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.robot.leg_chain import Point
from behgraph.sim.contacts import TRUNK, ContactReader, RobotContact, part_leg
from behgraph.sim.culling import RayCulling, TerrainBoxes
from behgraph.sim.model import HexapodModel

FloatArray = NDArray[np.float64]


@dataclass
class SensorReadings:
    joint_angles: FloatArray  # (6, 3) rad
    joint_torques: FloatArray  # (6, 3) N*m
    foot_force: FloatArray  # (6, 3) N, trunk frame
    ground_contact: NDArray[np.bool_]  # (6,)
    inclination: FloatArray  # (2,) rad: roll, pitch
    ir_forward: float  # m
    ir_down: float  # m
    yaw_rate: float  # rad/s, about the trunk z axis
    heading: float  # rad, since the first reading


def roll_pitch(rotation: FloatArray) -> tuple[float, float]:
    """Roll and pitch (Z-Y-X Euler) of a trunk whose world rotation matrix is `rotation`.

    The inclinometer sees the world's up direction in the trunk frame, u = Rᵀ·e_z =
    (−sin pitch, sin roll·cos pitch, cos roll·cos pitch). Positive roll lifts the left side,
    positive pitch lowers the nose.
    """
    up_x, up_y, up_z = rotation[2, 0], rotation[2, 1], rotation[2, 2]
    return math.atan2(up_y, up_z), math.atan2(-up_x, math.hypot(up_y, up_z))


class InfraredSensor:
    """A ray cast from a trunk-frame origin along a trunk-frame direction, environment only.

    With `boxes`, the ray is cast against only the terrain boxes it can reach
    (behgraph.sim.culling.RayCulling), with the same result.
    """

    def __init__(
        self,
        group: dart.collision.CollisionGroup,
        origin: tuple[float, float, float],
        direction: tuple[float, float, float],
        max_range: float,
        boxes: TerrainBoxes | None = None,
    ) -> None:
        self._group = group
        self._culling = None if boxes is None else RayCulling(group.getCollisionDetector(), boxes)
        self._origin = np.array(origin, dtype=float)
        self._reach = max_range * np.array(direction, dtype=float)
        self.max_range = max_range
        self._option = dart.collision.RaycastOption()
        self._option.mSortByClosest = True
        self._result = dart.collision.RaycastResult()

    def read(self, rotation: FloatArray, translation: FloatArray) -> float:
        start = rotation.dot(self._origin) + translation  # .dot: `@` without the ufunc overhead
        end = start + rotation.dot(self._reach)
        self._result.clear()
        group = self._group
        if self._culling is not None:
            group = self._culling.group_for(start.tolist(), end.tolist())
        group.raycast(start, end, self._option, self._result)
        hits = self._result.mRayHits
        if not hits:
            return self.max_range
        return min(hit.mFraction for hit in hits) * self.max_range


class SensorSuite:
    """All sensors of one robot. `read()` returns fresh arrays (safe to hand to ports)."""

    def __init__(
        self,
        world: dart.simulation.World,
        model: HexapodModel,
        environment: dart.collision.CollisionGroup,
        kinematics: HexapodKinematics,
        config: SensorConfig,
        ray_boxes: TerrainBoxes | None = None,
        run_seed: int = 0,
    ) -> None:
        self._model = model
        self._kinematics = kinematics
        self._skeleton = model.skeleton
        self._config = config
        self.contacts = ContactReader(world, model.shape_parts)
        self.ir_forward = InfraredSensor(
            environment,
            config.ir_forward_origin,
            (1.0, 0.0, 0.0),
            config.ir_forward_range,
            ray_boxes,
        )
        self.ir_down = InfraredSensor(
            environment, config.ir_down_origin, (0.0, 0.0, -1.0), config.ir_down_range, ray_boxes
        )
        self.environment = environment
        self._rng = np.random.default_rng((config.noise_seed, run_seed))
        self._robot_contacts: list[RobotContact] = []
        self._world = world
        self._heading = HeadingTracker()
        self._heading_error = 0.0
        self._last_time: float | None = None

    @property
    def robot_contacts(self) -> list[RobotContact]:
        """The contacts on the robot found by the last `read()` (part, world point, force)."""
        return self._robot_contacts

    def read(self) -> SensorReadings:
        # getTransform(): the world transform, as getWorldTransform() gives it, ~3 µs cheaper
        transform = self._model.trunk.getTransform()
        rotation, translation = transform.rotation(), transform.translation()
        joint_angles = self._skeleton.getPositions()[self._model.leg_dofs]
        self._robot_contacts.clear()
        self.contacts.update(self._robot_contacts)
        foot_force = self.contacts.foot_force.dot(rotation)  # rows: Rᵀ·f
        readings = SensorReadings(
            joint_angles=joint_angles.reshape(LEG_COUNT, JOINTS_PER_LEG),
            joint_torques=self.motor_torques(rotation, translation, joint_angles),
            foot_force=foot_force,
            ground_contact=foot_force[:, 2] > self._config.contact_threshold,
            inclination=np.array(roll_pitch(rotation)),
            ir_forward=self.ir_forward.read(rotation, translation),
            ir_down=self.ir_down.read(rotation, translation),
            yaw_rate=float(rotation[:, 2].dot(self._model.trunk.getAngularVelocity())),  # body z
            heading=self._heading.update(rotation),
        )
        self._add_noise(readings)
        self._add_heading_error(readings)
        return readings

    def motor_torques(
        self, rotation: FloatArray, translation: FloatArray, joint_angles: FloatArray
    ) -> FloatArray:
        """(6, 3) servo torques: constraint forces minus the contacts' Jᵀf (last update's).

        rotation, translation: the trunk's world transform; joint_angles: (18,) rad.
        """
        motor = self._skeleton.getConstraintForces()[self._model.leg_dofs]
        motor = motor.reshape(LEG_COUNT, JOINTS_PER_LEG)
        if self._robot_contacts:
            motor -= self._contact_torques(rotation.tolist(), translation.tolist(), joint_angles)
        return motor

    def _contact_torques(
        self, rotation: list[list[float]], translation: list[float], q: FloatArray
    ) -> FloatArray:
        """(6, 3) generalised forces of the robot's contacts on the leg joints (Jᵀf).

        Torque of joint j = axis_j · ((p − o_j) × f), in the trunk frame; plain floats, since
        numpy's per-call overhead dominates on 3-vectors.
        """
        kin = self._kinematics
        torques = [0.0] * (LEG_COUNT * JOINTS_PER_LEG)
        frames: dict[int, tuple[list[Point], list[Point]]] = {}
        tx, ty, tz = translation
        (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation
        for part, point, force in self._robot_contacts:
            if part == TRUNK:
                continue
            leg, joints = part_leg(part)
            # p = Rᵀ·(point − translation), f = Rᵀ·force
            vx, vy, vz = point.tolist()
            vx, vy, vz = vx - tx, vy - ty, vz - tz
            p0 = r00 * vx + r10 * vy + r20 * vz
            p1 = r01 * vx + r11 * vy + r21 * vz
            p2 = r02 * vx + r12 * vy + r22 * vz
            vx, vy, vz = force
            f0 = r00 * vx + r10 * vy + r20 * vz
            f1 = r01 * vx + r11 * vy + r21 * vz
            f2 = r02 * vx + r12 * vy + r22 * vz
            frame = frames.get(leg)
            if frame is None:
                first = JOINTS_PER_LEG * leg
                frame = frames[leg] = kin.joint_frames(leg, q[first : first + JOINTS_PER_LEG])
            origins, axes = frame
            base = JOINTS_PER_LEG * leg
            for j in range(min(joints, len(origins))):
                (ox, oy, oz), (ax, ay, az) = origins[j], axes[j]
                # axis · ((p − o) × f)
                lx, ly, lz = p0 - ox, p1 - oy, p2 - oz
                torques[base + j] += (
                    ax * (ly * f2 - lz * f1) + ay * (lz * f0 - lx * f2) + az * (lx * f1 - ly * f0)
                )
        return np.array(torques).reshape(LEG_COUNT, JOINTS_PER_LEG)

    def _add_noise(self, readings: SensorReadings) -> None:
        config, rng = self._config, self._rng
        if config.joint_angle_noise > 0:
            readings.joint_angles += rng.normal(0.0, config.joint_angle_noise, (LEG_COUNT, 3))
        if config.joint_torque_noise > 0:
            readings.joint_torques += rng.normal(0.0, config.joint_torque_noise, (LEG_COUNT, 3))
        if config.foot_force_noise > 0:
            readings.foot_force += rng.normal(0.0, config.foot_force_noise, (LEG_COUNT, 3))
            readings.ground_contact = readings.foot_force[:, 2] > config.contact_threshold
        if config.inclination_noise > 0:
            readings.inclination += rng.normal(0.0, config.inclination_noise, 2)
        if config.joint_angle_resolution > 0:
            step = config.joint_angle_resolution
            readings.joint_angles = np.round(readings.joint_angles / step) * step
        if config.yaw_rate_noise > 0:
            readings.yaw_rate += float(rng.normal(0.0, config.yaw_rate_noise))
        if config.ir_noise > 0:
            readings.ir_forward = _clip_range(
                readings.ir_forward + rng.normal(0.0, config.ir_noise), self.ir_forward.max_range
            )
            readings.ir_down = _clip_range(
                readings.ir_down + rng.normal(0.0, config.ir_noise), self.ir_down.max_range
            )

    def _add_heading_error(self, readings: SensorReadings) -> None:
        """The integrated gyro's error: drift·t plus an angle random walk (seeded)."""
        config = self._config
        if not (config.heading_drift or config.heading_walk):
            return  # the error stays 0.0
        now = float(self._world.getTime())
        if self._last_time is not None:
            dt = max(now - self._last_time, 0.0)
            self._heading_error += config.heading_drift * dt
            if config.heading_walk > 0:
                self._heading_error += float(
                    self._rng.normal(0.0, config.heading_walk * math.sqrt(dt))
                )
        self._last_time = now
        readings.heading += self._heading_error


class HeadingTracker:
    """Continuous yaw (Z-Y-X Euler) since the first update: wrapped steps are unwrapped."""

    def __init__(self) -> None:
        self._start: float | None = None
        self._last = 0.0
        self._total = 0.0

    def update(self, rotation: FloatArray) -> float:
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        if self._start is None:
            self._start, self._last = yaw, yaw
            return 0.0
        self._total += math.remainder(yaw - self._last, math.tau)
        self._last = yaw
        return self._total


def _clip_range(value: float, max_range: float) -> float:
    return min(max(value, 0.0), max_range)
