"""The built-in LAURON placeholder as leg chains, from the figures of a `RobotConfig`.

Per leg (docs/robot.md, "Frames and sign conventions"): alpha about the trunk's +z at the mount,
the leg's frame turned to point outwards (+90 deg left, -90 deg right); beta at the coxa's end
and gamma at the femur's end, both about the link's -y (w = u × z); the foot centre a tibia
length below the gamma axis. `behgraph.sim.model` builds the DART skeleton with the same frames,
and `behgraph.robot.export_urdf` writes them as robots/lauron/lauron.urdf.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import JOINT_NAMES, LEG_COUNT, LEG_NAMES, RobotConfig
from behgraph.robot.leg_chain import LegChain
from behgraph.robot.urdf import rpy_rotation

FloatArray = NDArray[np.float64]

YAW_AXIS = np.array((0.0, 0.0, 1.0))
PITCH_AXIS = np.array((0.0, -1.0, 0.0))


def leg_side(leg: int) -> float:
    """+1 for the left legs (0..2), -1 for the right legs (3..5)."""
    return 1.0 if leg < 3 else -1.0


def leg_pair(leg: int) -> int:
    """0 = front, 1 = middle, 2 = hind."""
    return leg % 3


def mount_point(config: RobotConfig, leg: int) -> FloatArray:
    return np.array((config.mount.x[leg_pair(leg)], leg_side(leg) * config.mount.y, config.mount.z))


def mount_heading(leg: int) -> float:
    return leg_side(leg) * math.pi / 2


def translation(x: float, y: float, z: float) -> FloatArray:
    matrix = np.eye(4)
    matrix[:3, 3] = (x, y, z)
    return matrix


def yaw_frame(heading: float, point: FloatArray) -> FloatArray:
    matrix = np.eye(4)
    matrix[:3, :3] = rpy_rotation(0.0, 0.0, heading)  # as the URDF file's frame loads
    matrix[:3, 3] = point
    return matrix


def lauron_chain(config: RobotConfig, leg: int) -> LegChain:
    geometry = config.leg
    actuators = config.actuators
    return LegChain(
        name=LEG_NAMES[leg],
        joint_names=tuple(f"{LEG_NAMES[leg]}_{joint}" for joint in JOINT_NAMES),
        origins=(
            yaw_frame(mount_heading(leg), mount_point(config, leg)),
            translation(geometry.coxa_length, 0.0, 0.0),
            translation(geometry.femur_length, 0.0, 0.0),
        ),
        axes=np.stack((YAW_AXIS, PITCH_AXIS, PITCH_AXIS)),
        limits=np.array(config.limits.radians()),
        effort=np.array(actuators.force_limit, dtype=float),
        velocity=np.full(3, actuators.velocity_limit),
        foot=np.array((0.0, 0.0, -geometry.tibia_length)),
        foot_radius=geometry.foot_radius,
    )


def lauron_chains(config: RobotConfig) -> tuple[LegChain, ...]:
    return tuple(lauron_chain(config, leg) for leg in range(LEG_COUNT))


def rectangular_feet(
    yaw_origins: FloatArray,
    height: float,
    width: float,
    x_offset: tuple[float, float, float],
    foot_radius: float,
) -> FloatArray:
    """Feet at y = ±width, x = the yaw axis's x + the pair's offset, z = foot_radius − height."""
    return np.array(
        [
            (
                yaw_origins[leg, 0] + x_offset[leg_pair(leg)],
                leg_side(leg) * width,
                foot_radius - height,
            )
            for leg in range(LEG_COUNT)
        ]
    )
