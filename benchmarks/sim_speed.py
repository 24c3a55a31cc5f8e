"""Speed of the simulated LAURON: physics alone vs physics plus all sensors at 100 Hz.

    .venv/bin/python benchmarks/sim_speed.py [--seconds 2] [--repeats 3]

Per terrain, measured side by side in one loop (medians over repeats):
- physics: steps of PHYSICS_TIME_STEP (2 ms) with the servo command recomputed every step
  (what the plant's advance does), the robot holding a gently swaying pose so contacts change;
- + sensors: plus every sensor read once per 10 ms (the controller rate) and written to the
  plant's ports, as `LauronPlant.sense()` does;
- real-time factors (simulated / CPU seconds of this process) and the ratio
  (physics + sensors) / (physics only).
Goal (issue 3): the sensors add at most 20 % at a 100 Hz controller rate.
"""

from __future__ import annotations

import argparse
import statistics
import time
from types import SimpleNamespace

import numpy as np

from behgraph.runtime.behaviour import Port
from behgraph.sim.plant import LEG_PORT_ARRAYS, SCALAR_PORTS, LauronPlant
from behgraph.sim.terrain import FlatTerrain, ObstacleTerrain, RampTerrain, RoughTerrain
from behgraph.sim.time_step import PHYSICS_TIME_STEP
from behgraph.sim.world import Simulation

TERRAINS = {
    "flat": FlatTerrain(),
    "rough": RoughTerrain(),
    "ramp": RampTerrain(start=-0.3),
    "obstacle": ObstacleTerrain(distance=0.1, height=0.05),
}
CONTROL_PERIOD = 0.01


def bound_plant(sim: Simulation) -> LauronPlant:
    plant = LauronPlant(sim)
    plant.o = SimpleNamespace(
        **{name: [Port(f"{name}[{k}]") for k in range(6)] for name in LEG_PORT_ARRAYS},
        **{name: Port(name) for name in SCALAR_PORTS},
    )
    plant.i = SimpleNamespace(joint_targets=[Port(f"joint_targets[{k}]") for k in range(6)])
    plant.setup()
    return plant


def timed_run(terrain_name: str, seconds: float, detector: str) -> tuple[float, float]:
    """CPU seconds of this process spent in physics and in the sensors, for `seconds` simulated.

    CPU time, not wall time: on a machine shared with other jobs, wall time mostly measures
    their load. Physics and sensors alternate in one loop, so both see the same conditions
    (cold caches after ten physics steps included).
    """
    sim = Simulation.create(terrain=TERRAINS[terrain_name], seed=1, detector=detector)
    plant = bound_plant(sim)
    reference = sim.kinematics.reference_joint_angles()
    sway = np.array((1.0, 0.0, 0.0))
    physics = sensing = 0.0
    for cycle in range(round(seconds / CONTROL_PERIOD)):
        sim.set_joint_targets(reference + 0.05 * np.sin(0.05 * cycle) * sway)
        start = time.process_time()
        sim.advance(CONTROL_PERIOD)
        middle = time.process_time()
        plant.sense()
        sensing += time.process_time() - middle
        physics += middle - start
    return physics, sensing


def per_call_costs(repeats: int) -> dict[str, float]:
    """Median CPU µs of single calls on flat ground, robot standing (after 0.5 s settling)."""
    sim = Simulation.create()
    plant = bound_plant(sim)
    calls = {
        "world.step": sim.world.step,
        "servo command": lambda: sim.servos.apply(sim.time),
        "read_sensors": sim.read_sensors,
        "plant.sense (sensors + ports)": plant.sense,
        "ground_truth": sim.ground_truth,
    }
    costs = {}
    for name, call in calls.items():
        samples = []
        for _ in range(repeats):
            start = time.process_time()
            for _ in range(500):
                call()
            samples.append((time.process_time() - start) / 500 * 1e6)
        costs[name] = statistics.median(samples)
    return costs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per run")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--terrain", choices=sorted(TERRAINS), action="append")
    parser.add_argument(
        "--detector",
        choices=("auto", "dart", "bullet"),
        default="auto",
        help="collision detector (auto: the terrain's preferred one)",
    )
    args = parser.parse_args()
    names = args.terrain or list(TERRAINS)
    print(
        f"{args.seconds:g} s simulated per run, median of {args.repeats}, "
        f"{PHYSICS_TIME_STEP * 1e3:g} ms physics, "
        f"sensors at {1 / CONTROL_PERIOD:g} Hz"
    )
    header = f"{'terrain':9} {'detector':8} {'physics µs/step':>15} {'RTF':>6} "
    header += f"{'+sensors µs/step':>16} {'RTF':>6} {'ratio':>6}"
    print(header)
    steps = args.seconds / PHYSICS_TIME_STEP
    for name in names:
        runs = [timed_run(name, args.seconds, args.detector) for _ in range(args.repeats)]
        p = statistics.median(physics for physics, _ in runs)
        s = statistics.median(physics + sensing for physics, sensing in runs)
        detector = TERRAINS[name].preferred_detector if args.detector == "auto" else args.detector
        print(
            f"{name:9} {detector:8} {p / steps * 1e6:15.1f} {args.seconds / p:6.1f} "
            f"{s / steps * 1e6:16.1f} {args.seconds / s:6.1f} {s / p:6.3f}"
        )
    print("\nper call, flat ground, standing (median CPU µs):")
    for name, cost in per_call_costs(args.repeats).items():
        print(f"  {name:30} {cost:7.1f}")


if __name__ == "__main__":
    main()
