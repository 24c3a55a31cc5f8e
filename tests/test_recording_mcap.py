"""`beh export LOG --to mcap`: a recording as MCAP for Foxglove (runs/recording_mcap.py), read
back with mcap's own reader: topics, schema names, message counts against the recording, the
values of a few ports, the winners and the trunk pose."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from mcap.reader import make_reader

from behgraph.cli import main
from behgraph.runs.recording_mcap import SEGMENTS, nanoseconds, segment_quaternion
from behgraph.runtime.recording import RECORDING_NAME, Recording, load_recording
from behgraph.sim.recorded_world import quaternion_matrix, recorded_world
from recorded_walk import record_walk
from test_recorder import record_run

WORLD_TOPICS = {
    "/arbiters": "behgraph.ArbiterWinners",
    "/tf": "foxglove.FrameTransforms",
    "/scene": "foxglove.SceneUpdate",
    "/world": "behgraph.World",
}


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Recording:
    out = record_walk(tmp_path_factory.mktemp("walk"), 0.5, "--no-animation")
    return load_recording(out / RECORDING_NAME)


@pytest.fixture(scope="module")
def mcap_file(recording: Recording, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("mcap") / "walk.mcap"
    result = CliRunner().invoke(
        main, ["export", str(recording.path), "--to", "mcap", "-o", str(path)]
    )
    assert result.exit_code == 0, result.output
    assert "messages on" in result.output
    return path


@pytest.fixture(scope="module")
def messages(mcap_file: Path) -> dict[str, list[tuple[str, int, Any]]]:
    """Per topic: (schema name, log time, decoded message), in log-time order."""
    by_topic: dict[str, list[tuple[str, int, Any]]] = {}
    with mcap_file.open("rb") as stream:
        reader = make_reader(stream)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            assert schema is not None and schema.encoding == "jsonschema"
            assert channel.message_encoding == "json"
            json.loads(schema.data)  # every schema is a JSON document
            entry = (schema.name, message.log_time, json.loads(message.data))
            by_topic.setdefault(channel.topic, []).append(entry)
    return by_topic


def test_one_topic_per_instance_and_the_world_topics(
    recording: Recording, messages: dict[str, list[tuple[str, int, Any]]]
) -> None:
    owners = {port["owner"] for port in recording.ports}
    assert set(messages) == {f"/ports/{owner}" for owner in owners} | set(WORLD_TOPICS)
    for topic, schema in WORLD_TOPICS.items():
        assert {name for name, _, _ in messages[topic]} == {schema}
    assert messages["/ports/plant"][0][0] == "behgraph.ports.plant"
    ported = sum(len(messages[f"/ports/{owner}"][0][2]) for owner in owners)
    assert ported == len(recording.ports)  # every port is on its instance's topic


def test_a_message_a_cycle_at_the_simulated_time(
    recording: Recording, messages: dict[str, list[tuple[str, int, Any]]], mcap_file: Path
) -> None:
    times = [nanoseconds(t) for t in recording.t]
    for topic, entries in messages.items():
        extra = 1 if topic == "/scene" else 0  # the terrain, once, first
        assert len(entries) == recording.cycles + extra, topic
        assert [t for _, t, _ in entries[extra:]] == times, topic
    with mcap_file.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and summary.statistics is not None
    assert summary.statistics.message_count == sum(len(e) for e in messages.values())


def test_port_values_and_winners_are_the_recordings(
    recording: Recording, messages: dict[str, list[tuple[str, int, Any]]]
) -> None:
    angles = recording.values("plant.joint_angles[2]")
    for cycle in (0, recording.cycles // 2, recording.cycles - 1):
        plant = messages["/ports/plant"][cycle][2]
        assert np.allclose(plant["joint_angles[2]"], angles[cycle])
    target = "lower.walk.step[0].target"
    step = [m["target"] for _, _, m in messages["/ports/lower.walk.step[0]"]]
    present = recording.present(target)
    assert present.any() and not present.all()
    assert [m is not None for m in step] == present.tolist()  # no message: null
    cycle = int(np.flatnonzero(present)[0])
    assert np.allclose([step[cycle][k] for k in "xyz"], recording.values(target)[cycle])
    arbiter = "lower.body.standing.legs.kin[0].foot_target:suppress1"
    won = [m["winner"][arbiter] for _, _, m in messages["/arbiters"]]
    assert won == recording.winners(arbiter) and "suppressor" in won
    holds = [m["hold"][arbiter] for _, _, m in messages["/arbiters"]]
    assert holds == recording.column(f"arbiter/{arbiter}/hold").values.tolist()


def test_the_trunk_and_leg_frames_are_the_recorded_pose(
    recording: Recording, messages: dict[str, list[tuple[str, int, Any]]]
) -> None:
    world = recorded_world(recording)
    cycle = recording.cycles - 1
    transforms = {t["child_frame_id"]: t for t in messages["/tf"][cycle][2]["transforms"]}
    legs = ("L1", "L2", "L3", "R1", "R2", "R3")
    assert set(transforms) == {"trunk"} | {f"{leg}/{s}" for leg in legs for s in SEGMENTS}
    trunk = transforms["trunk"]
    assert trunk["parent_frame_id"] == "world"
    position = recording.column("world/trunk_position").values[cycle]
    assert np.allclose([trunk["translation"][k] for k in "xyz"], position)
    quaternion = recording.column("world/trunk_orientation").values[cycle]
    assert np.allclose([trunk["rotation"][k] for k in "xyzw"], quaternion)
    points = world.joint_points(cycle)
    tibia = transforms["R2/tibia"]
    origin = np.array([tibia["translation"][k] for k in "xyz"])
    assert np.allclose(origin, points[4, 2])  # at R2's knee
    rotation = quaternion_matrix(np.array([tibia["rotation"][k] for k in "xyzw"]))
    along = points[4, 3] - points[4, 2]  # x runs down the tibia to the foot
    assert np.allclose(rotation @ (1.0, 0.0, 0.0), along / np.linalg.norm(along))


def test_the_scene_shows_terrain_trunk_legs_and_feet(
    recording: Recording, messages: dict[str, list[tuple[str, int, Any]]]
) -> None:
    terrain = messages["/scene"][0][2]["entities"]
    assert [e["id"] for e in terrain] == ["terrain"]
    boxes = recording.header["sources"]["world"]["terrain"]["boxes"]
    assert [c["size"]["x"] for c in terrain[0]["cubes"]] == [b["size"][0] for b in boxes]
    entities = {e["id"]: e for e in messages["/scene"][-1][2]["entities"]}
    assert entities["trunk"]["frame_id"] == "trunk" and len(entities["trunk"]["cubes"]) == 1
    legs = entities["legs"]
    assert len(legs["lines"]) == 6 and len(legs["spheres"]) == 6
    points = recorded_world(recording).joint_points(recording.cycles - 1)
    foot = legs["spheres"][0]["pose"]["position"]
    assert np.allclose([foot[k] for k in "xyz"], points[0, -1])


def test_a_segment_frame_points_x_along_the_segment() -> None:
    for direction in ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.3, -0.2, 0.5)):
        d = np.array(direction)
        rotation = quaternion_matrix(segment_quaternion(d))
        assert np.allclose(rotation @ (1.0, 0.0, 0.0), d / np.linalg.norm(d))


def test_a_recording_without_the_world_is_a_clear_error(tmp_path: Path) -> None:
    log = tmp_path / "no_world.arrows"
    record_run(log, 6)
    out = tmp_path / "x.mcap"
    result = CliRunner().invoke(main, ["export", str(log), "--to", "mcap", "-o", str(out)])
    assert result.exit_code == 2 and "no world state" in result.output
    assert "Traceback" not in result.output and not out.exists()
