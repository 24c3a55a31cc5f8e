"""Drive level: AEPs are the references rotated about the turning centre."""

from __future__ import annotations

import math

import numpy as np
import pytest

from behgraph.walking.drive import anterior_extreme_positions
from behgraph.walking.robot_model import kinematics

REFERENCES = kinematics().reference_feet()


def test_straight_ahead_moves_every_reference_forward_by_half_a_stride() -> None:
    aep = anterior_extreme_positions(REFERENCES, 0.12, None)
    np.testing.assert_allclose(aep - REFERENCES, [[0.06, 0.0, 0.0]] * 6)


def test_turning_centre_rotates_references_about_it() -> None:
    centre = (0.0, 1.0)
    aep = anterior_extreme_positions(REFERENCES, 0.12, centre)
    distance_before = np.hypot(REFERENCES[:, 0] - 0.0, REFERENCES[:, 1] - 1.0)
    distance_after = np.hypot(aep[:, 0] - 0.0, aep[:, 1] - 1.0)
    np.testing.assert_allclose(distance_after, distance_before)  # on circles about the centre
    np.testing.assert_allclose(aep[:, 2], REFERENCES[:, 2])
    assert (aep[:, 0] > REFERENCES[:, 0]).all()  # every foot forward (left turn, CCW)
    outer = np.hypot(*(aep - REFERENCES)[3, :2])  # R1, far from the centre
    inner = np.hypot(*(aep - REFERENCES)[0, :2])  # L1, near it
    assert outer > inner
    angle = math.atan2(aep[1, 0], 1.0 - aep[1, 1]) - math.atan2(
        REFERENCES[1, 0], 1.0 - REFERENCES[1, 1]
    )
    assert angle == pytest.approx(0.06 / 1.0)


def test_right_turn_is_the_mirror_image() -> None:
    left = anterior_extreme_positions(REFERENCES, 0.12, (0.0, 1.0))
    right = anterior_extreme_positions(REFERENCES, 0.12, (0.0, -1.0))
    mirrored = right[[3, 4, 5, 0, 1, 2]] * (1, -1, 1)
    np.testing.assert_allclose(mirrored, left, atol=1e-12)


def test_turning_about_the_trunk_centre_is_refused() -> None:
    with pytest.raises(ValueError, match="turning centre"):
        anterior_extreme_positions(REFERENCES, 0.12, (0.0, 0.0))
