"""Closed-loop cost of `beh run` and the walking acceptance figures.

    .venv/bin/python benchmarks/closed_loop.py              # timing: flat and rough, 3 runs each
    .venv/bin/python benchmarks/closed_loop.py --acceptance # the issue's long walking runs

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
import statistics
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

GRAPH = Path(__file__).resolve().parent.parent / "graphs" / "lauron.beh"


class Timer:
    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)

    def wrap(self, key: str, method: Callable[[], Any]) -> Callable[[], Any]:
        def timed(*args: Any) -> Any:
            start = time.perf_counter()
            try:
                return method(*args)
            finally:
                self.seconds[key] += time.perf_counter() - start

        return timed


def timed_run(terrain: str, seconds: float, seed: int, instrument: bool) -> dict[str, float]:
    # The session's parts, taken apart to time each (run_session is the same, untimed).
    options = RunOptions(terrain=terrain, seconds=seconds, seed=seed)
    schedule = compile_graph(GRAPH, graph_overrides_of(options))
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
    start = time.perf_counter()
    run(executor, plant, cycles, on_cycle=hook)
    wall = time.perf_counter() - start
    shares = dict(timer.seconds)
    accounted = sum(shares.values())
    shares["executor (rest)"] = max(0.0, wall - accounted)
    result = {"wall_s": wall, "real_time_factor": seconds / wall}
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
    for terrain in ("flat", "rough"):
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


def acceptance() -> dict[str, Any]:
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
        seed: figures(RunOptions(terrain="rough", seed=seed, seconds=30.0)) for seed in range(1, 6)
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
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    report = acceptance() if args.acceptance else timing(args.runs, args.seconds)
    print(json.dumps(report, indent=2, default=str))


if __name__ == "__main__":
    main()
