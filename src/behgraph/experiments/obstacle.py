"""`obstacle`: one box across the path — the compliance level's step-higher reflex.

The box's near face is at x = `DISTANCE_M`, `DEPTH_M` deep. A run succeeds when the robot did
not fall and its trunk got `BEYOND_M` past the box's far face (every foot has crossed it).
Clearance figures: the highest foot lift above the box top of any foot over it (how high the
reflex raised the feet), and the smallest trunk clearance above the box top while the trunk was
over it.
"""

from __future__ import annotations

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
from behgraph.robot.config import RobotConfig
from behgraph.runs.session import RunOptions

STANCE_HEIGHT_M = RobotConfig().stance.height
# up to half the stance height (issue 15's goal: 10 cm for LAURON's 20 cm)
HEIGHTS_M = (0.03, 0.05, 0.07, round(STANCE_HEIGHT_M / 2, 3))
QUICK_HEIGHTS_M = (0.05,)
DISTANCE_M = 0.35
DEPTH_M = 0.2
BEYOND_M = 0.3


def make_jobs(options: Options, graph: str) -> list[Job]:
    heights, seconds = (QUICK_HEIGHTS_M, 20.0) if options.quick else (HEIGHTS_M, 30.0)
    return [
        Job(
            graph=graph,
            options=RunOptions(
                seconds=seconds,
                terrain="obstacle",
                terrain_params=(("height", h), ("distance", DISTANCE_M), ("depth", DEPTH_M)),
            ),
            label=f"{h:g}",
        )
        for h in heights
    ]


def jobs(options: Options) -> list[Job]:
    return controller_jobs(make_jobs, options, ["decentralised"])


def crossing(outcome: Outcome) -> dict[str, Any]:
    height = dict(outcome.job.options.terrain_params)["height"]
    trace = outcome.trace
    x = trace.trunk[:, 0]
    far = DISTANCE_M + DEPTH_M
    beyond = np.flatnonzero(x >= far + BEYOND_M)
    feet = trace.feet
    over = (feet[:, :, 0] >= DISTANCE_M) & (feet[:, :, 0] <= far)
    radius = RobotConfig().leg.foot_radius
    lift = feet[:, :, 2] - radius - height
    half = RobotConfig().trunk.length / 2
    trunk_over = (x + half >= DISTANCE_M) & (x - half <= far)
    trunk_bottom = trace.trunk[:, 2] - RobotConfig().trunk.height / 2
    figures = walk_figures(outcome)
    figures.update(
        {
            "height_m": height,
            "success": (not figures["fell"]) and len(beyond) > 0,
            "seconds_to_cross": float(beyond[0] * trace.dt) if len(beyond) else None,
            "max_foot_lift_over_box_m": float(lift[over].max()) if over.any() else None,
            "min_trunk_clearance_m": (
                float((trunk_bottom[trunk_over] - height).min()) if trunk_over.any() else None
            ),
        }
    )
    return figures


def figures(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    return {outcome.job.label.split("/")[-1]: crossing(outcome) for outcome in outcomes}


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    return {
        "distance_m": DISTANCE_M,
        "depth_m": DEPTH_M,
        "beyond_m": BEYOND_M,
        "heights": figures(by_controller(outcomes)["decentralised"]),
    }


def table(result: dict[str, Any]) -> Table:
    rows = [
        [
            f"{float(h) * 100:g} cm",
            fmt(e["success"]),
            fmt(e["seconds_to_cross"], "{:.1f}"),
            fmt(e["max_foot_lift_over_box_m"], "{:.3f}"),
            fmt(e["min_trunk_clearance_m"], "{:.3f}"),
        ]
        for h, e in result["heights"].items()
    ]
    columns = ["box", "crossed", "time s", "max foot lift m", "min trunk clearance m"]
    return Table("obstacle: step-higher reflex over a box", columns, rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    fig, axes = plt.subplots(1, len(outcomes), figsize=(5 * len(outcomes), 3.6), squeeze=False)
    for ax, outcome in zip(axes[0], outcomes, strict=True):
        height = dict(outcome.job.options.terrain_params)["height"]
        for leg, name in enumerate(("L1", "L2", "L3")):
            feet = outcome.trace.feet[:, leg]
            ax.plot(feet[:, 0], feet[:, 2], lw=0.8, label=name)
        ax.fill_between([DISTANCE_M, DISTANCE_M + DEPTH_M], 0, height, color="gray", alpha=0.5)
        crossed = "crossed" if crossing(outcome)["success"] else "not crossed"
        ax.set_title(f"{outcome.job.label}: {height * 100:g} cm box, {crossed}", fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("foot centre z (m)")
        ax.legend(fontsize=7)
    return save(fig, out_dir, "obstacle.png")


EXPERIMENT = Experiment(
    "obstacle", "a box across the path: crossing and clearance", jobs, analyse, table, plot
)
