"""One run of a sweep: a `RunTask` in, one row of the table out, whatever happens in the run.

    row = run_task(task)      # {"key", every override, terrain, robot, seed, seconds,
                              #  every summary figure, "status", "reason"}

The run is one call of the one run pipeline (`run_session`) on the schedule compiled before the
sweep started (`behgraph.runs.compile.compiled`, installed in every worker). Its status is
`ok`, `fell` (the run finished, the robot fell: behgraph.runs.metrics.fell) or `fault` (the run
stopped: a behaviour fault or any other error, its message the reason); a fault is a row, never
the end of the sweep (tests/test_sweep.py). Rows hold no wall-clock figure, so a run gives the
same row on every backend and every machine.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from behgraph.runs.compile import compiled
from behgraph.runs.session import (
    WALL_CLOCK_KEYS,
    RunOptions,
    graph_overrides_of,
    run_record,
    run_session,
)

STATUS, REASON, KEY = "status", "reason", "key"
OK, FELL, FAULT = "ok", "fell", "fault"
RUN_COLUMNS = ("terrain", "robot", "seed", "seconds")

# Progress of one run: simulated seconds done so far.
Report = Callable[[float], None]


@dataclass(frozen=True)
class RunTask:
    key: str
    graph: str
    options: RunOptions
    keep_dir: Path | None = None  # --keep-runs: the run's own directory


def setting_columns(options: RunOptions) -> dict[str, Any]:
    """What a run was given: every override (by its name), terrain, robot, seed, seconds."""
    columns: dict[str, Any] = dict(options.overrides.defines)
    columns.update(options.overrides.sets)
    columns.update(
        terrain=options.terrain,
        robot="" if options.robot is None else str(options.robot),
        seed=options.seed,
        seconds=options.seconds,
    )
    return columns


def run_task(task: RunTask, report: Report | None = None) -> dict[str, Any]:
    row: dict[str, Any] = {KEY: task.key, **setting_columns(task.options)}
    options = task.options
    if task.keep_dir is not None:
        task.keep_dir.mkdir(parents=True, exist_ok=True)
        options = dataclasses.replace(options, record=task.keep_dir / "recording.arrows")
    progress = None if report is None else (lambda done, _total, _figures: report(done))
    try:
        schedule = compiled(task.graph, graph_overrides_of(task.options))
        result = run_session(schedule, options, progress)
    except Exception as error:  # any failure of a run is its row, not the sweep's end
        row.update({STATUS: FAULT, REASON: f"{type(error).__name__}: {error}"})
        return row
    figures = figures_of(result.summary, set(run_record(schedule, options)))
    fell = bool(figures.get("fell"))
    row.update(figures)
    row.update({STATUS: FELL if fell else OK, REASON: "the robot fell" if fell else ""})
    if task.keep_dir is not None:
        text = json.dumps(result.summary, indent=2, default=str, allow_nan=False)
        (task.keep_dir / "summary.json").write_text(text + "\n", encoding="utf-8")
    return row


def figures_of(summary: dict[str, Any], record_keys: set[str]) -> dict[str, Any]:
    """The summary's figures as flat columns: nested figures as `name.part`, per-leg lists as
    their mean (`name_mean`), missing values as NaN; no record field, no wall clock."""
    figures: dict[str, Any] = {}
    for name, value in summary.items():
        if name in record_keys or name in WALL_CLOCK_KEYS:
            continue
        if isinstance(value, dict):
            for part, inner in value.items():
                figures[f"{name}.{part}"] = _scalar(inner)
        elif isinstance(value, list | tuple):
            numbers = [float(v) for v in value if v is not None]
            figures[f"{name}_mean"] = sum(numbers) / len(numbers) if numbers else math.nan
        else:
            figures[name] = _scalar(value)
    return figures


def _scalar(value: Any) -> Any:
    if value is None:
        return math.nan
    if isinstance(value, bool | str):
        return value
    return float(value) if isinstance(value, int | float) else str(value)
