"""High blocks (issue 15): the walk level's diagonal condition, on the real robot.

On 8 cm blocks the paper's neighbour rule alone lets two opposite corner legs (L1 and R3, or
L3 and R1: not neighbours, and in different tripods) be off the ground together, leaving a Z of
four feet whose diagonal edges pass a few centimetres from the centre of mass; that is how the
robot fell on new seeds. walk.beh's DIAGONALS table wires each corner's `support_progress` to
the opposite corner, and a corner leg lifts only while that one supports (docs/controller.md,
"Terrain competence").
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, RunResult, run_session
from behgraph.walking import phases
from behgraph.walking.support import NO_SUPPORT

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
STEP = "lower.walk.step"
DIAGONAL_OF = {0: 5, 5: 0, 2: 3, 3: 2}  # L1-R3, L3-R1
PHASE = STEP + "[{}].phase"
PROGRESS = STEP + "[{}].support_progress"
MARGIN = "lower.walk.support.margin[{}]"


def _blocks_run(
    seed: int, seconds: float, ports: dict[str, str], actuators: str | None = None
) -> tuple[RunResult, dict[str, Any], dict[str, np.ndarray]]:
    """A run on 8 cm blocks probing each leg's port of every `ports` pattern ("...[{}]...");
    the result, the params of step[0], and per name a (cycles, 6) array of the probes."""
    probes = [pattern.format(leg) for pattern in ports.values() for leg in range(6)]
    options = RunOptions(
        seconds=seconds,
        terrain="rough",
        terrain_params=(("height_range", 0.08),),
        seed=seed,
        actuators=actuators,
        probes=tuple(probes),
    )
    schedule = compile_graph(GRAPHS / "lauron.beh")
    step = next(i for i in schedule.instances if i.path == f"{STEP}[0]")
    result = run_session(schedule, options)
    probed = {
        name: np.stack([result.probes[pattern.format(leg)] for leg in range(6)], axis=1)
        for name, pattern in ports.items()
    }
    return result, step.params, probed


def _lifts(phase: np.ndarray, legs: Iterable[int]) -> list[tuple[int, int]]:
    """(cycle, leg) of every lift of these legs: LIFT after SUPPORT."""
    return [
        (cycle, leg)
        for cycle in range(1, len(phase))
        for leg in legs
        if phase[cycle, leg] == phases.LIFT and phase[cycle - 1, leg] == phases.SUPPORT
    ]


def test_no_corner_leg_lifts_while_the_opposite_corner_is_off_the_ground() -> None:
    # Seed 41, 8 cm blocks: without the diagonal condition R1 lifts at 0.54 s while L3 steps.
    _, _, probed = _blocks_run(41, 1.2, {"phase": PHASE, "progress": PROGRESS})
    progress = probed["progress"]
    lifts = _lifts(probed["phase"], DIAGONAL_OF)
    assert lifts  # corner legs do step in this run
    # The lift is decided on the diagonal's value of the cycle before (a delayed edge).
    unsupported = [
        (cycle, leg) for cycle, leg in lifts if progress[cycle - 1, DIAGONAL_OF[leg]] < 0.0
    ]
    assert unsupported == []


def test_no_leg_lifts_where_its_lift_would_leave_the_centre_of_mass_near_an_edge() -> None:
    # Seed 68, 8 cm blocks: on main the robot tipped backwards at 9.0 s, R3 having lifted while
    # the L3-R2 edge of the feet left passed 1 cm from the centre of mass (the trunk pitched
    # 10 deg nose-up). The walk level's support polygon (LiftMargin) holds such a lift.
    result, params, probed = _blocks_run(68, 9.6, {"phase": PHASE, "margin": MARGIN})
    min_margin = float(params["min_margin"])
    assert not result.summary["fell"]
    margin = probed["margin"]
    lifts = _lifts(probed["phase"], range(6))
    assert len(lifts) > 20
    assert [(c, leg) for c, leg in lifts if margin[c, leg] < min_margin] == []


def test_a_foot_lifting_from_a_block_edge_does_not_drag_the_trunk_over() -> None:
    # Seed 67, 8 cm blocks, the realistic preset: L1 lifts from a block edge and its foot is
    # dragged up the block's face (80-140 N back, 140-180 N down: the face's friction); the
    # leg pulls the trunk's front-left corner down and the robot tipped forward at 10.0 s (on
    # main, and with the support polygon and the lift from the measured foot alone). With the
    # draw-back from a face (StepHigher.retreat) and the transfer going on from where the foot
    # is, it walks on. With 2 ms physics (docs/robot.md, "Physics time step") this seed no
    # longer tips without the draw-back either (10.5 s: 0.79 m with it, 0.90 m with
    # `retreat` 0, no fall; 8 cm realistic seeds 60-67 over 20 s: no fall either way), so this
    # is now a guard on the hardest block start we know, and the draw-back itself is pinned
    # by tests/test_compliance.py.
    result, _, _ = _blocks_run(67, 10.5, {}, actuators="realistic")
    assert not result.summary["fell"]
    assert result.summary["distance_m"] > 0.6  # walking on, not stuck at the block


def test_a_leg_in_a_long_step_puts_its_foot_down_when_the_feet_left_lose_their_margin() -> None:
    # Seed 126, 8 cm blocks, the realistic preset: R1 lifts (margin 3 cm or more) for a long
    # step onto a higher block, the trunk held 5 cm forward by the ramp shift; while it is up
    # the trunk advances and pitches nose-down, L3 loses its load, the margin of the feet left
    # shrinks below 0 and the robot tipped forward into R1's corner at 8.65 s on main. A leg
    # in the air puts its foot down when that margin falls below `touchdown_margin`.
    result, params, probed = _blocks_run(
        126, 9.2, {"phase": PHASE, "margin": MARGIN}, actuators="realistic"
    )
    floor = float(params["touchdown_margin"])
    delay = round(float(params["touchdown_delay"]) / 0.01)  # cycles at the walk's 100 Hz
    assert not result.summary["fell"]
    phase, margin = probed["phase"], probed["margin"]
    up = (phase == phases.LIFT) | (phase == phases.TRANSFER)
    low = (margin > NO_SUPPORT) & (margin < floor)  # a polygon, the centre of mass near its edge
    put_down = up[:-1] & (phase[1:] == phases.DESCEND) & low[1:]
    assert put_down.any()  # the reflex acted in this run
    # No leg stays up through more than `delay` cycles of a polygon margin below the floor.
    held = np.ones_like(up)
    for k in range(delay + 1):
        held[: len(up) - k] &= up[k:] & low[k:]
    assert not held[: len(up) - delay].any()
