"""Heading feedback for the drive level: steer by choosing the turning centre (paper, section 2).

The drive level's one steering input is the instantaneous turning centre: a centre far to the
side is straight ahead, a nearer one a sharper turn. `HeadingHold` closes the loop the paper
leaves open: from the heading sensor (the plant's integrated gyro) it picks, every drive cycle,
the centre on the trunk's y axis whose arc turns the trunk towards the commanded heading — or
towards a waypoint, whose bearing comes from `Odometry` (the stance feet's motion, dead
reckoning in the start frame). `TurnCentre` is the fixed centre of `--turn-centre`; the drive
level's priority module lets it win over the hold (graphs/levels/drive.beh).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from behgraph.robot.config import LEG_COUNT
from behgraph.runtime.behaviour import Behaviour, declare_ports
from behgraph.walking.robot_model import kinematics

MAX_RADIUS = 1000.0  # m: the "straight ahead" centre (a 12 cm stride turns it by 0.007 deg)
# A waypoint inside the sharpest turning circle is walked away from until it lies outside the
# circle this many times larger (a margin: the legs answer a new centre a step late).
CLEARANCE = 1.5


def steering_centre(
    error: float, stride: float, gain: float, max_angle: float
) -> tuple[float, float]:
    """The turning centre (trunk frame, on the y axis) that corrects a heading `error` (rad,
    + = turn left): the AEPs rotate by gain·error (at most `max_angle`) about it per half
    stride, so the centre lies at y = (stride / 2) / angle."""
    angle = max(-max_angle, min(max_angle, gain * error))
    half = stride / 2.0
    if abs(angle) * MAX_RADIUS < half:
        return (0.0, math.copysign(MAX_RADIUS, angle if angle != 0.0 else 1.0))
    return (0.0, half / angle)


def inside_turning_circle(ahead: float, left: float, radius: float) -> bool:
    """A point `ahead` m in front and `left` m to the left of the trunk lies inside the circle
    of `radius` the trunk would turn on towards it: turning there would circle it for ever."""
    return ahead * ahead + left * left < 2.0 * abs(left) * radius


class TurnCentre(Behaviour):
    """The commanded fixed turning centre: a message only when `turning`.

    params      turning: bool, turn_x, turn_y (m, trunk frame)
    """

    expected_ports = declare_ports("control out turn_centre: float[2]")

    def setup(self) -> None:
        p = self.params
        self.turning = bool(p.turning)
        self.centre = np.array((float(p.turn_x), float(p.turn_y)))

    def control(self) -> None:
        if self.turning:
            self.o.turn_centre.value = self.centre


class Odometry(Behaviour):
    """Dead reckoning: the trunk's position in the start frame (x forward at the start, y left).

    Each cycle the trunk moved by minus the mean motion (trunk frame) of the feet in ground
    contact now and in the previous cycle, turned into the start frame by the heading.

    params      robot: str
    """

    path_params = frozenset({"robot"})  # a robot file (the graph declares it `path`)
    expected_ports = declare_ports(
        "sensor in joint_angles[6]?: float[3]",
        "sensor in ground_contact[6]?: bool",
        "sensor in heading?: float",
        "sensor out position: float[2]",
    )

    def setup(self) -> None:
        self.kin = kinematics(getattr(self.params, "robot", ""))
        self.position = np.zeros(2)
        self.previous: list[tuple[float, float] | None] = [None] * LEG_COUNT

    def sense(self) -> None:
        heading_port = getattr(self.i, "heading", None)
        heading = None if heading_port is None else heading_port.value
        angle_ports = getattr(self.i, "joint_angles", None)
        contact_ports = getattr(self.i, "ground_contact", None)
        if heading is None or angle_ports is None or contact_ports is None:
            return
        # plain floats (the same values as numpy's mean over the rows, for a fraction of its cost)
        sum_x = sum_y = 0.0
        moves = 0
        for leg in range(LEG_COUNT):
            angles, contact = angle_ports[leg].value, contact_ports[leg].value
            if angles is None or not contact:
                self.previous[leg] = None
                continue
            fx, fy, _ = self.kin.foot_position(leg, angles).tolist()
            before = self.previous[leg]
            if before is not None:
                move_x, move_y = before[0] - fx, before[1] - fy
                sum_x, sum_y = (move_x, move_y) if moves == 0 else (sum_x + move_x, sum_y + move_y)
                moves += 1
            self.previous[leg] = (fx, fy)
        if moves:
            dx, dy = sum_x / moves, sum_y / moves
            c, s = math.cos(heading), math.sin(heading)
            x, y = self.position.tolist()  # plain floats: the same sums, one array fewer
            self.position = np.array((x + (c * dx - s * dy), y + (s * dx + c * dy)))
        self.o.position.value = self.position


class HeadingHold(Behaviour):
    """Hold a commanded heading, or steer to a waypoint, by choosing the turning centre.

    params      hold: bool (false: silent), heading_deg (relative to the start heading, + =
                left), to_waypoint: bool, waypoint: float[2] (m, start frame), reach (m: closer
                than this the waypoint is reached and the bearing of arrival is held), stride
                (m), gain (AEP rotation per radian of error), max_angle (rad per half stride)
    """

    expected_ports = declare_ports(
        "sensor in heading?: float",
        "sensor in position?: float[2]",
        "control out turn_centre: float[2]",
    )

    def setup(self) -> None:
        p = self.params
        self.hold = bool(p.hold)
        self.target = math.radians(float(p.heading_deg))
        self.to_waypoint = bool(p.to_waypoint)
        self.waypoint = np.array([float(v) for v in p.waypoint])
        self.reach = float(p.reach)
        self.stride = float(p.stride)
        self.gain = float(p.gain)
        self.max_angle = float(p.max_angle)
        self.clearing = False  # walking away from a waypoint inside the sharpest turn

    def control(self) -> None:
        heading = _value(self.i, "heading")
        if not self.hold or heading is None:
            return
        if self.to_waypoint:
            self._aim_at_waypoint(float(heading), _value(self.i, "position"))
        error = math.remainder(self.target - float(heading), math.tau)
        centre = steering_centre(error, self.stride, self.gain, self.max_angle)
        self.o.turn_centre.value = np.array(centre)

    def _aim_at_waypoint(self, heading: float, position: np.ndarray | None) -> None:
        if position is None:
            return
        dx, dy = self.waypoint[0] - position[0], self.waypoint[1] - position[1]
        if math.hypot(dx, dy) < self.reach:
            self.to_waypoint = False  # arrived: keep the bearing it arrived with
            return
        c, s = math.cos(heading), math.sin(heading)
        ahead, left = c * dx + s * dy, -s * dx + c * dy
        sharpest = self.stride / 2.0 / self.max_angle  # the radius of a saturated correction
        margin = CLEARANCE if self.clearing else 1.0
        self.clearing = inside_turning_circle(ahead, left, margin * sharpest)
        if self.clearing:
            self.target = heading  # walk straight on until the waypoint is outside the circle
            return
        self.target = math.atan2(dy, dx)


def _value(ports: object, name: str) -> Any:
    """The message on an optional input (None: no message, or the port left out)."""
    port = getattr(ports, name, None)
    return None if port is None else port.value
