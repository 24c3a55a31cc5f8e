"""The legs level: per-leg kinematics and ground-contact sensing, just above the plant.

`LegKinematics` turns a leg's measured joint angles into its foot position (sense pass) and a
commanded foot position into joint targets (control pass). It remembers the last command it was
given: the balance level's coordination mechanism computes new commands from it (paper,
section 4), and `lag` (the distance from the commanded to the measured foot) tells balance when
to wait. `FootContact` debounces the foot force into a `loaded` flag.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.robot_model import kinematics


class LegKinematics(Behaviour):
    """One leg: FK up, IK down, holding the last commanded foot position.

    params     leg: int, robot: str (TOML override file, "" = default robot)
    """

    path_params = frozenset({"robot"})  # a robot file (the graph declares it `path`)
    expected_ports = declare_ports(
        "sensor in joint_angles: float[3]",
        "sensor out foot_position: vec3",
        "sensor out foot_command: vec3",
        "sensor out lag: float",
        "control in foot_target: vec3",
        "control out joint_targets: float[3]",
    )

    def setup(self) -> None:
        self.leg = int(self.params.leg)
        self.kin = kinematics(getattr(self.params, "robot", ""))
        self.solver = self.kin.legs[self.leg]  # this leg's FK and IK, looked up once
        self.command: np.ndarray | None = None
        self.joint_command: np.ndarray | None = None

    def sense(self) -> None:
        angles = self.i.joint_angles.value
        if angles is None:
            return
        position = self.solver.foot_position(angles)
        if self.command is None:
            self.command = position
        self.o.foot_position.value = position
        self.o.foot_command.value = self.command
        (cx, cy, cz), (px, py, pz) = self.command.tolist(), position.tolist()  # plain floats
        dx, dy, dz = cx - px, cy - py, cz - pz
        self.o.lag.value = math.sqrt(dx * dx + dy * dy + dz * dz)

    def control(self) -> None:
        target = self.i.foot_target.value
        if target is not None and (self.joint_command is None or target is not self.command):
            joints, reason = self.solver.solve(target)
            # An unreachable target is projected onto the workspace, so that the held command
            # is a place the foot can actually be (otherwise balance would wait for it forever).
            self.command = target if reason is None else self.solver.foot_position(joints)
            self.joint_command = joints
        if self.joint_command is not None:
            self.o.joint_targets.value = self.joint_command


class FootContact(Behaviour):
    """A foot is `loaded` when its vertical force exceeded the threshold in the last few ticks.

    params     threshold: float (N; < 0: the robot's own `sensors.contact_threshold`, 2 N for
               LAURON III), hold_ticks: int, robot: str (robot file, "" = default robot)
    """

    path_params = frozenset({"robot"})  # a robot file (the graph declares it `path`)
    expected_ports = declare_ports("sensor in foot_force: vec3", "sensor out loaded: bool")

    def setup(self) -> None:
        self.threshold = float(self.params.threshold)
        if self.threshold < 0.0:
            robot = kinematics(self.params.robot).description
            self.threshold = robot.config.sensors.contact_threshold
        self.hold_ticks = int(self.params.hold_ticks)
        self.ticks_since_force = self.hold_ticks + 1

    def sense(self) -> None:
        force = self.i.foot_force.value
        if force is not None and force[2] > self.threshold:
            self.ticks_since_force = 0
        else:
            self.ticks_since_force += 1
        self.o.loaded.value = self.ticks_since_force < self.hold_ticks


def smoothing(tau: float, dt: float) -> float:
    """The weight of a new sample in a first-order low-pass of time constant `tau` sampled
    every `dt` (1: no filtering)."""
    return 1.0 if tau <= 0.0 else dt / (tau + dt)


def low_pass(state: np.ndarray | None, sample: object, weight: float) -> np.ndarray:
    """A new array: state + weight·(sample − state), or the sample itself at the start.

    Element by element in plain floats: the same values as the numpy expression, for a
    fraction of its per-call overhead on 2- and 3-vectors.
    """
    if state is None:
        return np.array(sample, dtype=float)
    values = sample if type(sample) is np.ndarray else np.asarray(sample, dtype=float)
    old, new = state.tolist(), values.tolist()
    if len(old) == 3 == len(new):  # six foot forces a cycle: the comprehension costs a third
        (s0, s1, s2), (v0, v1, v2) = old, new
        return np.array((s0 + weight * (v0 - s0), s1 + weight * (v1 - s1), s2 + weight * (v2 - s2)))
    return np.array([s + weight * (v - s) for s, v in zip(old, new, strict=True)])


class ContactFilter(Behaviour):
    """The foot force, low-passed (first order, time constant `tau`) before contact sensing:
    force-sensor noise must not make a swinging foot look loaded.

    params     tau: float (s; 0 = pass through)
    """

    expected_ports = declare_ports("sensor in foot_force: vec3", "sensor out filtered: vec3")

    def setup(self) -> None:
        self.weight = smoothing(float(self.params.tau), self.clock.dt)
        self.state: np.ndarray | None = None

    def sense(self) -> None:
        force = self.i.foot_force.value
        if force is None:
            return
        self.state = low_pass(self.state, force, self.weight)
        self.o.filtered.value = self.state


class InclinationFilter(Behaviour):
    """Roll and pitch, low-passed (first order, time constant `tau`) for the adaptation level,
    which levels the trunk slowly and must not chase inclinometer noise.

    params     tau: float (s; 0 = pass through)
    """

    expected_ports = declare_ports(
        "sensor in inclination: float[2]", "sensor out filtered: float[2]"
    )

    def setup(self) -> None:
        self.weight = smoothing(float(self.params.tau), self.clock.dt)
        self.state: np.ndarray | None = None

    def sense(self) -> None:
        tilt = self.i.inclination.value
        if tilt is None:
            return
        self.state = low_pass(self.state, tilt, self.weight)
        self.o.filtered.value = self.state
