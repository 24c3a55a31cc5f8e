"""Adaptation level: levelling, the uphill shift (held after a climb) and the body's height
over an obstacle or a drop below."""

from __future__ import annotations

import numpy as np
import pytest

from behgraph.walking.adaptation import Posture
from walking_fixtures import bind, ports

PARAMS = {
    "level_rate": 0.5,
    "unwind_rate": 2.0,
    "max_tilt": 0.08,
    "ramp_shift": 0.2,
    "max_shift": 0.04,
    "ir_nominal": 0.15,
    "clearance": 0.03,
    "max_raise": 0.04,
    "drop_clearance": 0.05,
    "max_lower": 0.05,
    "shift_release": 0.01,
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


def test_the_climbing_shift_outlasts_the_climb_and_goes_back_at_the_release_rate() -> None:
    posture, inputs, outputs = _posture()
    inputs.ir_down.value = 0.15
    inputs.inclination.value = np.array([0.0, -0.1])  # nose up: 2 cm of shift at once
    posture.control()
    assert outputs.offset.value[0] == pytest.approx(0.02, rel=0.01)
    inputs.inclination.value = np.array([0.0, 0.1])  # nose down (over a box): no shift wanted
    for _ in range(100):  # 1 s at 0.01 m/s: 1 cm back, not 2
        posture.control()
    assert outputs.offset.value[0] == pytest.approx(0.01, abs=0.001)
    for _ in range(200):
        posture.control()
    assert outputs.offset.value[0] == 0.0  # and never behind the reference


def test_a_drop_below_lowers_the_body_and_a_shallow_one_is_ignored() -> None:
    posture, inputs, outputs = _posture()
    inputs.inclination.value = np.zeros(2)
    inputs.ir_down.value = 0.19  # 4 cm lower than the nominal ground: ignored
    posture.control()
    assert outputs.offset.value[2] == 0.0
    inputs.ir_down.value = 0.21  # 6 cm: lower (at most 5 cm)
    posture.control()
    assert outputs.offset.value[2] == pytest.approx(-0.05)
    inputs.ir_down.value = 0.15  # ground at the nominal height again: back to the reference
    posture.control()
    assert outputs.offset.value[2] == 0.0


def test_a_trunk_pitched_nose_down_sees_no_obstacle_in_the_nearer_ground() -> None:
    posture, inputs, outputs = _posture()
    pitch = 0.2  # nose down: the ranger, 0.25 m ahead of the centre, dips 5 cm
    origin = posture.ir_origin
    # Flat ground seen from a trunk at its nominal height pitched nose-down.
    centre = 0.15 - origin[2]
    origin_z = -origin[0] * np.sin(pitch) + origin[2] * np.cos(pitch)
    inputs.ir_down.value = (centre + origin_z) / np.cos(pitch)
    assert 0.15 - inputs.ir_down.value > 0.03  # raw, it would pass for an obstacle
    inputs.inclination.value = np.array([0.0, pitch])
    posture.control()
    assert outputs.offset.value[2] == 0.0
    assert posture.ground_under_front(inputs.ir_down.value, 0.0, pitch) == pytest.approx(0.0)


def test_the_posture_says_when_the_ranger_sees_an_obstacle_below() -> None:
    # what raises the body (more than `clearance` above the nominal ground), in the sense pass:
    # the walk level's front corners read it (stacks.beh FourLevels)
    posture, inputs, _ = _posture()
    outputs = ports(offset=None, obstacle_below=None)
    posture.o = outputs
    seen = []
    for ir_down in (0.15, 0.14, 0.10, 0.21):  # flat, 1 cm (ignored), 5 cm box, a drop
        inputs.ir_down.value = ir_down
        inputs.inclination.value = np.array([0.0, 0.0])
        posture.sense()
        seen.append(outputs.obstacle_below.value)
    assert seen == [False, False, True, False]


def test_a_levelling_correction_leaning_the_trunk_the_way_it_tilts_is_taken_back_faster() -> None:
    # Wound up on a climb (the target pitched nose-down against a nose-up trunk), then over the
    # crest the trunk pitches nose-down: the correction now adds to the tilt and goes back at
    # unwind_rate; while it still opposes the tilt it moves at level_rate.
    posture, inputs, outputs = _posture()
    inputs.ir_down.value = 0.15
    posture.offset[4] = 0.06
    inputs.inclination.value = np.array([0.0, -0.05])  # still nose-up: keep levelling
    posture.control()
    assert outputs.offset.value[4] == pytest.approx(0.06 + 0.5 * 0.01 * 0.05)
    inputs.inclination.value = np.array([0.0, 0.05])  # nose-down over the crest
    before = posture.offset[4]
    posture.control()
    assert outputs.offset.value[4] == pytest.approx(before - 2.0 * 0.01 * 0.05)


def _range_to_slope(posture: Posture, pitch: float, slope: float) -> float:
    """The downward range from a trunk at its nominal height (0.15 m + the ranger's depth) over
    ground rising at `slope` (z = x tan slope), pitched `pitch` (nose up < 0)."""
    ox, _, oz = posture.ir_origin
    x0 = ox * np.cos(pitch) + oz * np.sin(pitch)
    z0 = (0.15 - oz) - ox * np.sin(pitch) + oz * np.cos(pitch)
    return (z0 - x0 * np.tan(slope)) / (np.cos(pitch) - np.sin(pitch) * np.tan(slope))


def test_ground_rising_ahead_with_the_slope_being_climbed_is_no_obstacle() -> None:
    posture = _posture()[0]
    pitch = -0.2  # nose up, on a 0.2 rad slope
    ir_down = _range_to_slope(posture, pitch, 0.2)
    assert posture.ground_under_front(ir_down, 0.0, pitch) > 0.03  # on flat ground: a box
    assert posture.ground_under_front(ir_down, 0.0, pitch, uphill=0.2) == pytest.approx(
        0.0, abs=0.01
    )
    # A box on the slope still stands out of it; a drop stays a drop.
    assert posture.ground_under_front(ir_down - 0.06, 0.0, pitch, uphill=0.2) > 0.05
    drop = posture.ground_under_front(0.25, 0.0, 0.0)
    assert posture.ground_under_front(0.25, 0.0, 0.0, uphill=0.2) == pytest.approx(drop)


def test_the_slope_is_trusted_as_far_as_the_leveller_has_followed_it() -> None:
    posture, inputs, outputs = _posture()
    inputs.ir_down.value = _range_to_slope(posture, -0.2, 0.2)
    inputs.inclination.value = np.array([0.0, -0.2])
    posture.control()  # nose up, nothing levelled yet: a box's front edge, or a slope's foot
    assert outputs.offset.value[2] > 0.03
    for _ in range(2000):  # the slope persists: levelled as far as allowed (0.08 rad)
        pitch = -0.2 + posture.offset[4]
        inputs.inclination.value = np.array([0.0, pitch])
        inputs.ir_down.value = _range_to_slope(posture, pitch, 0.2)
        posture.control()
    assert posture.offset[4] == pytest.approx(0.08)
    assert outputs.offset.value[2] == 0.0
