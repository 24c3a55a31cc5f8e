"""Adaptation level: levelling, the uphill shift and the raise over an obstacle below."""

from __future__ import annotations

import numpy as np
import pytest

from behgraph.walking.adaptation import Posture
from walking_fixtures import bind, ports

PARAMS = {
    "level_rate": 0.5,
    "max_tilt": 0.08,
    "ramp_shift": 0.2,
    "max_shift": 0.04,
    "ir_nominal": 0.15,
    "clearance": 0.03,
    "max_raise": 0.04,
}


def _posture():
    inputs = ports(inclination=None, ir_down=None)
    outputs = ports(offset=None)
    return bind(Posture(), PARAMS, inputs, outputs), inputs, outputs


def test_levelling_turns_the_target_against_the_measured_tilt_up_to_a_limit() -> None:
    posture, inputs, outputs = _posture()
    inputs.ir_down.value = 0.15
    inputs.inclination.value = np.array([0.05, 0.0])  # left side up
    posture.control()
    assert outputs.offset.value[3] == pytest.approx(-0.5 * 0.01 * 0.05)
    for _ in range(2000):
        posture.control()
    assert outputs.offset.value[3] == pytest.approx(-0.08)  # partial levelling only


def test_climbing_shifts_the_body_forward_by_the_ground_slope() -> None:
    posture, inputs, outputs = _posture()
    inputs.ir_down.value = 0.15
    inputs.inclination.value = np.array([0.0, -0.1])  # nose up: climbing a 0.1 rad slope
    posture.control()
    assert outputs.offset.value[0] == pytest.approx(0.02, rel=0.01)
    for _ in range(2000):  # levelled as far as allowed: the slope estimate stays 0.1 rad
        inputs.inclination.value = np.array([0.0, -0.1 + posture.offset[4]])
        posture.control()
    assert outputs.offset.value[0] == pytest.approx(0.02, rel=0.01)
    assert outputs.offset.value[4] == pytest.approx(0.08)


def test_an_obstacle_below_raises_the_body() -> None:
    posture, inputs, outputs = _posture()
    inputs.inclination.value = np.zeros(2)
    inputs.ir_down.value = 0.14  # 1 cm: below the clearance, ignored
    posture.control()
    assert outputs.offset.value[2] == 0.0
    inputs.ir_down.value = 0.10  # 5 cm high obstacle: raise (at most 4 cm)
    posture.control()
    assert outputs.offset.value[2] == pytest.approx(0.04)


def test_descending_does_not_shift_the_body_back() -> None:
    posture, inputs, outputs = _posture()
    inputs.ir_down.value = 0.15
    inputs.inclination.value = np.array([0.0, 0.1])  # nose down
    posture.control()
    assert outputs.offset.value[0] == 0.0
