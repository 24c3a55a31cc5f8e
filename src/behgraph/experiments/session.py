"""Run one experiment end to end: its jobs (in parallel), its figures, its files.

    result = run_experiment("rotation", Options(seeds=3), out_dir=Path("results"), workers=2)

writes `out_dir/rotation.json` (every figure, with the parameters used) and the experiment's
plots, and returns an `ExperimentResult` (the figures, the printable table, the plot names).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from behgraph import atomic
from behgraph.experiments.base import Options, Table
from behgraph.experiments.parallel import Progress, run_jobs
from behgraph.experiments.registry import experiment
from behgraph.experiments.runs import Job, Outcome


@dataclass
class ExperimentResult:
    name: str
    figures: dict[str, Any]
    table: Table
    plots: list[str]


def experiment_jobs(name: str, options: Options) -> list[Job]:
    """The jobs experiment `name` runs: its own, with the options' overrides and robot preset."""
    return [
        job.with_overrides(options.overrides).with_preset(options.robot_preset)
        for job in experiment(name).jobs(options)
    ]


def run_experiment(
    name: str,
    options: Options,
    out_dir: Path | None = None,
    workers: int | None = None,
    progress: Progress | None = None,
    cache: dict[Job, Outcome] | None = None,
) -> ExperimentResult:
    """Run experiment `name`. Jobs found in `cache` (outcomes of identical jobs run before, e.g.
    by another experiment of `beh experiment all`) are not run again; new ones are added."""
    spec = experiment(name)
    jobs = experiment_jobs(name, options)
    cache = {} if cache is None else cache
    missing = list(dict.fromkeys(job for job in jobs if job not in cache))
    for job in missing:  # every graph variant compiles (or fails) before anything runs
        job.schedule()
    for job, outcome in zip(missing, run_jobs(missing, workers, progress), strict=True):
        cache[job] = outcome
    outcomes = [cache[job] for job in jobs]
    figures = spec.analyse(outcomes, options)
    figures["options"] = _options_record(options)
    figures["runs"] = len(jobs)
    plots: list[str] = []
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        plots = spec.plot(outcomes, figures, out_dir)
        atomic.write_text(out_dir / f"{name}.json", json.dumps(clean(figures), indent=2) + "\n")
    return ExperimentResult(name, figures, spec.table(figures), plots)


def _options_record(options: Options) -> dict[str, Any]:
    record = dataclasses.asdict(options)
    record["graphs"] = {k: Path(v).name for k, v in options.graphs.items()}
    record["overrides"] = options.overrides.model_dump()
    return record


def clean(value: Any) -> Any:
    """JSON-ready: numpy scalars to Python, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
