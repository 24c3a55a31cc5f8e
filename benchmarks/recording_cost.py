"""What recording costs per cycle: the LAURON graph on the DART plant, with and without it.

Three candidates, run interleaved `--repeats` times each, every repeat a fresh simulation of
`--cycles` cycles (physics included, simulation set-up not):

  (a) no recording;
  (b) the Recorder: every port and every arbiter's winner and hold;
  (c) the Recorder with the world (behgraph.sim.world_sampler.WorldSampler).

Reported: the median time per cycle of each, the medians of the per-repeat ratios b/a and c/a,
and the recorder's own time per cycle (record() calls, chunk writes and close(), timed
directly), with the recording's size per cycle.

    .venv/bin/python benchmarks/recording_cost.py [--repeats 7] [--cycles 200]
"""

from __future__ import annotations

import argparse
import gc
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from behgraph.compiler.pipeline import compile_file
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.runner import run
from behgraph.sim.plant import LauronPlant
from behgraph.sim.world_sampler import WorldSampler

GRAPH = Path(__file__).resolve().parents[1] / "graphs" / "lauron.beh"
CANDIDATES = ("none", "ports + arbiters", "ports + arbiters + world")


class TimedRecorder:
    """The runner's recorder, with the time spent inside it summed."""

    def __init__(self, recorder: Recorder) -> None:
        self.recorder = recorder
        self.spent = 0.0

    def record(self) -> None:
        start = time.perf_counter()
        self.recorder.record()
        self.spent += time.perf_counter() - start

    def close(self, fault: BaseException | None = None) -> None:
        start = time.perf_counter()
        self.recorder.close(fault)
        self.spent += time.perf_counter() - start


def one_run(schedule: Schedule, cycles: int, candidate: str, log: Path) -> tuple[float, float]:
    """(seconds per cycle of the whole run, seconds per cycle inside the recorder)."""
    plant = LauronPlant()
    executor = Executor(schedule, plant)
    timed: Any = None
    if candidate != "none":
        sources = [WorldSampler(plant.sim)] if "world" in candidate else []
        timed = TimedRecorder(Recorder(log, executor, sources=sources))
    gc.collect()
    start = time.perf_counter()
    run(executor, plant, cycles, recorder=timed)
    if timed is not None:
        timed.close()
    total = time.perf_counter() - start
    return total / cycles, (timed.spent / cycles if timed is not None else 0.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--cycles", type=int, default=200)
    args = parser.parse_args()
    schedule = compile_file(str(GRAPH)).schedule
    assert schedule is not None, f"{GRAPH} does not compile"
    totals: dict[str, list[float]] = {name: [] for name in CANDIDATES}
    inside: dict[str, list[float]] = {name: [] for name in CANDIDATES}
    sizes: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for repeat in range(args.repeats + 1):  # the first round warms up (imports, caches)
            for name in CANDIDATES:
                log = Path(tmp) / f"{len(name)}.arrows"
                total, recorder = one_run(schedule, args.cycles, name, log)
                if repeat:
                    totals[name].append(total)
                    inside[name].append(recorder)
                if log.exists():
                    sizes[name] = log.stat().st_size
    base = totals["none"]
    print(
        f"LAURON graph ({len(schedule.ports)} ports, {len(schedule.arbiters)} arbiters) on the "
        f"DART plant, {args.cycles} cycles a run, median of {args.repeats} interleaved repeats:"
    )
    print(f"{'candidate':<26} {'per cycle':>10} {'ratio':>7} {'in recorder':>12} {'file':>12}")
    for name in CANDIDATES:
        ratio = statistics.median(t / b for t, b in zip(totals[name], base, strict=True))
        size = f"{sizes[name] / args.cycles / 1024:.1f} KiB/c" if name in sizes else "–"
        print(
            f"{name:<26} {statistics.median(totals[name]) * 1e6:8.0f} µs {ratio:7.3f} "
            f"{statistics.median(inside[name]) * 1e6:9.1f} µs {size:>12}"
        )


if __name__ == "__main__":
    main()
