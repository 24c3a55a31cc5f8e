"""Terrain boxes far from the robot are out of the collision group, and nothing changes for it."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from behgraph.sim.terrain import FlatTerrain, RoughTerrain
from behgraph.sim.world import Simulation

ROUGH = RoughTerrain(height_range=0.06)
FOLDED = np.tile((0.0, 1.4, -1.4), (6, 1))  # feet tucked up above the trunk's underside


def _walk_in_place(sim: Simulation, cycles: int) -> None:
    """Scripted leg motion, the same for every simulation it is given."""
    stance = sim.servos.targets.reshape(6, 3).copy()
    phases = np.arange(18).reshape(6, 3)
    for k in range(cycles):
        sim.set_joint_targets(stance + 0.15 * np.sin(0.05 * k + phases))
        sim.advance(0.01)


def _lay_trunk_on_blocks(sim: Simulation, x: float) -> None:
    """Teleport the robot, legs folded, so that its trunk drops onto the blocks around x."""
    heights = [ROUGH.height_at(x + dx, dy, sim.seed) for dx in (-0.3, 0, 0.3) for dy in (-0.1, 0.1)]
    positions = sim.model.skeleton.getPositions()
    positions[3:6] = (x, 0.0, max(heights) + sim.robot.trunk.height / 2 + 0.01)
    positions[6:] = FOLDED.ravel()
    sim.model.skeleton.setPositions(positions)
    sim.model.skeleton.setVelocities(np.zeros_like(positions))
    sim.servos.hold(FOLDED)


def _pair(**options: object) -> tuple[Simulation, Simulation]:
    return (
        Simulation.create(terrain=ROUGH, seed=4, cull_terrain=False, **options),  # type: ignore[arg-type]
        Simulation.create(terrain=ROUGH, seed=4, **options),  # type: ignore[arg-type]
    )


def _states(sims: tuple[Simulation, Simulation]) -> tuple[NDArray[np.float64], ...]:
    return tuple(sim.state() for sim in sims)


def test_culling_keeps_the_near_boxes_only() -> None:
    sim = Simulation.create(terrain=ROUGH, seed=4, settle_time=0.1)
    assert sim.culling is not None
    total = len(sim.geometry.boxes)
    assert 0 < sim.culling.near_count < total / 3
    # Every box under a foot and under the trunk is among the near ones.
    truth = sim.ground_truth()
    points = np.vstack((truth.foot_positions, truth.trunk_position))
    near = set(sim.culling.near_boxes)
    for x, y, _ in points:
        for index, box in enumerate(sim.geometry.boxes):
            (cx, cy, _), (sx, sy, _) = box.center, box.size
            if abs(x - cx) <= sx / 2 and abs(y - cy) <= sy / 2:
                assert index in near


def test_flat_ground_and_bullet_are_not_culled() -> None:
    assert Simulation.create(terrain=FlatTerrain(), settle_time=0.0).culling is None
    bullet = Simulation.create(terrain=ROUGH, detector="bullet", settle_time=0.0)
    assert bullet.culling is None  # Bullet has a broad phase of its own


def test_culled_run_is_bit_identical_to_the_full_one() -> None:
    sims = _pair(settle_time=0.2)
    for sim in sims:
        _walk_in_place(sim, 40)
    full, culled = _states(sims)
    assert np.array_equal(full, culled)
    contacts = [s.world.getLastCollisionResult().getNumContacts() for s in sims]
    assert contacts[0] == contacts[1] > 0


def test_trunk_dropped_on_far_blocks_still_touches_them() -> None:
    sims = _pair(settle_time=0.1)
    for sim in sims:
        assert sim.culling is None or sim.culling.near_count < len(sim.geometry.boxes)
        _lay_trunk_on_blocks(sim, 1.6)  # outside the near set of the start
        sim.advance(0.3)
    full, culled = (sim.ground_truth() for sim in sims)
    assert full.trunk_contact and culled.trunk_contact
    assert culled.trunk_position[0] > 1.5  # it rests there, on the blocks, not on the floor
    assert culled.trunk_position[2] > sims[1].robot.trunk.height / 2 + 1e-3
    full_state, culled_state = _states(sims)
    assert np.array_equal(full_state, culled_state)


def test_culled_ray_casts_give_the_same_ranges() -> None:
    sims = _pair(settle_time=0.0)
    rng = np.random.default_rng(7)
    hits = 0
    for _ in range(60):
        x, y, z = rng.uniform((-0.8, -0.8, 0.03), (2.8, 0.8, 0.3))
        yaw, pitch = rng.uniform((-np.pi, -0.5), (np.pi, 0.5))
        c, s, cp, sp = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
        rotation = np.array(((c, -s, 0), (s, c, 0), (0, 0, 1))) @ np.array(
            ((cp, 0, sp), (0, 1, 0), (-sp, 0, cp))
        )
        position = np.array((x, y, z))
        full, culled = (
            (
                sim.sensors.ir_forward.read(rotation, position),
                sim.sensors.ir_down.read(rotation, position),
            )
            for sim in sims
        )
        assert full == culled
        hits += full[0] < sims[0].sensors.ir_forward.max_range
    assert hits > 10  # the rays did hit blocks


def test_ray_casts_moving_in_small_steps_keep_giving_the_same_ranges() -> None:
    sims = _pair(settle_time=0.0)
    changes = 0
    previous = None
    for k in range(150):  # 1 cm a step along the field, the culled group mostly kept
        position = np.array((-0.4 + 0.01 * k, 0.1 * np.sin(0.1 * k), 0.2))
        rotation = np.eye(3)
        full, culled = (
            (
                sim.sensors.ir_forward.read(rotation, position),
                sim.sensors.ir_down.read(rotation, position),
            )
            for sim in sims
        )
        assert full == culled
        changes += previous is not None and full != previous
        previous = full
    assert changes > 10  # the ranges did vary along the way
