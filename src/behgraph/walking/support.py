"""The walk level's support polygon: how much stability each leg's lift would leave.

Paper, section 2: "as a general rule to grant robot stability, a leg will only enter the
transfer phase after their two neighbouring legs have finished their descent to the ground and
are supporting the robot". On flat ground the neighbour rule is enough; on high blocks the
trunk's tilt and the adaptation level's shift move the centre of mass several centimetres
towards one edge of the polygon of the supporting feet, and a leg that lifts there tips the
robot over that edge. `LiftMargin` tells each leg how far inside the polygon of the feet that
would still support the robot after its lift the centre of mass would be; the step (walk.py)
waits while that margin is below its `min_margin`.

The centre of mass is taken at the trunk's origin (the legs are light), projected along
gravity: the feet, measured in the trunk frame, are turned by the inclinometers' roll and pitch.
The legs that may lift in the same cycle (candidates) are those the neighbour rule lets lift
(walk.may_lift, from the same delayed progress the steps hear); they are ranked by their
progress (ties to the lower leg number), and each leg's polygon leaves out itself and every
candidate ranked before it. So the first candidate is judged alone, and the last of a tripod
against the other tripod.

A leg that is not supporting (in the air, or down but not yet loaded) is told the margin of the
feet that support now: while its step goes on, the trunk advances and tilts and the feet left
slip, and the polygon that was wide enough at the lift can pass under the centre of mass. The
step puts its foot down when that margin stays below its `touchdown_margin` for its
`touchdown_delay` (walk.py); fewer than three feet supporting (NO_SUPPORT) neither counts nor
restarts that delay: with a tripod up, a foot of the other tripod loses its load for a cycle or
a few as the load passes to it, and the robot stands on it all the same.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from behgraph.robot.support_polygon import hull_margin, hull_of_sorted
from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.walk import NO_SUPPORT, may_lift


def polygon_margin(points: Sequence[tuple[float, float]]) -> float:
    """Signed distance of the origin (the trunk's centre) from the nearest edge of the points'
    convex hull (+ inside); NO_SUPPORT for fewer than three points (no polygon)."""
    return _sorted_polygon_margin(sorted(points))


def _sorted_polygon_margin(ordered: Sequence[tuple[float, float]]) -> float:
    """`polygon_margin` of points already sorted (subsets of a sorted list stay sorted)."""
    if len(ordered) < 3:
        return NO_SUPPORT
    margin = hull_margin((0.0, 0.0), hull_of_sorted(ordered))
    return NO_SUPPORT if margin is None else margin


def ground_projection(foot: Sequence[float], roll: float, pitch: float) -> tuple[float, float]:
    """A foot measured in the trunk frame, in the trunk-centred horizontal frame (x, y)."""
    return ground_projections([foot], roll, pitch)[0]


def ground_projections(
    feet: Sequence[Sequence[float]], roll: float, pitch: float
) -> list[tuple[float, float]]:
    """`ground_projection` of each foot, the tilt's sines and cosines taken once."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    projected = []
    for foot in feet:
        x, y, z = _coordinates(foot)
        z_rolled = y * sr + z * cr
        projected.append((x * cp + z_rolled * sp, y * cr - z * sr))
    return projected


def _coordinates(foot: Sequence[float]) -> list[float]:
    """A foot's x, y, z as plain floats (one tolist, not three numpy scalar reads)."""
    if isinstance(foot, np.ndarray):
        return foot.tolist()
    return [float(value) for value in foot]


def lift_margins(
    feet: Sequence[tuple[float, float]],
    progress: Sequence[float | None],
    neighbours: Sequence[Sequence[int]],
    candidate_step: float,
    tie_margin: float,
) -> list[float]:
    """Per supporting leg (progress >= 0), the margin of the polygon of the supporting feet
    without that leg and without the candidates (legs the neighbour rule lets lift) ranked
    before it; per leg not supporting, the margin of the supporting feet as they are."""
    supporting = [k for k, p in enumerate(progress) if p is not None and p >= 0.0]
    candidates = []
    for k in supporting:
        legs = [n for n in neighbours[k] if n >= 0]
        others = [progress[n] for n in legs]
        if may_lift(float(progress[k] or 0.0), others, legs, k, candidate_step, tie_margin):
            candidates.append(k)

    def before(other: int, leg: int) -> bool:
        own, theirs = float(progress[leg] or 0.0), float(progress[other] or 0.0)
        if abs(theirs - own) <= tie_margin:
            return other < leg
        return theirs > own

    # sorted once: every polygon below is a subset of these feet, in this order
    ordered = sorted(supporting, key=feet.__getitem__)
    standing: float | None = None  # the supporting feet as they are, for the legs up
    margins = []
    for leg in range(len(feet)):
        if leg not in supporting:
            if standing is None:
                standing = _sorted_polygon_margin([feet[k] for k in ordered])
            margins.append(standing)
            continue
        lifted = {leg}
        if candidates:  # most cycles have none
            lifted.update(k for k in candidates if k != leg and before(k, leg))
        margins.append(_sorted_polygon_margin([feet[k] for k in ordered if k not in lifted]))
    return margins


class LiftMargin(Behaviour):
    """`progress`: each step's support_progress (delayed, as the neighbours hear it);
    `foot_position`: the feet in the trunk frame; `inclination`: roll, pitch (rad);
    `margin`: per supporting leg, the stability margin its lift would leave; per leg not
    supporting, the margin of the feet that support without it (m).
    params     neighbours (per leg, its neighbours; -1: none), candidate_step (m: the steps'
               min_step), tie_margin (m: the steps' tie margin)
    """

    expected_ports = declare_ports(
        "sensor in foot_position[6]: vec3",
        "sensor in progress[6]: float",
        "sensor in inclination?: float[2]",
        "sensor out margin[6]: float",
    )

    def setup(self) -> None:
        self.neighbours = [[int(n) for n in row] for row in self.params.neighbours]
        self.candidate_step = float(self.params.candidate_step)
        self.tie_margin = float(self.params.tie_margin)

    def sense(self) -> None:
        positions = [port.value for port in self.i.foot_position]
        if any(position is None for position in positions):
            return
        tilt_port = getattr(self.i, "inclination", None)
        tilt = None if tilt_port is None else tilt_port.value
        roll, pitch = (0.0, 0.0) if tilt is None else (float(tilt[0]), float(tilt[1]))
        feet = ground_projections(positions, roll, pitch)
        progress = [port.value for port in self.i.progress]
        margins = lift_margins(
            feet, progress, self.neighbours, self.candidate_step, self.tie_margin
        )
        for port, margin in zip(self.o.margin, margins, strict=True):
            port.value = margin
