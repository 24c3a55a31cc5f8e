"""The walk level's support polygon: the margin each leg's lift would leave (walking/support.py),
and the step that waits while it is too small."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from behgraph.walking import phases
from behgraph.walking.support import (
    NO_SUPPORT,
    ground_projection,
    lift_margins,
    polygon_margin,
)
from behgraph.walking.walk import Step
from walking_fixtures import REFERENCES, bound_step, ready_cycle

FEET = [(float(x), float(y)) for x, y, _ in REFERENCES]
NEIGHBOURS = [[1, 3, -1], [0, 2, 4], [1, 5, -1], [4, 0, -1], [3, 5, 1], [4, 2, -1]]


def test_the_margin_is_the_distance_to_the_nearest_edge_inside_and_negative_outside() -> None:
    square = [(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)]
    assert math.isclose(polygon_margin(square), 0.1)
    shifted = [(x + 0.15, y) for x, y in square]
    assert math.isclose(polygon_margin(shifted), -0.05)
    assert polygon_margin(square[:2]) == NO_SUPPORT


def test_a_tripod_is_judged_against_the_other_tripod() -> None:
    # All six support; L1, R2, L3 are far along their support phase (candidates), the others
    # just landed. L1 ranks first (tie, lowest number) and is judged alone; L3, the last of its
    # tripod, against R1, L2, R3 alone: 0.09 m on the reference stance.
    progress: list[float | None] = [0.1, 0.0, 0.1, 0.0, 0.1, 0.0]
    margins = lift_margins(FEET, progress, NEIGHBOURS, 0.03, 0.005)
    other_tripod = polygon_margin([FEET[1], FEET[3], FEET[5]])
    assert math.isclose(margins[2], other_tripod)
    assert margins[0] >= margins[2] > 0.05


def test_a_leg_the_neighbour_rule_holds_is_not_counted_as_lifting() -> None:
    # R2 steps; L1 and R3 are far along. R3 cannot lift (its neighbour R2 is up), so L1 is
    # judged with R3 still standing.
    progress: list[float | None] = [0.06, 0.0, 0.0, 0.0, -1.0, 0.09]
    margins = lift_margins(FEET, progress, NEIGHBOURS, 0.03, 0.005)
    standing = [FEET[k] for k in (1, 2, 3, 5)]
    assert math.isclose(margins[0], polygon_margin(standing))


def test_a_tilted_trunk_moves_the_feet_under_the_centre_of_mass() -> None:
    # Nose up (negative pitch about +y): the feet, 0.175 m below the trunk, come forward.
    foot = REFERENCES[0]
    x, y = ground_projection(foot, 0.0, -0.2)
    assert math.isclose(x, foot[0] * math.cos(0.2) + 0.175 * math.sin(0.2))
    assert math.isclose(y, foot[1])
    # With the front feet forward, the rear legs' polygon edge comes near the centre of mass:
    # the rear left leg's lift leaves less margin than on the level.
    feet = [ground_projection(f, 0.0, -0.3) for f in REFERENCES]
    progress: list[float | None] = [0.0, -1.0, 0.06, 0.0, 0.0, 0.0]
    assert (
        lift_margins(feet, progress, NEIGHBOURS, 0.03, 0.005)[2]
        < lift_margins(FEET, progress, NEIGHBOURS, 0.03, 0.005)[2]
    )


def _ready_step(margin: float | None) -> tuple[Step, SimpleNamespace, SimpleNamespace]:
    """L1 ready to lift (neighbours down and behind it), run for three cycles at this margin."""
    step, inputs, outputs = bound_step()
    for _ in range(3):
        _cycle(step, inputs, REFERENCES[0] - np.array((0.04, 0.0, 0.0)), margin)
    return step, inputs, outputs


def _cycle(step: Step, inputs: SimpleNamespace, foot: np.ndarray, margin: float | None) -> None:
    """ready_cycle with the foot at `foot` and this lift margin heard."""
    inputs.lift_margin.value = margin
    ready_cycle(step, inputs, foot=foot)


def _step_phase_for(margin: float | None) -> int:
    return int(_ready_step(margin)[2].phase.value)


def test_a_leg_stays_down_while_its_lift_would_leave_too_small_a_margin() -> None:
    assert _step_phase_for(0.01) == phases.SUPPORT
    assert _step_phase_for(-0.02) == phases.SUPPORT
    assert _step_phase_for(0.05) == phases.LIFT
    assert _step_phase_for(None) == phases.LIFT  # no margin heard: the neighbour rule alone


def test_a_leg_off_the_ground_is_told_the_margin_of_the_feet_that_support_now() -> None:
    # L1 and R2 are up (progress -1); the others support, the feet 8 cm ahead of the trunk's
    # centre. L1's and R2's margins are those of L2, L3, R1, R3 as they stand (12 cm), not of
    # a polygon that also leaves out L3, the one candidate (its lift would leave 2 cm).
    feet = [(x + 0.08, y) for x, y in FEET]
    progress: list[float | None] = [-1.0, 0.0, 0.09, 0.0, -1.0, 0.0]
    margins = lift_margins(feet, progress, NEIGHBOURS, 0.03, 0.005)
    standing = polygon_margin([feet[k] for k in (1, 2, 3, 5)])
    assert math.isclose(margins[0], standing)
    assert math.isclose(margins[4], standing)
    assert math.isclose(margins[2], polygon_margin([feet[k] for k in (1, 3, 5)]))
    assert margins[2] < standing - 0.05


def test_a_leg_in_the_air_puts_its_foot_down_when_the_support_margin_stays_too_low() -> None:
    # Lifted at 5 cm; while it rises the margin of the feet left shrinks (the trunk advances
    # and tilts). At 2 cm it goes on; below touchdown_margin (1 cm) for touchdown_delay
    # (0.05 s: 5 cycles) the step ends where the foot is and the compliance level takes it
    # down. A cycle back above the floor restarts the count; fewer than three feet loaded
    # (NO_SUPPORT, a load passing between feet) neither counts nor restarts it.
    step, inputs, outputs = _ready_step(0.05)
    assert outputs.phase.value == phases.LIFT
    foot = REFERENCES[0] - np.array((0.04, 0.0, 0.0))
    risen = foot + np.array((0.0, 0.0, 0.01))
    _cycle(step, inputs, risen, 0.02)
    for margin in (0.005, 0.005, 0.005, 0.005, 0.02, 0.005, 0.005, NO_SUPPORT, 0.005, 0.005):
        _cycle(step, inputs, risen, margin)
        assert outputs.phase.value == phases.LIFT
    _cycle(step, inputs, risen, 0.005)
    assert outputs.phase.value == phases.DESCEND
    assert math.isclose(float(outputs.target.value[0]), float(foot[0]))  # not towards the AEP
    # loaded again on the ground: supporting, and it lifts only at min_margin once more
    _cycle(step, inputs, foot, 0.02)
    assert outputs.phase.value == phases.SUPPORT


def test_the_put_down_count_runs_on_from_the_lift_into_the_transfer() -> None:
    # 2 ms physics, realistic seed 126: the margin fell below the floor as the lift ended;
    # entering the transfer restarted the count, and the leg stayed up six cycles at a margin
    # below the floor instead of touchdown_delay's five.
    step, inputs, outputs = _ready_step(0.05)
    top = REFERENCES[0] - np.array((0.04, 0.0, -0.03))  # the foot risen by `lift`
    while step.point[2] < step.top_z - 2 * step.lift_step:
        _cycle(step, inputs, top, 0.02)
        assert outputs.phase.value == phases.LIFT
    seen = []
    for _ in range(step.touchdown_ticks):
        _cycle(step, inputs, top, 0.005)
        seen.append(outputs.phase.value)
    assert phases.TRANSFER in seen  # the count crossed from the lift into the transfer
    assert seen[-1] == phases.DESCEND and phases.DESCEND not in seen[:-1]
