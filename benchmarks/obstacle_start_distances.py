"""How the start distance decides whether LAURON crosses a box: one 30 s run per distance.

    PYTHONPATH=src .venv/bin/python benchmarks/obstacle_start_distances.py  # 10 cm, 23 boxes
    PYTHONPATH=src .venv/bin/python benchmarks/obstacle_start_distances.py --height 0.07 --count 8

The box (`--depth` deep) has its near face at 0.28 m + k x `--step` ahead of the trunk centre,
k = 0 .. count-1. Printed per distance: fell (any trunk contact or a tilt beyond 45 degrees,
runs/metrics.fell), crossed (the trunk ended `obstacle.BEYOND_M` past the far face: the
experiment's criterion), the trunk's final x and the largest pitch (deg). `beh experiment obstacle`
draws its distances from the seed; this script walks them in order.

Measured 2026-12-15, 10 cm, 23 boxes 0.28-0.555 m, `--jobs 1`: main after the blocks and box
changes: all 23 crossed, 19 without a fall (0.28 and 0.29 m tip the robot, pitch 45-53 deg;
0.44 and 0.52 m touch the box with the trunk); with the front corners climbing without their
diagonal wait at an obstacle (docs/controller.md, "Front corners at a box face"): all 23
crossed, 22 without a fall (0.4425 m: the trunk's nose into the ground beyond the box); with
also `lower.adaptation.posture.unwind_rate=2` (not the default): 23 without a fall.
After merging that with the support-polygon lift rule (blocks) and the ramp slope discount:
all 23 crossed, 21 without a fall (0.38 and 0.455 m fell; pitch 30 and 33 deg).
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import behgraph
from behgraph.experiments.obstacle import BEYOND_M

FIRST_M = 0.28


def one(args: tuple[float, float, float, float]) -> tuple[float, bool, bool, float, float]:
    distance, height, depth, seconds = args
    run = behgraph.run(
        "graphs/lauron.beh",
        terrain="obstacle",
        terrain_params={"height": height, "distance": distance, "depth": depth},
        seconds=seconds,
    )
    trace = run.result.trace
    n = trace.count
    final_x = float(trace.trunk[n - 1, 0])
    pitch = float(np.degrees(np.abs(trace.tilt[:n, 1]).max()))
    crossed = final_x > distance + depth + BEYOND_M
    return distance, bool(run.summary["fell"]), crossed, final_x, pitch


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--height", type=float, default=0.1)
    parser.add_argument("--depth", type=float, default=0.2)
    parser.add_argument("--count", type=int, default=23)
    parser.add_argument("--step", type=float, default=0.0125)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    jobs = [
        (round(FIRST_M + args.step * k, 4), args.height, args.depth, args.seconds)
        for k in range(args.count)
    ]
    print("distance_m fell crossed final_x_m max_pitch_deg")
    falls = crossings = 0
    with ProcessPoolExecutor(args.jobs) as pool:
        for distance, fell, crossed, final_x, pitch in pool.map(one, jobs):
            falls += fell
            crossings += crossed
            print(f"{distance:.4f} {fell} {crossed} {final_x:.2f} {pitch:.1f}", flush=True)
    print(f"{crossings}/{len(jobs)} crossed, {len(jobs) - falls}/{len(jobs)} without a fall")


if __name__ == "__main__":
    main()
