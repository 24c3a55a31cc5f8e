"""The compliance level: keep supporting feet on the ground, and step higher after a collision.

`GroundContact` (paper, section 2): a supporting or descending foot with no vertical force
descends until it has one. A descending foot (after a step) goes down fast; a supporting foot
that lost its load goes down slowly and only after several unloaded ticks (faster would make
it fight the balance level's height correction and rock the robot between tripods). When the
foot touches down, the command is set to where the foot really is, so that balance, which
continues from the last command, does not see a lagging leg; and so it is whenever a loaded
supporting foot is held more than `press_tolerance` above its command (a foot on a box edge,
commanded into the box): otherwise the balance level waits for a lag that never ends.

`StepHigher`: a leg in a long horizontal move (the transfer phase) whose foot meets a force
raises it further and retries: while it does, its raised target suppresses the step's own on
the way to the leg's priority module (wiring, not a choice made here). It reports the conflict
upwards so that the walk level lifts no other leg meanwhile. A foot raised against a face
first draws back from it by `retreat` (along the face's horizontal push), and so does a foot
that meets a face while it lifts (dragged up a block's side: the face pushes it away and its
friction pulls it down): raised straight up along the face, the friction of the leg's push
drags the trunk down at that corner, and on high blocks the robot tipped over it.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking import phases


class GroundContact(Behaviour):
    """Without a walk level (no `phase`) every leg is supporting.
    params     descent_speed, support_speed (m/s), unloaded_ticks: int, max_depth (m below the
               position where the foot started to descend), press_tolerance (m: a loaded foot
               held this far above its command is commanded where it is)
    """

    expected_ports = declare_ports(
        "sensor in loaded: bool",
        "sensor in foot_position: vec3",
        "sensor in foot_command: vec3",
        "control in phase?: int",
        "control out foot_target: vec3",
    )

    def setup(self) -> None:
        self.descent_step = float(self.params.descent_speed) * self.clock.dt
        self.support_step = float(self.params.support_speed) * self.clock.dt
        self.unloaded_ticks = int(self.params.unloaded_ticks)
        self.max_depth = float(self.params.max_depth)
        self.press_tolerance = float(self.params.press_tolerance)
        self.unloaded_for = 0
        self.lowest_z: float | None = None
        self.descending = False
        self.after_step = False  # a step ended and the foot has not been re-seated since
        self.phase_port = getattr(self.i, "phase", None)  # None: no walk level

    def control(self) -> None:
        command = self.i.foot_command.value
        if command is None:
            return
        phase_port = self.phase_port
        phase = (
            phases.SUPPORT if phase_port is None or phase_port.value is None else phase_port.value
        )
        if phase in phases.STEPPING:
            self._reset()
            self.after_step = True
            return
        if self.i.loaded.value:
            position = self.i.foot_position.value
            pressed = position is not None and (
                float(command[2]) < float(position[2]) - self.press_tolerance
            )
            if self.descending or self.after_step or pressed:
                # touch-down, or held up by the ground: command where the foot really is. Also
                # when the step ended on a loaded foot (it met a block top or face before its
                # AEP): the step's final target suppresses this one in that cycle, so the first
                # support cycle re-seats, or the AEP stays commanded inside the block and the
                # lag makes balance wait for good.
                self.o.foot_target.value = position
                self.after_step = phase == phases.DESCEND
            self._reset()
            return
        self.unloaded_for += 1
        if phase == phases.DESCEND:
            step = self.descent_step
        elif self.unloaded_for >= self.unloaded_ticks:
            step = self.support_step
        else:
            return
        self.descending = True
        x, y, z = command.tolist()  # plain floats, not three numpy scalars
        if self.lowest_z is None:
            self.lowest_z = z - self.max_depth
        self.o.foot_target.value = np.array((x, y, max(self.lowest_z, z - step)))

    def _reset(self) -> None:
        self.unloaded_for = 0
        self.lowest_z = None
        self.descending = False


class StepHigher(Behaviour):
    """`step_target`: the step behaviour's command; `foot_target`: only while it raises the
    foot (it suppresses the step's target); `conflict`: a collision is being resolved.
    params     force_threshold (N, horizontal), raise_by (m per collision), max_raise (m),
               tolerance (m: how close to the raised height before the move resumes),
               retreat (m: how far a raised or lifting foot draws back from the face it met)

    Which target wins is wiring: `step.target -> ... suppressed by higher.foot_target`.
    """

    expected_ports = declare_ports(
        "sensor in foot_force: vec3",
        "sensor in foot_position: vec3",
        "control in step_target: vec3",
        "control in phase: int",
        "control out foot_target: vec3",
        "sensor out conflict: bool",
    )

    def setup(self) -> None:
        self.force_threshold = float(self.params.force_threshold)
        self.raise_by = float(self.params.raise_by)
        self.max_raise = float(self.params.max_raise)
        self.tolerance = float(self.params.tolerance)
        self.retreat = float(getattr(self.params, "retreat", 0.0))
        self.lift_xy: tuple[float, float] | None = None
        self.extra = 0.0
        self.raising = False
        self.hold_xy: tuple[float, float] = (0.0, 0.0)
        self.conflict = False

    def sense(self) -> None:
        self.o.conflict.value = self.conflict

    def control(self) -> None:
        target, phase = self.i.step_target.value, self.i.phase.value
        if target is None or phase not in phases.STEPPING:
            self.extra, self.raising, self.conflict = 0.0, False, False
            self.lift_xy = None
            return
        position = self.i.foot_position.value
        if phase == phases.LIFT:
            self._lift_clear_of_a_face(target, position)
            return
        if phase == phases.TRANSFER and self._collided():
            if not self.raising and self.extra < self.max_raise:
                self.extra = min(self.max_raise, self.extra + self.raise_by)
                self.raising = True
                self.hold_xy = self._drawn_back(position)
            self.conflict = True
        raised_z = float(target[2]) + self.extra
        if self.raising:
            if position[2] >= raised_z - self.tolerance:
                self.raising = False
            else:
                self.o.foot_target.value = np.array((self.hold_xy[0], self.hold_xy[1], raised_z))
                return
        if self.extra != 0.0:
            self.o.foot_target.value = np.array((target[0], target[1], raised_z))

    def _drawn_back(self, position: np.ndarray) -> tuple[float, float]:
        """The foot's place moved `retreat` along the horizontal force on it (off the face)."""
        force = self.i.foot_force.value
        x, y = float(position[0]), float(position[1])
        if force is None:
            return (x, y)
        fx, fy = float(force[0]), float(force[1])
        push = math.hypot(fx, fy)
        if push <= 0.0:
            return (x, y)
        return (x + self.retreat * fx / push, y + self.retreat * fy / push)

    def _lift_clear_of_a_face(self, target: np.ndarray, position: np.ndarray) -> None:
        """While lifting: a foot dragged up a face (horizontal force above the threshold and
        friction pulling it down) draws back from it and lifts from there."""
        force = self.i.foot_force.value
        if self.retreat > 0.0 and self.lift_xy is None and force is not None:
            dragged = float(force[2]) < -self.force_threshold
            if dragged and self._collided():
                self.lift_xy = self._drawn_back(position)
                self.conflict = True
        if self.lift_xy is not None:
            self.o.foot_target.value = np.array((*self.lift_xy, float(target[2])))

    def _collided(self) -> bool:
        force = self.i.foot_force.value
        if force is None:
            return False
        return math.hypot(float(force[0]), float(force[1])) > self.force_threshold
