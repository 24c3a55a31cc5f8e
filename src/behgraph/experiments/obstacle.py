"""`obstacle`: one box across the path — the compliance level's step-higher reflex.

The box is `DEPTH_M` deep; its near face is at x = `box_distance(seed)`: `DISTANCE_M` for seed
0, and for every other seed a distance drawn from it in `DISTANCE_RANGE_M` (where the box meets
the gait decides which legs reach it first: a 10 cm box crossed from one start distance may tip
the robot over from another). A run succeeds when the robot did not fall and its trunk got
`BEYOND_M` past the box's far face (every foot has crossed it); a height succeeds when every
seed's run does. Clearance figures: the highest foot lift above the box top of any foot over it
(how high the reflex raised the feet), and the smallest trunk clearance above the box top while
the trunk was over it.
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
    median,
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
DISTANCE_RANGE_M = (0.28, 0.5)
DEPTH_M = 0.2
BEYOND_M = 0.3


def box_distance(seed: int) -> float:
    """The near face's x for this seed: `DISTANCE_M` for seed 0, else drawn from the seed."""
    if seed == 0:
        return DISTANCE_M
    low, high = DISTANCE_RANGE_M
    return round(float(np.random.default_rng(seed).uniform(low, high)), 3)


def make_jobs(options: Options, graph: str) -> list[Job]:
    heights, seconds = (QUICK_HEIGHTS_M, 20.0) if options.quick else (HEIGHTS_M, 30.0)
    seeds = range(options.first_seed, options.first_seed + options.seeds)
    return [
        Job(
            graph=graph,
            options=RunOptions(
                seconds=seconds,
                terrain="obstacle",
                terrain_params=(
                    ("height", h),
                    ("distance", box_distance(seed)),
                    ("depth", DEPTH_M),
                ),
                seed=seed,
            ),
            label=f"{h:g}",
        )
        for h in heights
        for seed in seeds
    ]


def jobs(options: Options) -> list[Job]:
    return controller_jobs(make_jobs, options, ["decentralised"])


def crossing(outcome: Outcome) -> dict[str, Any]:
    """One run's figures."""
    box = dict(outcome.job.options.terrain_params)
    height, near = box["height"], box["distance"]
    trace = outcome.trace
    x = trace.trunk[:, 0]
    far = near + box["depth"]
    beyond = np.flatnonzero(x >= far + BEYOND_M)
    feet = trace.feet
    over = (feet[:, :, 0] >= near) & (feet[:, :, 0] <= far)
    radius = RobotConfig().leg.foot_radius
    lift = feet[:, :, 2] - radius - height
    half = RobotConfig().trunk.length / 2
    trunk_over = (x + half >= near) & (x - half <= far)
    trunk_bottom = trace.trunk[:, 2] - RobotConfig().trunk.height / 2
    figures = walk_figures(outcome)
    figures.update(
        {
            "height_m": height,
            "box_distance_m": near,
            "success": (not figures["fell"]) and len(beyond) > 0,
            "seconds_to_cross": float(beyond[0] * trace.dt) if len(beyond) else None,
            "max_foot_lift_over_box_m": float(lift[over].max()) if over.any() else None,
            "min_trunk_clearance_m": (
                float((trunk_bottom[trunk_over] - height).min()) if trunk_over.any() else None
            ),
        }
    )
    return figures


def height_figures(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One height over its seeds: crossed by all of them (`success`), how many crossed and
    fell, the median time to cross (a run that did not cross counts as never), the extremes
    of the clearance figures, and every seed's figures."""
    lifts = [r["max_foot_lift_over_box_m"] for r in runs if r["max_foot_lift_over_box_m"]]
    clearances = [r["min_trunk_clearance_m"] for r in runs if r["min_trunk_clearance_m"]]
    return {
        "height_m": runs[0]["height_m"],
        "success": all(r["success"] for r in runs),
        "runs": len(runs),
        "crossed": sum(bool(r["success"]) for r in runs),
        "falls": sum(bool(r["fell"]) for r in runs),
        "seconds_to_cross": median([r["seconds_to_cross"] for r in runs]),
        "max_foot_lift_over_box_m": max(lifts) if lifts else None,
        "min_trunk_clearance_m": min(clearances) if clearances else None,
        "per_seed": list(runs),
    }


def figures(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    runs: dict[str, list[dict[str, Any]]] = {}
    for outcome in outcomes:
        runs.setdefault(outcome.job.label.split("/")[-1], []).append(crossing(outcome))
    return {height: height_figures(seeds) for height, seeds in runs.items()}


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    return {
        "distance_m": DISTANCE_M,
        "distance_range_m": list(DISTANCE_RANGE_M),
        "depth_m": DEPTH_M,
        "beyond_m": BEYOND_M,
        "heights": figures(by_controller(outcomes)["decentralised"]),
    }


def table(result: dict[str, Any]) -> Table:
    rows = [
        [
            f"{float(h) * 100:g} cm",
            f"{e['crossed']}/{e['runs']}",
            str(e["falls"]),
            fmt(e["seconds_to_cross"], "{:.1f}"),
            fmt(e["max_foot_lift_over_box_m"], "{:.3f}"),
            fmt(e["min_trunk_clearance_m"], "{:.3f}"),
        ]
        for h, e in result["heights"].items()
    ]
    columns = [
        "box",
        "crossed",
        "falls",
        "median time s",
        "max foot lift m",
        "min trunk clearance m",
    ]
    return Table("obstacle: step-higher reflex over a box", columns, rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    firsts: dict[str, Outcome] = {}  # one run (the first seed) a height
    for outcome in outcomes:
        firsts.setdefault(outcome.job.label, outcome)
    fig, axes = plt.subplots(1, len(firsts), figsize=(5 * len(firsts), 3.6), squeeze=False)
    for ax, outcome in zip(axes[0], firsts.values(), strict=True):
        box = dict(outcome.job.options.terrain_params)
        height, near = box["height"], box["distance"]
        for leg, name in enumerate(("L1", "L2", "L3")):
            feet = outcome.trace.feet[:, leg]
            ax.plot(feet[:, 0], feet[:, 2], lw=0.8, label=name)
        ax.fill_between([near, near + box["depth"]], 0, height, color="gray", alpha=0.5)
        crossed = "crossed" if crossing(outcome)["success"] else "not crossed"
        title = (
            f"{height * 100:g} cm box at {near:g} m (seed {outcome.job.options.seed}), {crossed}"
        )
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("foot centre z (m)")
        ax.legend(fontsize=7)
    return save(fig, out_dir, "obstacle.png")


EXPERIMENT = Experiment(
    "obstacle", "a box across the path: crossing and clearance", jobs, analyse, table, plot
)
