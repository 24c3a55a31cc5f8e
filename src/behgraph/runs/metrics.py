"""Walking metrics from ground truth: distance, speed, falls, stance slip, stability, gait.

A `Trace` collects one ground-truth sample per controller cycle (trunk pose, feet in the world,
which feet are loaded, centre of mass, trunk contact). `summarise` turns it into the figures of
`beh run`'s summary.json. Definitions:

- `distance_m`: trunk displacement along its initial heading (x axis at the start).
- `fell`: the trunk touched the ground, |roll| or |pitch| exceeded 45°, or a state went non-finite.
- stance: a foot on the ground (its lowest point within `ON_GROUND` of the terrain surface) from
  touch-down to lift-off. Ground truth is geometric on purpose: between six stiff legs on rigid
  ground the contact solver shares the load differently every physics step, so one step's
  contact forces say little about which feet carry the robot. Spells off the ground up to
  `MAX_GAP_S` inside a stance do not end it, spells on it shorter than `MIN_STANCE_S` are
  not stances. A swing is the time between two stances. Stance slip: the largest horizontal
  distance of the foot from where it touched down.
- `min_stability_margin_m`: the smallest distance of the centre of mass's ground projection inside
  the support polygon of the feet in stance (negative: outside), over the samples (every fifth)
  with at least three feet in stance.
- `duty_factor`: per leg, the share of the run in stance.
- `tripod_fraction`: the share of swings (starting after `settle_s`) that overlap in time with the
  swings of both other legs of their tripod and with no swing of the other tripod's legs.
- `heading_change_deg`: the trunk's yaw at the end minus at the start (unwrapped: a full turn
  left is +360), in degrees, + = turned left.
- `turn_radius_m`: radius of the circle fitted (least squares) to the trunk's path.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from behgraph.robot.support_polygon import support_margin

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

LEGS = 6
TRIPODS = ((0, 4, 2), (3, 1, 5))  # {L1, R2, L3}, {R1, L2, R3}
FALL_TILT = math.radians(45.0)
ON_GROUND = 0.002  # m: a foot whose lowest point is this close to the ground stands on it
MIN_STANCE_S = 0.03  # shorter loaded spells are contact flicker
MAX_GAP_S = 0.08  # a stance foot unloaded this briefly (rocking) is still in the same stance


@dataclass
class Trace:
    """Ground truth sampled once per controller cycle; grows in preallocated blocks."""

    capacity: int
    dt: float
    count: int = 0
    time: FloatArray = field(init=False)
    trunk: FloatArray = field(init=False)  # (n, 3) world position
    tilt: FloatArray = field(init=False)  # (n, 3) roll, pitch, yaw
    feet: FloatArray = field(init=False)  # (n, 6, 3) world
    clearance: FloatArray = field(init=False)  # (n, 6) foot sphere bottom above the ground (m)
    com: FloatArray = field(init=False)  # (n, 3)
    trunk_contact: BoolArray = field(init=False)  # (n,)
    feet_local: FloatArray = field(init=False)  # (n, 6, 3) feet in the trunk frame

    def __post_init__(self) -> None:
        n = self.capacity
        self.time = np.zeros(n)
        self.trunk = np.zeros((n, 3))
        self.tilt = np.zeros((n, 3))
        self.feet = np.zeros((n, LEGS, 3))
        self.clearance = np.zeros((n, LEGS))
        self.com = np.zeros((n, 3))
        self.trunk_contact = np.zeros(n, dtype=bool)
        self.feet_local = np.zeros((n, LEGS, 3))

    def add(
        self,
        t: float,
        trunk: FloatArray,
        tilt: FloatArray,
        feet: FloatArray,
        clearance: FloatArray,
        com: FloatArray,
        trunk_contact: bool,
        feet_local: FloatArray,
    ) -> None:
        k = self.count
        self.add_trunk(t, trunk, tilt, com, trunk_contact)
        self.feet[k] = feet
        self.clearance[k] = clearance
        self.feet_local[k] = feet_local

    def add_trunk(
        self, t: float, trunk: FloatArray, tilt: FloatArray, com: FloatArray, trunk_contact: bool
    ) -> None:
        """One sample without its feet: `set_feet` fills them in later (in one batch)."""
        k = self.count
        if k == self.capacity:
            raise IndexError("trace full")
        self.time[k] = t
        self.trunk[k] = trunk
        self.tilt[k] = tilt
        self.com[k] = com
        self.trunk_contact[k] = trunk_contact
        self.count = k + 1

    def add_trunks(
        self,
        t: FloatArray,
        trunk: FloatArray,
        tilt: FloatArray,
        com: FloatArray,
        trunk_contact: BoolArray,
    ) -> None:
        """`add_trunk` of n samples at once ((n,), (n, 3), (n, 3), (n, 3), (n,))."""
        k, n = self.count, len(t)
        if k + n > self.capacity:
            raise IndexError("trace full")
        self.time[k : k + n] = t
        self.trunk[k : k + n] = trunk
        self.tilt[k : k + n] = tilt
        self.com[k : k + n] = com
        self.trunk_contact[k : k + n] = trunk_contact
        self.count = k + n

    def set_feet(
        self, start: int, feet: FloatArray, clearance: FloatArray, feet_local: FloatArray
    ) -> None:
        """The feet of the samples from `start` on ((n, 6, 3), (n, 6), (n, 6, 3))."""
        end = start + len(feet)
        self.feet[start:end] = feet
        self.clearance[start:end] = clearance
        self.feet_local[start:end] = feet_local

    def view(self) -> Trace:
        """A trace holding only the samples recorded so far (arrays are views)."""
        out = Trace.__new__(Trace)
        n = self.count
        out.capacity, out.dt, out.count = n, self.dt, n
        for name in (
            "time",
            "trunk",
            "tilt",
            "feet",
            "clearance",
            "com",
            "trunk_contact",
            "feet_local",
        ):
            setattr(out, name, getattr(self, name)[:n])
        return out


def stance_intervals(loaded: BoolArray, min_stance: int, max_gap: int) -> list[tuple[int, int]]:
    """[start, end) sample intervals of stance for one leg; unloaded gaps of at most `max_gap`
    samples are merged into the stance, stances shorter than `min_stance` samples dropped."""
    intervals: list[tuple[int, int]] = []
    n = len(loaded)
    k = 0
    while k < n:
        if not loaded[k]:
            k += 1
            continue
        start = k
        end = k
        while end < n:
            while end < n and loaded[end]:
                end += 1
            gap = end
            while gap < n and not loaded[gap] and gap - end < max_gap + 1:
                gap += 1
            if gap < n and loaded[gap] and gap - end <= max_gap:
                end = gap
                continue
            break
        if end - start >= min_stance:
            intervals.append((start, end))
        k = end
    return intervals


def swing_intervals(stances: list[tuple[int, int]], n: int) -> list[tuple[int, int]]:
    """The swings between consecutive stances (a leg's first and last partial phases excluded)."""
    return [(a[1], b[0]) for a, b in itertools.pairwise(stances)]


def stance_slips(feet: FloatArray, stances: list[tuple[int, int]]) -> list[float]:
    """Per stance: the largest horizontal distance of the foot from its touch-down point."""
    slips = []
    for start, end in stances:
        xy = feet[start:end, :2]
        slips.append(float(np.max(np.hypot(*(xy - xy[0]).T))))
    return slips


def _overlaps(a: tuple[int, int], b: tuple[int, int]) -> bool:
    return a[0] < b[1] and b[0] < a[1]


def tripod_fraction(swings: list[list[tuple[int, int]]], first_sample: int) -> float | None:
    """Share of swings (starting at or after `first_sample`) that are clean tripod swings."""
    total = clean = 0
    for tripod, other in (TRIPODS, TRIPODS[::-1]):
        for leg in tripod:
            mates = [m for m in tripod if m != leg]
            for swing in swings[leg]:
                if swing[0] < first_sample:
                    continue
                total += 1
                with_mates = all(any(_overlaps(swing, s) for s in swings[m]) for m in mates)
                alone = not any(_overlaps(swing, s) for o in other for s in swings[o])
                clean += with_mates and alone
    return clean / total if total else None


def stability_margin(com_xy: FloatArray, feet_xy: FloatArray) -> float:
    """Signed distance of the COM projection to the support polygon's nearest edge (+ inside);
    NaN without a polygon (robot/support_polygon.py)."""
    px, py = com_xy.tolist()
    margin = support_margin((px, py), [(x, y) for x, y in feet_xy.tolist()])
    return math.nan if margin is None else margin


def fitted_turn_radius(path_xy: FloatArray) -> float | None:
    """Radius of the least-squares (Kåsa) circle through a path; None if it is straight."""
    if len(path_xy) < 10:
        return None
    x, y = path_xy[:, 0], path_xy[:, 1]
    a = np.column_stack((x, y, np.ones_like(x)))
    b = x * x + y * y
    (cx2, cy2, c), *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = cx2 / 2.0, cy2 / 2.0
    r2 = c + cx * cx + cy * cy
    if r2 <= 0 or not math.isfinite(r2):
        return None
    return math.sqrt(r2)


def _duty(stances: list[tuple[int, int]], n: int) -> float:
    return sum(end - start for start, end in stances) / n


def leg_stances(trace: Trace) -> list[list[tuple[int, int]]]:
    """Every leg's stance intervals (sample indices), as the summary counts them."""
    touching = trace.clearance < ON_GROUND
    min_stance = max(1, round(MIN_STANCE_S / trace.dt))
    max_gap = max(1, round(MAX_GAP_S / trace.dt))
    return [stance_intervals(touching[:, leg], min_stance, max_gap) for leg in range(LEGS)]


def fell(trace: Trace) -> bool:
    finite = bool(np.isfinite(trace.trunk).all() and np.isfinite(trace.tilt).all())
    tilted = bool((np.abs(trace.tilt[:, :2]) > FALL_TILT).any())
    return (not finite) or tilted or bool(trace.trunk_contact.any())


def summarise(trace: Trace, settle_s: float = 5.0, turning: bool = False) -> dict[str, object]:
    """The walking figures of a run (see the module docstring for each definition)."""
    n = trace.count
    if n == 0:
        raise ValueError("empty trace")
    heading = trace.tilt[0, 2]
    direction = np.array((math.cos(heading), math.sin(heading)))
    displacement = trace.trunk[-1, :2] - trace.trunk[0, :2]
    distance = float(displacement @ direction)
    sim_seconds = n * trace.dt
    stances = leg_stances(trace)
    touching = np.zeros((n, LEGS), dtype=bool)
    for leg in range(LEGS):
        for start, end in stances[leg]:
            touching[start:end, leg] = True
    swings = [swing_intervals(stances[leg], n) for leg in range(LEGS)]
    slips = [s for leg in range(LEGS) for s in stance_slips(trace.feet[:, leg], stances[leg])]
    margins = [
        stability_margin(trace.com[k, :2], trace.feet[k, touching[k], :2])
        for k in range(0, n, 5)
        if touching[k].sum() >= 3
    ]
    min_margin = min(margins, default=math.nan)
    tripod = tripod_fraction(swings, round(settle_s / trace.dt))
    return {
        "distance_m": distance,
        "mean_speed_mps": distance / sim_seconds,
        "fell": fell(trace),
        "sim_seconds": sim_seconds,
        "max_stance_slip_m": max(slips) if slips else 0.0,
        "mean_stance_slip_m": float(np.mean(slips)) if slips else 0.0,
        "min_stability_margin_m": min_margin if math.isfinite(min_margin) else None,
        "duty_factor": [_duty(stances[leg], n) for leg in range(LEGS)],
        "tripod_fraction": tripod,
        "swings": sum(len(s) for s in swings),
        "turn_radius_m": fitted_turn_radius(trace.trunk[:, :2]) if turning else None,
        "heading_change_deg": heading_change_deg(trace.tilt[:n, 2]),
    }


def heading_change_deg(yaw: FloatArray) -> float:
    """Final minus initial yaw (rad samples, wrapped to ±π), unwrapped, in degrees."""
    return float(np.degrees(np.unwrap(yaw)[-1] - yaw[0]))
