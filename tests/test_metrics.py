"""Walking metrics on synthetic ground truth: every figure against a hand-computed answer."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behgraph.runs import metrics
from behgraph.runs.metrics import Trace, summarise

DT = 0.01


def _gait_trace(seconds: float, tripod: bool, speed: float = 0.1) -> Trace:
    """Trunk along +x at `speed`; feet on the ground except in their swing windows."""
    n = round(seconds / DT)
    trace = Trace(n, DT)
    period = 1.0
    feet0 = np.array(
        [
            [0.2, 0.24, 0.025],
            [0, 0.24, 0.025],
            [-0.2, 0.24, 0.025],
            [0.2, -0.24, 0.025],
            [0, -0.24, 0.025],
            [-0.2, -0.24, 0.025],
        ]
    )
    if tripod:
        offsets = {0: 0.0, 4: 0.0, 2: 0.0, 3: 0.5, 1: 0.5, 5: 0.5}
    else:  # a wave gait: one leg at a time
        offsets = {leg: leg / 6 for leg in range(6)}
    for k in range(n):
        t = k * DT
        trunk = np.array([speed * t, 0.0, 0.2])
        clearance = np.zeros(6)
        for leg, offset in offsets.items():
            phase = ((t / period) - offset) % 1.0
            width = 0.3 if tripod else 0.12
            clearance[leg] = 0.03 if phase < width else 0.0
        trace.add(t, trunk, np.zeros(3), feet0, clearance, trunk, False, feet0 - trunk)
    return trace


def test_distance_speed_and_no_fall() -> None:
    summary = summarise(_gait_trace(10.0, tripod=True))
    assert summary["distance_m"] == pytest.approx(0.999, abs=1e-9)
    assert summary["mean_speed_mps"] == pytest.approx(0.0999, abs=1e-9)
    assert summary["fell"] is False


def test_tripod_fraction_is_one_for_a_tripod_and_zero_for_a_wave_gait() -> None:
    assert summarise(_gait_trace(12.0, tripod=True))["tripod_fraction"] == 1.0
    assert summarise(_gait_trace(12.0, tripod=False))["tripod_fraction"] == 0.0


def test_duty_factor_counts_stance_time() -> None:
    duty = summarise(_gait_trace(10.0, tripod=True))["duty_factor"]
    assert duty == pytest.approx([0.7] * 6, abs=0.05)


def test_stance_slip_is_the_horizontal_drift_between_touch_down_and_lift_off() -> None:
    trace = _gait_trace(10.0, tripod=True)
    trace.feet[:, 0, 0] += np.linspace(0.0, 0.02, trace.count)  # L1 drifts 2 cm in 10 s
    summary = summarise(trace)
    assert summary["max_stance_slip_m"] == pytest.approx(0.002 * 0.7, rel=0.05)  # per stance
    assert summary["mean_stance_slip_m"] < summary["max_stance_slip_m"]


def test_tilt_over_45_degrees_or_trunk_contact_is_a_fall() -> None:
    trace = _gait_trace(2.0, tripod=True)
    trace.tilt[150, 0] = math.radians(50)
    assert summarise(trace)["fell"] is True
    trace = _gait_trace(2.0, tripod=True)
    trace.trunk_contact[10] = True
    assert summarise(trace)["fell"] is True


def test_stability_margin_of_a_square_support() -> None:
    square = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    assert metrics.stability_margin(np.array([0.0, 0.0]), square) == pytest.approx(1.0)
    assert metrics.stability_margin(np.array([0.5, 0.0]), square) == pytest.approx(0.5)
    assert metrics.stability_margin(np.array([1.5, 0.0]), square) == pytest.approx(-0.5)


def test_turn_radius_fitted_to_a_circle() -> None:
    angles = np.linspace(0.0, 1.5, 300)
    path = np.column_stack((np.sin(angles), 1.0 - np.cos(angles)))
    assert metrics.fitted_turn_radius(path) == pytest.approx(1.0, rel=1e-6)


def test_short_unloaded_gaps_do_not_split_a_stance() -> None:
    loaded = np.ones(100, dtype=bool)
    loaded[40:43] = False  # rocking, 30 ms
    loaded[60:80] = False  # a real swing
    assert metrics.stance_intervals(loaded, 3, 8) == [(0, 60), (80, 100)]


def test_heading_change_is_unwrapped_and_signed() -> None:
    from behgraph.runs.metrics import heading_change_deg

    yaw = np.radians([170.0, 179.0, -179.0, -170.0])  # 20 deg left across the ±180 seam
    assert heading_change_deg(yaw) == pytest.approx(20.0)
    assert heading_change_deg(np.radians([0.0, -0.5])) == pytest.approx(-0.5)
