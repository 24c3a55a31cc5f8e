"""The adaptation level: shift the balance target from exteroceptive data (paper, section 2).

Balance only sees where the feet are relative to the body. `Posture` moves its target from the
body's other sensors: it levels the trunk from the inclinometers (slowly, as an integrator, and
only partly: a trunk level on a steep slope leaves the legs at the ends of their range), shifts
the body forward in proportion to the ground's slope when climbing, and raises it when the
downward infrared ranger sees an obstacle under the front of the trunk.
"""

from __future__ import annotations

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.robot_model import kinematics


def clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


class Posture(Behaviour):
    """`inclination`: roll, pitch (rad); `ir_down` (m); `offset`: the body's target relative to
    the reference stance.
    params     level_rate (1/s), max_tilt (rad), ramp_shift (m per rad of pitch), max_shift (m),
               ir_nominal (m, the downward range on flat ground; < 0: the robot's own, its
               stance height less the ranger's depth below the trunk origin), clearance (m),
               max_raise (m), robot (robot file, "" = the built-in LAURON)
    """

    expected_ports = declare_ports(
        "sensor in inclination: float[2]",
        "sensor in ir_down: float",
        "control out offset: pose",
    )

    def setup(self) -> None:
        p = self.params
        self.level_rate = float(p.level_rate) * self.clock.dt
        self.max_tilt = float(p.max_tilt)
        self.ramp_shift = float(p.ramp_shift)
        self.max_shift = float(p.max_shift)
        self.ir_nominal = float(p.ir_nominal)
        if self.ir_nominal < 0.0:
            robot = kinematics(getattr(p, "robot", "")).description
            self.ir_nominal = robot.stance_height + robot.config.sensors.ir_down_origin[2]
        self.clearance = float(p.clearance)
        self.max_raise = float(p.max_raise)
        self.offset = np.zeros(6)

    def control(self) -> None:
        inclination = self.i.inclination.value
        if inclination is not None:
            roll, pitch = float(inclination[0]), float(inclination[1])
            # Rotating the target against the measured tilt levels the trunk over time.
            self.offset[3] = clamp(self.offset[3] - self.level_rate * roll, self.max_tilt)
            self.offset[4] = clamp(self.offset[4] - self.level_rate * pitch, self.max_tilt)
            # The ground's slope is the trunk's pitch minus the pitch the leveller added to the
            # target. Nose-up is negative about +y: climbing, shift the body forward (uphill).
            # Forward only: shifting the body back on a descent would bring every foot nearer
            # its AEP than a step's minimum, and no leg would step again.
            slope = pitch - self.offset[4]
            self.offset[0] = min(self.max_shift, max(0.0, -self.ramp_shift * slope))
        ir_down = self.i.ir_down.value
        if ir_down is not None:
            obstacle = self.ir_nominal - float(ir_down)
            self.offset[2] = min(self.max_raise, obstacle) if obstacle > self.clearance else 0.0
        self.o.offset.value = self.offset.copy()
