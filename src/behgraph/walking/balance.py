"""The balance level: six independent behaviours, one per body DOF, and the legs they move.

Paper, section 2: the body target minimises the distance of the supporting feet to their
reference positions; all supporting feet move together, so their mutual distances stay
constant and only the body moves. Section 4: every cycle only a small movement; new commands
are computed from the *last commanded* foot positions, and when a leg lags its command by more
than a threshold the others wait for it.

- `BalanceFit` computes the least-squares body correction once per cycle (a pose).
- `BalanceDof` (six instances, `dof` = 0..5 for x, y, z, roll, pitch, yaw) each take their own
  component of it and decide, independently, how far to move the body along that DOF this
  cycle: a fraction of the error, limited in size and in change per cycle (acceleration).
- `BalanceLegs` applies the six steps to every foot as one rigid motion, from the last commanded
  positions (coordinated) or from the measured ones (`coordinated = false`).
- `LagWatch` says when a supporting leg lags; the graph inhibits the body step reaching
  `BalanceLegs` while it does, so all legs wait (the waiting is wiring, visible in `beh graph`).
"""

from __future__ import annotations

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking import phases
from behgraph.walking.rigid import body_correction, feet_after_body_step, offset_targets
from behgraph.walking.robot_model import kinematics

LEGS = 6


def supporting_legs(loaded: list[bool], phase: list[int | None]) -> list[bool]:
    """For each leg: does it support the body (loaded and not stepping)?"""
    support = phases.SUPPORT
    return [
        bool(down) and (step is None or step == support)
        for down, step in zip(loaded, phase, strict=True)
    ]


def limited_step(
    error: float, gain: float, max_step: float, previous: float, max_change: float
) -> float:
    """A fraction of the error, clamped to ±max_step and to ±max_change from the previous step."""
    step = max(-max_step, min(max_step, gain * error))
    return max(previous - max_change, min(previous + max_change, step))


def _values(ports: list, default: object = None) -> list:
    return [default if p.value is None else p.value for p in ports]


class BalanceFit(Behaviour):
    """The body correction that brings the supporting feet to their references: `correction`,
    the body step that would centre the body exactly. `phase` comes from walk, `offset` from
    adaptation; a graph without those levels leaves them out.

    params     coordinated: bool (fit the commanded, not the measured, feet), robot: str,
               criterion: "squares" (sum of squared distances) or "distances" (sum of distances)
    """

    path_params = frozenset({"robot"})  # a robot file (the graph declares it `path`)
    expected_ports = declare_ports(
        "sensor in foot_position[6]: vec3",
        "sensor in foot_command[6]: vec3",
        "sensor in loaded[6]: bool",
        "control in phase[6]?: int",
        "control in offset?: pose",
        "control out correction: pose",
    )

    def setup(self) -> None:
        self.references = kinematics(getattr(self.params, "robot", "")).reference_feet()
        self.coordinated = bool(self.params.coordinated)
        criterion = getattr(self.params, "criterion", "squares")
        if criterion not in ("squares", "distances"):
            raise ValueError(f"criterion must be 'squares' or 'distances', not {criterion!r}")
        self.distances = criterion == "distances"
        self.feet = np.zeros((LEGS, 3))

    def control(self) -> None:
        source = self.i.foot_command if self.coordinated else self.i.foot_position
        feet = [p.value for p in source]
        if any(foot is None for foot in feet):
            return
        self.feet = np.array(feet)  # (6, 3): one conversion, cheaper than six row copies
        support = supporting_legs(_values(self.i.loaded, False), _phases(self.i))
        if sum(support) < 3:
            return  # too few feet on the ground to say where the body belongs
        weights = np.array(support, dtype=np.float64)  # 1.0 supporting, 0.0 not
        offset = getattr(self.i, "offset", None)
        targets = self.references
        if offset is not None and offset.value is not None:
            targets = offset_targets(self.references, offset.value)
        self.o.correction.value = body_correction(self.feet, targets, weights, self.distances)


def _phases(ports: object) -> list[int | None]:
    phase_ports = getattr(ports, "phase", None)
    if phase_ports is None:
        return [None] * LEGS
    return [p.value for p in phase_ports]


class BalanceDof(Behaviour):
    """One body DOF: move a fraction of the remaining error, with limited speed and acceleration.

    `step`: m or rad this cycle.
    params      dof: int (0..5 = x, y, z, roll, pitch, yaw), gain, max_step, max_change
    """

    expected_ports = declare_ports("control in correction: pose", "control out step: float")

    def setup(self) -> None:
        self.dof = int(self.params.dof)
        self.gain = float(self.params.gain)
        self.max_step = float(self.params.max_step)
        self.max_change = float(self.params.max_change)
        self.previous = 0.0

    def control(self) -> None:
        correction = self.i.correction.value
        error = 0.0 if correction is None else float(correction[self.dof])
        step = limited_step(error, self.gain, self.max_step, self.previous, self.max_change)
        self.previous = step
        if step != 0.0:
            self.o.step.value = step


class BalanceLegs(Behaviour):
    """Moves all feet by the inverse of the body step, so that only the body moves.

    `dof`: the six BalanceDof steps; `foot_target`: nothing while no body step arrives.
    params     coordinated: bool (true: from the last commanded feet; false: from the measured)

    Whether the legs wait for a lagging one is not decided here: the graph inhibits the body
    step on its way here while LagWatch says so (graphs/levels/balance.beh).
    """

    expected_ports = declare_ports(
        "sensor in foot_position[6]: vec3",
        "sensor in foot_command[6]: vec3",
        "control in dof[6]: float",
        "control out foot_target[6]: vec3",
    )

    def setup(self) -> None:
        self.coordinated = bool(self.params.coordinated)
        self.feet = np.zeros((LEGS, 3))
        self.step = np.zeros(6)

    def control(self) -> None:
        source = self.i.foot_command if self.coordinated else self.i.foot_position
        if any(p.value is None for p in source):
            return
        moving = False
        for k, port in enumerate(self.i.dof):
            value = port.value
            self.step[k] = 0.0 if value is None else value
            moving = moving or value is not None
        if not moving:
            return
        self.feet = np.array([p.value for p in source])
        moved = feet_after_body_step(self.feet, self.step)
        for leg, port in enumerate(self.o.foot_target):
            port.value = moved[leg]


class LagWatch(Behaviour):
    """The paper's section 4 coordination: while a supporting leg lags its command by more than
    `threshold`, every leg waits for it. The waiting itself is wiring: `wait` inhibits the body
    step on its way to BalanceLegs (graphs/levels/balance.beh).

    `lag` (m) and `loaded` per leg; `phase` (from the walk level: who is stepping) may be left
    out; `wait`: a message, true, only while a supporting leg lags.
    params     coordinated: bool (false: never wait), threshold: float (m)
    """

    expected_ports = declare_ports(
        "sensor in lag[6]: float",
        "sensor in loaded[6]: bool",
        "control in phase[6]?: int",
        "control out wait: bool",
    )

    def setup(self) -> None:
        self.coordinated = bool(self.params.coordinated)
        self.threshold = float(self.params.threshold)

    def control(self) -> None:
        if not self.coordinated:
            return
        support = supporting_legs(_values(self.i.loaded, False), _phases(self.i))
        for supporting, lag in zip(support, self.i.lag, strict=True):
            if supporting and (lag.value or 0.0) > self.threshold:
                self.o.wait.value = True
                return
