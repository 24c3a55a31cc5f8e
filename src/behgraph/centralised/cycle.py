"""The centralised controller's clock: one cycle phase for all legs (FZI's approach).

The paper (section 1) describes FZI's controller for LAURON III as centralised: "a cycle phase is
centrally defined for the coordination of the movement of all legs, and individual leg
trajectories are computed for each part of the leg cycle (transfer and support)". `CentralCycle`
is that clock. Every cycle it advances the phase by dt / period and sends it to every leg, with
the rigid motion that every supporting foot makes this cycle (`support_step`, a body step as in
behgraph.walking.rigid): the feet sweep from their AEP to their PEP in one support phase, by a
translation (straight ahead) or a rotation about the turning centre. The AEPs come from the same
drive level as the decentralised controller's (walking.drive); the centre and the stroke are
recovered from them by a rigid fit of the reference feet onto the AEPs.

The phase starts at duty / 2: the legs start at their reference positions, which is mid-support
for the legs with phase offset 0 and mid-transfer for those with offset 0.5.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.drive import anterior_extreme_positions
from behgraph.walking.rigid import rigid_fit
from behgraph.walking.robot_model import kinematics


def support_body_step(references: np.ndarray, aeps: np.ndarray, fraction: float) -> np.ndarray:
    """The body step (x, y, z, rx, ry, rz) for `fraction` of one support stroke.

    Over one whole stroke the feet go from AEP (the reference moved by the drive's motion M) to
    PEP (the reference moved by M⁻¹), so the body moves by M² relative to the ground.
    """
    rotation, translation = rigid_fit(references, aeps, np.ones(len(references)))
    angle = math.atan2(rotation[1, 0], rotation[0, 0])
    step = np.zeros(6)
    if abs(angle) < 1e-9:
        step[:2] = 2.0 * fraction * translation[:2]
        return step
    # The drive's motion is a rotation about the turning centre c: (I − R) c = t.
    centre = np.linalg.solve(np.eye(2) - rotation[:2, :2], translation[:2])
    phi = 2.0 * angle * fraction
    c, s = math.cos(phi), math.sin(phi)
    turned = np.array((c * centre[0] - s * centre[1], s * centre[0] + c * centre[1]))
    step[:2] = centre - turned
    step[5] = phi
    return step


class CentralCycle(Behaviour):
    """`aep` from the drive level (without one: straight ahead); `phase` in [0, 1);
    `support_step`: this cycle's body step.
    params      period (s per step cycle), duty (support share of the cycle), stride (m,
                without a drive level), robot
    """

    path_params = frozenset({"robot"})  # a robot file (the graph declares it `path`)
    expected_ports = declare_ports(
        "control in aep[6]?: vec3",
        "control out phase: float",
        "control out support_step: pose",
    )

    def setup(self) -> None:
        p = self.params
        self.period = float(p.period)
        self.duty = float(p.duty)
        if not 0.0 < self.duty < 1.0 or self.period <= 0.0:
            raise ValueError("period must be positive and duty within (0, 1)")
        self.references = kinematics(getattr(p, "robot", "")).reference_feet()
        self.default_aeps = anterior_extreme_positions(self.references, float(p.stride), None)
        self.aeps = np.zeros_like(self.references)
        self.phase = self.duty / 2.0
        self.fraction = self.clock.dt / (self.duty * self.period)
        self.last_aeps: np.ndarray | None = None
        self.step = np.zeros(6)

    def control(self) -> None:
        aep_ports = getattr(self.i, "aep", None)
        if aep_ports is not None and all(port.value is not None for port in aep_ports):
            for leg, port in enumerate(aep_ports):
                self.aeps[leg] = port.value
        else:
            self.aeps[:] = self.default_aeps
        if self.last_aeps is None or not np.array_equal(self.aeps, self.last_aeps):
            self.step = support_body_step(self.references, self.aeps, self.fraction)
            self.last_aeps = self.aeps.copy()
        self.o.phase.value = self.phase
        self.o.support_step.value = self.step.copy()
        self.phase = (self.phase + self.clock.dt / self.period) % 1.0
