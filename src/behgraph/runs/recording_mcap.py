"""A recording as an MCAP file that Foxglove opens: JSON messages with JSON-schema channels,
log time = simulated time (ns), one message per topic per cycle.

Topics (tests/test_recording_mcap.py reads them back with mcap's own reader):

- `/ports/<instance>` (schema `behgraph.ports.<instance>`): one topic per instance (`plant`,
  `lower.walk.step[0]`, the arbiters' `...:suppress1`), a message a cycle holding each of its
  ports by name: `{"target": {"x": .., "y": .., "z": ..}, "active": true, ...}`. vec3 as
  `{x, y, z}`, pose as `{x, y, z, roll, pitch, yaw}`, arrays as JSON arrays of those, null when
  the port carried no message that cycle (a non-finite float is null too: JSON has no NaN);
- `/arbiters` (schema `behgraph.ArbiterWinners`): per cycle `winner` (arbiter path -> the name
  of the input that won, null: none) and `hold` (suppressor / inhibitor path -> hold counter);
- `/tf` (`foxglove.FrameTransforms`): frame `trunk` in `world` (the recorded trunk pose) and,
  per leg, `<leg>/coxa`, `<leg>/femur`, `<leg>/tibia` in `world` (L1 ... R3): origin at the
  segment's proximal joint, x along the segment to the next joint, computed from the recorded
  joint positions through the robot's kinematics (sim/recorded_world.py);
- `/scene` (`foxglove.SceneUpdate`): the terrain boxes (entity `terrain`, once, at the first
  cycle), the trunk (a cube in frame `trunk`) and each leg (a line strip through its joints,
  a sphere per foot, green while loaded) per cycle;
- `/world` (schema `behgraph.World`): the recorded foot forces and contacts per cycle.

Foxglove recognises `foxglove.*` schemas by name; their JSON schemas here name the fields this
export writes (a subset of Foxglove's own).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np
from mcap.writer import CompressionType, Writer

from behgraph.compiler.schedule import PortType
from behgraph.robot.config import LEG_COUNT, LEG_NAMES
from behgraph.runtime.recording import Recording, hold_column
from behgraph.sim.recorded_world import RecordedWorld, recorded_world
from behgraph.sim.world import FloatArray

PROFILE = ""  # no ROS: plain JSON
SEGMENTS = ("coxa", "femur", "tibia")
_COMPONENTS = {"vec3": ("x", "y", "z"), "pose": ("x", "y", "z", "roll", "pitch", "yaw")}
_JSON_TYPES = {"bool": "boolean", "int": "integer", "float": "number"}

# ---- JSON schemas ------------------------------------------------------------------------------


def _object(properties: dict[str, Any], title: str | None = None) -> dict[str, Any]:
    schema: dict[str, Any] = {"type": "object", "properties": properties}
    if title:
        schema["title"] = title
    return schema


_NUMBER = {"type": "number"}
_TIME = _object({"sec": {"type": "integer"}, "nsec": {"type": "integer"}}, "time")
_VECTOR3 = _object({k: _NUMBER for k in "xyz"}, "foxglove.Vector3")
_QUATERNION = _object({k: _NUMBER for k in "xyzw"}, "foxglove.Quaternion")
_COLOR = _object({k: _NUMBER for k in "rgba"}, "foxglove.Color")
_POSE = _object({"position": _VECTOR3, "orientation": _QUATERNION}, "foxglove.Pose")
_FRAME_TRANSFORM = _object(
    {
        "timestamp": _TIME,
        "parent_frame_id": {"type": "string"},
        "child_frame_id": {"type": "string"},
        "translation": _VECTOR3,
        "rotation": _QUATERNION,
    },
    "foxglove.FrameTransform",
)
FRAME_TRANSFORMS = _object(
    {"transforms": {"type": "array", "items": _FRAME_TRANSFORM}}, "foxglove.FrameTransforms"
)
_SHAPE = _object({"pose": _POSE, "size": _VECTOR3, "color": _COLOR})
_LINE = _object(
    {
        "type": {"type": "integer"},
        "pose": _POSE,
        "thickness": _NUMBER,
        "scale_invariant": {"type": "boolean"},
        "points": {"type": "array", "items": _VECTOR3},
        "color": _COLOR,
        "colors": {"type": "array", "items": _COLOR},
        "indices": {"type": "array", "items": {"type": "integer"}},
    },
    "foxglove.LinePrimitive",
)
_ENTITY = _object(
    {
        "timestamp": _TIME,
        "frame_id": {"type": "string"},
        "id": {"type": "string"},
        "lifetime": _object({"sec": {"type": "integer"}, "nsec": {"type": "integer"}}),
        "frame_locked": {"type": "boolean"},
        "metadata": {"type": "array"},
        "arrows": {"type": "array"},
        "cubes": {"type": "array", "items": _SHAPE},
        "spheres": {"type": "array", "items": _SHAPE},
        "cylinders": {"type": "array"},
        "lines": {"type": "array", "items": _LINE},
        "triangles": {"type": "array"},
        "texts": {"type": "array"},
        "models": {"type": "array"},
    },
    "foxglove.SceneEntity",
)
SCENE_UPDATE = _object(
    {"deletions": {"type": "array"}, "entities": {"type": "array", "items": _ENTITY}},
    "foxglove.SceneUpdate",
)


def port_schema(port_type: PortType) -> dict[str, Any]:
    """The JSON schema of one message of `port_type` (null: no message)."""
    components = _COMPONENTS.get(port_type.base)
    element: dict[str, Any] = (
        _object({c: _NUMBER for c in components})
        if components
        else {"type": _JSON_TYPES[port_type.base]}
    )
    for _ in port_type.shape:
        element = {"type": "array", "items": element}
    return {"anyOf": [element, {"type": "null"}]}


# ---- messages ----------------------------------------------------------------------------------


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def port_message(value: Any, port_type: PortType) -> Any:
    """A message as JSON (see the module docstring); None stays None."""
    if value is None:
        return None
    components = _COMPONENTS.get(port_type.base)

    def convert(item: Any, depth: int) -> Any:
        if depth < len(port_type.shape):
            return [convert(sub, depth + 1) for sub in item]
        if components:
            return {c: _finite(float(v)) for c, v in zip(components, item, strict=True)}
        if port_type.base == "float":
            return _finite(float(item))
        return bool(item) if port_type.base == "bool" else int(item)

    return convert(np.asarray(value).tolist() if hasattr(value, "tolist") else value, 0)


def _time(t: float) -> dict[str, int]:
    ns = nanoseconds(t)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def nanoseconds(t: float) -> int:
    return max(0, round(t * 1e9))


def _vector(v: FloatArray) -> dict[str, float]:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _quaternion(q: FloatArray) -> dict[str, float]:
    return {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])}


def segment_quaternion(direction: FloatArray) -> FloatArray:
    """The shortest rotation (x, y, z, w) taking +x onto `direction`."""
    d = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(d))
    if norm < 1e-12:
        return np.array((0.0, 0.0, 0.0, 1.0))
    d = d / norm
    axis = np.cross((1.0, 0.0, 0.0), d)
    w = 1.0 + float(d[0])
    if w < 1e-9:  # opposite to +x: half a turn about z
        return np.array((0.0, 0.0, 1.0, 0.0))
    q = np.array((*axis, w))
    return q / np.linalg.norm(q)


def pitch_quaternion(pitch: float) -> FloatArray:
    return np.array((0.0, math.sin(pitch / 2), 0.0, math.cos(pitch / 2)))


def _transform(t: float, parent: str, child: str, origin: FloatArray, q: FloatArray) -> Any:
    return {
        "timestamp": _time(t),
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": _vector(origin),
        "rotation": _quaternion(q),
    }


def frame_transforms(world: RecordedWorld, cycle: int, points: FloatArray) -> dict[str, Any]:
    """The trunk's frame and every leg segment's at `cycle` (`points`: world joint points)."""
    t = float(world.time[cycle])
    transforms = [
        _transform(t, "world", "trunk", world.trunk_position[cycle], world.trunk_quaternion[cycle])
    ]
    for leg in range(LEG_COUNT):
        for k, segment in enumerate(SEGMENTS):
            start, end = points[leg, k], points[leg, k + 1]
            transforms.append(
                _transform(
                    t,
                    "world",
                    f"{LEG_NAMES[leg]}/{segment}",
                    start,
                    segment_quaternion(end - start),
                )
            )
    return {"transforms": transforms}


_IDENTITY = {"position": _vector(np.zeros(3)), "orientation": _quaternion(np.array((0, 0, 0, 1)))}
_TRUNK_COLOUR = {"r": 0.35, "g": 0.35, "b": 0.4, "a": 1.0}
_LEG_COLOURS = {
    "L": {"r": 0.12, "g": 0.47, "b": 0.71, "a": 1.0},
    "R": {"r": 0.84, "g": 0.15, "b": 0.16, "a": 1.0},
}
_LOADED = {"r": 0.17, "g": 0.63, "b": 0.17, "a": 1.0}
_LIFTED = {"r": 1.0, "g": 0.5, "b": 0.05, "a": 1.0}
_GROUND = {"r": 0.8, "g": 0.8, "b": 0.78, "a": 1.0}


def _entity(t: float, frame: str, name: str, **shapes: Any) -> dict[str, Any]:
    entity: dict[str, Any] = {
        "timestamp": _time(t),
        "frame_id": frame,
        "id": name,
        "lifetime": {"sec": 0, "nsec": 0},
        "frame_locked": frame != "world",
        "metadata": [],
    }
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts"):
        entity[kind] = shapes.get(kind, [])
    entity["models"] = []
    return entity


def terrain_scene(world: RecordedWorld) -> dict[str, Any]:
    cubes = [
        {
            "pose": {
                "position": _vector(np.array(box.center)),
                "orientation": _quaternion(pitch_quaternion(box.pitch)),
            },
            "size": _vector(np.array(box.size)),
            "color": _GROUND,
        }
        for box in world.geometry.boxes
    ]
    return {
        "deletions": [],
        "entities": [_entity(float(world.time[0]), "world", "terrain", cubes=cubes)],
    }


def robot_scene(world: RecordedWorld, cycle: int, points: FloatArray) -> dict[str, Any]:
    """The trunk (a cube in its frame) and the legs (line strips, foot spheres) at `cycle`."""
    t = float(world.time[cycle])
    size = np.array(world.robot.trunk_size)
    trunk = _entity(
        t,
        "trunk",
        "trunk",
        cubes=[{"pose": _IDENTITY, "size": _vector(size), "color": _TRUNK_COLOUR}],
    )
    threshold = world.robot.config.sensors.contact_threshold
    radius = world.robot.foot_radius
    lines, spheres = [], []
    for leg in range(LEG_COUNT):
        lines.append(
            {
                "type": 0,
                "pose": _IDENTITY,
                "thickness": 0.02,
                "scale_invariant": False,
                "points": [_vector(p) for p in points[leg]],
                "color": _LEG_COLOURS[LEG_NAMES[leg][0]],
                "colors": [],
                "indices": [],
            }
        )
        loaded = float(world.foot_force[cycle, leg, 2]) > threshold
        spheres.append(
            {
                "pose": {
                    "position": _vector(points[leg, -1]),
                    "orientation": _IDENTITY["orientation"],
                },
                "size": _vector(np.full(3, 2 * radius)),
                "color": _LOADED if loaded else _LIFTED,
            }
        )
    legs = _entity(t, "world", "legs", lines=lines, spheres=spheres)
    return {"deletions": [], "entities": [trunk, legs]}


# ---- the file ----------------------------------------------------------------------------------


def write_mcap(recording: Recording, output: str | Path | IO[Any]) -> dict[str, int]:
    """Write the recording as MCAP (see the module docstring); messages per topic."""
    world = recorded_world(recording)
    writer = Writer(
        str(output) if isinstance(output, Path) else output, compression=CompressionType.ZSTD
    )
    writer.start(profile=PROFILE, library="behgraph")
    counts: dict[str, int] = {}

    def channel(topic: str, schema_name: str, schema: dict[str, Any]) -> int:
        schema_id = writer.register_schema(
            name=schema_name, encoding="jsonschema", data=json.dumps(schema).encode()
        )
        counts[topic] = 0
        return writer.register_channel(topic=topic, message_encoding="json", schema_id=schema_id)

    def put(channel_id: int, topic: str, t: float, message: Any) -> None:
        ns = nanoseconds(t)
        data = json.dumps(message, separators=(",", ":"), allow_nan=False).encode()
        writer.add_message(
            channel_id, log_time=ns, data=data, publish_time=ns, sequence=counts[topic]
        )
        counts[topic] += 1

    families = list(_port_families(recording))
    port_channels = [
        channel(
            f"/ports/{owner}",
            f"behgraph.ports.{owner}",
            _object({p.name: port_schema(p.type) for p in ports}),
        )
        for owner, ports in families
    ]
    arbiters = recording.header_model.arbiters
    arbiter_channel = channel(
        "/arbiters",
        "behgraph.ArbiterWinners",
        _object(
            {
                "winner": _object({a.path: {"type": ["string", "null"]} for a in arbiters}),
                "hold": _object(
                    {a.path: {"type": "integer"} for a in arbiters if a.kind != "priority"}
                ),
            }
        ),
    )
    tf_channel = channel("/tf", "foxglove.FrameTransforms", FRAME_TRANSFORMS)
    scene_channel = channel("/scene", "foxglove.SceneUpdate", SCENE_UPDATE)
    world_channel = channel("/world", "behgraph.World", _WORLD_SCHEMA)

    messages = {p.path: recording.messages(p.path) for _, ports in families for p in ports}
    winners = {a.path: recording.winners(a.path) for a in arbiters}
    holds = {
        a.path: recording.column(hold_column(a.path)).values.tolist()
        for a in arbiters
        if a.kind != "priority"
    }
    kinematics = world.kinematics
    put(scene_channel, "/scene", float(world.time[0]), terrain_scene(world))
    for cycle in range(recording.cycles):
        t = float(recording.t[cycle])
        for channel_id, (owner, ports) in zip(port_channels, families, strict=True):
            put(
                channel_id,
                f"/ports/{owner}",
                t,
                {p.name: port_message(messages[p.path][cycle], p.type) for p in ports},
            )
        put(
            arbiter_channel,
            "/arbiters",
            t,
            {
                "winner": {path: won[cycle] for path, won in winners.items()},
                "hold": {path: int(hold[cycle]) for path, hold in holds.items()},
            },
        )
        points = world.joint_points(cycle, kinematics)
        put(tf_channel, "/tf", t, frame_transforms(world, cycle, points))
        put(scene_channel, "/scene", t, robot_scene(world, cycle, points))
        put(world_channel, "/world", t, _world_message(world, cycle))
    writer.finish()
    return counts


_WORLD_SCHEMA = _object(
    {
        "foot_force": {"type": "array", "items": _VECTOR3},
        "foot_in_contact": {"type": "array", "items": {"type": "boolean"}},
        "trunk_contact": {"type": "boolean"},
    }
)


def _world_message(world: RecordedWorld, cycle: int) -> dict[str, Any]:
    return {
        "foot_force": [_vector(f) for f in world.foot_force[cycle]],
        "foot_in_contact": [bool(c) for c in world.foot_in_contact[cycle]],
        "trunk_contact": bool(world.trunk_contact[cycle]),
    }


def _port_families(recording: Recording) -> Iterator[tuple[str, list[Any]]]:
    """Each instance (port owner) with its ports, in the recording's order."""
    owners: dict[str, list[Any]] = {}
    for port in recording.header_model.ports:
        owners.setdefault(port.owner, []).append(port)
    yield from owners.items()
