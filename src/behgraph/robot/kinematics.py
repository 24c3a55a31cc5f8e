"""Leg kinematics of the hexapod in the trunk frame (x forward, y left, z up).

Legs 0..5 are L1 L2 L3 R1 R2 R3. Each leg has three revolute joints q = (alpha, beta, gamma):

- alpha (thorax–coxa) about the trunk's +z axis at the leg's mount point. At alpha = 0 the
  leg points straight outwards (+y for left legs, −y for right legs); positive alpha turns it
  counter-clockwise seen from above (a left leg swings backwards, a right leg forwards).
- beta (coxa–femur) about the horizontal axis w = u × z, u the leg's outward direction; at
  beta = 0 the femur is horizontal, positive beta lifts it.
- gamma (femur–tibia) about the same axis w; at gamma = 0 the tibia is perpendicular to the
  femur, pointing down when beta = 0; positive gamma swings the foot outwards (extends the leg).

The foot point is the centre of the foot sphere at the tibia's end. In the leg's vertical plane,
with r the horizontal distance outwards from the alpha axis and z the height above the mount:

    r = coxa + femur·cos(beta) + tibia·sin(beta + gamma)
    z =        femur·sin(beta) − tibia·cos(beta + gamma)

Inverse kinematics picks the knee-up solution with the foot outward of the alpha axis (a foot
tucked in beyond the alpha axis, under the trunk, is reported unreachable). The DART model
(behgraph.sim.model) is built from the same numbers and axes; tests/test_sim_kinematics.py
checks that both agree.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import LEG_COUNT, LEG_NAMES, RobotConfig

FloatArray = NDArray[np.float64]

_REACH_EPS = 1e-9


class UnreachableError(ValueError):
    """A foot position no joint configuration of the leg reaches (within its limits)."""

    def __init__(self, leg: int, position: FloatArray, reason: str) -> None:
        self.leg = leg
        self.position = np.array(position, dtype=float)
        self.reason = reason
        p = ", ".join(f"{c:.4f}" for c in self.position)
        super().__init__(
            f"leg {LEG_NAMES[leg]} ({leg}): foot position ({p}) m unreachable: {reason}"
        )


def leg_side(leg: int) -> float:
    """+1 for the left legs (0..2), -1 for the right legs (3..5)."""
    return 1.0 if leg < 3 else -1.0


def leg_pair(leg: int) -> int:
    """0 = front, 1 = middle, 2 = hind."""
    return leg % 3


class HexapodKinematics:
    """Forward and inverse kinematics of the six legs, built from a `RobotConfig`.

    Single-leg calls use plain floats (cheap in a 100 Hz loop); the `_all` variants take and
    return (6, 3) arrays.
    """

    def __init__(self, config: RobotConfig) -> None:
        self.config = config
        leg = config.leg
        self.coxa = leg.coxa_length
        self.femur = leg.femur_length
        self.tibia = leg.tibia_length
        self.limits: FloatArray = np.array(config.limits.radians())  # (3 joints, low/high)
        self.mounts: FloatArray = np.array(
            [
                (config.mount.x[leg_pair(i)], leg_side(i) * config.mount.y, config.mount.z)
                for i in range(LEG_COUNT)
            ]
        )
        # Heading of the leg's outward direction at alpha = 0: +90 deg left, -90 deg right.
        self.base_heading: FloatArray = np.array(
            [leg_side(i) * math.pi / 2 for i in range(LEG_COUNT)]
        )

    # ----------------------------------------------------------------- forward

    def foot_position(self, leg: int, q: FloatArray) -> FloatArray:
        """Foot centre in the trunk frame for joint angles q = (alpha, beta, gamma)."""
        alpha, beta, gamma = float(q[0]), float(q[1]), float(q[2])
        r = self.coxa + self.femur * math.cos(beta) + self.tibia * math.sin(beta + gamma)
        z = self.femur * math.sin(beta) - self.tibia * math.cos(beta + gamma)
        heading = self.base_heading[leg] + alpha
        mount = self.mounts[leg]
        return np.array(
            (mount[0] + r * math.cos(heading), mount[1] + r * math.sin(heading), mount[2] + z)
        )

    def foot_positions(self, q: FloatArray) -> FloatArray:
        """All six feet: q is (6, 3), the result (6, 3)."""
        q = np.asarray(q, dtype=float)
        alpha, beta, gamma = q[:, 0], q[:, 1], q[:, 2]
        r = self.coxa + self.femur * np.cos(beta) + self.tibia * np.sin(beta + gamma)
        z = self.femur * np.sin(beta) - self.tibia * np.cos(beta + gamma)
        heading = self.base_heading + alpha
        return self.mounts + np.stack((r * np.cos(heading), r * np.sin(heading), z), axis=1)

    def joint_points(self, leg: int, q: FloatArray) -> FloatArray:
        """(4, 3) trunk-frame points: alpha axis (mount), beta axis, gamma axis (knee), foot."""
        alpha, beta, gamma = float(q[0]), float(q[1]), float(q[2])
        heading = self.base_heading[leg] + alpha
        outward = np.array((math.cos(heading), math.sin(heading), 0.0))
        up = np.array((0.0, 0.0, 1.0))
        mount = self.mounts[leg]
        hip = mount + self.coxa * outward
        knee = hip + self.femur * (math.cos(beta) * outward + math.sin(beta) * up)
        foot = knee + self.tibia * (math.sin(beta + gamma) * outward - math.cos(beta + gamma) * up)
        return np.stack((mount, hip, knee, foot))

    def joint_points_all(self, q: FloatArray) -> FloatArray:
        """(6, 4, 3) `joint_points` of all six legs for (6, 3) joint angles."""
        q = np.asarray(q, dtype=float)
        heading = self.base_heading + q[:, 0]
        knee_r = self.coxa + self.femur * np.cos(q[:, 1])
        knee_z = self.femur * np.sin(q[:, 1])
        radial = np.empty((LEG_COUNT, 4))
        radial[:, 0] = 0.0
        radial[:, 1] = self.coxa
        radial[:, 2] = knee_r
        radial[:, 3] = knee_r + self.tibia * np.sin(q[:, 1] + q[:, 2])
        points = np.empty((LEG_COUNT, 4, 3))
        points[:, :, 0] = radial * np.cos(heading)[:, None]
        points[:, :, 1] = radial * np.sin(heading)[:, None]
        points[:, :2, 2] = 0.0
        points[:, 2, 2] = knee_z
        points[:, 3, 2] = knee_z - self.tibia * np.cos(q[:, 1] + q[:, 2])
        points += self.mounts[:, None, :]
        return points

    def foot_velocities(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """(6, 3) foot velocities in the trunk frame (trunk at rest) for (6, 3) q and q̇."""
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        heading = self.base_heading + q[:, 0]
        c, s = np.cos(heading), np.sin(heading)
        beta, knee = q[:, 1], q[:, 1] + q[:, 2]
        r = self.coxa + self.femur * np.cos(beta) + self.tibia * np.sin(knee)
        dr = -self.femur * np.sin(beta) * dq[:, 1] + self.tibia * np.cos(knee) * (
            dq[:, 1] + dq[:, 2]
        )
        dz = self.femur * np.cos(beta) * dq[:, 1] + self.tibia * np.sin(knee) * (
            dq[:, 1] + dq[:, 2]
        )
        velocity = np.empty((LEG_COUNT, 3))
        velocity[:, 0] = dr * c - r * s * dq[:, 0]
        velocity[:, 1] = dr * s + r * c * dq[:, 0]
        velocity[:, 2] = dz
        return velocity

    def jacobian(self, leg: int, q: FloatArray) -> FloatArray:
        """d foot_position / d q, a (3, 3) matrix (columns alpha, beta, gamma)."""
        alpha, beta, gamma = float(q[0]), float(q[1]), float(q[2])
        heading = self.base_heading[leg] + alpha
        c, s = math.cos(heading), math.sin(heading)
        r = self.coxa + self.femur * math.cos(beta) + self.tibia * math.sin(beta + gamma)
        dr_db = -self.femur * math.sin(beta) + self.tibia * math.cos(beta + gamma)
        dr_dg = self.tibia * math.cos(beta + gamma)
        dz_db = self.femur * math.cos(beta) + self.tibia * math.sin(beta + gamma)
        dz_dg = self.tibia * math.sin(beta + gamma)
        return np.array(
            (
                (-r * s, dr_db * c, dr_dg * c),
                (r * c, dr_db * s, dr_dg * s),
                (0.0, dz_db, dz_dg),
            )
        )

    # ----------------------------------------------------------------- inverse

    def solve(self, leg: int, position: FloatArray) -> tuple[FloatArray, str | None]:
        """Joint angles for a foot position, and None or the reason it is unreachable.

        When unreachable, the angles returned are the closest the leg gets: the planar reach
        clamped to the workspace and every joint clamped to its limits.
        """
        # Plain floats throughout: numpy's per-call overhead dominates on three values.
        mx, my, mz = self.mounts[leg].tolist()
        dx, dy, dz = float(position[0]) - mx, float(position[1]) - my, float(position[2]) - mz
        alpha = _wrap(math.atan2(dy, dx) - float(self.base_heading[leg]))
        r = math.hypot(dx, dy) - self.coxa
        reach = math.hypot(r, dz)
        cos_knee = (reach * reach - self.femur**2 - self.tibia**2) / (2 * self.femur * self.tibia)
        reason = None
        if cos_knee > 1 + _REACH_EPS:
            reason = f"{reach:.4f} m from the beta axis, more than the leg's reach"
        elif cos_knee < -1 - _REACH_EPS:
            reason = f"{reach:.4f} m from the beta axis, closer than the folded leg"
        knee = -math.acos(min(1.0, max(-1.0, cos_knee)))  # knee up: tibia turned down
        gamma = knee + math.pi / 2
        beta = math.atan2(dz, r) - math.atan2(
            self.tibia * math.sin(knee), self.femur + self.tibia * math.cos(knee)
        )
        q = (alpha, _wrap(beta), gamma)
        bounds = list(zip(q, self.limits.tolist(), strict=True))
        outside = [v < lo - _REACH_EPS or v > hi + _REACH_EPS for v, (lo, hi) in bounds]
        if reason is None and any(outside):
            names = ", ".join(
                f"{name} {math.degrees(v):.1f} deg"
                for name, v, out in zip(("alpha", "beta", "gamma"), q, outside, strict=True)
                if out
            )
            reason = f"joint limits exceeded ({names})"
        return np.array([min(max(v, lo), hi) for v, (lo, hi) in bounds]), reason

    def joint_angles(self, leg: int, position: FloatArray) -> FloatArray:
        """Joint angles placing the foot at `position`; raises UnreachableError if none do."""
        q, reason = self.solve(leg, position)
        if reason is not None:
            raise UnreachableError(leg, position, reason)
        return q

    def joint_angles_all(self, positions: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
        """(6, 3) joint angles for (6, 3) foot positions, and a (6,) reachability mask.

        Unreachable legs get their closest clamped solution (see `solve`).
        """
        q = np.empty((LEG_COUNT, 3))
        reachable = np.empty(LEG_COUNT, dtype=bool)
        for leg in range(LEG_COUNT):
            q[leg], reason = self.solve(leg, positions[leg])
            reachable[leg] = reason is None
        return q, reachable

    # ----------------------------------------------------------------- stance

    def reference_feet(self) -> FloatArray:
        """(6, 3) foot centres of the reference stance, trunk frame."""
        stance = self.config.stance
        foot_z = -(stance.height - self.config.leg.foot_radius)
        return np.array(
            [
                (
                    self.mounts[i, 0] + stance.x_offset[leg_pair(i)],
                    leg_side(i) * stance.width,
                    foot_z,
                )
                for i in range(LEG_COUNT)
            ]
        )

    def reference_joint_angles(self) -> FloatArray:
        """(6, 3) joint angles of the reference stance; raises if it is unreachable."""
        feet = self.reference_feet()
        return np.array([self.joint_angles(leg, feet[leg]) for leg in range(LEG_COUNT)])


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def foot_position(config: RobotConfig, leg: int, q: FloatArray) -> FloatArray:
    """Convenience: forward kinematics with a throw-away HexapodKinematics."""
    return HexapodKinematics(config).foot_position(leg, q)


def joint_angles(config: RobotConfig, leg: int, position: FloatArray) -> FloatArray:
    """Convenience: inverse kinematics with a throw-away HexapodKinematics."""
    return HexapodKinematics(config).joint_angles(leg, position)
