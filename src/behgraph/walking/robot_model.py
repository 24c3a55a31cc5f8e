"""The robot geometry the controller's behaviours share (one kinematics object per robot file).

Every behaviour with a `robot` param (the graph's constant ROBOT) reaches the robot's geometry
through `kinematics(robot)`: its leg chains, its reference stance. "" is the built-in LAURON;
any other value is a robot file (`.urdf` or robot `.toml`) read by
`behgraph.robot.description.load_robot`, the one entry point for robot files.
"""

from __future__ import annotations

from functools import cache

from behgraph.robot.description import default_robot, load_robot
from behgraph.robot.kinematics import HexapodKinematics


@cache
def kinematics(robot: str = "") -> HexapodKinematics:
    """Kinematics of the built-in robot (""), or of a `.urdf` / robot `.toml` file's robot."""
    return HexapodKinematics(load_robot(robot) if robot else default_robot())


@cache
def gait_scale(robot: str = "") -> float:
    """The factor the graphs' gait lengths (LAURON III's) are multiplied by for this robot:
    `RobotDescription.gait_scale`, exactly 1.0 for LAURON III (docs/controller.md, "Other
    robots")."""
    return kinematics(robot).description.gait_scale
