"""The robot configuration: defaults, validation and TOML overrides."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from behgraph.robot.config import (
    ActuatorConfig,
    JointLimitConfig,
    RobotConfig,
    RobotConfigError,
    preset,
)


def test_defaults_are_the_placeholder_lauron_figures() -> None:
    config = RobotConfig()
    assert config.total_mass == pytest.approx(18.0)
    assert config.leg.mass == pytest.approx(1.5)
    assert config.stance.height == pytest.approx(0.20)
    assert config.stance.width == pytest.approx(0.243)


def test_toml_overrides_only_the_given_fields(tmp_path: Path) -> None:
    path = tmp_path / "weak.toml"
    path.write_text("[actuators]\ngain = 10.0\nforce_limit = [8.0, 8.0, 8.0]\nseed = 3\n")
    config = RobotConfig.from_toml(path)
    assert config.actuators.gain == 10.0
    assert config.actuators.force_limit == (8.0, 8.0, 8.0)
    assert config.actuators.seed == 3
    assert config.actuators.velocity_limit == RobotConfig().actuators.velocity_limit
    assert config.trunk == RobotConfig().trunk


def test_unknown_key_names_file_and_field(tmp_path: Path) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[actuators]\ngian = 10.0\n")
    with pytest.raises(RobotConfigError, match=r"bad\.toml.*\n.*actuators\.gian"):
        RobotConfig.from_toml(path)


def test_invalid_toml_syntax_is_a_config_error(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("[actuators\n")
    with pytest.raises(RobotConfigError, match="invalid TOML"):
        RobotConfig.from_toml(path)


def test_missing_file_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(RobotConfigError, match="cannot read"):
        RobotConfig.from_toml(tmp_path / "absent.toml")


def test_values_are_validated() -> None:
    with pytest.raises(ValidationError):
        ActuatorConfig(gain=-1.0)
    with pytest.raises(ValidationError):
        ActuatorConfig(force_limit=(10.0, 0.0, 10.0))
    with pytest.raises(ValidationError, match="lower limit"):
        JointLimitConfig(beta_deg=(30.0, -30.0))


def test_unreachable_reference_stance_is_rejected() -> None:
    with pytest.raises(ValidationError, match="reference stance is not reachable"):
        RobotConfig().with_overrides({"stance": {"height": 0.6}})


def test_with_overrides_merges_nested_sections() -> None:
    config = RobotConfig().with_overrides({"sensors": {"ir_noise": 0.01}})
    assert config.sensors.ir_noise == 0.01
    assert config.sensors.contact_threshold == 2.0


def test_presets_and_a_file_starting_from_one(tmp_path: Path) -> None:
    assert preset("weak").actuators.force_limit == (8.0, 8.0, 8.0)
    uneven = preset("uneven").actuators
    assert uneven.gain_spread == 0.5 and not uneven.velocity_feedforward
    assert preset("stuck").actuators.dead_band_deg > 0
    path = tmp_path / "mine.toml"
    path.write_text('preset = "uneven"\n[actuators]\nseed = 5\n')
    config = RobotConfig.from_toml(path)
    assert config.actuators.gain_spread == 0.5 and config.actuators.seed == 5
    with pytest.raises(ValueError, match="unknown robot preset 'lazy'"):
        preset("lazy")
    path.write_text('preset = "lazy"\n')
    with pytest.raises(RobotConfigError, match=r"mine\.toml: preset: unknown preset 'lazy'"):
        RobotConfig.from_toml(path)
