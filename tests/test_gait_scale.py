"""The gait scale (RobotDescription.gait_scale, docs/controller.md "Other robots"): the graphs'
gait lengths are LAURON III's; a robot whose feet have less room than 3/4 of LAURON's walks
with them shrunk. LAURON itself gets exactly its old constants; a half-size LAURON walks a
tripod gait in real dartpy physics."""

from __future__ import annotations

from pathlib import Path

import pytest

from behgraph.robot.description import (
    GAIT_ROOM_FRACTION,
    default_robot,
    gait_scale,
    lauron_stride_room,
    load_robot,
)
from behgraph.robot.scaled_urdf import write_scaled_urdf
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, graph_overrides_of, run_session
from behgraph.walking import robot_model

ROOT = Path(__file__).parent.parent
LAURON_URDF = ROOT / "robots" / "lauron" / "lauron.urdf"


def scaled_lauron(directory: Path, factor: float) -> Path:
    """LAURON's URDF with every origin, box size and cylinder/sphere radius/length scaled."""
    return write_scaled_urdf(LAURON_URDF, factor, directory)


@pytest.mark.parametrize("robot", ["", "robots/lauron/lauron.toml", "robots/lauron/lauron.urdf"])
def test_lauron_keeps_its_gait_lengths_exactly(robot: str) -> None:
    description = load_robot(ROOT / robot) if robot else default_robot()
    assert description.gait_scale == 1.0
    assert 0.12 * robot_model.gait_scale(str(ROOT / robot) if robot else "") == 0.12


def test_a_robot_with_enough_room_keeps_lauron_gait_lengths() -> None:
    arachne = load_robot(ROOT / "robots" / "arachne" / "arachne.toml")
    assert arachne.stride_room < lauron_stride_room()  # less room, but enough
    assert arachne.gait_scale == 1.0


def test_a_half_size_lauron_shrinks_its_gait_with_its_room(tmp_path: Path) -> None:
    half = load_robot(scaled_lauron(tmp_path, 0.5))
    assert half.stride_room < GAIT_ROOM_FRACTION * lauron_stride_room()
    expected = half.stride_room / (GAIT_ROOM_FRACTION * lauron_stride_room())
    assert half.gait_scale == pytest.approx(expected, abs=0.005)
    assert 0.5 < half.gait_scale < 0.9


def test_gait_scale_is_at_most_one_and_rounded() -> None:
    assert gait_scale(10.0) == 1.0
    assert gait_scale(0.5 * lauron_stride_room()) == pytest.approx(0.67)
    assert (
        round(gait_scale(0.3 * lauron_stride_room()) * 100)
        == gait_scale(0.3 * lauron_stride_room()) * 100
    )


def test_a_half_size_lauron_walks_a_tripod_gait(tmp_path: Path) -> None:
    # Before the gait scale, LAURON's 12 cm stride on half-size legs broke the tripod
    # (fraction 0.77 over 20 s, 23 mm stance slip).
    robot = scaled_lauron(tmp_path, 0.5)
    options = RunOptions(robot=robot, seconds=8.0, snapshots=False)
    schedule = compile_graph(ROOT / "graphs" / "lauron.beh", graph_overrides_of(options))
    summary = run_session(schedule, options).summary
    assert not summary["fell"]
    assert summary["tripod_fraction"] > 0.95
    assert summary["max_stance_slip_m"] < 0.015
    assert summary["distance_m"] > 0.3
