"""The one run pipeline: a compiled Schedule plus run options in, a measured run out."""

from __future__ import annotations

from pathlib import Path

from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, run_session

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"


def test_posture_error_is_measured_against_the_runs_own_robot(tmp_path: Path) -> None:
    """A robot standing in its own reference stance has no posture error, whatever the robot."""
    robot = tmp_path / "low.toml"
    robot.write_text("[stance]\nheight = 0.17\nwidth = 0.22\n")
    schedule = compile_graph(GRAPHS / "balance_only.beh")
    start = run_session(schedule, RunOptions(seconds=0.05, robot=robot)).summary[
        "posture_error_start"
    ]
    assert start["translation_m"] < 0.002 and start["rotation_rad"] < 0.002
