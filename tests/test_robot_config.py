"""The robot configuration: defaults, validation and TOML overrides."""

from __future__ import annotations

import math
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


@pytest.mark.parametrize(
    ("toml", "field"),
    [
        ("[actuators]\nforce_limit = [nan, 20.0, 20.0]\n", "actuators.force_limit.0"),
        ("[actuators]\ngain = inf\n", "actuators.gain"),
        ("[trunk]\nmass = inf\n", "trunk.mass"),
        ("[leg]\nfemur_length = nan\n", "leg.femur_length"),
        ("[limits]\nbeta_deg = [-inf, 90.0]\n", "limits.beta_deg.0"),
        ("[mount]\nz = nan\n", "mount.z"),
        ("[trunk]\nmass = -9.0\n", "trunk.mass"),
        ("[leg]\ntibia_length = 0.0\n", "leg.tibia_length"),
        # numpy's generators take no negative seed: the run failed, naming neither file nor field
        ("[sensors]\nnoise_seed = -1\n", "sensors.noise_seed"),
        ("[actuators]\nseed = -5\n", "actuators.seed"),
    ],
)
def test_non_finite_and_unphysical_values_are_refused(
    tmp_path: Path, toml: str, field: str
) -> None:
    """NaN force limits, infinite masses or gains passed and were simulated (DART warned)."""
    path = tmp_path / "robot.toml"
    path.write_text(toml)
    with pytest.raises(RobotConfigError) as caught:
        RobotConfig.from_toml(path)
    message = str(caught.value)
    assert message.startswith(str(path)) and f"  {field}:" in message


def test_a_robot_file_that_is_not_utf8_is_a_config_error(tmp_path: Path) -> None:
    """It was a UnicodeDecodeError traceback."""
    path = tmp_path / "robot.toml"
    path.write_bytes(b"[trunk]\nmass = 9.0  # \xff\xfe\n")
    with pytest.raises(RobotConfigError, match=r"not UTF-8 text \(byte 22\)"):
        RobotConfig.from_toml(path)


def test_a_bad_robot_file_fails_beh_run_the_same_way_every_time_before_compiling(
    tmp_path: Path,
) -> None:
    """Ten identical runs with a NaN `mount.z` gave different exit codes; the NaN was reported
    only after compiling. Now: exit 2, the field named, the graph (broken here) never compiled."""
    from click.testing import CliRunner

    from behgraph.cli import main

    robot = tmp_path / "robot.toml"
    robot.write_text("[mount]\nz = nan\n")
    graph = tmp_path / "broken.beh"
    graph.write_text("this is not a graph\n")
    outcomes = set()
    for _ in range(10):
        result = CliRunner().invoke(main, ["run", str(graph), "--robot", str(robot)])
        assert "Traceback" not in result.output and "mount.z" in result.output
        assert "E00" not in result.output  # refused before the graph was read
        outcomes.add(result.exit_code)
    assert outcomes == {2}
    robot.write_bytes(b"\xff\n")
    result = CliRunner().invoke(main, ["run", str(graph), "--robot", str(robot)])
    assert result.exit_code == 2 and "not UTF-8" in result.output


def test_realistic_preset_turns_sensor_noise_on_and_a_toml_can_start_from_it(tmp_path) -> None:
    from behgraph.robot.config import RobotConfig, preset

    clean, realistic = RobotConfig().sensors, preset("realistic").sensors
    assert clean.foot_force_noise == clean.joint_angle_noise == clean.heading_drift == 0.0
    assert realistic.joint_angle_resolution == pytest.approx(math.tau / 4096)
    assert realistic.foot_force_noise > 0 and realistic.yaw_rate_noise > 0
    path = tmp_path / "noisy.toml"
    path.write_text('preset = "realistic"\n[sensors]\nnoise_seed = 3\n')
    loaded = RobotConfig.from_toml(path).sensors
    assert loaded.noise_seed == 3 and loaded.inclination_noise == realistic.inclination_noise
