"""A sweep from plan to table: key every run, skip the finished ones, run the rest, keep each.

    schedules = {variant: compile(...) for variant in variants(points)}   # before any run
    outcome = run_sweep(points, schedules, out_dir, LocalBackend(4))
    outcome.rows, outcome.ran, outcome.skipped

Each run's key hashes its compiled schedule and its options (behgraph.sweeps.store.run_key).
Runs whose key the store holds are not run again; every other run is handed to the backend and
its row stored as soon as it finishes, so a killed or interrupted sweep keeps everything that
finished and a rerun does only the rest (tests/test_sweep_resume.py). On Ctrl-C the backend
stops its workers, the table of what finished is written, and KeyboardInterrupt propagates
(the CLI says how to resume). The table is always in plan order, whatever order runs finish in.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from behgraph.runs.compile import CacheKey
from behgraph.sweeps.backends import Backend, Schedules
from behgraph.sweeps.execute import RunTask, run_task
from behgraph.sweeps.plan import Point
from behgraph.sweeps.store import RunStore, run_key, write_table

Progress = Callable[[float, float], None]  # (simulated seconds done, in total)
KEPT_RUNS_DIR = "kept"


@dataclass
class SweepOutcome:
    rows: list[dict[str, Any]]  # in plan order; only finished runs if interrupted
    ran: int  # runs executed now
    skipped: int  # runs found finished in the store
    total: int


def tasks_of(
    points: list[Point], schedules: Schedules, out_dir: Path, keep_runs: bool
) -> list[RunTask]:
    tasks = []
    for point in points:
        key = run_key(schedules[point.variant], point.options)
        keep = out_dir / KEPT_RUNS_DIR / key if keep_runs else None
        tasks.append(RunTask(key, point.graph, point.options, keep))
    return tasks


def run_sweep(
    points: list[Point],
    schedules: dict[CacheKey, Any],
    out_dir: Path,
    backend: Backend,
    keep_runs: bool = False,
    progress: Progress | None = None,
    on_start: Callable[[int, int], None] | None = None,
) -> SweepOutcome:
    """Run what the store of `out_dir` lacks; `on_start(done before, to run)` before running."""
    store = RunStore(out_dir)
    tasks = tasks_of(points, schedules, out_dir, keep_runs)
    finished = store.done()
    todo = [task for task in tasks if task.key not in finished]
    if on_start is not None:
        on_start(len(tasks) - len(todo), len(todo))
    tally = _Tally(todo, progress)

    def keep(index: int, row: dict[str, Any]) -> None:
        store.add(row)
        finished[row["key"]] = row
        tally.finish(index)

    try:
        backend.run(run_task, todo, schedules, keep, tally.update)
    finally:
        rows = [finished[task.key] for task in tasks if task.key in finished]
        if rows:
            write_table(rows, out_dir)
    return SweepOutcome(rows, tally.ran, len(tasks) - len(todo), len(tasks))


class _Tally:
    """Simulated seconds done over all runs to do (a run that stops early counts whole)."""

    def __init__(self, tasks: list[RunTask], progress: Progress | None) -> None:
        self.seconds = [task.options.seconds for task in tasks]
        self.done = [0.0] * len(tasks)
        self.total = float(sum(self.seconds))
        self.progress = progress
        self.ran = 0

    def update(self, index: int, seconds: float) -> None:
        self.done[index] = max(self.done[index], seconds)  # late reports never go back
        if self.progress is not None:
            self.progress(sum(self.done), self.total)

    def finish(self, index: int) -> None:
        self.ran += 1
        self.update(index, self.seconds[index])
