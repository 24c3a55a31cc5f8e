"""The body rotation of the rotation experiment: a yaw command for the balance level.

The paper's section 5 test: with the legs at their reference positions, the body turns about
the vertical axis from −15° to +15°. `BodyYawSweep` sits at the adaptation level and sends the
balance fit its target offset (a pose whose only non-zero component is yaw), so that the balance
level itself carries the rotation out, at its own pace and with its coordination mechanism on or
off.

The sweep runs through phases (`phase` sensor out): HOLD (the start pose, `hold_s`), TO_START
(target −A), SWEEP (target +A), DONE. It moves on when the body has arrived — the body's yaw
relative to the feet, estimated proprioceptively as the balance level does (a rigid fit of the
measured feet to their references), within `tolerance_deg` — or after `timeout_s`. The target
yaw moves towards the phase's goal at `rate_deg_s` (0: at once; the balance level's step limits
then set the speed).
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.rigid import body_correction
from behgraph.walking.robot_model import kinematics

HOLD, TO_START, SWEEP, DONE = 0, 1, 2, 3
PHASE_NAMES = ("hold", "to_start", "sweep", "done")


def body_yaw(feet: np.ndarray, references: np.ndarray) -> float:
    """The body's yaw (rad) relative to the reference stance, from trunk-frame feet."""
    return -float(body_correction(feet, references, np.ones(len(references)))[5])


def approach(current: float, goal: float, max_change: float) -> float:
    """`current` moved towards `goal` by at most `max_change` (no limit if max_change <= 0)."""
    if max_change <= 0.0:
        return goal
    return current + max(-max_change, min(max_change, goal - current))


class BodyYawSweep(Behaviour):
    """`foot_position`: measured, trunk frame; `phase`: HOLD, TO_START, SWEEP, DONE; `offset`:
    the balance target (yaw only).
    params      amplitude_deg, rate_deg_s, hold_s, tolerance_deg, timeout_s (per phase)
    """

    expected_ports = declare_ports(
        "sensor in foot_position[6]: vec3",
        "sensor out phase: int",
        "sensor out finished: bool",
        "control out offset: pose",
    )

    def setup(self) -> None:
        p = self.params
        self.amplitude = math.radians(float(p.amplitude_deg))
        self.rate_step = math.radians(float(p.rate_deg_s)) * self.clock.dt
        self.hold_ticks = round(float(p.hold_s) / self.clock.dt)
        self.tolerance = math.radians(float(p.tolerance_deg))
        self.timeout_ticks = max(1, round(float(p.timeout_s) / self.clock.dt))
        self.references = kinematics().reference_feet()
        self.feet = np.zeros((len(self.references), 3))
        self.phase = HOLD
        self.ticks = 0
        self.target = 0.0
        self.offset = np.zeros(6)

    def sense(self) -> None:
        self.o.phase.value = self.phase
        self.o.finished.value = self.phase == DONE

    def control(self) -> None:
        self.ticks += 1
        if self.phase == HOLD:
            if self.ticks >= self.hold_ticks:
                self._enter(TO_START)
        elif self.phase in (TO_START, SWEEP):
            goal = -self.amplitude if self.phase == TO_START else self.amplitude
            self.target = approach(self.target, goal, self.rate_step)
            if self._arrived(goal) or self.ticks >= self.timeout_ticks:
                self._enter(SWEEP if self.phase == TO_START else DONE)
        self.offset[5] = self.target
        self.o.offset.value = self.offset.copy()

    def _arrived(self, goal: float) -> bool:
        if self.target != goal or any(port.value is None for port in self.i.foot_position):
            return False
        for leg, port in enumerate(self.i.foot_position):
            self.feet[leg] = port.value
        return abs(body_yaw(self.feet, self.references) - goal) <= self.tolerance

    def _enter(self, phase: int) -> None:
        self.phase = phase
        self.ticks = 0
