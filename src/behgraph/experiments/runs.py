"""One simulated run of an experiment: a picklable `Job` in, an `Outcome` (summary, trace) out.

    job = Job(graph="graphs/lauron.beh", label="rough",
              options=RunOptions(seconds=20, terrain="rough", seed=3,
                                 terrain_params=(("height_range", 0.04),)))
    outcome = run_job(job)
    outcome.summary["distance_m"], outcome.trace.feet, outcome.probes["lower.walk.step[0].phase"]

A job is a graph and the run options of the one run pipeline (`behgraph.runs.session`): the
same plant, executor, ground-truth sampler and summary as `beh run`. What an experiment varies in
the graph it says as overrides in the options (`-D`/`--set` of the command line), compiled in
once per distinct (graph, overrides) in the process (`behgraph.runs.compile.compiled`).
A job holds only plain values, so it can be sent to another process
(behgraph.experiments.parallel) and gives the same outcome wherever it runs.

The summary leaves out the wall-clock figures of `beh run`, so that outcomes are identical
between a serial and a parallel run.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from behgraph.compiler.overrides import Overrides
from behgraph.compiler.schedule import Schedule
from behgraph.runs import metrics
from behgraph.runs.compile import compiled
from behgraph.runs.session import (
    WALL_CLOCK_KEYS,
    RunOptions,
    graph_overrides_of,
    run_session,
)
from behgraph.runs.sugar import combined

# Progress callback of one job: simulated seconds done so far.
JobProgress = Callable[[float], None]


@dataclass(frozen=True)
class Job:
    """A graph and the options of one run (picklable, hashable)."""

    graph: str
    options: RunOptions = field(default_factory=RunOptions)
    label: str = ""

    @property
    def seconds(self) -> float:
        return self.options.seconds

    def with_overrides(self, base: Overrides) -> Job:
        """This job on top of `base` (the experiment's own overrides win)."""
        if base.empty:
            return self
        merged = combined(base, self.options.overrides)
        return dataclasses.replace(
            self, options=dataclasses.replace(self.options, overrides=merged)
        )

    def with_preset(self, name: str | None) -> Job:
        """This job on the robot preset `name`; a job that chose its own actuators (rotation
        does) keeps them and takes only the preset's sensors (its noise)."""
        if name is None:
            return self
        if self.options.actuators is not None:
            options = dataclasses.replace(self.options, sensors=name)
        else:
            options = dataclasses.replace(self.options, actuators=name)
        return dataclasses.replace(self, options=options)

    def overrides(self) -> Overrides:
        """What the job's graph is compiled with (its overrides and sugar)."""
        return graph_overrides_of(self.options)

    def schedule(self) -> Schedule:
        """The job's graph compiled with its overrides (once per process)."""
        return compiled(self.graph, self.overrides())


@dataclass
class Outcome:
    job: Job
    summary: dict[str, Any]
    trace: metrics.Trace
    probes: dict[str, np.ndarray] = field(default_factory=dict)


def run_job(job: Job, progress: JobProgress | None = None) -> Outcome:
    """Run one job to the end and measure it (deterministic in the job)."""
    report = None if progress is None else (lambda done, _total, _figures: progress(done))
    result = run_session(job.schedule(), job.options, report)
    summary = {k: v for k, v in result.summary.items() if k not in WALL_CLOCK_KEYS}
    summary["actuators"] = job.options.actuators or "default"
    summary["sensors"] = job.options.sensors or job.options.actuators or "default"
    return Outcome(job=job, summary=summary, trace=result.trace, probes=result.probes)
