"""`beh experiment --robot-preset`: every run on the preset, except one that chose its own."""

from __future__ import annotations

from behgraph.experiments.runs import Job
from behgraph.runs.session import RunOptions


def test_a_robot_preset_reaches_every_job_that_has_none() -> None:
    plain = Job("graphs/lauron.beh", RunOptions(seed=2))
    own = Job("graphs/rotation.beh", RunOptions(actuators="uneven"))
    assert plain.with_preset("realistic").options.actuators == "realistic"
    assert own.with_preset("realistic").options.actuators == "uneven"
    assert plain.with_preset(None) is plain
