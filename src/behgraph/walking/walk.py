"""The walk level: each leg decides locally when to step (paper, section 2).

`Step` (one per leg) runs the leg's step cycle: support → lift → transfer → descend → support.
A step only raises the leg and carries it to its target (the AEP, from the drive level); the
descent is left to the compliance level and the body's advance to the balance level.

The decision to lift is local: a leg lifts when it is more than `min_step` (or half its own
AEP's distance from its reference, if less: inner legs of a tight turn) away from its AEP
(a leg that waited to be *behind* its reference would never start: the start-up deadlock),
both (all) its neighbours are down, loaded and not resolving a conflict, and it is further along
its support phase than each of them (ties, within `tie_margin`, go to the lower leg number).
A corner leg with a `diagonal` (the opposite corner: L1-R3, L3-R1) also waits until that leg
supports: in the tripod the two never swing together, and in a free gait on high blocks they
did, leaving four feet in a Z whose diagonal edges pass close to the centre of mass.
A leg whose ground-contact search gave up (in support, unloaded, its command no longer going
down: the foot hangs at the end of its reach or of the search's depth, e.g. a rear foot behind a
box while the trunk stands on it) supports nothing: it steps as soon as its neighbours (and its
diagonal) support, whatever its progress next to theirs, and without the stability-margin
check (its lift takes no foot out of the support polygon). Its neighbours still wait for it.
Neighbours exchange one number, `support_progress`: the distance still to travel back from the
AEP while free to step, or −1 when not free. The exchange runs over edges delayed by one cycle,
and each leg compares its neighbour's value with its own value of the same cycle, so that two
neighbours always agree on which of them goes first.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking import phases
from behgraph.walking.robot_model import gait_scale, kinematics

NOT_FREE = -1.0
SEARCH_STEP_M = 1e-4  # a supporting foot's command going down by less than this is not searching
NO_SUPPORT = -1.0  # the support polygon's margin when fewer than three feet support (m)


def may_lift(
    own_progress: float,
    neighbour_progress: list[float | None],
    neighbour_legs: list[int],
    leg: int,
    min_step: float,
    tie_margin: float,
) -> bool:
    """The lift rule, from the leg's own progress and its neighbours' (all of the same cycle)."""
    if own_progress <= min_step:
        return False
    for other, progress in zip(neighbour_legs, neighbour_progress, strict=True):
        if progress is None or progress < 0.0:
            return False  # neighbour not down and loaded, or resolving a conflict
        if progress > own_progress + tie_margin:
            return False
        if abs(progress - own_progress) <= tie_margin and other < leg:
            return False
    return True


def neighbours_support(neighbour_progress: list[float | None]) -> bool:
    """Every neighbour is down, loaded and not resolving a conflict."""
    return all(supporting(progress) for progress in neighbour_progress)


def supporting(progress: float | None) -> bool:
    """A leg's published `support_progress` says it is down, loaded and not in conflict."""
    return progress is not None and progress >= 0.0


class Step(Behaviour):
    """`neighbour`: the support_progress of the neighbours, delayed one cycle. `aep`: the last
    one received holds; before any, and without a drive level, the reference moved forward by
    stride / 2. `target` while lifting and transferring; `phase` every cycle.
    `diagonal_progress`: the opposite corner's support_progress, delayed (with `diagonal`).
    `lift_margin`: how far inside the polygon of the feet left supporting the centre of mass
    would be after this leg's lift (support.py); below `min_margin` the leg stays down. While
    the leg lifts or transfers, the margin of the feet supporting without it: below
    `touchdown_margin` for `touchdown_delay` the step ends where the foot is, and the
    compliance level lowers it.
    `at_obstacle`: while true, the leg does not wait for its diagonal (the graph wires it).
    A foot unloaded in support whose command has not gone down for `hang_time` hangs: its
    ground-contact search gave up (`hanging`), and it steps without waiting its turn.
    params     leg, neighbours (leg number in each neighbour slot, -1: none), diagonal (the
               opposite corner leg, -1: none, the port is then not read), lift (m),
               lift_speed, swing_speed (m/s), min_step, tie_margin, reach_tolerance (m),
               stride (m), timeout (s per phase), min_margin, touchdown_margin (m),
               touchdown_delay (s), hang_time (s), robot;
               stride, min_step and the margins are LAURON's, times the robot's `gait_scale`
    """

    expected_ports = declare_ports(
        "sensor in loaded: bool",
        "sensor in conflict: bool",
        "sensor in foot_position: vec3",
        "sensor in foot_command: vec3",
        "sensor in neighbour[3]: float",
        "sensor in diagonal_progress?: float",
        "sensor in lift_margin?: float",
        "sensor in at_obstacle?: bool",
        "sensor out support_progress: float",
        "control in aep?: vec3",
        "control out target: vec3",
        "control out phase: int",
    )

    def setup(self) -> None:
        p = self.params
        self.leg = int(p.leg)
        # Slot k of the `neighbour` port array carries leg neighbours[k]; -1 marks an empty slot.
        self.slots = [k for k, n in enumerate(p.neighbours) if int(n) >= 0]
        self.neighbour_legs = [int(p.neighbours[k]) for k in self.slots]
        self.has_diagonal = int(getattr(p, "diagonal", -1)) >= 0
        robot = getattr(p, "robot", "")
        scale = gait_scale(robot)  # the gait lengths are LAURON's; 1.0 for LAURON
        self.min_margin = float(getattr(p, "min_margin", -math.inf)) * scale
        self.touchdown_margin = float(getattr(p, "touchdown_margin", -math.inf)) * scale
        delay = float(getattr(p, "touchdown_delay", 0.0))
        self.touchdown_ticks = max(1, round(delay / self.clock.dt))
        self.low_ticks = 0  # cycles up with the margin of the feet supporting below the floor
        self.lift = float(p.lift)
        self.lift_step = float(p.lift_speed) * self.clock.dt
        self.swing_step = float(p.swing_speed) * self.clock.dt
        self.min_step = float(p.min_step) * scale
        self.tie_margin = float(p.tie_margin)
        self.tolerance = float(p.reach_tolerance)
        self.timeout_ticks = max(1, round(float(p.timeout) / self.clock.dt))
        self.hang_ticks = max(1, round(float(p.hang_time) / self.clock.dt))
        reference = kinematics(robot).reference_feet()[self.leg]
        self.reference = reference
        self.reference_x, self.reference_y = float(reference[0]), float(reference[1])
        self.aep = reference + np.array((float(p.stride) * scale / 2.0, 0.0, 0.0))  # until told
        self.phase = phases.SUPPORT
        self.progress = 0.0
        self.published = NOT_FREE
        self.previous_published = NOT_FREE
        self.point = np.zeros(3)
        self.top_z = 0.0
        self.ticks_in_phase = 0
        self.search_low: float | None = None  # lowest command z of this unloaded spell
        self.search_stalled = 0  # cycles since that command last went down
        # the ports read every cycle, looked up once (None: the instance leaves the port out)
        self.aep_port = getattr(self.i, "aep", None)
        self.margin_port = getattr(self.i, "lift_margin", None)
        self.neighbour_ports = [self.i.neighbour[k] for k in self.slots]

    def sense(self) -> None:
        self.previous_published = self.published
        free = self.phase == phases.SUPPORT and bool(self.i.loaded.value)
        free = free and not self.i.conflict.value
        self.published = self.progress if free else NOT_FREE
        self.o.support_progress.value = self.published

    def control(self) -> None:
        position = self.i.foot_position.value
        command = self.i.foot_command.value
        if position is None or command is None:
            return
        aep_port = self.aep_port
        if aep_port is not None and aep_port.value is not None:
            self.aep = aep_port.value  # held: the drive level may run at a lower rate
        # plain floats: numpy's per-element indexing and arithmetic dominate on 3-vectors
        foot = position.tolist()
        aep = self.aep.tolist()
        self.progress = math.hypot(foot[0] - aep[0], foot[1] - aep[1])
        self.ticks_in_phase += 1
        phase = self.phase
        self._follow_the_ground_search(command)
        if phase in phases.STEPPING and self._support_failing():
            self._enter(phases.DESCEND)  # put the foot down where it is
        elif phase == phases.SUPPORT:
            self._support(command, aep)
        elif phase == phases.LIFT:
            self._lift(foot)
        elif phase == phases.TRANSFER:
            self._transfer(foot, aep)
        elif self.i.loaded.value:
            self._enter(phases.SUPPORT)
        phase = self.phase
        self.o.phase.value = phase
        step_ended = phase == phases.DESCEND and self.ticks_in_phase == 0
        if phase in phases.STEPPING or step_ended:  # the cycle a step ends commands its final point
            self.o.target.value = self.point.copy()

    def _follow_the_ground_search(self, command: np.ndarray) -> None:
        """Count the cycles an unloaded supporting foot's command has not gone down."""
        if self.phase != phases.SUPPORT or self.i.loaded.value:
            self.search_low, self.search_stalled = None, 0
            return
        z = float(command[2])
        if self.search_low is None or z < self.search_low - SEARCH_STEP_M:
            self.search_low, self.search_stalled = z, 0
        else:
            self.search_stalled += 1

    def hanging(self) -> bool:
        """Unloaded in support, the ground-contact search no longer lowering the foot."""
        return self.search_low is not None and self.search_stalled >= self.hang_ticks

    def _support(self, command: np.ndarray, aep: list[float]) -> None:
        if self.i.conflict.value:
            return
        if self.hanging():
            free = self.progress > self._min_step(aep) and neighbours_support(self._neighbours())
            if free and not self.waits_for_diagonal():
                self._start_step(command, aep)
            return
        if self.previous_published < 0.0:
            return
        if self.waits_for_diagonal():
            return  # the opposite corner is not supporting: lifting now leaves a Z of four
        if not self._stable_without_me():
            return
        if may_lift(
            self.previous_published,
            self._neighbours(),
            self.neighbour_legs,
            self.leg,
            self._min_step(aep),
            self.tie_margin,
        ):
            self._start_step(command, aep)

    def _neighbours(self) -> list[float | None]:
        """The neighbours' support_progress, in the order of `neighbour_legs`."""
        return [port.value for port in self.neighbour_ports]

    def _min_step(self, aep: list[float]) -> float:
        """Near a tight turning centre a leg's AEP is close to its reference: its minimum step
        shrinks with it, or that leg would never step."""
        half_step = math.hypot(aep[0] - self.reference_x, aep[1] - self.reference_y) / 2.0
        return min(self.min_step, half_step)

    def _start_step(self, command: np.ndarray, aep: list[float]) -> None:
        self.point[:] = command
        self.top_z = max(float(command[2]), aep[2]) + self.lift
        self._enter(phases.LIFT)

    def _stable_without_me(self) -> bool:
        """The support polygon left by this lift keeps the centre of mass `min_margin` inside
        (support.py); without a `lift_margin` input, always."""
        port = self.margin_port
        margin = None if port is None else port.value
        return margin is None or margin >= self.min_margin

    def _support_failing(self) -> bool:
        """The feet supporting while this leg is up have kept the centre of mass less than
        `touchdown_margin` inside their polygon (support.py) for `touchdown_delay`; without a
        `lift_margin`, never. Fewer than three feet loaded (no polygon: a load passing between
        feet) neither counts nor restarts the count."""
        port = self.margin_port
        margin = None if port is None else port.value
        if margin is None or margin >= self.touchdown_margin:
            self.low_ticks = 0
            return False
        if margin > NO_SUPPORT:
            self.low_ticks += 1
        return self.low_ticks >= self.touchdown_ticks

    def waits_for_diagonal(self) -> bool:
        """A corner leg waits while its opposite corner does not support, unless the graph tells
        it that it stands at an obstacle (`at_obstacle`: it must climb, and waiting for the rear
        diagonal there holds it back into a three-leg step on the obstacle's face)."""
        if not self.has_diagonal or supporting(self.i.diagonal_progress.value):
            return False
        at_obstacle = getattr(self.i, "at_obstacle", None)
        return not (at_obstacle is not None and bool(at_obstacle.value))

    def _lift(self, foot: list[float]) -> None:
        if self.ticks_in_phase == 1:
            self._lift_from_where_the_foot_is(foot)
        z = min(self.top_z, float(self.point[2]) + self.lift_step)
        self.point[2] = z
        risen = foot[2] >= self.top_z - self.tolerance
        if z >= self.top_z and (risen or self.ticks_in_phase > self.timeout_ticks):
            self._lift_from_where_the_foot_is(foot)  # it may have drawn back from a face
            self._enter(phases.TRANSFER)

    def _lift_from_where_the_foot_is(self, foot: list[float]) -> None:
        """The lift rises from the measured foot, not from its command: a foot held back by a
        block's face while its command lies inside the block would otherwise press on the face
        all the way up, and the friction of that push drags the trunk down at its corner."""
        self.point[0], self.point[1] = foot[0], foot[1]

    def _transfer(self, foot: list[float], aep: list[float]) -> None:
        x, y = float(self.point[0]), float(self.point[1])
        dx, dy = aep[0] - x, aep[1] - y
        distance = math.hypot(dx, dy)
        if distance > self.swing_step:
            self.point[0] = x + dx * self.swing_step / distance
            self.point[1] = y + dy * self.swing_step / distance
            return
        self.point[0], self.point[1] = aep[0], aep[1]
        arrived = math.hypot(foot[0] - aep[0], foot[1] - aep[1]) < self.tolerance
        if arrived or self.ticks_in_phase > self.timeout_ticks:
            self._enter(phases.DESCEND)

    def _enter(self, phase: int) -> None:
        self.phase = phase
        self.ticks_in_phase = 0
        if phase == phases.LIFT:
            self.low_ticks = 0  # one count over the whole step: lift and transfer
