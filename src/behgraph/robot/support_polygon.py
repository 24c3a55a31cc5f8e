"""The support polygon: the convex hull of the supporting feet on the ground plane, and how far
a point (the centre of mass's ground projection) lies inside it.

One definition for the controller (walking/support.py: the margin a leg's lift would leave) and
the metrics (runs/metrics.py: the run's smallest stability margin). Plain floats: a hull of at
most six points costs more in numpy's per-call overhead than in arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

Point = tuple[float, float]

_SHORTEST_EDGE = 1e-12  # m: an edge this short has no direction to measure from


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points: Iterable[Point]) -> list[Point]:
    """The points' convex hull, counter-clockwise (Andrew's monotone chain); collinear and
    repeated points are dropped. Fewer than three points come back sorted, as they are."""
    ordered = sorted(points)
    if len(ordered) < 3:
        return ordered
    lower: list[Point] = []
    for p in ordered:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list[Point] = []
    for p in reversed(ordered):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def support_margin(point: Point, feet: Iterable[Point]) -> float | None:
    """Signed distance (m) of `point` from the nearest edge of the feet's convex hull, positive
    inside; None when the hull has fewer than three corners (no polygon)."""
    hull = convex_hull(feet)
    if len(hull) < 3:
        return None
    px, py = point
    margin = math.inf
    for k, a in enumerate(hull):
        b = hull[(k + 1) % len(hull)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        length = math.hypot(ex, ey)
        if length < _SHORTEST_EDGE:
            continue
        # Counter-clockwise hull: the inside is to the left of each edge.
        margin = min(margin, (ex * (py - a[1]) - ey * (px - a[0])) / length)
    return margin
