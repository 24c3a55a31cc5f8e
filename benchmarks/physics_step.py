"""CPU cost of the physics alone (`Simulation.advance`), this tree against a baseline.

    PYTHONPATH=src .venv/bin/python benchmarks/physics_step.py --baseline main --runs 5
    PYTHONPATH=src .venv/bin/python benchmarks/physics_step.py               # this tree only

One run: `Simulation.create(terrain, seed=1)` with the tree's defaults, then `--seconds` of
100 Hz cycles, each setting new joint targets (the legs sway, alternate legs lift a little, so
contacts come and go) and timing `advance(0.01)` with `time.process_time` (CPU time: the
machine is shared). Reported per terrain and tree, medians over `--runs` runs in fresh
interpreters, the trees alternating: CPU µs per physics step, CPU µs per simulated millisecond
(the figure that counts when the time step differs) and the physics-only real-time factor, and
the speed-up of this tree (ratio of the medians and median of the paired ratios).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from side_by_side import ROOT, baseline_tree, run_in_tree

TERRAINS = ("flat", "rough")
CONTROL_PERIOD = 0.01


def timed_run(terrain: str, seconds: float) -> dict[str, float]:
    import numpy as np

    from behgraph.sim.terrain import FlatTerrain, RoughTerrain
    from behgraph.sim.world import Simulation

    ground = FlatTerrain() if terrain == "flat" else RoughTerrain()
    sim = Simulation.create(terrain=ground, seed=1)
    reference = sim.kinematics.reference_joint_angles()
    sway = np.array((1.0, 0.0, 0.0))
    lift = np.array((0.0, 1.0, 0.0)) * (np.arange(6)[:, None] % 2)
    cycles = round(seconds / CONTROL_PERIOD)
    start_time, cpu = sim.world.getTime(), 0.0
    for cycle in range(cycles):
        sim.set_joint_targets(
            reference + 0.15 * np.sin(0.05 * cycle) * sway + 0.2 * np.sin(0.03 * cycle) * lift
        )
        start = time.process_time()
        sim.advance(CONTROL_PERIOD)
        cpu += time.process_time() - start
    simulated = sim.world.getTime() - start_time
    steps = round(simulated / sim.time_step)
    return {
        "time_step_ms": sim.time_step * 1e3,
        "us_per_step": cpu / steps * 1e6,
        "us_per_simulated_ms": cpu / (simulated * 1e3) * 1e6,
        "real_time_factor": simulated / cpu,
    }


def _worker_run(tree: Path, terrain: str, seconds: float) -> dict[str, float]:
    arguments = ["--worker", terrain, "--seconds", str(seconds)]
    result: dict[str, float] = run_in_tree(tree, __file__, arguments)
    return result


def compare(trees: dict[str, Path], runs: int, seconds: float) -> dict[str, Any]:
    samples = {t: {name: [] for name in trees} for t in TERRAINS}  # type: ignore[var-annotated]
    for _ in range(runs):
        for terrain in TERRAINS:
            for name, tree in trees.items():
                samples[terrain][name].append(_worker_run(tree, terrain, seconds))
    report: dict[str, Any] = {}
    for terrain, by_tree in samples.items():
        figures: dict[str, Any] = {}
        for key in ("time_step_ms", "us_per_step", "us_per_simulated_ms", "real_time_factor"):
            values = {name: [r[key] for r in rs] for name, rs in by_tree.items()}
            figures[key] = {name: round(statistics.median(v), 2) for name, v in values.items()}
            figures[key + "_runs"] = {name: [round(x, 1) for x in v] for name, v in values.items()}
        if "baseline" in by_tree:
            old = [r["us_per_simulated_ms"] for r in by_tree["baseline"]]
            new = [r["us_per_simulated_ms"] for r in by_tree["current"]]
            figures["speed_up_of_medians"] = round(
                statistics.median(old) / statistics.median(new), 3
            )
            pairs = [o / n for o, n in zip(old, new, strict=True)]
            figures["speed_up_median_of_pairs"] = round(statistics.median(pairs), 3)
        report[terrain] = figures
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="git revision or tree to time side by side")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per run")
    parser.add_argument("--worker", choices=TERRAINS, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        print(json.dumps(timed_run(args.worker, args.seconds)))
        return
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="physics-step-baseline-") as scratch:
        trees = {"current": ROOT}
        if args.baseline:
            trees = {"baseline": baseline_tree(args.baseline, Path(scratch)), "current": ROOT}
        report = compare(trees, args.runs, args.seconds)
    report["baseline"] = args.baseline
    report["load_average_1min"] = {"before": load_before, "after": os.getloadavg()[0]}
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
