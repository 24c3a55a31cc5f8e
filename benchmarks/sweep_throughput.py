"""Throughput of `beh sweep`: simulated seconds per wall second, 1 core vs all cores vs Ray.

    nice -n 10 .venv/bin/python benchmarks/sweep_throughput.py [--runs 8] [--seconds 2]
        [--repeats 3] [--address ADDR]

One sweep (stride x terrain x seeds on graphs/lauron.beh, `--runs` runs of `--seconds`
simulated seconds each), its graph variants compiled once beforehand (not timed), run through
the sweep engine (behgraph.sweeps.engine.run_sweep) into a fresh directory per measurement on:
- local, 1 job (serially, in this process);
- local, all cores (the spawned process pool; the pool's start-up is inside the time, as in
  every `beh sweep`);
- Ray, all cores (a local Ray instance, or the cluster at --address; its start-up is reported
  apart, and not timed in the sweeps), if ray is importable.
Reported: the median wall time over repeats, simulated seconds per wall second, the speed-up
over 1 core, and Ray's overhead per run: (Ray wall - local all-cores wall) / runs, with the
same runs on the same cores. Also the tiny-run overhead: the median wall time per run of
`--runs` runs of one cycle (10 ms) on each backend, which is almost all dispatch and plant
build.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from behgraph.runs.compile import compile_graph
from behgraph.sweeps.axes import Axis
from behgraph.sweeps.backends import LocalBackend, RayBackend
from behgraph.sweeps.engine import run_sweep
from behgraph.sweeps.plan import Point, SweepSpec, plan, variants

GRAPH = "graphs/lauron.beh"
STRIDE = "lower.walk.step[*].stride"


def points_of(runs: int, seconds: float) -> list[Point]:
    stride = Axis.parse("set", f"{STRIDE}=0.10,0.14")
    terrain = Axis.of_list("terrain", "terrain", "flat,rough")
    seeds = max(1, runs // 4)
    return plan(SweepSpec(GRAPH, (stride, terrain), seeds=seeds, seconds=seconds))


def timed(points: list[Point], schedules: dict[Any, Any], backend: Any) -> float:
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        outcome = run_sweep(points, schedules, Path(out), backend)
        wall = time.perf_counter() - started
    assert outcome.ran == len(points)
    return wall


def median_wall(
    points: list[Point], schedules: dict[Any, Any], backend: Any, repeats: int
) -> float:
    return statistics.median(timed(points, schedules, backend) for _ in range(repeats))


def backends(address: str | None) -> tuple[list[tuple[str, Any]], float | None]:
    cores = os.cpu_count() or 1
    chosen: list[tuple[str, Any]] = [
        ("local, 1 job", LocalBackend(1)),
        (f"local, {cores} jobs", LocalBackend(cores)),
    ]
    try:
        import ray
    except ImportError:
        print("ray is not importable: the Ray column is left out (pip install 'behgraph[ray]')")
        return chosen, None
    started = time.perf_counter()
    ray.init(address=address, include_dashboard=False, log_to_driver=False)
    start_up = time.perf_counter() - started
    ray_backend = RayBackend(address)
    chosen.append((f"ray, {ray_backend.workers} CPUs", ray_backend))
    return chosen, start_up


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=2.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--address", default=None, help="a Ray cluster (default: a local one)")
    args = parser.parse_args()
    points = points_of(args.runs, args.seconds)
    tiny = points_of(args.runs, 0.01)
    schedules = {key: compile_graph(g, o) for key, (g, o) in variants(points).items()}
    chosen, ray_start = backends(args.address)
    simulated = len(points) * args.seconds
    print(f"{len(points)} runs x {args.seconds:g} s simulated ({GRAPH}), median of {args.repeats}")
    if ray_start is not None:
        print(f"ray.init (not in the times below): {ray_start:.2f} s")
    print(f"{'backend':<18}{'wall s':>9}{'sim s / wall s':>16}{'speed-up':>10}{'tiny run s':>12}")
    walls: dict[str, float] = {}
    for name, backend in chosen:
        wall = median_wall(points, schedules, backend, args.repeats)
        tiny_wall = median_wall(tiny, schedules, backend, args.repeats) / len(tiny)
        walls[name] = wall
        speed_up = walls[chosen[0][0]] / wall
        print(f"{name:<18}{wall:>9.2f}{simulated / wall:>16.2f}{speed_up:>9.2f}x{tiny_wall:>12.3f}")
    if len(chosen) == 3:
        overhead = (walls[chosen[2][0]] - walls[chosen[1][0]]) / len(points)
        print(
            f"Ray's overhead per run over the local pool (same runs, same cores): {overhead:+.3f} s"
        )


if __name__ == "__main__":
    main()
