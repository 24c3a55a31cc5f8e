"""The physics time step: PHYSICS_TIME_STEP (2 ms) by default, any other on request.

The walking and rotation figures at 2 ms against 1 ms are benchmarks
(benchmarks/physics_fidelity.py, benchmarks/physics_rotation.py, docs/robot.md "Physics time
step"); here: the default is applied, the robot stands alike at both steps, the culling keeps
its update period in simulated time (and stays bit-identical at 2 ms), and `beh run --rate` is
checked against the physics rate that follows from the step.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.sim.culling import UPDATE_PERIOD, update_every
from behgraph.sim.terrain import RoughTerrain
from behgraph.sim.time_step import PHYSICS_HZ, PHYSICS_TIME_STEP
from behgraph.sim.world import Simulation

GRAPH = str(Path(__file__).parent.parent / "graphs" / "lauron.beh")
FINE = 0.001  # s: the former default, measured against the default
COARSE = 0.002  # s: the default


def stood(time_step: float | None, seconds: float = 1.0) -> Simulation:
    sim = Simulation.create() if time_step is None else Simulation.create(time_step=time_step)
    sim.advance(seconds)
    return sim


def test_the_default_world_steps_at_the_physics_time_step() -> None:
    sim = Simulation.create(settle_time=0.0)
    assert PHYSICS_TIME_STEP == COARSE
    assert sim.world.getTimeStep() == sim.time_step == PHYSICS_TIME_STEP
    fine = Simulation.create(settle_time=0.0, time_step=FINE)
    for world, steps in ((sim, 5), (fine, 10)):
        before = round(world.world.getTime() / world.time_step)
        world.advance(0.01)
        assert round(world.world.getTime() / world.time_step) - before == steps


def test_the_robot_stands_alike_at_one_and_two_milliseconds() -> None:
    fine, coarse = stood(FINE), stood(None)
    assert fine.world.getTimeStep() == FINE and coarse.world.getTimeStep() == COARSE
    for sim in (fine, coarse):
        truth = sim.ground_truth()
        assert not truth.trunk_contact and not truth.leg_contact.any()
        assert (truth.foot_forces[:, 2] > 5.0).all()  # six loaded feet
    a, b = fine.ground_truth(), coarse.ground_truth()
    assert np.abs(a.trunk_position - b.trunk_position).max() < 1e-3
    weight_fine, weight_coarse = a.foot_forces[:, 2].sum(), b.foot_forces[:, 2].sum()
    assert weight_coarse == pytest.approx(weight_fine, rel=0.01)
    assert np.abs(a.joint_angles - b.joint_angles).max() < np.radians(0.5)


def test_culling_updates_every_ten_milliseconds_at_any_step() -> None:
    assert UPDATE_PERIOD == 0.01
    assert update_every(0.001) == 10
    assert update_every(0.002) == 5
    assert update_every(0.02) == 1


def test_a_culled_two_millisecond_run_is_bit_identical_to_the_full_one() -> None:
    def walked(cull: bool) -> np.ndarray:
        sim = Simulation.create(
            terrain=RoughTerrain(), seed=4, time_step=COARSE, cull_terrain=cull, settle_time=0.2
        )
        reference = sim.kinematics.reference_joint_angles()
        for cycle in range(30):
            sim.set_joint_targets(reference + 0.1 * np.sin(0.2 * cycle))
            sim.advance(0.01)
        return sim.state()

    np.testing.assert_array_equal(walked(True), walked(False))


def test_run_rates_must_divide_the_physics_rate() -> None:
    assert PHYSICS_HZ == 1.0 / PHYSICS_TIME_STEP
    rate = PHYSICS_HZ / 2.5  # a period of 2.5 physics steps
    result = CliRunner().invoke(main, ["run", GRAPH, "--rate", f"{rate:g}", "--seconds", "0.1"])
    assert result.exit_code == 2
    assert f"does not divide the physics rate ({PHYSICS_HZ:g} Hz)" in result.stderr
