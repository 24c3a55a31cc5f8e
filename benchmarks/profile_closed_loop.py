"""Where the closed loop's time goes: one `beh run`-like run under cProfile, or timed in place.

    PYTHONPATH=src .venv/bin/python benchmarks/profile_closed_loop.py               # flat, 5 s
    PYTHONPATH=src .venv/bin/python benchmarks/profile_closed_loop.py --terrain rough --top 30
    PYTHONPATH=src .venv/bin/python benchmarks/profile_closed_loop.py --in-loop     # per step

Default: the own (exclusive) time grouped by where it is spent — DART's `world.step`
(physics), the other dartpy calls, each behgraph subpackage (sim, walking, robot, runtime,
runs), numpy's Python layer and the rest — then the functions with the most own time. cProfile
slows Python code more than C++ code, so the Python shares come out larger than without it.

`--in-loop`: no profiler; the thread's CPU time (`time.thread_time`) around every executor
step (instances of an array summed: `legs.kin[*]`), the message checks, physics (and the
servo commands inside it, the terrain culling's updates) and the ground-truth sampling,
in µs per cycle. Each reading costs ~1 µs, so the small steps come out a little high; but
these are the costs *inside* the loop, where caches are cold after ten physics steps — often
several times what the same call costs when repeated in a micro-benchmark. For the DART side
of a step (collision, LCP, dynamics), run py-spy with native frames:
`py-spy record --native -f raw -o out.raw -- python benchmarks/closed_loop.py --worker flat`.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import re
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

from behgraph.runs import metrics
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import GroundTruthSampler, RunOptions, graph_overrides_of, make_plant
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


def in_loop(terrain: str, seconds: float, seed: int) -> tuple[float, dict[str, float]]:
    """CPU µs per cycle of the whole cycle and of each part, timed inside a real run."""
    options = RunOptions(terrain=terrain, seconds=seconds, seed=seed)
    schedule = compile_graph(GRAPH, graph_overrides_of(options))
    plant = make_plant(options)
    executor = Executor(schedule, plant)
    cost: dict[str, float] = defaultdict(float)
    clock = time.thread_time

    def timed(name: str, call: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any) -> Any:
            start = clock()
            try:
                return call(*args)
            finally:
                cost[name] += clock() - start

        return wrapper

    for phase in executor._phases:  # the executor's compiled op lists (a private structure)
        phase.ops[:] = [timed(_op_name(executor, op), op) for op in phase.ops]
    sim = plant.sim
    plant.advance = timed("physics (plant.advance)", plant.advance)
    sim.servos.apply = timed("  of which servo commands", sim.servos.apply)
    if sim.culling is not None:
        sim.culling.update = timed("  of which terrain culling", sim.culling.update)
    cycles = round(seconds * schedule.base_rate_hz)
    trace = metrics.Trace(cycles, 1.0 / schedule.base_rate_hz)
    sampler = GroundTruthSampler(sim, trace, cycles, None, snapshots=False)
    start = clock()
    run(executor, plant, cycles, on_cycle=timed("ground truth", sampler))
    finish = getattr(sampler, "finish", None)
    if finish is not None:
        timed("ground truth", finish)()
    total = clock() - start
    per_cycle = {name: 1e6 * seconds_ / cycles for name, seconds_ in cost.items()}
    return 1e6 * total / cycles, dict(sorted(per_cycle.items(), key=lambda kv: -kv[1]))


def _op_name(executor: Executor, op: Callable[[], None]) -> str:
    info = executor._op_info.get(id(op))
    if info is None:
        return "message checks"
    return re.sub(r"\[\d+\]", "[*]", f"{info.path} ({info.pass_})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--terrain", choices=("flat", "rough"), default="flat")
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--top", type=int, default=20, help="functions to list by own time")
    parser.add_argument("--in-loop", action="store_true", help="CPU per part, timed in place")
    args = parser.parse_args()
    if args.in_loop:
        total, parts = in_loop(args.terrain, args.seconds, args.seed)
        print(f"{args.terrain}, {args.seconds} s simulated: {total:.0f} µs CPU per 10 ms cycle")
        for name, micros in list(parts.items())[: args.top]:
            print(f"  {micros:7.1f} µs  {micros / total:6.1%}  {name}")
        return
    stats = profile(args.terrain, args.seconds, args.seed)
    print(f"{args.terrain}, {args.seconds} s simulated: own time by area (under cProfile)")
    for name, share in shares(stats).items():
        print(f"  {share:6.1%}  {name}")
    print()
    stats.sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
