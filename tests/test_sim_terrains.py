"""Every terrain builds, is deterministic in its seed, and the robot stands on it."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from behgraph.sim.sensors import InfraredSensor
from behgraph.sim.terrain import (
    FlatTerrain,
    ObstacleTerrain,
    RampTerrain,
    RoughTerrain,
    Terrain,
    make_terrain,
)
from behgraph.sim.world import Simulation

TERRAINS = [
    FlatTerrain(),
    RoughTerrain(height_range=0.04, cell_size=0.15),
    RampTerrain(angle_deg=10.0, start=-0.3),
    RampTerrain(angle_deg=20.0, start=0.6, length=0.5, descending=True),
    ObstacleTerrain(height=0.05, distance=0.1, depth=0.1),
]


@pytest.mark.parametrize("terrain", TERRAINS, ids=lambda t: t.kind)
def test_robot_stands_on_every_terrain(terrain: Terrain) -> None:
    sim = Simulation.create(terrain=terrain, seed=5)
    start = sim.ground_truth()
    sim.advance(1.0)
    end = sim.ground_truth()
    readings = sim.read_sensors()
    weight = sim.robot.total_mass * 9.81
    assert readings.foot_force[:, 2].sum() == pytest.approx(weight, rel=0.05)
    assert np.linalg.norm(end.trunk_position - start.trunk_position) < 2e-3
    assert not end.trunk_contact
    ground = terrain.height_at(0.0, 0.0, 5)
    assert end.trunk_position[2] - ground == pytest.approx(sim.robot.stance.height, abs=0.03)
    assert np.abs(end.trunk_rpy[:2]).max() < 0.05


def test_rough_terrain_is_deterministic_in_its_seed() -> None:
    rough = RoughTerrain(height_range=0.05, cell_size=0.1)
    same = rough.geometry(3).boxes == rough.geometry(3).boxes
    other = rough.geometry(3).boxes != rough.geometry(4).boxes
    assert same and other
    heights = rough.heights(3)
    assert heights.min() >= 0.0 and heights.max() <= 0.05
    assert heights.shape == (30, 12)
    assert heights.std() > 0.01


def test_rough_height_matches_a_ray_cast() -> None:
    terrain = RoughTerrain(height_range=0.06, cell_size=0.2)
    sim = Simulation.create(terrain=terrain, seed=2, settle_time=0.0)
    points = np.random.default_rng(0).uniform((-0.45, -0.55), (2.45, 0.55), size=(40, 2))
    offsets = (points - (terrain.start_x, -0.6)) / terrain.cell_size
    inside = np.abs(offsets - np.round(offsets)).min(axis=1) > 0.01  # off the cell edges
    for x, y in points[inside]:
        probe = InfraredSensor(sim.sensors.environment, (x, y, 1.0), (0.0, 0.0, -1.0), 2.0)
        hit_z = 1.0 - probe.read(np.eye(3), np.zeros(3))
        assert hit_z == pytest.approx(terrain.height_at(x, y, 2), abs=1e-6)


def test_a_descending_ramp_starts_on_a_plateau_and_goes_down_to_the_floor() -> None:
    ramp = RampTerrain(angle_deg=20.0, start=0.5, length=1.0, descending=True)
    rise = np.tan(np.radians(20))
    assert ramp.height_at(0.0, 0.0, 0) == pytest.approx(rise)
    assert ramp.height_at(1.0, 0.0, 0) == pytest.approx(0.5 * rise)
    assert ramp.height_at(1.6, 0.0, 0) == 0.0
    sim = Simulation.create(terrain=ramp, seed=0, settle_time=0.0)
    for x in (0.8, 1.2):  # the slope's surface is where height_at says
        probe = InfraredSensor(sim.sensors.environment, (x, 0.0, 1.0), (0.0, 0.0, -1.0), 2.0)
        assert 1.0 - probe.read(np.eye(3), np.zeros(3)) == pytest.approx(
            ramp.height_at(x, 0.0, 0), abs=1e-6
        )


def test_ramp_and_obstacle_heights() -> None:
    ramp = RampTerrain(angle_deg=15.0, start=0.5, length=1.0)
    assert ramp.height_at(0.4, 0.0, 0) == 0.0
    assert ramp.height_at(1.0, 0.0, 0) == pytest.approx(0.5 * np.tan(np.radians(15)))
    assert ramp.height_at(2.0, 0.0, 0) == pytest.approx(np.tan(np.radians(15)))
    box = ObstacleTerrain(height=0.08, distance=0.4, depth=0.2)
    assert box.height_at(0.5, 0.0, 0) == 0.08
    assert box.height_at(0.3, 0.0, 0) == 0.0


def test_terrains_are_chosen_by_name_and_validated() -> None:
    assert make_terrain("ramp", angle_deg=5.0) == RampTerrain(angle_deg=5.0)
    with pytest.raises(ValueError, match="unknown terrain 'lava'"):
        make_terrain("lava")
    with pytest.raises(ValidationError):
        RampTerrain(angle_deg=80.0)
    parsed = TypeAdapter(Terrain).validate_python({"kind": "rough", "cell_size": 0.2})
    assert parsed == RoughTerrain(cell_size=0.2)


def test_feet_on_rough_ground_all_carry_load() -> None:
    # Exact contacts at the blocks' edges (the reason rough ground uses DART's detector).
    sim = Simulation.create(terrain=RoughTerrain(), seed=1)
    forces = sim.read_sensors().foot_force[:, 2]
    assert forces.min() > 10.0
