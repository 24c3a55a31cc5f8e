"""Leg kinematics of the hexapod in the trunk frame (x forward, y left, z up).

Legs 0..5 are L1 L2 L3 R1 R2 R3, each a chain of three revolute joints q = (alpha, beta, gamma)
from the trunk outwards, as the robot description loaded them (`behgraph.robot.leg_chain`):
closed-form FK and IK for yaw-pitch-pitch legs, damped least squares for any other chain.

For the built-in LAURON placeholder (a `RobotConfig`):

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

Inverse kinematics picks the solution whose knee bends as in the zero pose (LAURON: knee up)
with the foot outward of the alpha axis (a foot tucked in beyond the alpha axis, under the
trunk, is reported unreachable). The DART model (behgraph.sim.model) is built from the same
chains; tests/test_sim_kinematics.py and tests/test_robot_description.py check that both agree.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import LEG_COUNT, LEG_NAMES, RobotConfig
from behgraph.robot.lauron import leg_pair, leg_side
from behgraph.robot.leg_chain import LegSolver, PlanarLeg, Point, leg_solver

if TYPE_CHECKING:
    from behgraph.robot.description import RobotDescription

FloatArray = NDArray[np.float64]

__all__ = ["HexapodKinematics", "UnreachableError", "leg_pair", "leg_side"]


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


class HexapodKinematics:
    """Forward and inverse kinematics of the six legs of a robot description.

    Built from a `RobotDescription` (`behgraph.robot.description`) or, for the built-in LAURON,
    a `RobotConfig`. Single-leg calls use plain floats where the leg is yaw-pitch-pitch (cheap
    in a 100 Hz loop); the `_all` variants take and return (6, ...) arrays.
    """

    def __init__(self, robot: RobotDescription | RobotConfig) -> None:
        from behgraph.robot.description import RobotDescription, describe_config

        description = robot if isinstance(robot, RobotDescription) else describe_config(robot)
        self.description = description
        self.config = description.config
        self.legs: tuple[LegSolver, ...] = tuple(leg_solver(chain) for chain in description.legs)
        self.limits: FloatArray = np.array([chain.limits for chain in description.legs])
        self.mounts: FloatArray = np.array([leg.yaw_origin for leg in self.legs])
        # Heading of each leg's plane at alpha = 0 (LAURON: +90 deg left, -90 deg right).
        self.base_heading: FloatArray = np.array([leg.neutral_heading for leg in self.legs])
        self._planar = all(isinstance(leg, PlanarLeg) for leg in self.legs)

    # ----------------------------------------------------------------- forward

    def foot_position(self, leg: int, q: FloatArray) -> FloatArray:
        """Foot centre in the trunk frame for joint angles q = (alpha, beta, gamma)."""
        return self.legs[leg].foot_position(q)

    def foot_positions(self, q: FloatArray) -> FloatArray:
        """All six feet: q is (6, 3), the result (6, 3)."""
        q = np.asarray(q, dtype=float)
        return np.array([leg.foot_position(q[i]) for i, leg in enumerate(self.legs)])

    def foot_positions_many(self, q: FloatArray) -> FloatArray:
        """`foot_positions` of many poses at once: (n, 6, 3) angles, (n, 6, 3) feet (numpy
        vectorised: the same values as one pose at a time, to rounding)."""
        q = np.asarray(q, dtype=float)
        feet = np.empty(q.shape)
        for i, leg in enumerate(self.legs):
            feet[:, i] = leg.foot_positions(q[:, i])
        return feet

    def joint_points(self, leg: int, q: FloatArray) -> FloatArray:
        """(4, 3) trunk-frame points: alpha axis (mount), beta axis, gamma axis (knee), foot."""
        return self.legs[leg].joint_points(q)

    def joint_points_all(self, q: FloatArray) -> FloatArray:
        """(6, 4, 3) `joint_points` of all six legs for (6, 3) joint angles."""
        q = np.asarray(q, dtype=float)
        return np.array([leg.joint_points(q[i]) for i, leg in enumerate(self.legs)])

    def joint_axes(self, leg: int, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(3, 3) joint origins and (3, 3) unit axes of one leg, trunk frame."""
        return self.legs[leg].joint_axes(q)

    def joint_frames(self, leg: int, q: FloatArray) -> tuple[list[Point], list[Point]]:
        """`joint_axes` as plain-float (x, y, z) tuples (cheaper in a per-cycle loop)."""
        return self.legs[leg].joint_frames(q)

    def foot_velocities(self, q: FloatArray, dq: FloatArray) -> FloatArray:
        """(6, 3) foot velocities in the trunk frame (trunk at rest) for (6, 3) q and q̇."""
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        return np.array([leg.jacobian(q[i]) @ dq[i] for i, leg in enumerate(self.legs)])

    def jacobian(self, leg: int, q: FloatArray) -> FloatArray:
        """d foot_position / d q, a (3, 3) matrix (columns alpha, beta, gamma)."""
        return self.legs[leg].jacobian(q)

    # ----------------------------------------------------------------- inverse

    def solve(self, leg: int, position: FloatArray) -> tuple[FloatArray, str | None]:
        """Joint angles for a foot position, and None or the reason it is unreachable.

        When unreachable, the angles returned are the closest the leg gets (every joint within
        its limits).
        """
        return self.legs[leg].solve(position)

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
        return self.description.reference_feet.copy()

    def reference_joint_angles(self) -> FloatArray:
        """(6, 3) joint angles of the reference stance; raises if it is unreachable."""
        feet = self.reference_feet()
        return np.array([self.joint_angles(leg, feet[leg]) for leg in range(LEG_COUNT)])


def foot_position(config: RobotConfig, leg: int, q: FloatArray) -> FloatArray:
    """Convenience: forward kinematics with a throw-away HexapodKinematics."""
    return HexapodKinematics(config).foot_position(leg, q)


def joint_angles(config: RobotConfig, leg: int, position: FloatArray) -> FloatArray:
    """Convenience: inverse kinematics with a throw-away HexapodKinematics."""
    return HexapodKinematics(config).joint_angles(leg, position)
