"""Independent runs spread over the machine's cores, with one progress report for them all.

    outcomes = run_jobs(jobs, workers=4, progress=lambda done, total: ...)

Outcomes come back in job order whatever order the workers finish in. Every run is
deterministic in its Job, and nothing in a worker depends on which worker runs it or what ran
before (each run builds its own world; the compiled schedule cache holds only pure data), so a
parallel run gives exactly the outcomes of a serial one (tests/test_experiments.py checks it).
The runs go through the sweep engine's local backend (behgraph.sweeps.backends.LocalBackend:
spawned workers, each distinct (graph, overrides) compiled once, here, and handed to every
worker), the one process pool of behgraph.

Progress is counted in simulated seconds over all jobs (a run that stops early is counted as
finished).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from behgraph.experiments.runs import Job, Outcome, run_job
from behgraph.runs.compile import cache_key
from behgraph.sweeps.backends import LocalBackend, default_workers

Progress = Callable[[float, float], None]  # (simulated seconds done, in total)

__all__ = ["Progress", "default_workers", "run_jobs"]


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


def run_jobs(
    jobs: Sequence[Job], workers: int | None = None, progress: Progress | None = None
) -> list[Outcome]:
    """Run every job (in `workers` processes; 1 = here, serially); outcomes in job order.
    A failed run raises here."""
    tally = _Tally(jobs, progress)
    results: list[Outcome | None] = [None] * len(jobs)

    def keep(index: int, outcome: Outcome) -> None:
        results[index] = outcome
        tally.update(index, jobs[index].seconds)

    schedules = {cache_key(job.graph, job.overrides()): job.schedule() for job in jobs}
    LocalBackend(workers).run(run_job, jobs, schedules, keep, tally.update)
    return [outcome for outcome in results if outcome is not None]
