"""Where the closed loop's time goes: one `beh run`-like run under cProfile.

    PYTHONPATH=src .venv/bin/python benchmarks/profile_closed_loop.py               # flat, 5 s
    PYTHONPATH=src .venv/bin/python benchmarks/profile_closed_loop.py --terrain rough --top 30

Prints the own (exclusive) time grouped by where it is spent — DART's `world.step` (physics),
the other dartpy calls, each behgraph subpackage (sim, walking, robot, runtime, runs), numpy's
Python layer and the rest — then the functions with the most own time. cProfile slows Python
code more than C++ code, so the Python shares come out larger than without it; the unprofiled
shares are `benchmarks/closed_loop.py`'s (perf_counter around plant and behaviour calls).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
from collections import defaultdict
from pathlib import Path

from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, graph_overrides_of, make_plant
from behgraph.runtime.executor import Executor
from behgraph.runtime.runner import run

GRAPH = Path(__file__).resolve().parent.parent / "graphs" / "lauron.beh"
Key = tuple[str, int, str]


def area(key: Key) -> str:
    """The group a profiled function belongs to."""
    filename, _, name = key
    if "dartpy.simulation.step" in name:
        return "physics (world.step)"
    if "dartpy" in name:
        return "dartpy calls (reads, commands, ray casts)"
    if "/behgraph/" in filename:
        package = filename.split("/behgraph/", 1)[1].split("/", 1)[0]
        return f"behgraph.{package}"
    if "numpy" in filename or "numpy" in name:
        return "numpy (Python layer and ufuncs)"
    return "other (builtins, math)"


def profile(terrain: str, seconds: float, seed: int) -> pstats.Stats:
    options = RunOptions(terrain=terrain, seconds=seconds, seed=seed)
    schedule = compile_graph(GRAPH, graph_overrides_of(options))
    plant = make_plant(options)
    executor = Executor(schedule, plant)
    cycles = round(seconds * schedule.base_rate_hz)
    profiler = cProfile.Profile()
    profiler.enable()
    run(executor, plant, cycles)
    profiler.disable()
    return pstats.Stats(profiler)


def shares(stats: pstats.Stats) -> dict[str, float]:
    own: dict[str, float] = defaultdict(float)
    for key, (_, _, tottime, _, _) in stats.stats.items():  # type: ignore[attr-defined]
        own[area(key)] += tottime
    total = sum(own.values())
    return {name: seconds / total for name, seconds in sorted(own.items(), key=lambda kv: -kv[1])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrain", choices=("flat", "rough"), default="flat")
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--top", type=int, default=20, help="functions to list by own time")
    args = parser.parse_args()
    stats = profile(args.terrain, args.seconds, args.seed)
    print(f"{args.terrain}, {args.seconds} s simulated: own time by area (under cProfile)")
    for name, share in shares(stats).items():
        print(f"  {share:6.1%}  {name}")
    print()
    stats.sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
