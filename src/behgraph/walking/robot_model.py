"""The robot geometry the controller's behaviours share (one kinematics object per config)."""

from __future__ import annotations

from functools import cache

from behgraph.robot.config import RobotConfig
from behgraph.robot.kinematics import HexapodKinematics


@cache
def kinematics(config_path: str = "") -> HexapodKinematics:
    """Kinematics of the default robot, or of the robot a TOML override file describes."""
    config = RobotConfig.from_toml(config_path) if config_path else RobotConfig()
    return HexapodKinematics(config)
