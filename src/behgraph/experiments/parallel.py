"""Independent runs spread over the machine's cores, with one progress report for them all.

    outcomes = run_jobs(jobs, workers=4, progress=lambda done, total: ...)

Outcomes come back in job order whatever order the workers finish in. Every run is
deterministic in its Job, and nothing in a worker depends on which worker runs it or what ran
before (each run builds its own world; the compiled schedule cache holds only pure data), so a
parallel run gives exactly the outcomes of a serial one (tests/test_experiments.py checks it).
Workers are started with `spawn`, so no state of the parent (a DART world, open files) leaks in;
each distinct (graph, overrides) is compiled once, in the parent, and its Schedule handed to
every worker.

Progress is counted in simulated seconds over all jobs (a run that stops early is counted as
finished).
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import queue
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from behgraph.experiments.runs import Job, Outcome, run_job
from behgraph.runs.compile import cache_key, install

Progress = Callable[[float, float], None]  # (simulated seconds done, in total)


def default_workers() -> int:
    return os.cpu_count() or 1


def _run_in_worker(index: int, job: Job, updates: Any) -> Outcome:
    def report(done: float) -> None:
        updates.put((index, done))

    return run_job(job, report)


class _Tally:
    def __init__(self, jobs: Sequence[Job], progress: Progress | None) -> None:
        self.done = [0.0] * len(jobs)
        self.total = float(sum(job.seconds for job in jobs))
        self.progress = progress

    def update(self, index: int, seconds: float) -> None:
        # A worker's report may be read after its job finished: progress never goes back.
        self.done[index] = max(self.done[index], seconds)
        if self.progress is not None:
            self.progress(sum(self.done), self.total)

    def finish(self, index: int, job: Job) -> None:
        self.update(index, job.seconds)


def run_jobs(
    jobs: Sequence[Job], workers: int | None = None, progress: Progress | None = None
) -> list[Outcome]:
    """Run every job (in `workers` processes; 1 = here, serially); outcomes in job order."""
    workers = default_workers() if workers is None else max(1, workers)
    tally = _Tally(jobs, progress)
    if workers == 1 or len(jobs) <= 1:
        outcomes = []
        for index, job in enumerate(jobs):
            outcomes.append(run_job(job, functools.partial(tally.update, index)))
            tally.finish(index, job)
        return outcomes
    return _run_pool(jobs, min(workers, len(jobs)), tally)


def _run_pool(jobs: Sequence[Job], workers: int, tally: _Tally) -> list[Outcome]:
    context = multiprocessing.get_context("spawn")
    results: list[Outcome | None] = [None] * len(jobs)
    schedules = {cache_key(job.graph, job.overrides()): job.schedule() for job in jobs}
    pool = ProcessPoolExecutor(
        workers, mp_context=context, initializer=install, initargs=(schedules,)
    )
    with context.Manager() as manager, pool:
        updates = manager.Queue()
        pending: dict[Future, int] = {
            pool.submit(_run_in_worker, index, job, updates): index
            for index, job in enumerate(jobs)
        }
        while pending:
            finished, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _drain(updates, tally)
            for future in finished:
                index = pending.pop(future)
                results[index] = future.result()  # a failed run raises here
                tally.finish(index, jobs[index])
    return [outcome for outcome in results if outcome is not None]


def _drain(updates: Any, tally: _Tally) -> None:
    while True:
        try:
            index, done = updates.get_nowait()
        except queue.Empty:
            return
        tally.update(index, done)
