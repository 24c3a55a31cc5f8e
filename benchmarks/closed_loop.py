"""Closed-loop cost of `beh run` and the walking acceptance figures.

    PYTHONPATH=src .venv/bin/python benchmarks/closed_loop.py        # flat and rough, 3 runs
    PYTHONPATH=src .venv/bin/python benchmarks/closed_loop.py --baseline main --runs 7
    PYTHONPATH=src .venv/bin/python benchmarks/closed_loop.py --acceptance --seeds 21 22 23

Side by side (`--baseline REV`): the tree at git revision REV (or a directory holding `src/`)
and this tree are timed alternately, one uninstrumented run per subprocess (each with its own
`src` on PYTHONPATH and its own graphs), in the same invocation. The report gives, for the
wall-clock and the CPU-time real-time factor, both medians, each tree's best run, the ratio
of the medians and the median of the paired ratios (a loaded machine slows both trees alike;
CPU time is the steadier of the two), and the machine's load average before and after. Other
tenants of a shared host slow a run without showing in the load average (runs of one tree
have spread 7-12x within a minute): use several runs, and read the paired ratio first.

Timing: the real-time factor of the whole closed loop (compile excluded) and the share of wall
time spent in physics (plant.advance), sensors (plant.sense), writing commands (plant.control),
the behaviours' sense/control calls, the executor (the rest of a cycle: copies, arbiters,
output checks) and the ground-truth sampling for the metrics. Behaviour calls are timed by
wrapping each method, which adds its own cost: the executor share is the cycle time minus the
timed parts, reported with that caveat. Medians over the runs.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

from behgraph.runs import metrics
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import (
    GroundTruthSampler,
    RunOptions,
    graph_overrides_of,
    make_plant,
    run_session,
)
from behgraph.runtime.executor import Executor
from behgraph.runtime.runner import run
from side_by_side import ROOT, baseline_tree, run_in_tree

GRAPH = ROOT / "graphs" / "lauron.beh"
TERRAINS = ("flat", "rough")


class Timer:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)

    def wrap(self, key: str, method: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any) -> Any:
            start = time.perf_counter()
            try:
                return method(*args)
            finally:
                self.seconds[key] += time.perf_counter() - start

        return timed


def timed_run(
    terrain: str, seconds: float, seed: int, instrument: bool, graph: Path = GRAPH
) -> dict[str, float]:
    # The session's parts, taken apart to time each (run_session is the same, untimed).
    options = RunOptions(terrain=terrain, seconds=seconds, seed=seed)
    schedule = compile_graph(graph, graph_overrides_of(options))
    plant = make_plant(options)
    timer = Timer()
    plant.sense = timer.wrap("sensors", plant.sense)
    plant.control = timer.wrap("commands", plant.control)
    plant.advance = timer.wrap("physics", plant.advance)
    patched = _wrap_behaviour_classes(timer) if instrument else []
    try:
        executor = Executor(schedule, plant)
    finally:
        for cls, name, original in patched:
            setattr(cls, name, original)
    cycles = round(seconds * schedule.base_rate_hz)
    trace = metrics.Trace(cycles, 1.0 / schedule.base_rate_hz)
    sampler = GroundTruthSampler(plant.sim, trace, cycles, None, snapshots=False)
    hook = timer.wrap("ground truth", sampler)
    start, cpu_start = time.perf_counter(), time.process_time()
    run(executor, plant, cycles, on_cycle=hook)
    finish = getattr(sampler, "finish", None)  # the feet in one batch (a baseline may lack it)
    if finish is not None:
        timer.wrap("ground truth", finish)()
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    shares = dict(timer.seconds)
    accounted = sum(shares.values())
    shares["executor (rest)"] = max(0.0, wall - accounted)
    result = {
        "wall_s": wall,
        "real_time_factor": seconds / wall,
        "cpu_real_time_factor": seconds / cpu,
    }
    result.update({f"share_{k}": v / wall for k, v in shares.items()})
    return result


def _wrap_behaviour_classes(timer: Timer) -> list[tuple[type, str, Any]]:
    """Time every walking behaviour's sense/control (class-level, undone after binding)."""
    from behgraph.runtime.registry import Registry
    from behgraph.walking.catalog import IMPLEMENTATIONS

    registry = Registry()
    patched = []
    for name in IMPLEMENTATIONS:
        cls = registry.resolve(name)
        for method in ("sense", "control"):
            original = cls.__dict__.get(method)
            if original is None:
                continue
            patched.append((cls, method, original))

            def timed(self: Any, _original: Any = original) -> Any:
                start = time.perf_counter()
                try:
                    return _original(self)
                finally:
                    timer.seconds["behaviours"] += time.perf_counter() - start

            setattr(cls, method, timed)
    return patched


def timing(runs: int, seconds: float) -> dict[str, Any]:
    report: dict[str, Any] = {}
    for terrain in TERRAINS:
        plain = [timed_run(terrain, seconds, 1, instrument=False) for _ in range(runs)]
        detailed = [timed_run(terrain, seconds, 1, instrument=True) for _ in range(runs)]
        report[terrain] = {
            "real_time_factor_median": statistics.median(r["real_time_factor"] for r in plain),
            "shares_median (behaviours wrapped)": {
                key: round(statistics.median(r[key] for r in detailed), 3)
                for key in detailed[0]
                if key.startswith("share_")
            },
        }
    return report


def side_by_side(baseline: str, runs: int, seconds: float) -> dict[str, Any]:
    """Time the baseline tree and this one alternately: medians, their ratio, paired ratios.

    Both the wall-clock real-time factor and the CPU-time one (simulated seconds per second of
    the process's CPU time: less sensitive to other jobs on the machine) are reported.
    """
    trees: dict[str, Path] = {}
    samples: dict[str, dict[str, list[dict[str, float]]]] = {t: {} for t in TERRAINS}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="closed-loop-baseline-") as scratch:
        trees = {"baseline": baseline_tree(baseline, Path(scratch)), "current": ROOT}
        for terrain in TERRAINS:
            samples[terrain] = {name: [] for name in trees}
        for _ in range(runs):
            for terrain in TERRAINS:
                for name, tree in trees.items():
                    samples[terrain][name].append(_worker_run(tree, terrain, seconds))
    report: dict[str, Any] = {"baseline": baseline, "runs": runs, "seconds": seconds}
    # 1-minute load averages: other processes slow both trees, the wall clock more than CPU time
    report["load_average_1min"] = {"before": load_before[0], "after": os.getloadavg()[0]}
    for terrain, by_tree in samples.items():
        report[terrain] = {
            key: _compare(by_tree, key) for key in ("real_time_factor", "cpu_real_time_factor")
        }
    return report


def _compare(by_tree: dict[str, list[dict[str, float]]], key: str) -> dict[str, Any]:
    values = {name: [run[key] for run in runs] for name, runs in by_tree.items()}
    medians = {name: statistics.median(v) for name, v in values.items()}
    pairs = [c / b for b, c in zip(values["baseline"], values["current"], strict=True)]
    return {
        "median": {name: round(m, 2) for name, m in medians.items()},
        # the run least slowed by other jobs on the machine (the same code cannot run faster
        # than its fastest run): on a shared machine, the steadier of the absolute figures
        "best": {name: round(max(v), 2) for name, v in values.items()},
        "speed_up_of_medians": round(medians["current"] / medians["baseline"], 3),
        "speed_up_median_of_pairs": round(statistics.median(pairs), 3),
        "runs": {name: [round(x, 2) for x in v] for name, v in values.items()},
    }


def _worker_run(tree: Path, terrain: str, seconds: float) -> dict[str, float]:
    """One uninstrumented timed run of `tree`'s code and graph in a fresh interpreter."""
    graph = str(tree / "graphs" / "lauron.beh")
    arguments = ["--worker", terrain, "--seconds", str(seconds), "--graph", graph]
    result: dict[str, float] = run_in_tree(tree, __file__, arguments)
    return result


def acceptance(seeds: list[int]) -> dict[str, Any]:
    keys = (
        "distance_m",
        "fell",
        "tripod_fraction",
        "max_stance_slip_m",
        "turn_radius_m",
        "real_time_factor",
    )

    def session(graph: Path, options: RunOptions) -> dict[str, Any]:
        return run_session(compile_graph(graph, graph_overrides_of(options)), options).summary

    def figures(options: RunOptions) -> dict[str, Any]:
        summary = session(GRAPH, options)
        return {k: summary[k] for k in keys}

    report: dict[str, Any] = {"flat_20s": figures(RunOptions(seconds=20.0))}
    report["rough_30s"] = {
        seed: figures(RunOptions(terrain="rough", seed=seed, seconds=30.0)) for seed in seeds
    }
    report["turn_left_1m_30s"] = figures(RunOptions(seconds=30.0, turn_centre=(0.0, 1.0)))
    balance = session(
        GRAPH.parent / "balance_only.beh",
        RunOptions(seconds=5.0, initial_offset=(0.03, -0.02, 0.0, 0.0, 0.0, 0.08)),
    )
    report["balance_only_5s"] = {
        "posture_error_start": balance["posture_error_start"],
        "posture_error_end": balance["posture_error_end"],
        "fell": balance["fell"],
    }
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--acceptance", action="store_true")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--baseline", help="git revision or tree to time side by side")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--worker", choices=TERRAINS, help=argparse.SUPPRESS)
    parser.add_argument("--graph", type=Path, default=GRAPH, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        report = timed_run(args.worker, args.seconds, 1, instrument=False, graph=args.graph)
    elif args.acceptance:
        report = acceptance(args.seeds)
    elif args.baseline:
        report = side_by_side(args.baseline, args.runs, args.seconds)
    else:
        report = timing(args.runs, args.seconds)
    print(json.dumps(report, indent=2, default=str))


if __name__ == "__main__":
    main()
