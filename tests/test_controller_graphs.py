"""The shipped controller graphs: they compile clean, wire Fig. 5 in the language, and work.

The physics runs are short (a few simulated seconds); long runs live in benchmarks/closed_loop.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from behgraph.catalogs import implementation_names
from behgraph.compiler import compile_file
from behgraph.compiler.schedule import Schedule
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, RunResult, run_session
from behgraph.runtime.bind_checks import BindError, check_expected_ports
from behgraph.walking.balance import BalanceLegs, LagWatch
from behgraph.walking.compliance import StepHigher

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


def _writers(schedule: Schedule) -> dict[int, str]:
    """Input port id -> the instance or arbiter whose output is copied into it."""
    return {
        step.dst: schedule.ports[step.src].owner for step in schedule.steps if step.kind == "copy"
    }


def test_fig5_arbitration_is_wired_per_leg_in_the_graph() -> None:
    """Per leg: step higher's raised target suppresses the step's target, which suppresses the
    priority module `contact > balance` (the paper's Fig. 5; stacks.beh FourLevels)."""
    schedule = compile_file(str(GRAPHS / "lauron.beh"), known_impls=implementation_names()).schedule
    assert schedule is not None
    writers = _writers(schedule)
    arbiters = {a.path: a for a in schedule.arbiters}
    inst = "lower.body.standing.legs.kin"
    for leg in range(6):
        outer = arbiters[f"{inst}[{leg}].foot_target:suppress2"]
        inner = arbiters[f"{inst}[{leg}].foot_target:suppress1"]
        kin = next(i for i in schedule.instances if i.path == f"{inst}[{leg}]")
        assert writers[kin.ports["foot_target"]] == outer.path
        assert [writers[p] for p in outer.inputs] == [f"lower.swing.higher[{leg}]", inner.path]
        priority = arbiters[f"lower.body.target[{leg}]"]
        assert [writers[p] for p in inner.inputs] == [f"lower.walk.step[{leg}]", priority.path]
        assert [writers[p] for p in priority.inputs] == [
            f"lower.body.stance.gc[{leg}]",
            "lower.body.standing.balance.move",
        ]


@pytest.mark.parametrize("name", ["lauron.beh", "four_levels.beh"])
def test_only_the_front_corners_hear_of_an_obstacle_below(name: str) -> None:
    """L1 and R1 (not the middle or rear legs) climb an obstacle the ranger sees without waiting
    for their diagonal: the waiver is an edge from the posture (stacks.beh FourLevels)."""
    schedule = compile_file(str(GRAPHS / name), known_impls=implementation_names()).schedule
    assert schedule is not None
    writers = _writers(schedule)
    steps = {i.path: i for i in schedule.instances if ".walk.step[" in i.path}
    heard = {
        path: writers.get(step.ports["at_obstacle"])
        for path, step in steps.items()
        if "at_obstacle" in step.ports
    }
    wired = {path: writer for path, writer in heard.items() if writer is not None}
    assert sorted(wired) == [p for p in sorted(steps) if p.endswith(("step[0]", "step[3]"))]
    assert all(writer.endswith("adaptation.posture") for writer in wired.values())


@pytest.mark.parametrize("name", ["lauron.beh", "balance_only.beh", "rotation.beh"])
def test_the_legs_wait_for_a_lagging_one_through_an_inhibition(name: str) -> None:
    """Paper section 4 as wiring: LagWatch's `wait` inhibits each body step on its way to
    BalanceLegs (graphs/levels/balance.beh)."""
    schedule = compile_file(str(GRAPHS / name), known_impls=implementation_names()).schedule
    assert schedule is not None
    writers = _writers(schedule)
    inhibitions = [a for a in schedule.arbiters if a.kind == "inhibit"]
    assert len(inhibitions) == 6
    for k, arbiter in enumerate(sorted(inhibitions, key=lambda a: a.path)):
        inhibitor, subsumed = (writers[p] for p in arbiter.inputs)
        assert inhibitor.endswith("balance.watch") and subsumed.endswith(f"balance.dof[{k}]")
        assert arbiter.path.endswith(f"balance.move.dof[{k}]:inhibit1")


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


def test_the_coordination_behaviours_declare_their_ports_and_bind_checks_them() -> None:
    """LagWatch, BalanceLegs and StepHigher declare `expected_ports`; the shipped graph matches
    them, and a declaration that differs is refused, every difference listed."""
    schedule = compile_file(str(GRAPHS / "lauron.beh")).schedule
    assert schedule is not None
    classes = {
        "walking.lag_watch": LagWatch,
        "walking.balance_legs": BalanceLegs,
        "walking.step_higher": StepHigher,
    }
    checked = 0
    for inst in schedule.instances:
        if inst.impl in classes:
            check_expected_ports(inst, schedule, classes[inst.impl].expected_ports)
            checked += 1
    assert checked == 1 + 1 + 6
    watch = next(i for i in schedule.instances if i.impl == "walking.lag_watch")
    with pytest.raises(BindError) as refused:  # the watch's ports, checked as BalanceLegs'
        check_expected_ports(watch, schedule, BalanceLegs.expected_ports)
    assert "missing control in dof[6]: float" in str(refused.value)
    assert "not declared by the implementation: lag" in str(refused.value)
