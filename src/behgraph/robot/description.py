"""A robot description from a file: the one entry point `load_robot(path)`.

    from behgraph.robot.description import load_robot
    robot = load_robot("robots/lauron/lauron.toml")   # or a .urdf file, or today's robot TOML
    robot.legs[0]            # LegChain of L1 (joints from the trunk outwards, foot)
    robot.reference_feet     # (6, 3) trunk frame
    robot.config             # RobotConfig: actuators, contact, sensors (and LAURON's figures)

Three kinds of file:

- a robot TOML without `urdf` (a preset plus overrides of the LAURON figures, sensors,
  actuators): the built-in LAURON placeholder, exactly as `RobotConfig.from_toml` reads it;
- a `.urdf` file: its six legs found, ordered and read (`behgraph.robot.urdf_robot`), the
  stance derived from the leg geometry, actuators from the joints' effort and velocity limits;
- a robot TOML with `urdf = "file.urdf"` (relative to the TOML), which may add what the model
  does not say: `package_paths`, `mesh_collision`, `[feet]` (foot links, a foot radius), and
  the override sections `[actuators]`, `[contact]`, `[sensors]`, `[stance]` (and `preset`).

Every problem is a `RobotDescriptionError` (a `RobotConfigError`, a ValueError) with one message
that names the file and what is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from behgraph.robot.config import (
    LEG_COUNT,
    LEG_NAMES,
    PRESETS,
    RobotConfig,
    RobotConfigError,
    _deep_merge,
    _describe,
    read_robot_toml,
)
from behgraph.robot.lauron import lauron_chains, leg_pair, rectangular_feet
from behgraph.robot.leg_chain import LegChain, NumericLeg, PlanarLeg, leg_solver

FloatArray = NDArray[np.float64]

# The derived stance: each foot this fraction of the leg's reach from the beta axis, this far
# below the horizontal (LAURON's hand-set stance is 0.62 of its reach, 65 degrees down).
STANCE_REACH_FRACTION = 0.65
STANCE_ANGLE_DEG = 60.0

# The gait scale (`RobotDescription.gait_scale`): the stride room (how far each foot can travel
# along the trunk's x axis through its reference position, searched in steps of WORKSPACE_STEP up
# to WORKSPACE_LIMIT either way; the smallest of the six legs) relative to GAIT_ROOM_FRACTION of
# the built-in LAURON III's, at most 1, rounded to GAIT_SCALE_QUANTUM. A robot whose feet have
# at least that fraction of LAURON's room keeps LAURON's gait lengths (Arachne has 0.76 and
# walks tripod at LAURON's stride); a smaller one's shrink with its room.
GAIT_ROOM_FRACTION = 0.75
WORKSPACE_STEP = 0.005
WORKSPACE_LIMIT = 0.4
GAIT_SCALE_QUANTUM = 0.01


class RobotDescriptionError(RobotConfigError):
    """A robot file that cannot be used; the message names the file and the problem."""


@dataclass(frozen=True)
class LegLinks:
    """Where a leg is in the URDF model (for the simulation, which loads the same file)."""

    segments: tuple[tuple[str, ...], ...]  # links moved by each joint (its child + welded ones)
    foot_link: str
    foot_point: FloatArray  # (3,) foot centre in the foot link's frame
    foot_shape: bool  # the foot link has a sphere collision there (else the simulation adds one)


@dataclass(frozen=True)
class UrdfSource:
    """What the simulation needs to build the physics model from the URDF file."""

    path: Path
    packages: dict[str, Path]
    base_links: tuple[str, ...]
    legs: tuple[LegLinks, ...]  # in leg order L1 L2 L3 R1 R2 R3
    mesh_collision: str  # "box", "sphere" or "mesh"


@dataclass(frozen=True)
class RobotDescription:
    """A hexapod: six leg chains (L1 L2 L3 R1 R2 R3), its reference stance, its settings."""

    name: str
    config: RobotConfig
    legs: tuple[LegChain, ...]
    reference_feet: FloatArray  # (6, 3) trunk frame, foot centres
    stance_height: float  # trunk origin above flat ground in the reference stance (m)
    urdf: UrdfSource | None = None  # None: the built-in LAURON model from `config`
    source: Path | None = None
    trunk_size: tuple[float, float, float] = field(default=(0.5, 0.2, 0.1))

    @property
    def foot_radius(self) -> float:
        return max(leg.foot_radius for leg in self.legs)

    @property
    def effort_limits(self) -> FloatArray:
        """(6, 3) servo torque limits (N*m)."""
        return np.array([leg.effort for leg in self.legs])

    @property
    def velocity_limits(self) -> FloatArray:
        """(6, 3) servo speed limits (rad/s)."""
        return np.array([leg.velocity for leg in self.legs])

    @property
    def body_length(self) -> float:
        return self.trunk_size[0]

    @property
    def stride_room(self) -> float:
        """The shortest x travel (m) any foot has through its reference position within the
        joint limits, at the reference height (`foot_stride_room`)."""
        return min(
            foot_stride_room(leg, foot)
            for leg, foot in zip(self.legs, self.reference_feet, strict=True)
        )

    @property
    def gait_scale(self) -> float:
        """The factor the walk controller's gait lengths (stride, min step, lift margin; given
        for LAURON III in the graphs) are multiplied by for this robot: `stride_room` relative
        to GAIT_ROOM_FRACTION of the built-in LAURON's, at most 1, rounded to
        GAIT_SCALE_QUANTUM. Exactly 1.0 for LAURON III (built in or from robots/lauron) and
        for any robot with that much room."""
        return gait_scale(self.stride_room)


def foot_stride_room(chain: LegChain, foot: FloatArray) -> float:
    """How far (m) the foot can move along x, forward plus back, from `foot` at its height
    while the leg's solver reaches it (searched in WORKSPACE_STEP steps)."""
    solver = leg_solver(chain)
    room = 0.0
    for direction in (1.0, -1.0):
        steps = 0
        while (steps + 1) * WORKSPACE_STEP <= WORKSPACE_LIMIT:
            point = foot + np.array((direction * (steps + 1) * WORKSPACE_STEP, 0.0, 0.0))
            if solver.solve(point)[1] is not None:
                break
            steps += 1
        room += steps * WORKSPACE_STEP
    return room


@cache
def lauron_stride_room() -> float:
    return default_robot().stride_room


def gait_scale(stride_room: float) -> float:
    """`stride_room` relative to GAIT_ROOM_FRACTION of LAURON III's, at most 1.0, rounded to
    GAIT_SCALE_QUANTUM."""
    room = stride_room / (GAIT_ROOM_FRACTION * lauron_stride_room())
    steps = round(room / GAIT_SCALE_QUANTUM)
    return round(steps * GAIT_SCALE_QUANTUM, 6) if steps < round(1.0 / GAIT_SCALE_QUANTUM) else 1.0


def describe_config(config: RobotConfig, source: Path | None = None) -> RobotDescription:
    """The built-in LAURON placeholder with the figures of `config`."""
    legs = lauron_chains(config)
    stance = config.stance
    yaw_origins = np.array([leg.origins[0][:3, 3] for leg in legs])
    feet = rectangular_feet(
        yaw_origins, stance.height, stance.width, stance.x_offset, config.leg.foot_radius
    )
    trunk = config.trunk
    return RobotDescription(
        name="lauron",
        config=config,
        legs=legs,
        reference_feet=feet,
        stance_height=stance.height,
        source=source,
        trunk_size=(trunk.length, trunk.width, trunk.height),
    )


def default_robot() -> RobotDescription:
    return describe_config(RobotConfig())


def load_robot(path: str | Path, package_paths: tuple[str | Path, ...] = ()) -> RobotDescription:
    """The robot a `.urdf` file or a robot `.toml` describes (see the module docstring).

    `package_paths`: extra directories searched for `package://` meshes (after the TOML's).
    """
    path = Path(path)
    extra = tuple(Path(p) for p in package_paths)
    if path.suffix.lower() == ".urdf":
        return _urdf_robot(path, {}, extra, source=path)
    try:
        table = read_robot_toml(path)
    except RobotConfigError as error:
        raise RobotDescriptionError(str(error)) from None
    if "urdf" not in table:
        try:
            return describe_config(RobotConfig.from_toml(path), source=path)
        except RobotConfigError as error:
            raise RobotDescriptionError(str(error)) from None
    urdf = table.pop("urdf")
    if not isinstance(urdf, str):
        raise RobotDescriptionError(f"{path}: urdf: expected a file name (a string)")
    return _urdf_robot(path.parent / urdf, table, extra, source=path)


# ------------------------------------------------------------------ URDF robots


class _Feet(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    links: tuple[str, ...] | None = Field(None, description="the six foot links, any order")
    radius: float | None = Field(None, gt=0, description="sphere for feet without one (m)")


class _Stance(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    height: float | None = Field(None, gt=0, description="trunk origin above the ground (m)")
    spread: float | None = Field(
        None, gt=0, description="foot from its alpha axis along the leg's neutral direction (m)"
    )
    width: float | None = Field(None, gt=0, description="feet at y = ±width (LAURON's rule) (m)")
    x_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


class _UrdfToml(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)
    preset: str | None = None
    package_paths: tuple[str, ...] = ()
    mesh_collision: str = Field("box", pattern="^(box|sphere|mesh)$")
    feet: _Feet = _Feet()
    stance: _Stance = _Stance()
    actuators: dict[str, Any] = {}
    contact: dict[str, Any] = {}
    sensors: dict[str, Any] = {}


GEOMETRY_SECTIONS = ("trunk", "leg", "mount", "limits")


def _urdf_robot(
    urdf_path: Path, table: dict[str, Any], extra: tuple[Path, ...], source: Path
) -> RobotDescription:
    from behgraph.robot.urdf import UrdfError, read_urdf
    from behgraph.robot.urdf_robot import find_legs

    for section in GEOMETRY_SECTIONS:
        if section in table:
            raise RobotDescriptionError(
                f"{source}: [{section}]: a URDF robot's geometry comes from {urdf_path.name}; "
                "remove this section (it describes the built-in LAURON)"
            )
    try:
        options = _UrdfToml.model_validate(table)
    except ValidationError as error:
        raise RobotDescriptionError(_describe(source, error)) from None
    if options.preset is not None and options.preset not in PRESETS:
        known = ", ".join(PRESETS)
        raise RobotDescriptionError(f"{source}: preset: unknown preset {options.preset!r}; {known}")
    search = tuple(source.parent / p for p in options.package_paths) + extra
    try:
        model = read_urdf(urdf_path, search)
        found = find_legs(model, options.feet.links, options.feet.radius)
    except UrdfError as error:
        raise RobotDescriptionError(str(error)) from None
    config = _settings(options, found.foot_radius, found.trunk_size, found.trunk_mass, source)
    chains = _with_actuator_overrides(found.chains, options.actuators, config, source)
    height, feet = _stance(chains, options.stance, source)
    description = RobotDescription(
        name=model.name,
        config=config,
        legs=chains,
        reference_feet=feet,
        stance_height=height,
        urdf=UrdfSource(
            path=urdf_path,
            packages=found.packages,
            base_links=found.base_links,
            legs=found.links,
            mesh_collision=options.mesh_collision,
        ),
        source=source,
        trunk_size=found.trunk_size,
    )
    _check_stance(description, source)
    return description


def _with_actuator_overrides(
    chains: tuple[LegChain, ...], actuators: dict[str, Any], config: RobotConfig, source: Path
) -> tuple[LegChain, ...]:
    """The URDF's effort and velocity limits, replaced by the TOML's where it gives them (the
    values `config` validated)."""
    import dataclasses

    force = config.actuators.force_limit if "force_limit" in actuators else None
    speed = config.actuators.velocity_limit if "velocity_limit" in actuators else None
    missing = [
        f"{leg.name} {name}"
        for leg in chains
        for name, effort, velocity in zip(leg.joint_names, leg.effort, leg.velocity, strict=True)
        if (force is None and not (math.isfinite(effort) and effort > 0))
        or (speed is None and not (math.isfinite(velocity) and velocity > 0))
    ]
    if missing:
        raise RobotDescriptionError(
            f"{source}: joints without a positive effort or velocity limit in the URDF: "
            f"{', '.join(missing[:4])}{' ...' if len(missing) > 4 else ''}; give them in the "
            "URDF's <limit effort=.. velocity=..> or as [actuators] force_limit / velocity_limit"
        )
    updated = []
    for leg in chains:
        effort = leg.effort if force is None else np.array(force, dtype=float)
        velocity = leg.velocity if speed is None else np.full(3, float(speed))
        updated.append(dataclasses.replace(leg, effort=effort, velocity=velocity))
    return tuple(updated)


def _settings(
    options: _UrdfToml,
    foot_radius: float,
    trunk_size: tuple[float, float, float],
    trunk_mass: float,
    source: Path,
) -> RobotConfig:
    """A RobotConfig holding the TOML's actuator, contact and sensor settings.

    Its trunk box and foot radius are the URDF robot's (for drawings and ground clearance); its
    leg, mount, limits and stance sections are unused (the chains and the stance rule).
    """
    length, width, height = trunk_size
    sensors = {
        "ir_forward_origin": (length / 2, 0.0, 0.0),
        "ir_down_origin": (length / 2, 0.0, -height / 2),
    }
    overrides: dict[str, Any] = {
        "trunk": {"length": length, "width": width, "height": height, "mass": trunk_mass},
        "leg": {"foot_radius": foot_radius},
        "sensors": sensors,
    }
    if options.preset is not None:
        overrides = _deep_merge(overrides, PRESETS[options.preset])
    overrides = _deep_merge(
        overrides,
        {"actuators": options.actuators, "contact": options.contact, "sensors": options.sensors},
    )
    try:
        return RobotConfig().with_overrides(overrides)
    except ValidationError as error:
        raise RobotDescriptionError(_describe(source, error)) from None


def _leg_plane(solver: PlanarLeg | NumericLeg) -> tuple[float, float, float, float]:
    """(beta axis out from the alpha axis, beta axis height, reach, sideways offset of the foot)."""
    if isinstance(solver, PlanarLeg):
        reach = solver.femur + solver.tibia
        return solver.u1, float(solver.o0[2]) + solver.z1, reach, solver.wp
    points = solver.joint_points(np.zeros(solver.chain.joint_count))
    heading = np.array((math.cos(solver.neutral_heading), math.sin(solver.neutral_heading)))
    reach = float(np.linalg.norm(np.diff(points[1:], axis=0), axis=1).sum())
    return float((points[1, :2] - points[0, :2]) @ heading), float(points[1, 2]), reach, 0.0


def _stance(
    chains: tuple[LegChain, ...], stance: _Stance, source: Path
) -> tuple[float, FloatArray]:
    """Trunk height and the six feet of the reference stance: derived, then overridden.

    Derived: each foot STANCE_REACH_FRACTION of its leg's reach from the beta axis,
    STANCE_ANGLE_DEG below it, along the leg's neutral direction; the height the mean of the
    legs'. `height`, `spread` (or LAURON's `width`) and `x_offset` override it.
    """
    solvers = [leg_solver(chain) for chain in chains]
    planes = [_leg_plane(solver) for solver in solvers]  # type: ignore[arg-type]
    radius = max(chain.foot_radius for chain in chains)
    yaw_origins = np.array([s.yaw_origin for s in solvers])
    angle = math.radians(STANCE_ANGLE_DEG)
    if stance.height is not None:
        foot_z = radius - stance.height
    else:
        drops = [z1 - STANCE_REACH_FRACTION * reach * math.sin(angle) for _, z1, reach, _ in planes]
        foot_z = float(np.mean(drops))
    height = radius - foot_z
    if stance.width is not None:
        return height, rectangular_feet(yaw_origins, height, stance.width, stance.x_offset, radius)
    feet = np.empty((LEG_COUNT, 3))
    for leg, (solver, (u1, z1, reach, sideways)) in enumerate(zip(solvers, planes, strict=True)):
        spread = stance.spread
        if spread is None:
            distance, down = STANCE_REACH_FRACTION * reach, z1 - foot_z
            spread = u1 + math.sqrt(max(distance * distance - down * down, 0.0))
        c, s = math.cos(solver.neutral_heading), math.sin(solver.neutral_heading)
        feet[leg] = (
            yaw_origins[leg, 0] + spread * c - sideways * s + stance.x_offset[leg_pair(leg)],
            yaw_origins[leg, 1] + spread * s + sideways * c,
            foot_z,
        )
    return height, feet


def _check_stance(description: RobotDescription, source: Path) -> None:
    for leg, (chain, foot) in enumerate(
        zip(description.legs, description.reference_feet, strict=True)
    ):
        _, reason = leg_solver(chain).solve(foot)
        if reason is not None:
            p = ", ".join(f"{c:.4f}" for c in foot)
            raise RobotDescriptionError(
                f"{source}: the reference stance is not reachable: leg {LEG_NAMES[leg]}: "
                f"foot ({p}) m: {reason}; set [stance] height / spread in the robot TOML"
            )
