"""A leg of the centralised controller: its trajectory for each part of the central cycle.

The leg's own phase is the central phase plus its offset (0 or 0.5: the two tripods). While it
is below `duty` the leg supports: its commanded foot makes the cycle's rigid support motion
(the same for every supporting foot), whatever the other legs do — nothing waits. Above `duty`
the leg transfers, on a trajectory computed from where the transfer began to the leg's AEP:
lift (first quarter), swing at the raised height (middle half), descend (last quarter) to
`search_depth` below the reference height.

The trajectories are modified when a problem occurs (FZI's reflexes, as the paper describes
them): a foot that meets a horizontal force during the swing is raised by `raise_by` (up to
`max_raise`); a descending foot stops where it meets the ground; a foot that has not met the
ground when the support phase starts keeps descending during support, and a supporting foot that
lost its load descends slowly, both until it is loaded again or `max_depth` below the reference.

Commands are computed from the leg's own commanded position (the trajectory), never from the
measured one: a lagging leg is not waited for.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.rigid import feet_after_body_step
from behgraph.walking.robot_model import kinematics

SUPPORT, TRANSFER = 0, 1
LIFT_END, SWING_END = 0.25, 0.75  # shares of the transfer


class LegTrajectory(Behaviour):
    """`phase`: the central cycle's; `state`: 0 support, 1 transfer.
    params      leg, offset, duty, lift, search_depth, max_depth (m), descent_speed,
                support_speed (m/s), unloaded_ticks, force_threshold (N), raise_by,
                max_raise (m), stride (m, without a drive level), robot
    """

    path_params = frozenset({"robot"})  # a robot file (the graph declares it `path`)
    expected_ports = declare_ports(
        "sensor in loaded: bool",
        "sensor in foot_force: vec3",
        "sensor in foot_command: vec3",
        "control in phase: float",
        "control in support_step: pose",
        "control in aep?: vec3",
        "control out foot_target: vec3",
        "sensor out state: int",
    )

    def setup(self) -> None:
        p = self.params
        self.leg = int(p.leg)
        self.offset = float(p.offset)
        self.duty = float(p.duty)
        self.lift = float(p.lift)
        self.reference = kinematics(getattr(p, "robot", "")).reference_feet()[self.leg]
        self.ground_z = float(self.reference[2])
        self.search_z = self.ground_z - float(p.search_depth)
        self.lowest_z = self.ground_z - float(p.max_depth)
        self.descent_step = float(p.descent_speed) * self.clock.dt
        self.support_step = float(p.support_speed) * self.clock.dt
        self.unloaded_ticks = int(p.unloaded_ticks)
        self.force_threshold = float(p.force_threshold)
        self.raise_by = float(p.raise_by)
        self.max_raise = float(p.max_raise)
        self.default_aep = self.reference + np.array((float(p.stride) / 2.0, 0.0, 0.0))
        self.command = np.zeros(3)  # valid once `started`
        self.started = False
        self.state = SUPPORT
        self.touched = True
        self.unloaded_for = 0
        self.transfer_start = np.zeros(3)
        self.transfer_from = 0.0  # transfer share at which this transfer began
        self.extra = 0.0
        self.colliding = False

    def sense(self) -> None:
        self.o.state.value = self.state

    def control(self) -> None:
        phase = self.i.phase.value
        if not self.started:
            if self.i.foot_command.value is None or phase is None:
                return
            self.command = np.array(self.i.foot_command.value, dtype=float)
            self.started = True
        if phase is None:
            return
        local = (float(phase) + self.offset) % 1.0
        if local < self.duty:
            self._support()
        else:
            self._transfer((local - self.duty) / (1.0 - self.duty))
        self.o.foot_target.value = self.command.copy()

    # ---- support ----------------------------------------------------------------------------

    def _support(self) -> None:
        if self.state != SUPPORT:
            self.state = SUPPORT
            self.unloaded_for = 0
        step = self.i.support_step.value
        if step is not None:
            self.command = feet_after_body_step(self.command[None, :], np.asarray(step))[0]
        if self.i.loaded.value:
            self.touched, self.unloaded_for = True, 0
            return
        self.unloaded_for += 1
        if not self.touched:
            speed = self.descent_step  # the transfer ended before the foot met the ground
        elif self.unloaded_for >= self.unloaded_ticks:
            speed = self.support_step
        else:
            return
        self.command[2] = max(self.lowest_z, self.command[2] - speed)

    # ---- transfer ---------------------------------------------------------------------------

    def _transfer(self, share: float) -> None:
        if self.state != TRANSFER:
            self.state = TRANSFER
            self.transfer_start = self.command.copy()
            self.transfer_from = share
            self.extra = 0.0
            self.touched = False
        aep = self._aep()
        progress = (share - self.transfer_from) / max(1e-9, 1.0 - self.transfer_from)
        top = max(float(self.transfer_start[2]), float(aep[2])) + self.lift
        if progress < LIFT_END:
            z = self.transfer_start[2] + (top - self.transfer_start[2]) * progress / LIFT_END
            self.command = np.array((*self.transfer_start[:2], z))
        elif progress < SWING_END:
            self._react_to_collision()
            s = (progress - LIFT_END) / (SWING_END - LIFT_END)
            s = 0.5 - 0.5 * math.cos(math.pi * s)
            xy = self.transfer_start[:2] + (aep[:2] - self.transfer_start[:2]) * s
            self.command = np.array((*xy, top + self.extra))
        else:
            self._descend(aep, top + self.extra, (progress - SWING_END) / (1.0 - SWING_END))

    def _descend(self, aep: np.ndarray, top: float, s: float) -> None:
        if self.touched or (self.i.loaded.value and s > 0.0):
            self.touched = True
            return  # stopped where it met the ground
        z = top + (self.search_z - top) * s
        self.command = np.array((aep[0], aep[1], z))

    def _react_to_collision(self) -> None:
        force = self.i.foot_force.value
        hit = force is not None and math.hypot(force[0], force[1]) > self.force_threshold
        if hit and not self.colliding and self.extra < self.max_raise:
            self.extra = min(self.max_raise, self.extra + self.raise_by)
        self.colliding = hit

    def _aep(self) -> np.ndarray:
        port = getattr(self.i, "aep", None)
        return self.default_aep if port is None or port.value is None else port.value
