"""`turn`: the drive level's turning centre, commanded against the radius actually walked.

For each commanded centre (trunk frame, +y = left) the commanded radius is the centre's distance
from the trunk's centre; the fitted radius is the least-squares circle through the trunk's path
(behgraph.runs.metrics.fitted_turn_radius), over the run after the first `SETTLE_S`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.experiments.base import (
    Experiment,
    Options,
    Table,
    by_controller,
    controller_jobs,
    fmt,
    walk_figures,
)
from behgraph.experiments.runs import Job, Outcome
from behgraph.runs.metrics import fitted_turn_radius
from behgraph.runs.session import RunOptions

CENTRES = ((0.0, 0.6), (0.0, 1.0), (0.0, -1.0), (0.0, 2.0))
QUICK_CENTRES = ((0.0, 1.0),)
SETTLE_S = 2.0


def make_jobs(options: Options, graph: str) -> list[Job]:
    centres, seconds = (QUICK_CENTRES, 15.0) if options.quick else (CENTRES, 30.0)
    return [
        Job(
            graph=graph,
            options=RunOptions(seconds=seconds, turn_centre=centre),
            label=f"{centre[0]:g},{centre[1]:g}",
        )
        for centre in centres
    ]


def jobs(options: Options) -> list[Job]:
    return controller_jobs(make_jobs, options, ["decentralised"])


def figures(outcomes: Sequence[Outcome]) -> list[dict[str, Any]]:
    out = []
    for outcome in outcomes:
        centre = outcome.job.options.turn_centre or (0.0, 0.0)
        trace = outcome.trace
        start = min(trace.count - 1, round(SETTLE_S / trace.dt))
        fitted = fitted_turn_radius(trace.trunk[start:, :2])
        commanded = math.hypot(*centre)
        yaw = np.unwrap(trace.tilt[:, 2])
        heading = math.degrees(yaw[-1] - yaw[0])
        out.append(
            {
                "centre_m": list(centre),
                "commanded_radius_m": commanded,
                "fitted_radius_m": fitted,
                "radius_error": None if fitted is None else (fitted - commanded) / commanded,
                "heading_change_deg": heading,
                **walk_figures(outcome),
            }
        )
    return out


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    return {"settle_s": SETTLE_S, "turns": figures(by_controller(outcomes)["decentralised"])}


def table(result: dict[str, Any]) -> Table:
    rows = [
        [
            f"({t['centre_m'][0]:g}, {t['centre_m'][1]:g})",
            fmt(t["commanded_radius_m"], "{:.2f}"),
            fmt(t["fitted_radius_m"], "{:.2f}"),
            fmt(t["radius_error"], "{:+.0%}"),
            fmt(t["heading_change_deg"], "{:.0f}"),
            fmt(t["fell"]),
        ]
        for t in result["turns"]
    ]
    columns = ["centre (m)", "commanded r", "fitted r", "error", "heading °", "fell"]
    return Table("turn: commanded vs walked radius", columns, rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    fig, ax = plt.subplots(figsize=(6, 6))
    for outcome in outcomes:
        trunk = outcome.trace.trunk
        ax.plot(trunk[:, 0], trunk[:, 1], label=f"centre {outcome.job.label}")
        cx, cy = outcome.job.options.turn_centre or (0.0, 0.0)
        ax.add_patch(plt.Circle((cx, cy), math.hypot(cx, cy), fill=False, ls=":", color="gray"))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("trunk paths (dotted: commanded circles)")
    ax.legend(fontsize=8)
    return save(fig, out_dir, "turn.png")


EXPERIMENT = Experiment(
    "turn", "turning centres: commanded vs fitted radius", jobs, analyse, table, plot
)
