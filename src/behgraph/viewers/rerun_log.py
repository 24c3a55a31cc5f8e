"""A recorded run as a Rerun recording (rerun-sdk): the robot in 3D, every port, the arbiters.

    from behgraph.runtime.recording import load_recording
    from behgraph.viewers.rerun_log import save_rrd
    save_rrd(load_recording("out/recording.arrows"), "out/run.rrd")   # open with `rerun run.rrd`

Everything is on the `sim_time` timeline (a duration, s) and the `cycle` timeline (sequence).
The entity tree (docs/viewing.md):

- `world/terrain` (static Boxes3D): the terrain's boxes from the recording's header;
- `world/robot` (Transform3D per cycle): the trunk pose; under it, in the trunk frame,
  `world/robot/trunk` (static Boxes3D, the trunk) and `world/robot/legs` (LineStrips3D per
  cycle: per leg mount -> beta axis -> knee -> foot, through the robot's kinematics);
- `world/foot_forces` (Arrows3D per cycle): the ground's force on each foot touching it, from
  its contact point, `FORCE_SCALE_M_PER_N` metres per newton;
- `world/trunk_path/<first cycle>` (static LineStrips3D): where the trunk went, one strip per
  logged run of cycles (one for a whole recording, one per chunk when streaming live);
- `ports/<owner>/<port>` (Scalars): every port, one series per component (vec3: x, y, z; an
  array flattened), bools as 0/1, only in the cycles that had a message;
- `arbiters/<path>` (StateChange, shown by the state timeline view): the name of the input that
  won, logged when it changes ("none": no input won);
- `gait/<leg>` (Scalars): 1 in stance (the foot touches the ground), 0 in swing.

Ports are sent column-wise (`rr.send_columns`): a 10 s run (1,000 cycles x 375 ports) converts
and writes in 0.6 s (benchmarks/rerun_export.py, docs/viewing.md). `log_cycles` takes any
consecutive run of cycles, so the same code serves the export after a run and the live stream
during one (behgraph.viewers.rerun_live).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import rerun as rr
from pydantic import BaseModel, ValidationError

from behgraph.robot.config import LEG_COUNT, LEG_NAMES, RobotConfig, RobotConfigError
from behgraph.robot.description import RobotDescription, describe_config, load_robot
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.runtime.recording import Column, Header, Recording, winner_column

APPLICATION_ID = "behgraph"
TIMELINE = "sim_time"
CYCLE_TIMELINE = "cycle"
FORCE_SCALE_M_PER_N = 0.002  # arrow length per newton: LAURON's ~25 N stance force -> 5 cm
NO_WINNER = "none"
TERRAIN_COLOUR = (150, 140, 120)
TRUNK_COLOUR = (70, 110, 200)
LEG_COLOURS = ((220, 80, 60),) * 3 + ((60, 160, 90),) * 3  # left legs red, right legs green
FORCE_COLOUR = (240, 200, 40)
PATH_COLOUR = (90, 90, 90)

Columns = Mapping[str, Column]  # a run of consecutive cycles: "cycle", "t" and every column


def port_entity(path: str) -> str:
    """`lower.walk.step[0].target` -> `ports/lower/walk/step\\[0\\]/target`."""
    return "ports/" + "/".join(rr.escape_entity_path_part(part) for part in path.split("."))


def arbiter_entity(path: str) -> str:
    return "arbiters/" + "/".join(rr.escape_entity_path_part(part) for part in path.split("."))


def gait_entity(leg: int) -> str:
    return f"gait/{LEG_NAMES[leg]}"


class TerrainBox(BaseModel):
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    pitch: float = 0.0


class WorldDescription(BaseModel):
    """What the export reads of the header's `sources.world` (behgraph.sim.world_sampler)."""

    terrain_boxes: list[TerrainBox]
    robot: RobotConfig


class WorldDescriptionError(ValueError):
    """The recording's world description cannot be drawn; the message says what is wrong."""


def world_of(header: Header) -> WorldDescription:
    world = header.sources.get("world", {})
    try:
        return WorldDescription.model_validate(
            {
                "terrain_boxes": (world.get("terrain") or {}).get("boxes", []),
                "robot": world.get("robot") or {},
            }
        )
    except (ValidationError, AttributeError) as error:
        raise WorldDescriptionError(
            f"the recording's world description (header sources.world) is unreadable: "
            f"{str(error).splitlines()[0]}"
        ) from error


@functools.lru_cache(maxsize=4)
def _load_named_robot(path: str) -> RobotDescription | None:
    try:
        return load_robot(path)
    except RobotConfigError:
        return None


def robot_of(header: Header) -> RobotDescription:
    """The recorded robot: its description file if the run named one and it still loads, else
    the built-in LAURON with the recorded figures (the header's `sources.world.robot`)."""
    named = header.meta.get("robot")
    if isinstance(named, str) and Path(named).is_file():
        robot = _load_named_robot(named)
        if robot is not None:
            return robot
    return describe_config(world_of(header).robot)


def has_world(header: Header) -> bool:
    return any(c.path == "world/trunk_position" for c in header.columns)


def save_rrd(recording: Recording, path: str | Path) -> None:
    """Write the whole recording as one Rerun file (`.rrd`)."""
    stream = new_stream(recording.header_model)
    stream.save(str(path))
    log_static(stream, recording.header_model)
    columns = {name: recording.column(name) for name in recording.column_names()}
    log_cycles(stream, recording.header_model, columns)
    stream.flush()
    stream.disconnect()


def new_stream(header: Header) -> rr.RecordingStream:
    """A Rerun recording stream (no sink yet); its own recording id, so that two runs opened
    together stay apart; the stream's name is the run's graph, terrain and seed."""
    return rr.RecordingStream(APPLICATION_ID)


def recording_name(header: Header) -> str:
    meta = header.meta
    graph = Path(header.source).name if header.source else "run"
    terrain = meta.get("terrain", "?")
    return f"{graph} on {terrain} (seed {meta.get('seed', '?')})"


def log_static(stream: rr.RecordingStream, header: Header) -> None:
    """What does not change: the name, the coordinate frame, the terrain, the trunk's box."""
    stream.send_recording_name(recording_name(header))
    stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    if not has_world(header):
        return
    boxes = world_of(header).terrain_boxes
    if boxes:
        stream.log(
            "world/terrain",
            rr.Boxes3D(
                centers=[box.center for box in boxes],
                sizes=[box.size for box in boxes],
                quaternions=[_pitch_quaternion(box.pitch) for box in boxes],
                colors=TERRAIN_COLOUR,
                fill_mode="solid",
            ),
            static=True,
        )
    size = robot_of(header).trunk_size
    stream.log(
        "world/robot/trunk",
        rr.Boxes3D(sizes=[size], colors=TRUNK_COLOUR, fill_mode="solid"),
        static=True,
    )


def log_cycles(
    stream: rr.RecordingStream,
    header: Header,
    columns: Columns,
    winners: dict[str, int] | None = None,
) -> None:
    """Log a run of consecutive cycles: the world, every port, the arbiters, the gait.

    `winners` carries each arbiter's last winner (-1: none) from one call to the next, so that
    cycles logged in chunks log a state change only where the winner changed."""
    winners = {} if winners is None else winners
    t = columns["t"].values
    if len(t) == 0:
        return
    times = [
        rr.TimeColumn(TIMELINE, duration=t),
        rr.TimeColumn(CYCLE_TIMELINE, sequence=columns["cycle"].values),
    ]
    if has_world(header):
        _log_world(stream, header, columns, times)
    for port in header.ports:
        _log_port(stream, port.path, columns[port.path], columns["t"], columns["cycle"])
    for arbiter in header.arbiters:
        winners[arbiter.path] = _log_arbiter(
            stream, arbiter.path, arbiter.inputs, columns, winners.get(arbiter.path)
        )


def _log_world(
    stream: rr.RecordingStream, header: Header, columns: Columns, times: list[rr.TimeColumn]
) -> None:
    n = len(columns["t"].values)
    position = columns["world/trunk_position"].values
    quaternion = columns["world/trunk_orientation"].values
    stream.send_columns(
        "world/robot",
        indexes=times,
        columns=rr.Transform3D.columns(translation=position, quaternion=quaternion),
    )
    kinematics = HexapodKinematics(robot_of(header))
    joints = columns["world/joint_positions"].values
    points = np.array([kinematics.joint_points_all(q) for q in joints])  # (n, 6, 4, 3)
    stream.send_columns(
        "world/robot/legs",
        indexes=times,
        columns=rr.LineStrips3D.columns(
            strips=list(points.reshape(n * LEG_COUNT, -1, 3)),
            colors=np.tile(np.array(LEG_COLOURS, dtype=np.uint8), (n, 1)),
        ).partition([LEG_COUNT] * n),
    )
    _log_foot_forces(stream, columns, times)
    stream.log(
        f"world/trunk_path/{int(columns['cycle'].values[0])}",
        rr.LineStrips3D([position], colors=PATH_COLOUR),
        static=True,
    )
    in_contact = columns["world/foot_in_contact"].values
    for leg in range(LEG_COUNT):
        stream.send_columns(
            gait_entity(leg),
            indexes=times,
            columns=rr.Scalars.columns(scalars=in_contact[:, leg].astype(float)),
        )


def _log_foot_forces(
    stream: rr.RecordingStream, columns: Columns, times: list[rr.TimeColumn]
) -> None:
    """Per cycle one arrow per foot in contact, from its contact point (world frame)."""
    forces = columns["world/foot_force"].values
    points = columns["world/foot_contact_point"].values
    touching = columns["world/foot_in_contact"].values & np.isfinite(points).all(axis=2)
    origins = np.where(touching[..., None], points, 0.0)
    vectors = np.where(touching[..., None], forces * FORCE_SCALE_M_PER_N, 0.0)
    stream.send_columns(
        "world/foot_forces",
        indexes=times,
        columns=rr.Arrows3D.columns(
            origins=origins[touching],
            vectors=vectors[touching],
            colors=np.tile(np.array(FORCE_COLOUR, dtype=np.uint8), (int(touching.sum()), 1)),
        ).partition(touching.sum(axis=1).tolist()),
    )


def _log_port(
    stream: rr.RecordingStream, path: str, column: Column, t: Column, cycle: Column
) -> None:
    present = column.present
    if not present.any():
        return
    values = np.asarray(column.values[present], dtype=float)
    width = int(np.prod(values.shape[1:])) if values.ndim > 1 else 1
    rows = len(values)
    scalars = rr.Scalars.columns(scalars=values.reshape(rows * width))
    stream.send_columns(
        port_entity(path),
        indexes=[
            rr.TimeColumn(TIMELINE, duration=t.values[present]),
            rr.TimeColumn(CYCLE_TIMELINE, sequence=cycle.values[present]),
        ],
        columns=scalars.partition([width] * rows) if width > 1 else scalars,
    )


def _log_arbiter(
    stream: rr.RecordingStream,
    path: str,
    inputs: list[str],
    columns: Columns,
    before: int | None,
) -> int:
    """The winner's name in the cycles where it changed from the one `before` (None: the
    first cycle is a change); returns the last winner (-1: none)."""
    column = columns[winner_column(path)]
    index = np.where(column.present, column.values.astype(np.int64), -1)
    changed = np.ones(len(index), dtype=bool)
    changed[1:] = index[1:] != index[:-1]
    if before is not None:
        changed[0] = index[0] != before
    last = int(index[-1])
    if not changed.any():
        return last
    names = [inputs[k] if k >= 0 else NO_WINNER for k in index[changed].tolist()]
    stream.send_columns(
        arbiter_entity(path),
        indexes=[
            rr.TimeColumn(TIMELINE, duration=columns["t"].values[changed]),
            rr.TimeColumn(CYCLE_TIMELINE, sequence=columns["cycle"].values[changed]),
        ],
        columns=rr.StateChange.columns(state=names),
    )
    return last


def _pitch_quaternion(pitch: float) -> tuple[float, float, float, float]:
    """A rotation about +y by `pitch` (rad), as x, y, z, w (the terrain's ramps and boxes)."""
    return (0.0, float(np.sin(pitch / 2)), 0.0, float(np.cos(pitch / 2)))
