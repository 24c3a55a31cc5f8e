"""The joints' position servos: DART SERVO actuators fed a velocity command every physics step.

Per joint, every step: v = k·e + q̇*, where e = q* − q (zero inside the dead band), clipped to the
velocity limit; DART realises v under the joint's force limit, so a loaded or fast-commanded
joint lags. q̇* (velocity feed-forward, optional) is the target's rate of change estimated from
successive targets. Gains and force limits carry a seeded per-joint spread (real motors differ).
"""

from __future__ import annotations

import math

import dartpy as dart
import numpy as np
from numpy.typing import NDArray

from behgraph.robot.config import JOINTS_PER_LEG, LEG_COUNT, ActuatorConfig
from behgraph.sim.model import HexapodModel

FloatArray = NDArray[np.float64]
JOINT_COUNT = LEG_COUNT * JOINTS_PER_LEG
# Targets further apart than this are steps, not a stream to extrapolate: no feed-forward.
FEEDFORWARD_MAX_INTERVAL = 0.05  # s (command streams of 20 Hz and faster)


def actuator_spread(config: ActuatorConfig) -> tuple[FloatArray, FloatArray]:
    """(6, 3) gain factors and (6, 3) strength factors, uniform in [1 − spread, 1 + spread]."""
    rng = np.random.default_rng(config.seed)
    gain = 1.0 + config.gain_spread * rng.uniform(-1.0, 1.0, size=(LEG_COUNT, JOINTS_PER_LEG))
    strength = 1.0 + config.strength_spread * rng.uniform(
        -1.0, 1.0, size=(LEG_COUNT, JOINTS_PER_LEG)
    )
    return gain, strength


class ServoBank:
    """The 18 leg servos of one hexapod. `apply()` must be called before every physics step."""

    def __init__(
        self,
        model: HexapodModel,
        config: ActuatorConfig,
        force_limits: FloatArray | None = None,
        velocity_limits: FloatArray | None = None,
    ) -> None:
        """`force_limits`, `velocity_limits`: (6, 3) per joint (a URDF robot's), else the
        config's per joint kind."""
        self._skeleton = model.skeleton
        self._dofs = model.leg_dofs
        gain_factor, strength_factor = actuator_spread(config)
        self.gains: FloatArray = (config.gain * gain_factor).ravel()
        force = np.array(config.force_limit) if force_limits is None else force_limits
        self.force_limits: FloatArray = (force * strength_factor).ravel()
        speed = config.velocity_limit if velocity_limits is None else velocity_limits
        self.velocity_limit: FloatArray = np.broadcast_to(speed, (LEG_COUNT, 3)).ravel().copy()
        self.dead_band = math.radians(config.dead_band_deg)
        self.feedforward = config.velocity_feedforward
        self.targets: FloatArray = np.zeros(JOINT_COUNT)
        self.target_velocities: FloatArray = np.zeros(JOINT_COUNT)
        self._last_set_time = [-math.inf] * LEG_COUNT
        # plain floats: the expiry check runs every cycle, numpy's per-call overhead dominates
        self._feedforward_until = [math.inf] * LEG_COUNT
        self._next_expiry = math.inf
        self._commands: FloatArray = np.zeros(model.skeleton.getNumDofs())
        self._upper: FloatArray = np.broadcast_to(self.velocity_limit, (JOINT_COUNT,)).copy()
        self._lower: FloatArray = -self._upper
        self._error: FloatArray = np.zeros(JOINT_COUNT)
        # A slice of the DOFs (the built-in model) makes the velocity a view of the commands.
        self._velocity: FloatArray = (
            self._commands[self._dofs] if isinstance(self._dofs, slice) else np.zeros(JOINT_COUNT)
        )
        self._configure_joints(model, config)

    def _configure_joints(self, model: HexapodModel, config: ActuatorConfig) -> None:
        # The speed limit is applied by clipping the command. DART's own joint velocity limits
        # are left infinite: with a SERVO joint at its velocity limit, DART 6.20 kept the joint
        # at that speed whatever the command (measured: a swing ran through its target into
        # the joint stop at -4 rad/s while +4 rad/s was commanded).
        limits = self.force_limits.reshape(LEG_COUNT, JOINTS_PER_LEG)
        for leg, bodies in enumerate(model.legs):
            for j, joint in enumerate(bodies.joints):
                joint.setActuatorType(dart.dynamics.ActuatorType.SERVO)
                joint.setForceLowerLimit(0, -limits[leg, j])
                joint.setForceUpperLimit(0, limits[leg, j])
                joint.setDampingCoefficient(0, config.joint_damping)

    def hold(self, q: FloatArray) -> None:
        """Set all targets to `q` (6, 3) with no feed-forward (e.g. to hold a pose)."""
        self.targets[:] = np.asarray(q, dtype=float).ravel()
        self.target_velocities[:] = 0.0
        self._feedforward_until = [math.inf] * LEG_COUNT
        self._next_expiry = math.inf

    def set_leg_target(self, leg: int, q: FloatArray, time: float) -> None:
        """A new target for one leg at simulated `time`; updates its feed-forward velocity.

        The feed-forward lasts one command interval (the time since the leg's previous target):
        if no new target comes by then, the target is standing still and it stops. Targets more
        than FEEDFORWARD_MAX_INTERVAL apart get none: a lone jump is a step, not a ramp.
        """
        first = JOINTS_PER_LEG * leg
        elapsed = time - self._last_set_time[leg]
        # plain floats: numpy's per-call overhead dominates on 3-vectors (same values)
        q0, q1, q2 = np.asarray(q, dtype=float).tolist()
        targets = self.targets
        if self.feedforward and 0.0 < elapsed <= FEEDFORWARD_MAX_INTERVAL + 1e-9:
            old0, old1, old2 = targets[first : first + JOINTS_PER_LEG].tolist()
            _set_row(
                self.target_velocities,
                first,
                ((q0 - old0) / elapsed, (q1 - old1) / elapsed, (q2 - old2) / elapsed),
            )
            self._feedforward_until[leg] = time + elapsed
            self._next_expiry = min(self._next_expiry, time + elapsed)
        else:
            _set_row(self.target_velocities, first, (0.0, 0.0, 0.0))
        _set_row(targets, first, (q0, q1, q2))
        self._last_set_time[leg] = time

    def _expire_feedforward(self, time: float) -> None:
        until, limit = self._feedforward_until, time + 1e-9
        for leg, end in enumerate(until):
            if end <= limit:
                _set_row(self.target_velocities, JOINTS_PER_LEG * leg, (0.0, 0.0, 0.0))
                until[leg] = math.inf
        self._next_expiry = min(until)

    def apply(self, time: float) -> None:
        """Compute and set the velocity commands for the physics step starting at `time`."""
        if time >= self._next_expiry - 1e-9:
            self._expire_feedforward(time)
        error = self._error
        np.subtract(self.targets, self._skeleton.getPositions()[self._dofs], out=error)
        if self.dead_band > 0.0:
            error[np.abs(error) < self.dead_band] = 0.0
        velocity = self._velocity
        np.multiply(self.gains, error, out=velocity)
        np.add(velocity, self.target_velocities, out=velocity)
        # np.clip's Python wrapper costs more than these two ufuncs (same result).
        np.maximum(velocity, self._lower, out=velocity)
        np.minimum(velocity, self._upper, out=velocity)
        if velocity.base is not self._commands:
            self._commands[self._dofs] = velocity
        self._skeleton.setCommands(self._commands)


def _set_row(values: FloatArray, first: int, row: tuple[float, float, float]) -> None:
    """values[first : first + 3] = row, element by element (a slice assignment costs 2.5x)."""
    values[first], values[first + 1], values[first + 2] = row
