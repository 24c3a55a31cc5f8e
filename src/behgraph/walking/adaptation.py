"""The adaptation level: shift the balance target from exteroceptive data (paper, section 2).

Balance only sees where the feet are relative to the body. `Posture` moves its target from the
body's other sensors: it levels the trunk from the inclinometers (slowly, as an integrator, and
only partly: a trunk level on a steep slope leaves the legs at the ends of their range), shifts
the body forward in proportion to the ground's slope when climbing — at once, and back only
slowly (`shift_release`), so that the shift outlasts a climb as short as a box, over which the
trunk's pitch swings nose-up and nose-down within a step — and keeps the front of the trunk at
its height above what lies below it: raised when the downward infrared ranger sees an obstacle,
lowered when it sees the ground fall away (the far side of a box), so that the front legs
reach down to it. The ground rising ahead with a slope being climbed is no obstacle: on a 20°
ramp the ranger, ahead of the trunk's centre, sees the slope ~8 cm higher than the ground under
the centre, and raising the body for it left the legs stretched downhill at the end of their
range (docs/controller.md, "Ramps of 20° with sensor noise"). It also says when it sees an
obstacle (`obstacle_below`, in the sense pass): the walk level lets a front corner leg climb
without waiting for its diagonal while the ranger sees one.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.robot_model import kinematics


def clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def released(target: float, current: float, release: float) -> float:
    """Follow a larger target at once, a smaller one by at most `release` a cycle."""
    return max(target, current - release)


def levelled(correction: float, tilt: float, rate: float, unwind: float, limit: float) -> float:
    """One step of the levelling integrator: against the measured `tilt` by `rate` a cycle, or
    by `unwind` while the correction leans the trunk the way it already tilts (wound up on a
    climb that has ended: over a box's crest the trunk pitches nose-down while the correction
    taken on the way up still pitches it further down)."""
    step = unwind if correction * tilt > 0.0 else rate
    return clamp(correction - step * tilt, limit)


def elevation(
    obstacle: float, clearance: float, max_raise: float, drop_clearance: float, max_lower: float
) -> float:
    """The body's height offset for what the downward ranger sees: `obstacle` (m) above the
    nominal ground, negative for a drop. Obstacles lower than `clearance` and drops shallower
    than `drop_clearance` leave the body where it is."""
    if obstacle > clearance:
        return min(max_raise, obstacle)
    if obstacle < -drop_clearance:
        return max(-max_lower, obstacle)
    return 0.0


class Posture(Behaviour):
    """`inclination`: roll, pitch (rad); `ir_down` (m); `offset`: the body's target relative to
    the reference stance; `obstacle_below`: the ranger sees ground more than `clearance` above
    the nominal ground (what raises the body), every cycle it has a range.
    params     level_rate (1/s), unwind_rate (1/s: a correction leaning the trunk the way it
               tilts goes back this fast), max_tilt (rad), ramp_shift (m per rad of pitch),
               max_shift (m),
               ir_nominal (m, the downward range on flat ground; < 0: the robot's own, its
               stance height less the ranger's depth below the trunk origin), clearance (m),
               max_raise (m), drop_clearance (m), max_lower (m), shift_release (m/s),
               robot (robot file, "" = the built-in LAURON)
    """

    expected_ports = declare_ports(
        "sensor in inclination: float[2]",
        "sensor in ir_down: float",
        "control out offset: pose",
        "sensor out obstacle_below?: bool",
    )

    def setup(self) -> None:
        p = self.params
        self.level_rate = float(p.level_rate) * self.clock.dt
        self.unwind_rate = float(getattr(p, "unwind_rate", p.level_rate)) * self.clock.dt
        self.max_tilt = float(p.max_tilt)
        self.ramp_shift = float(p.ramp_shift)
        self.max_shift = float(p.max_shift)
        robot = kinematics(getattr(p, "robot", "")).description
        self.ir_origin = robot.config.sensors.ir_down_origin
        self.ir_nominal = float(p.ir_nominal)
        if self.ir_nominal < 0.0:
            self.ir_nominal = robot.stance_height + self.ir_origin[2]
        self.clearance = float(p.clearance)
        self.max_raise = float(p.max_raise)
        self.drop_clearance = float(p.drop_clearance)
        self.max_lower = float(p.max_lower)
        self.shift_release = float(p.shift_release) * self.clock.dt
        # plain floats: numpy's scalar reads and writes dominate on six numbers
        self.offset = [0.0] * 6
        self.uphill = 0.0  # rad, the climbed slope the ranger discounts (set by control)

    def ground_under_front(
        self, ir_down: float, roll: float, pitch: float, uphill: float = 0.0
    ) -> float:
        """How far the ground under the ranger lies above the ground the robot stands on,
        measured along the vertical from the trunk's centre: a trunk pitched nose-down brings
        the ranger (ahead of the centre) nearer the ground, which is no obstacle; nose-up, the
        reverse. `uphill` (rad, > 0 climbing) is the slope being climbed: ground that rises
        ahead with the slope, as far as the beam reaches forward of the centre, is no obstacle
        either (it takes a rise down to the ground level, never below: a drop stays a drop)."""
        ox, _, oz = self.ir_origin
        origin_z = -ox * math.sin(pitch) + oz * math.cos(pitch) * math.cos(roll)
        centre_height = ir_down * math.cos(pitch) * math.cos(roll) - origin_z
        ground = (self.ir_nominal - oz) - centre_height
        ahead = ox * math.cos(pitch) + (oz - ir_down) * math.sin(pitch)  # the beam's foot
        slope_rise = ahead * math.tan(max(0.0, uphill))
        return ground - min(slope_rise, max(ground, 0.0))

    def sense(self) -> None:
        out = getattr(self.o, "obstacle_below", None)
        ir_down, inclination = self.i.ir_down.value, self.i.inclination.value
        if out is None or ir_down is None:
            return
        roll, pitch = (0.0, 0.0) if inclination is None else (inclination[0], inclination[1])
        # the slope discount of the last control pass: a ramp climbed is no obstacle here either
        obstacle = self.ground_under_front(float(ir_down), float(roll), float(pitch), self.uphill)
        out.value = obstacle > self.clearance

    def control(self) -> None:
        inclination = self.i.inclination.value
        uphill = 0.0  # the slope being climbed (rad), as far as the ranger should discount it
        if inclination is not None:
            roll, pitch = float(inclination[0]), float(inclination[1])
            # Rotating the target against the measured tilt levels the trunk over time.
            rate, unwind, limit = self.level_rate, self.unwind_rate, self.max_tilt
            self.offset[3] = levelled(self.offset[3], roll, rate, unwind, limit)
            self.offset[4] = levelled(self.offset[4], pitch, rate, unwind, limit)
            # The ground's slope is the trunk's pitch minus the pitch the leveller added to the
            # target. Nose-up is negative about +y: climbing, shift the body forward (uphill).
            # Forward only: shifting the body back on a descent would bring every foot nearer
            # its AEP than a step's minimum, and no leg would step again.
            slope = pitch - self.offset[4]
            shift = min(self.max_shift, max(0.0, -self.ramp_shift * slope))
            self.offset[0] = released(shift, self.offset[0], self.shift_release)
            # Trusted as far as the leveller has followed it: a slope persists; the nose-up
            # of a box's front climb, while the raise carries the trunk over it, is new.
            followed = min(1.0, max(0.0, self.offset[4] / self.max_tilt))
            uphill = -slope * followed
        self.uphill = uphill
        ir_down = self.i.ir_down.value
        if ir_down is not None:
            roll, pitch = (0.0, 0.0) if inclination is None else (roll, pitch)
            obstacle = self.ground_under_front(float(ir_down), roll, pitch, uphill)
            self.offset[2] = elevation(
                obstacle, self.clearance, self.max_raise, self.drop_clearance, self.max_lower
            )
        self.o.offset.value = np.array(self.offset)
