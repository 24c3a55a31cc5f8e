"""The robot's physical description: every parameter of the simulated LAURON III in one place.

The DART model (behgraph.sim), the leg kinematics (behgraph.robot.kinematics) and the controller
all read their numbers from one `RobotConfig`. Defaults are the placeholder LAURON III figures of
the project notes (exact figures are not public): trunk 0.50 x 0.20 x 0.10 m, 9 kg; six legs of
1.5 kg (coxa 0.06 m, femur 0.15 m, tibia 0.16 m); 18 kg in total.

Units: metres, kilograms, seconds, radians unless a field name says `_deg`. Angles that people
edit by hand (joint limits, dead band) are in degrees; the kinematics converts once.

A TOML file overrides any subset of the fields, by section:

    [actuators]
    force_limit = [12.0, 20.0, 20.0]
    gain_spread = 0.5
    seed = 7

    [stance]
    height = 0.18

Load it with `RobotConfig.from_toml(path)`; bad keys or values raise `RobotConfigError`, whose
message names the file and the offending field. Every number must be finite (NaN and ±inf are
refused), masses, lengths and gains positive; the file is read as the file-access policy reads
imports (a regular file, at most MAX_ROBOT_FILE_BYTES, never blocking) and must be UTF-8.
A file may start from a named preset (`preset = "uneven"`, see `PRESETS`) and override fields
of it.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, Self

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from behgraph.compiler.file_access import Refused, read_regular

Triple = tuple[float, float, float]
Limits = tuple[float, float]

LEG_NAMES: tuple[str, ...] = ("L1", "L2", "L3", "R1", "R2", "R3")
JOINT_NAMES: tuple[str, ...] = ("alpha", "beta", "gamma")
MAX_ROBOT_FILE_BYTES = 1024 * 1024
LEG_COUNT = 6
JOINTS_PER_LEG = 3


class _Section(BaseModel):
    # NaN and ±inf are refused in every float (DART would only warn and simulate garbage).
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class TrunkConfig(_Section):
    """The trunk: a box centred on the trunk frame's origin, COM at the centre."""

    length: float = Field(0.50, gt=0, description="extent along x (m)")
    width: float = Field(0.20, gt=0, description="extent along y (m)")
    height: float = Field(0.10, gt=0, description="extent along z (m)")
    mass: float = Field(9.0, gt=0, description="kg")


class LegConfig(_Section):
    """One leg (all six are equal). Segment COMs sit at the middle of each segment."""

    coxa_length: float = Field(0.06, gt=0, description="alpha axis to beta axis (m)")
    femur_length: float = Field(0.15, gt=0, description="beta axis to gamma axis (m)")
    tibia_length: float = Field(0.16, gt=0, description="gamma axis to the foot centre (m)")
    segment_radius: float = Field(0.02, gt=0, description="radius of the segment capsules (m)")
    foot_radius: float = Field(0.025, gt=0, description="radius of the foot sphere (m)")
    coxa_mass: float = Field(0.4, gt=0, description="kg")
    femur_mass: float = Field(0.6, gt=0, description="kg")
    tibia_mass: float = Field(0.5, gt=0, description="kg, foot included")

    @property
    def mass(self) -> float:
        return self.coxa_mass + self.femur_mass + self.tibia_mass


class MountConfig(_Section):
    """Where the legs attach (alpha axes), in the trunk frame: x per leg pair, ±y, z."""

    x: Triple = Field((0.20, 0.0, -0.20), description="front, middle, hind pair (m)")
    y: float = Field(0.10, gt=0, description="lateral offset, +y left, -y right (m)")
    z: float = Field(0.0, description="height above the trunk centre (m)")


class JointLimitConfig(_Section):
    """Joint ranges in degrees (see docs/robot.md for the zero pose and signs)."""

    alpha_deg: Limits = (-40.0, 40.0)
    beta_deg: Limits = (-60.0, 90.0)
    gamma_deg: Limits = (-90.0, 60.0)

    @model_validator(mode="after")
    def _ordered(self) -> Self:
        for name in ("alpha_deg", "beta_deg", "gamma_deg"):
            low, high = getattr(self, name)
            if not low < high:
                raise ValueError(f"{name}: lower limit {low} must be below upper limit {high}")
        return self

    def radians(self) -> tuple[Limits, Limits, Limits]:
        """(alpha, beta, gamma) limits in radians."""
        alpha, beta, gamma = (
            (math.radians(lo), math.radians(hi))
            for lo, hi in (self.alpha_deg, self.beta_deg, self.gamma_deg)
        )
        return alpha, beta, gamma


class ActuatorConfig(_Section):
    """Position servos: joint velocity command k·(q* − q) + q̇*, torque and speed limited.

    Real motors differ: each joint's gain and force limit are scaled by a seeded factor drawn
    uniformly from [1 − spread, 1 + spread]. A dead band makes the servo ignore position errors
    smaller than `dead_band_deg` (the "gets stuck" effect of the paper's section 4).
    """

    gain: float = Field(20.0, gt=0, description="servo gain k (1/s)")
    force_limit: Triple = Field(
        (20.0, 20.0, 20.0), description="torque limit per joint kind alpha, beta, gamma (N*m)"
    )
    velocity_limit: float = Field(4.0, gt=0, description="joint speed limit (rad/s)")
    velocity_feedforward: bool = Field(
        True, description="add q̇* estimated from successive targets to the servo command"
    )
    gain_spread: float = Field(0.0, ge=0, lt=1, description="relative spread of the gains")
    strength_spread: float = Field(0.0, ge=0, lt=1, description="relative spread of force limits")
    dead_band_deg: float = Field(0.0, ge=0, description="position errors below this are ignored")
    joint_damping: float = Field(0.0, ge=0, description="viscous joint damping (N*m*s/rad)")
    seed: int = Field(0, ge=0, description="seed of the per-joint spread")

    @model_validator(mode="after")
    def _positive_limits(self) -> Self:
        if min(self.force_limit) <= 0:
            raise ValueError(f"force_limit must be positive, got {self.force_limit}")
        return self


class ContactConfig(_Section):
    friction: float = Field(1.0, gt=0, description="Coulomb friction coefficient")
    restitution: float = Field(0.0, ge=0, le=1)
    leg_collisions: bool = Field(
        True,
        description="femur and tibia capsules collide (a swinging leg can hit an obstacle); "
        "off: only the feet and the trunk do, ~10 % less physics time",
    )


class SensorConfig(_Section):
    """Sensor parameters. Noise is Gaussian, seeded by `noise_seed`; 0 disables it (the default:
    noise-free sensors). The `realistic` preset sets datasheet figures (docs/robot.md)."""

    contact_threshold: float = Field(2.0, ge=0, description="foot force z for ground contact (N)")
    joint_angle_noise: float = Field(0.0, ge=0, description="std dev (rad)")
    joint_angle_resolution: float = Field(
        0.0, ge=0, description="encoder quantisation step (rad); 0: continuous"
    )
    joint_torque_noise: float = Field(0.0, ge=0, description="std dev (N*m)")
    foot_force_noise: float = Field(0.0, ge=0, description="std dev per axis (N)")
    inclination_noise: float = Field(0.0, ge=0, description="std dev (rad)")
    ir_noise: float = Field(0.0, ge=0, description="std dev (m)")
    yaw_rate_noise: float = Field(0.0, ge=0, description="gyro std dev (rad/s)")
    heading_drift: float = Field(0.0, description="integrated gyro bias (rad/s)")
    heading_walk: float = Field(0.0, ge=0, description="heading angle random walk (rad/sqrt(s))")
    noise_seed: int = Field(0, ge=0, description="seed of the sensor noise")
    ir_forward_origin: Triple = Field((0.25, 0.0, 0.0), description="trunk frame (m)")
    ir_forward_range: float = Field(1.0, gt=0, description="max range, forward along +x (m)")
    ir_down_origin: Triple = Field((0.25, 0.0, -0.05), description="trunk frame (m)")
    ir_down_range: float = Field(0.5, gt=0, description="max range, down along -z (m)")


class StanceConfig(_Section):
    """The reference (neutral) stance the robot stands in and the balance level aims for.

    `height` is the trunk origin's height above flat ground (foot sphere bottoms touch z = 0);
    `width` the lateral distance of each foot centre from the trunk's x axis; `x_offset` shifts the
    front, middle and hind feet forward from their mount's x.
    """

    height: float = Field(0.20, gt=0, description="m")
    width: float = Field(0.243, gt=0, description="m")
    x_offset: Triple = Field((0.0, 0.0, 0.0), description="front, middle, hind (m)")


class RobotConfig(_Section):
    """Every physical parameter of the simulated hexapod."""

    trunk: TrunkConfig = TrunkConfig()
    leg: LegConfig = LegConfig()
    mount: MountConfig = MountConfig()
    limits: JointLimitConfig = JointLimitConfig()
    actuators: ActuatorConfig = ActuatorConfig()
    contact: ContactConfig = ContactConfig()
    sensors: SensorConfig = SensorConfig()
    stance: StanceConfig = StanceConfig()

    @property
    def total_mass(self) -> float:
        return self.trunk.mass + LEG_COUNT * self.leg.mass

    @model_validator(mode="after")
    def _stance_reachable(self) -> Self:
        from behgraph.robot.kinematics import HexapodKinematics, UnreachableError

        try:
            HexapodKinematics(self).reference_joint_angles()
        except UnreachableError as error:
            raise ValueError(f"the reference stance is not reachable: {error}") from None
        return self

    def with_overrides(self, overrides: dict[str, Any]) -> RobotConfig:
        """A copy with the nested `overrides` ({"actuators": {"gain": 10}}) applied."""
        merged = _deep_merge(self.model_dump(), overrides)
        return RobotConfig.model_validate(merged)

    @classmethod
    def from_toml(cls, path: str | Path, base: RobotConfig | None = None) -> RobotConfig:
        """Load overrides from a TOML file on top of `base` (default: the LAURON placeholders)."""
        path = Path(path)
        overrides = read_robot_toml(path)
        name = overrides.pop("preset", None)
        if name is not None:
            if not isinstance(name, str) or name not in PRESETS:
                known = ", ".join(PRESETS)
                raise RobotConfigError(f"{path}: preset: unknown preset {name!r}; choose {known}")
            base = preset(name)
        try:
            return (base or cls()).with_overrides(overrides)
        except ValidationError as error:
            raise RobotConfigError(_describe(path, error)) from None


_UNEVEN = {"gain": 10.0, "gain_spread": 0.5, "velocity_feedforward": False}

# Sensor noise of real parts (docs/robot.md, "Sensor noise"). Standard deviations at the 100 Hz
# sensor rate; each figure names the datasheet it is taken from.
_REALISTIC_SENSORS = {
    # AS5045 12-bit magnetic rotary encoder: 4096 steps/turn (0.0879 deg), transition noise
    # 0.06 deg rms (datasheet maximum).
    "joint_angle_resolution": math.tau / 4096,
    "joint_angle_noise": math.radians(0.06),
    # Motor-current torque sensing through an ACS712-05B (185 mV/A, 21 mV peak-to-peak noise at
    # 80 kHz bandwidth, ~0.03 A rms after filtering) and a ~1 N*m/A joint: 0.03 N*m.
    "joint_torque_noise": 0.03,
    # A foot force sensor at 1 % of a 50 N range per axis (strain-gauge 3-axis load cells and
    # FSR 402 single-part repeatability of +/-2 % are of this order): 0.5 N.
    "foot_force_noise": 0.5,
    # ADXL335 accelerometer as inclinometer: 150 ug/sqrt(Hz) on x and y, at a 50 Hz bandwidth
    # (x1.6 for a one-pole filter) = 1.3 mg rms = 1.3e-3 rad.
    "inclination_noise": 1.3e-3,
    # Sharp GP2Y0A21YK0F IR ranger (10-80 cm): readings of one part spread by a few mm at
    # 20-30 cm; 5 mm std.
    "ir_noise": 0.005,
    # ADXRS450 gyro: rate noise density 0.015 deg/s/sqrt(Hz) at 50 Hz (x1.6): 0.13 deg/s rms;
    # in-run bias stability 25 deg/h (the drift of the integrated heading); angle random walk
    # 2 deg/sqrt(h).
    "yaw_rate_noise": math.radians(0.015 * math.sqrt(80.0)),
    "heading_drift": math.radians(25.0 / 3600.0),
    "heading_walk": math.radians(2.0 / 60.0),
}

# Actuator settings of the experiments (docs/controller.md, "What the prototype taught"):
# overrides of the defaults.
PRESETS: dict[str, dict[str, Any]] = {
    "default": {},
    "strong": {"actuators": {"force_limit": (40.0, 40.0, 40.0), "gain": 30.0}},
    "weak": {"actuators": {"force_limit": (8.0, 8.0, 8.0), "gain": 10.0}},
    # Unevenly lagging joints: the paper's section 4 rotation effect appears only with these.
    "uneven": {"actuators": _UNEVEN},
    # The same with a small servo dead band (`beh experiment rotation --actuators ...`).
    "uneven_dead_band": {"actuators": {**_UNEVEN, "dead_band_deg": 0.5}},
    # A dead band in the low-level servo: the paper's "gets stuck" problem.
    "stuck": {"actuators": {"gain": 10.0, "dead_band_deg": 0.75, "velocity_feedforward": False}},
    # Default actuators, sensors with the noise of real parts (_REALISTIC_SENSORS above).
    "realistic": {"sensors": _REALISTIC_SENSORS},
}


def read_robot_toml(path: Path) -> dict[str, Any]:
    """A robot TOML file's table: a regular file only, read without blocking and bounded
    (compiler/file_access.py), UTF-8, valid TOML; else RobotConfigError naming the file."""
    try:
        data = read_regular(str(path), MAX_ROBOT_FILE_BYTES)
    except OSError as error:
        raise RobotConfigError(f"{path}: cannot read: {error.strerror}") from None
    except Refused as error:
        raise RobotConfigError(f"{path}: cannot read: {error}") from None
    try:
        text = data.decode("utf-8")
        return tomllib.loads(text)
    except UnicodeDecodeError as error:
        raise RobotConfigError(
            f"{path}: not UTF-8 text (byte {error.start}); a robot file is UTF-8 TOML"
        ) from None
    except tomllib.TOMLDecodeError as error:
        raise RobotConfigError(f"{path}: invalid TOML: {error}{_xml_hint(text)}") from None


def _xml_hint(text: str) -> str:
    """For an XML file given where TOML is read: the file is XML, what to do about it."""
    if not text.lstrip().startswith("<"):
        return ""
    if "xmlns:xacro" in text or "<xacro:" in text:
        return "; this is a xacro file: expand it first (`xacro FILE > robot.urdf`)"
    return "; this looks like XML: a URDF file is read by its .urdf name"


def preset(name: str) -> RobotConfig:
    """A named preset (`PRESETS`); ValueError naming the known ones if unknown."""
    if name not in PRESETS:
        raise ValueError(f"unknown robot preset {name!r}; choose one of {', '.join(PRESETS)}")
    return RobotConfig().with_overrides(PRESETS[name])


class RobotConfigError(ValueError):
    """A robot configuration file that cannot be used; the message names file and field."""


def _deep_merge(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    merged = dict(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def _describe(path: Path, error: ValidationError) -> str:
    lines = [f"{path}: invalid robot configuration"]
    for item in error.errors():
        field = ".".join(str(part) for part in item["loc"]) or "(top level)"
        lines.append(f"  {field}: {item['msg']}")
    return "\n".join(lines)
