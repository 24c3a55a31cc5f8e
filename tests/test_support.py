"""The walk level's support polygon: the margin each leg's lift would leave (walking/support.py),
and the step that waits while it is too small."""

from __future__ import annotations

import math

from behgraph.walking import phases
from behgraph.walking.support import (
    NO_SUPPORT,
    ground_projection,
    lift_margins,
    polygon_margin,
)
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


def _step_phase_for(margin: float | None) -> int:
    """L1 ready to lift (neighbours down and behind it) for three cycles at this margin."""
    step, inputs, outputs = bound_step()
    inputs.lift_margin.value = margin
    for _ in range(3):
        ready_cycle(step, inputs)
    return int(outputs.phase.value)


def test_a_leg_stays_down_while_its_lift_would_leave_too_small_a_margin() -> None:
    assert _step_phase_for(0.01) == phases.SUPPORT
    assert _step_phase_for(-0.02) == phases.SUPPORT
    assert _step_phase_for(0.05) == phases.LIFT
    assert _step_phase_for(None) == phases.LIFT  # no margin heard: the neighbour rule alone
