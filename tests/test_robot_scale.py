"""The size scale (RobotDescription.size_scale, docs/controller.md "Other robots"): the
controller's body-motion lengths are LAURON III's; a robot of another stance height moves its
trunk by them times its stance height relative to LAURON's. LAURON itself gets exactly its old
constants."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import behgraph
from behgraph.robot.description import default_robot, lauron_stance_height, load_robot, size_scale
from behgraph.robot.scaled_urdf import scaled_urdf_text, write_scaled_urdf
from behgraph.walking import robot_model
from behgraph.walking.adaptation import Posture
from test_adaptation import PARAMS
from walking_fixtures import bind, ports

ROOT = Path(__file__).parent.parent
LAURON_URDF = ROOT / "robots" / "lauron" / "lauron.urdf"
ARACHNE = ROOT / "robots" / "arachne" / "arachne.toml"


@pytest.mark.parametrize("robot", ["", "robots/lauron/lauron.toml", "robots/lauron/lauron.urdf"])
def test_lauron_keeps_its_body_motion_lengths_exactly(robot: str) -> None:
    description = load_robot(ROOT / robot) if robot else default_robot()
    assert description.size_scale == 1.0
    assert 0.06 * robot_model.size_scale(str(ROOT / robot) if robot else "") == 0.06


def test_the_size_scale_is_the_stance_height_relative_to_lauron_rounded() -> None:
    arachne = load_robot(ARACHNE)
    assert arachne.stance_height < 0.7 * lauron_stance_height()
    assert arachne.size_scale == pytest.approx(arachne.stance_height / 0.2, abs=0.005)
    assert size_scale(0.8 * lauron_stance_height()) == 0.8
    assert size_scale(1.3 * lauron_stance_height()) == 1.3  # not capped: a taller robot
    assert size_scale(0.123) == 0.62


def test_a_scaled_lauron_has_its_factor_as_size_scale(tmp_path: Path) -> None:
    assert load_robot(write_scaled_urdf(LAURON_URDF, 0.8, tmp_path)).size_scale == 0.8
    assert load_robot(write_scaled_urdf(LAURON_URDF, 0.5, tmp_path)).size_scale == 0.5


def test_a_scaled_urdf_scales_origins_shapes_and_nothing_else() -> None:
    text = '<origin xyz="0.1 -0.2 3" rpy="0.5 0 0"/><box size="1 2 4"/><mass value="2"/>'
    assert scaled_urdf_text(text, 0.5) == (
        '<origin xyz="0.05 -0.1 1.5" rpy="0.5 0 0"/><box size="0.5 1.0 2.0"/><mass value="2"/>'
    )


def _climbing_shift(robot: str) -> float:
    """The posture's forward shift climbing a steep slope (0.5 rad): its `max_shift`."""
    inputs = ports(inclination=None, ir_down=None)
    outputs = ports(offset=None)
    posture = bind(Posture(), {**PARAMS, "robot": robot}, inputs, outputs)
    inputs.inclination.value = np.array([0.0, -0.5])
    for _ in range(3):
        posture.control()
    return float(outputs.offset.value[0])


def test_the_uphill_shift_follows_the_stance_height() -> None:
    assert _climbing_shift("") == PARAMS["max_shift"]  # LAURON: the graph's figure, exactly
    assert _climbing_shift(str(ARACHNE)) == pytest.approx(0.6 * PARAMS["max_shift"])


def test_the_raise_over_an_obstacle_does_not_follow_the_size() -> None:
    # the raise clears the obstacle, which is as high for any robot (as the step's lift)
    inputs = ports(inclination=None, ir_down=None)
    outputs = ports(offset=None)
    posture = bind(Posture(), {**PARAMS, "robot": str(ARACHNE)}, inputs, outputs)
    inputs.inclination.value = np.zeros(2)
    inputs.ir_down.value = PARAMS["ir_nominal"] - 0.05
    posture.control()
    assert outputs.offset.value[2] == pytest.approx(PARAMS["max_raise"])


OFFSET = "lower.adaptation.posture.offset"
START = 0.15  # the slope's foot (m), as tests/test_ramp_climb.py


def test_arachne_on_a_20_degree_ramp_shifts_its_trunk_for_its_height() -> None:
    # Before the size scale Arachne (stance height 0.12 m) shifted its trunk as LAURON (0.2 m)
    # does: 8 cm forward on an 18 cm trunk; now 0.6 x 8 cm.
    run = behgraph.run(
        "graphs/lauron.beh",
        robot=ARACHNE,
        terrain="ramp",
        terrain_params={"angle_deg": 20.0, "start": START, "length": 1.0},
        seconds=8.0,
        probes=[OFFSET],
    )
    n = run.result.trace.count
    offset = np.array([np.asarray(o, dtype=float) for o in run.result.probes[OFFSET][:n]])
    assert not run.summary["fell"]
    assert run.result.trace.trunk[n - 1, 0] > START  # on the slope
    assert offset[:, 0].max() > 0.02  # it does shift uphill ...
    assert offset[:, 0].max() <= 0.6 * 0.08 + 1e-9  # ... by at most its own max_shift
