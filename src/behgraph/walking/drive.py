"""The drive level: steer by an instantaneous turning centre (paper, section 2).

A direction command is the turning centre in the trunk's x-y plane (or none: straight ahead).
Each leg's AEP is its reference position rotated about that centre by the angle that moves the
trunk's centre half a stride along its arc (straight ahead: the reference moved forward by half
a stride). No body trajectory is computed: balance makes the body follow the legs.
"""

from __future__ import annotations

import math

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.robot_model import gait_scale, kinematics


def anterior_extreme_positions(
    references: np.ndarray, stride: float, turn_centre: tuple[float, float] | None
) -> np.ndarray:
    """(6, 3) AEPs: references rotated about the turning centre (None: translated forward).

    A centre on the left (+y) turns the robot left (counter-clockwise seen from above).
    """
    aep = references.copy()
    if turn_centre is None:
        aep[:, 0] += stride / 2.0
        return aep
    cx, cy = turn_centre
    radius = math.hypot(cx, cy)
    if radius < 1e-9:
        raise ValueError("the turning centre cannot be the trunk's centre (turning on the spot)")
    angle = math.copysign(stride / 2.0 / radius, cy if cy != 0.0 else 1.0)
    c, s = math.cos(angle), math.sin(angle)
    dx, dy = references[:, 0] - cx, references[:, 1] - cy
    aep[:, 0] = cx + c * dx - s * dy
    aep[:, 1] = cy + s * dx + c * dy
    return aep


class Drive(Behaviour):
    """The AEPs for the turning centre of this cycle (`turn_centre`; no message: straight).

    params      stride (m, LAURON's: times the robot's `gait_scale`), robot
    """

    expected_ports = declare_ports(
        "control in turn_centre?: float[2]",
        "control out aep[6]: vec3",
    )

    def setup(self) -> None:
        p = self.params
        robot = getattr(p, "robot", "")
        self.stride = float(p.stride) * gait_scale(robot)  # LAURON's stride; 1.0 for LAURON
        self.references = kinematics(robot).reference_feet()
        self.centre: tuple[float, float] | None = None
        self.messages = self._messages(None)

    def control(self) -> None:
        port = getattr(self.i, "turn_centre", None)
        value = None if port is None else port.value
        centre = None if value is None else (float(value[0]), float(value[1]))
        if centre != self.centre:
            self.centre = centre
            self.messages = self._messages(centre)
        for leg, out in enumerate(self.o.aep):
            out.value = self.messages[leg]

    def _messages(self, centre: tuple[float, float] | None) -> list[np.ndarray]:
        aep = anterior_extreme_positions(self.references, self.stride, centre)
        return [aep[leg].copy() for leg in range(len(aep))]
