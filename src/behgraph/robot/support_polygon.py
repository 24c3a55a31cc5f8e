"""The support polygon: the convex hull of the supporting feet on the ground plane, and how far
a point (the centre of mass's ground projection) lies inside it.

One definition for the controller (walking/support.py: the margin a leg's lift would leave) and
the metrics (runs/metrics.py: the run's smallest stability margin). Plain floats: a hull of at
most six points costs more in numpy's per-call overhead than in arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

Point = tuple[float, float]

_SHORTEST_EDGE = 1e-12  # m: an edge this short has no direction to measure from


def convex_hull(points: Iterable[Point]) -> list[Point]:
    """The points' convex hull, counter-clockwise (Andrew's monotone chain); collinear and
    repeated points are dropped. Fewer than three points come back sorted, as they are."""
    return hull_of_sorted(sorted(points))


def hull_of_sorted(ordered: Sequence[Point]) -> list[Point]:
    """`convex_hull` of points already sorted (by x, then y): subsets of one sorted list of
    feet stay sorted, so the caller sorts once."""
    if len(ordered) < 3:
        return list(ordered)
    return _half_hull(ordered) + _half_hull(ordered[::-1])


def _half_hull(ordered: Sequence[Point]) -> list[Point]:
    """One chain of the monotone chain, without its last point (the other chain's first)."""
    chain: list[Point] = []
    for p in ordered:
        px, py = p
        while len(chain) >= 2:
            (ox, oy), (ax, ay) = chain[-2], chain[-1]
            # the cross product (a - o) x (p - o), written out: a call costs more than it
            if not (ax - ox) * (py - oy) - (ay - oy) * (px - ox) <= 0.0:
                break
            chain.pop()
        chain.append(p)
    chain.pop()
    return chain


def support_margin(point: Point, feet: Iterable[Point]) -> float | None:
    """Signed distance (m) of `point` from the nearest edge of the feet's convex hull, positive
    inside; None when the hull has fewer than three corners (no polygon)."""
    return hull_margin(point, convex_hull(feet))


def hull_margin(point: Point, hull: list[Point]) -> float | None:
    """`support_margin` of a hull `convex_hull` made."""
    if len(hull) < 3:
        return None
    px, py = point
    margin = math.inf
    ends = hull[1:] + hull[:1]
    for (ax, ay), (bx, by) in zip(hull, ends, strict=True):  # each edge, from hull[0] on
        ex, ey = bx - ax, by - ay
        length = math.hypot(ex, ey)
        if length < _SHORTEST_EDGE:
            continue
        # Counter-clockwise hull: the inside is to the left of each edge.
        distance = (ex * (py - ay) - ey * (px - ax)) / length
        if distance < margin:  # what min(margin, distance) returns, without the call
            margin = distance
    return margin
