"""Walk level: the decentralised lift rule and the step cycle of one leg."""

from __future__ import annotations

import numpy as np

from behgraph.runtime.behaviour import Port
from behgraph.walking import phases
from behgraph.walking.walk import may_lift
from walking_fixtures import REFERENCES, bound_step, ready_cycle


def test_lift_rule() -> None:
    assert may_lift(0.06, [0.02, 0.03], [1, 3], 0, 0.03, 0.005)
    assert not may_lift(0.02, [0.0, 0.0], [1, 3], 0, 0.03, 0.005)  # too close to its AEP
    assert not may_lift(0.06, [0.02, -1.0], [1, 3], 0, 0.03, 0.005)  # a neighbour is stepping
    assert not may_lift(0.06, [0.02, None], [1, 3], 0, 0.03, 0.005)  # no news from it yet
    assert not may_lift(0.06, [0.08, 0.0], [1, 3], 0, 0.03, 0.005)  # a neighbour is further
    # a tie goes to the lower leg number: L2 (1) yields to L1 (0), L1 does not yield to L2
    assert not may_lift(0.06, [0.062, 0.0, 0.0], [0, 2, 4], 1, 0.03, 0.005)
    assert may_lift(0.062, [0.06, 0.0], [1, 3], 0, 0.03, 0.005)


def test_two_neighbours_never_both_decide_to_lift() -> None:
    rng = np.random.default_rng(1)
    for _ in range(500):
        a, b = rng.uniform(0.0, 0.1, size=2)
        first = may_lift(a, [b], [1], 0, 0.03, 0.005)
        second = may_lift(b, [a], [0], 1, 0.03, 0.005)
        assert not (first and second)


def test_a_step_lifts_carries_the_foot_to_the_aep_and_leaves_the_descent() -> None:
    step, inputs, outputs = bound_step()
    foot = REFERENCES[0] - (0.04, 0.0, 0.0)  # behind its reference
    aep = REFERENCES[0] + (0.06, 0.0, 0.0)
    seen = []
    for _ in range(200):
        inputs.foot_position.value = foot.copy()
        inputs.foot_command.value = foot.copy()
        inputs.loaded.value = bool(step.phase in (phases.SUPPORT,)) and foot[2] <= REFERENCES[0][2]
        inputs.conflict.value = False
        inputs.aep.value = aep
        for port in inputs.neighbour:
            port.value = 0.0  # both neighbours down, loaded, just stepped
        outputs.target.value = None
        step.sense()
        step.control()
        seen.append(outputs.phase.value)
        if outputs.target.value is not None:
            foot = outputs.target.value  # an ideal leg follows its command
        if outputs.phase.value == phases.DESCEND:
            break
    assert seen[0] == phases.SUPPORT and phases.LIFT in seen and phases.TRANSFER in seen
    assert seen[-1] == phases.DESCEND
    np.testing.assert_allclose(foot[:2], aep[:2], atol=1e-9)
    assert foot[2] == REFERENCES[0][2] + 0.03  # still up: the descent is compliance's job
    assert outputs.target.value is None or step.phase == phases.DESCEND


def test_no_lift_while_the_leg_resolves_a_conflict() -> None:
    step, inputs, outputs = bound_step()
    for _ in range(5):
        ready_cycle(step, inputs, conflict=True)
        assert outputs.phase.value == phases.SUPPORT
        assert outputs.support_progress.value == -1.0


def _phases_beside_a_diagonal(diagonal_progress: list[float | None]) -> list[int]:
    """L1, ready to lift (neighbours down and behind it), one cycle per diagonal value."""
    step, inputs, outputs = bound_step(diagonal=5)
    seen = []
    for value in diagonal_progress:
        inputs.diagonal_progress.value = value
        ready_cycle(step, inputs)
        seen.append(outputs.phase.value)
    return seen


def test_a_corner_leg_waits_while_the_opposite_corner_does_not_support() -> None:
    # R3 (L1's diagonal) stepping (-1) or not heard from yet (None): L1 stays down, however
    # far along its support phase; as soon as R3 supports, at any progress, L1 lifts.
    assert _phases_beside_a_diagonal([None, -1.0, -1.0, -1.0]) == [phases.SUPPORT] * 4
    assert _phases_beside_a_diagonal([-1.0, -1.0, 0.09])[-1] == phases.LIFT
    assert _phases_beside_a_diagonal([-1.0, 0.0, 0.0])[-1] == phases.LIFT


def test_a_corner_leg_at_an_obstacle_does_not_wait_for_the_opposite_corner() -> None:
    # L1 ready to lift, R3 stepping: it waits, unless the graph's `at_obstacle` says it stands
    # at an obstacle (the ranger sees one below the trunk's nose), and only while it says so.
    step, inputs, outputs = bound_step(diagonal=5)
    inputs.at_obstacle = Port("at_obstacle")
    seen = []
    for at_obstacle in (None, False, False, True):
        inputs.diagonal_progress.value = -1.0
        inputs.at_obstacle.value = at_obstacle
        ready_cycle(step, inputs)
        seen.append(outputs.phase.value)
    assert seen == [phases.SUPPORT] * 3 + [phases.LIFT]


def test_a_middle_leg_has_no_diagonal_to_wait_for() -> None:
    step, inputs, outputs = bound_step(leg=1, neighbours=(0, 2, 4))
    for _ in range(3):
        ready_cycle(step, inputs, leg=1)
    assert inputs.diagonal_progress.value is None and outputs.phase.value == phases.LIFT


def _hanging_rear_corner(cycles: int, neighbours: float, searching: bool = False) -> list[int]:
    """R3 (leg 5) in support, unloaded, 15 cm behind its AEP, its diagonal L1 supporting, both
    neighbours at progress `neighbours`; its command goes down 8 mm a cycle while `searching`,
    else it stays where the ground-contact search left it (the end of the leg's reach)."""
    step, inputs, outputs = bound_step(
        leg=5, diagonal=0, neighbours=(4, 2, -1), hang_time=0.05  # 5 cycles
    )
    foot = REFERENCES[5] - (0.1, 0.0, 0.1)
    seen = []
    for cycle in range(cycles):
        command = foot - (0.0, 0.0, 0.008 * cycle) if searching else foot
        inputs.foot_position.value = command
        inputs.foot_command.value = command
        inputs.loaded.value = False
        inputs.conflict.value = False
        inputs.aep.value = REFERENCES[5] + (0.05, 0.0, 0.0)
        inputs.diagonal_progress.value = 0.02
        for port in inputs.neighbour:
            port.value = neighbours
        step.sense()
        step.control()
        seen.append(outputs.phase.value)
    return seen


def test_a_leg_hanging_unloaded_steps_once_its_neighbours_support_whatever_their_progress() -> None:
    # seed 208 at a 10 cm box: R3 hung unloaded behind the box at full reach; with its
    # published progress -1 it never stepped, and its neighbours waited for it for good.
    # Neighbours further along (0.18 > R3's 0.15) would win the lift rule; R3 supports nothing.
    seen = _hanging_rear_corner(cycles=8, neighbours=0.18)
    assert seen[:5] == [phases.SUPPORT] * 5  # 5 cycles of 10 ms: not yet hanging
    assert seen[-1] == phases.LIFT


def test_a_hanging_leg_waits_for_a_neighbour_that_does_not_support() -> None:
    assert set(_hanging_rear_corner(cycles=20, neighbours=-1.0)) == {phases.SUPPORT}


def test_a_foot_still_searching_for_the_ground_does_not_step() -> None:
    assert set(_hanging_rear_corner(cycles=20, neighbours=0.0, searching=True)) == {phases.SUPPORT}
