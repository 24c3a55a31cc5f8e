"""The support polygon (robot/support_polygon.py): the convex hull of the supporting feet and the
margin of a point inside it; the walk level's LiftMargin sorts the feet once and hulls subsets."""

from __future__ import annotations

import itertools
import math
import random

from behgraph.robot.support_polygon import (
    convex_hull,
    hull_margin,
    hull_of_sorted,
    support_margin,
)

SQUARE = [(0.1, 0.1), (-0.1, 0.1), (-0.1, -0.1), (0.1, -0.1)]


def test_the_hull_runs_counter_clockwise_without_inner_repeated_or_collinear_points() -> None:
    points = [*SQUARE, (0.0, 0.0), (0.1, 0.0), (0.1, 0.1)]  # centre, edge midpoint, repeat
    assert convex_hull(points) == [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)]


def test_the_margin_is_the_distance_to_the_nearest_edge_and_none_without_a_polygon() -> None:
    assert math.isclose(support_margin((0.0, 0.05), SQUARE) or 0.0, 0.05)
    assert math.isclose(support_margin((0.3, 0.0), SQUARE) or 0.0, -0.2)
    assert support_margin((0.0, 0.0), SQUARE[:2]) is None
    assert support_margin((0.0, 0.0), [(0.0, 0.0), (0.1, 0.1), (0.2, 0.2)]) is None  # collinear
    assert hull_margin((0.0, 0.0), convex_hull(SQUARE)) == support_margin((0.0, 0.0), SQUARE)


def test_every_subset_of_one_sorted_list_hulls_as_the_subset_itself_does() -> None:
    # LiftMargin sorts the supporting feet once and hulls subsets of that list: the same hull
    # and the same margin, bit for bit, as sorting each subset (random and grid-degenerate feet)
    rng = random.Random(5)
    for trial in range(200):
        if trial % 2:
            feet = [(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)) for _ in range(6)]
        else:
            feet = [(rng.randint(-2, 2) * 0.1, rng.randint(-2, 2) * 0.1) for _ in range(6)]
        ordered = sorted(feet)
        for size in range(7):
            for kept in itertools.combinations(range(6), size):
                subset = [ordered[k] for k in kept]
                shuffled = rng.sample(subset, len(subset))
                assert hull_of_sorted(subset) == convex_hull(shuffled)
                hull = hull_of_sorted(subset)
                expected = support_margin((0.0, 0.0), shuffled)
                assert repr(hull_margin((0.0, 0.0), hull)) == repr(expected)
