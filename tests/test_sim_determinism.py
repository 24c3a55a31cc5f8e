"""Same terrain, seed, configuration and commands: bit-identical runs."""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from behgraph.robot.config import RobotConfig
from behgraph.sim.terrain import RoughTerrain
from behgraph.sim.world import Simulation

UNEVEN = RobotConfig().with_overrides(
    {
        "actuators": {"gain_spread": 0.5, "strength_spread": 0.3, "seed": 11},
        "sensors": {"foot_force_noise": 0.2, "noise_seed": 2},
    }
)


def run(terrain_seed: int, robot: RobotConfig = UNEVEN) -> tuple[np.ndarray, np.ndarray]:
    sim = Simulation.create(terrain=RoughTerrain(height_range=0.04), seed=terrain_seed, robot=robot)
    base = sim.kinematics.reference_joint_angles()
    forces = []
    for cycle in range(40):
        q = base.copy()
        q[:, 0] += 0.15 * np.sin(0.2 * cycle)  # sway all legs
        sim.set_joint_targets(q)
        sim.advance(0.01)
        forces.append(sim.read_sensors().foot_force)
    return sim.state(), np.array(forces)


def test_identical_runs_give_identical_states() -> None:
    state_a, forces_a = run(7)
    state_b, forces_b = run(7)
    assert np.array_equal(state_a, state_b)
    assert np.array_equal(forces_a, forces_b)


def test_another_terrain_seed_gives_another_run() -> None:
    state_a, _ = run(7)
    state_c, _ = run(8)
    assert not np.array_equal(state_a, state_c)


SCRIPT = """
import hashlib, numpy as np
from behgraph.sim.terrain import RoughTerrain
from behgraph.sim.world import Simulation
sim = Simulation.create(terrain=RoughTerrain(height_range=0.04), seed=7, settle_time=0.2)
q = sim.kinematics.reference_joint_angles()
q[:, 0] += 0.1
sim.set_joint_targets(q)
sim.advance(0.2)
print(hashlib.sha256(sim.state().tobytes()).hexdigest())
"""


def test_runs_in_separate_processes_are_identical() -> None:
    digests = {
        subprocess.run(
            [sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True
        ).stdout.strip()
        for _ in range(2)
    }
    assert len(digests) == 1 and len(digests.pop()) == 64
