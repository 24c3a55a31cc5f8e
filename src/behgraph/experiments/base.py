"""What every experiment shares: its options, its result, and the protocol it follows.

An experiment is a module with four functions, so that the CLI, the parallel runner and the
report treat them all alike:

    jobs(options) -> list[Job]                     the independent runs (any order)
    analyse(outcomes, options) -> dict             the figures, JSON-ready (outcomes in job order)
    table(result) -> Table                         the small table the CLI prints
    plot(outcomes, result, out_dir) -> list[str]   plot files written (names relative to out_dir)

`Experiment` bundles them; `EXPERIMENTS` (behgraph.experiments.registry) names them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.compiler.overrides import Overrides
from behgraph.experiments.runs import Job, Outcome

GRAPHS_DIR = Path(__file__).resolve().parents[3] / "graphs"
DECENTRALISED = str(GRAPHS_DIR / "lauron.beh")
CENTRALISED = str(GRAPHS_DIR / "centralised.beh")
CONTROLLERS = {"decentralised": DECENTRALISED, "centralised": CENTRALISED}


@dataclass(frozen=True)
class Options:
    seeds: int = 10
    first_seed: int = 0  # seeds first_seed … first_seed + seeds - 1 (new seeds for a measurement)
    quick: bool = False
    amplitude_deg: float = 15.0  # rotation
    actuators: str = "uneven"  # rotation's actuator setting
    robot_preset: str | None = None  # a robot preset for every other run (e.g. "realistic")
    graphs: dict[str, str] = field(default_factory=lambda: dict(CONTROLLERS))
    # -D / --set / --rate for every run's graph (an experiment's own variations win)
    overrides: Overrides = field(default_factory=Overrides)


@dataclass(frozen=True)
class Table:
    title: str
    columns: list[str]
    rows: list[list[str]]


@dataclass(frozen=True)
class Experiment:
    name: str
    summary: str
    jobs: Callable[[Options], list[Job]]
    analyse: Callable[[Sequence[Outcome], Options], dict[str, Any]]
    table: Callable[[dict[str, Any]], Table]
    plot: Callable[[Sequence[Outcome], dict[str, Any], Path], list[str]]


def median(values: Sequence[float | None]) -> float | None:
    """Median with None counted as +inf (a run that never got there); None if that is the
    median itself or there are no values."""
    if not values:
        return None
    filled = [math.inf if v is None else float(v) for v in values]
    value = float(np.median(filled))
    return value if math.isfinite(value) else None


def mean(values: Sequence[float | None]) -> float | None:
    kept = [float(v) for v in values if v is not None and math.isfinite(v)]
    return float(np.mean(kept)) if kept else None


def fmt(value: Any, spec: str = "{:.3f}") -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    return spec.format(value)


def by_label(outcomes: Sequence[Outcome]) -> dict[str, list[Outcome]]:
    groups: dict[str, list[Outcome]] = {}
    for outcome in outcomes:
        groups.setdefault(outcome.job.label, []).append(outcome)
    return groups


WALK_KEYS = (
    "distance_m",
    "mean_speed_mps",
    "fell",
    "max_stance_slip_m",
    "mean_stance_slip_m",
    "min_stability_margin_m",
    "tripod_fraction",
)


def walk_figures(outcome: Outcome) -> dict[str, Any]:
    """The `beh run` summary figures of one run that every walking experiment reports."""
    figures = {key: outcome.summary.get(key) for key in WALK_KEYS}
    figures["seed"] = outcome.job.options.seed
    return figures


def controller_jobs(
    make: Callable[[Options, str], list[Job]], options: Options, controllers: Sequence[str]
) -> list[Job]:
    """`make(options, graph)` for each controller, labels prefixed "controller/"."""
    out = []
    for controller in controllers:
        for job in make(options, options.graphs[controller]):
            out.append(dataclasses.replace(job, label=f"{controller}/{job.label}"))
    return out


def split_label(label: str) -> tuple[str, str]:
    controller, _, rest = label.partition("/")
    return controller, rest


def by_controller(outcomes: Sequence[Outcome]) -> dict[str, list[Outcome]]:
    groups: dict[str, list[Outcome]] = {}
    for outcome in outcomes:
        groups.setdefault(split_label(outcome.job.label)[0], []).append(outcome)
    return groups


def rate(flags: Sequence[bool]) -> float | None:
    return sum(bool(f) for f in flags) / len(flags) if flags else None
