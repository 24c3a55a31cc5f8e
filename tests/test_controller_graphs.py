"""The shipped controller graphs: they compile clean, wire Fig. 5 in the language, and work.

The physics runs are short (a few simulated seconds); long runs live in benchmarks/closed_loop.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from behgraph.catalogs import implementation_names
from behgraph.compiler import compile_file
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, RunResult, run_session

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
CONTROLLERS = ["lauron.beh", "balance_only.beh", "balance_compliance.beh", "four_levels.beh"]


def _run(name: str, options: RunOptions) -> RunResult:
    return run_session(compile_graph(GRAPHS / name), options)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_controller_graph_compiles_without_errors_or_warnings(name: str) -> None:
    result = compile_file(str(GRAPHS / name), known_impls=implementation_names())
    assert result.ok and not result.diagnostics, [
        f"{d.code} {d.message}" for d in result.diagnostics
    ]


def test_fig5_arbitration_is_a_priority_module_per_leg() -> None:
    schedule = compile_file(str(GRAPHS / "lauron.beh"), known_impls=implementation_names()).schedule
    assert schedule is not None
    ports = schedule.ports
    arbiters = [a for a in schedule.arbiters if a.kind == "priority"]
    assert len(arbiters) == 6
    writers = {}
    for step in schedule.steps:
        if step.kind == "copy":
            writers[step.dst] = ports[step.src].owner
    for leg, arbiter in enumerate(sorted(arbiters, key=lambda a: a.path)):
        sources = [writers.get(slot) for slot in arbiter.inputs]
        # slot order = priority: the step (through step-higher) > ground contact > balance
        assert sources == [f"higher[{leg}]", f"gc[{leg}]", "move"], sources


def test_balance_only_recentres_a_displaced_body() -> None:
    options = RunOptions(seconds=3.0, initial_offset=(0.03, -0.02, 0.0, 0.0, 0.0, 0.08))
    summary = _run("balance_only.beh", options).summary
    start, end = summary["posture_error_start"], summary["posture_error_end"]
    assert start["translation_m"] > 0.03 and start["rotation_rad"] > 0.07
    assert end["translation_m"] < 0.003 and end["rotation_rad"] < 0.005
    assert summary["fell"] is False
    assert summary["swings"] == 0  # balance never lifts a leg


def test_lauron_walks_forward_in_a_tripod_gait() -> None:
    summary = _run("lauron.beh", RunOptions(seconds=6.0)).summary
    assert summary["fell"] is False
    assert summary["distance_m"] > 0.3
    assert abs(summary["mean_speed_mps"]) > 0.05
    assert summary["max_stance_slip_m"] < 0.02


def test_runs_are_deterministic() -> None:
    options = RunOptions(seconds=2.0, terrain="rough", seed=3)
    first, second = _run("lauron.beh", options), _run("lauron.beh", options)
    np.testing.assert_array_equal(first.trace.trunk, second.trace.trunk)
    np.testing.assert_array_equal(first.trace.feet, second.trace.feet)
    assert first.summary["max_stance_slip_m"] == second.summary["max_stance_slip_m"]
