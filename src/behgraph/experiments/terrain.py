"""`terrain`: rough ground of several block heights, N seeds each.

A run succeeds when the robot did not fall (behgraph.runs.metrics.fell: trunk contact, tilt
beyond 45°, a broken state) and its trunk advanced at least `GOAL_M` along its heading. Per
height: success rate, mean speed, mean of the runs' largest stance slip, mean of their smallest
stability margin, and the mean speed as a share of the flat-ground speed (`speed_vs_flat`:
flat ground, the same seconds, is run as height 0). The paper: "the robot is able to reliably
walk on irregular terrain". Goal (issue 15): blocks up to 8 cm, ≥ 90 % without a fall, speed
≥ 60 % of flat.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from behgraph.experiments.base import (
    Experiment,
    Options,
    Table,
    by_controller,
    controller_jobs,
    fmt,
    mean,
    rate,
    split_label,
    walk_figures,
)
from behgraph.experiments.runs import Job, Outcome
from behgraph.runs.session import RunOptions

HEIGHTS_M = (0.02, 0.04, 0.06, 0.08)
QUICK_HEIGHTS_M = (0.04, 0.08)
FLAT = 0.0  # the reference: flat ground, one run (it has no seed to vary)
PAPER = "reliable walking on irregular terrain (no figure given)"


def settings(options: Options) -> tuple[tuple[float, ...], int, float, float]:
    """(heights, seeds, seconds, goal distance)."""
    if options.quick:
        return QUICK_HEIGHTS_M, min(options.seeds, 2), 12.0, 0.3
    return HEIGHTS_M, options.seeds, 30.0, 0.75


def make_jobs(options: Options, graph: str) -> list[Job]:
    heights, seeds, seconds, _ = settings(options)
    flat = Job(graph=graph, options=RunOptions(seconds=seconds), label=f"{FLAT:g}")
    return [flat] + [
        Job(
            graph=graph,
            options=RunOptions(
                seconds=seconds,
                terrain="rough",
                terrain_params=(("height_range", height),),
                seed=seed + options.first_seed,
            ),
            label=f"{height:g}",
        )
        for height in heights
        for seed in range(seeds)
    ]


def jobs(options: Options) -> list[Job]:
    return controller_jobs(make_jobs, options, ["decentralised"])


def figures(outcomes: Sequence[Outcome], goal: float) -> dict[str, Any]:
    per_height: dict[str, list[dict[str, Any]]] = {}
    for outcome in outcomes:
        run = walk_figures(outcome)
        run["success"] = not run["fell"] and run["distance_m"] >= goal
        per_height.setdefault(split_label(outcome.job.label)[1], []).append(run)
    flat = per_height.get(f"{FLAT:g}", [])
    flat_speed = mean([r["mean_speed_mps"] for r in flat])
    return {
        height: {
            "success_rate": rate([r["success"] for r in runs]),
            "no_fall_rate": rate([not r["fell"] for r in runs]),
            "mean_speed_mps": mean([r["mean_speed_mps"] for r in runs]),
            "speed_vs_flat": _ratio(mean([r["mean_speed_mps"] for r in runs]), flat_speed),
            "mean_tripod_fraction": mean([r["tripod_fraction"] for r in runs]),
            "mean_max_stance_slip_m": mean([r["max_stance_slip_m"] for r in runs]),
            "mean_min_stability_margin_m": mean([r["min_stability_margin_m"] for r in runs]),
            "falls": sum(bool(r["fell"]) for r in runs),
            "per_seed": runs,
        }
        for height, runs in per_height.items()
    }


def _ratio(value: float | None, reference: float | None) -> float | None:
    if value is None or reference is None or reference <= 0.0:
        return None
    return value / reference


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    _, seeds, seconds, goal = settings(options)
    return {
        "goal_m": goal,
        "seconds": seconds,
        "seeds": seeds,
        "paper": PAPER,
        "heights": figures(by_controller(outcomes)["decentralised"], goal),
    }


def table(result: dict[str, Any]) -> Table:
    rows = [
        [
            _name(h),
            fmt(e["success_rate"], "{:.0%}"),
            fmt(e["mean_speed_mps"], "{:.3f}"),
            fmt(e.get("speed_vs_flat"), "{:.0%}"),
            fmt(e.get("mean_tripod_fraction"), "{:.2f}"),
            fmt(
                None if e["mean_max_stance_slip_m"] is None else e["mean_max_stance_slip_m"] * 1000,
                "{:.1f}",
            ),
            fmt(e["mean_min_stability_margin_m"], "{:.3f}"),
        ]
        for h, e in result["heights"].items()
    ]
    title = f"terrain: rough blocks, {result['seeds']} seed(s), goal {result['goal_m']} m"
    columns = [
        "blocks",
        "success",
        "speed m/s",
        "of flat",
        "tripod",
        "max slip mm",
        "min margin m",
    ]
    return Table(title, columns, rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    fig, ax = plt.subplots(figsize=(6, 4))
    for outcome in outcomes:
        trunk = outcome.trace.trunk
        ax.plot(
            outcome.trace.time,
            trunk[:, 0] - trunk[0, 0],
            lw=0.8,
            color=_colour(split_label(outcome.job.label)[1]),
        )
    for height in result["heights"]:
        ax.plot([], [], color=_colour(height), label=_name(height))
    ax.axhline(result["goal_m"], color="k", ls="--", lw=1, label="goal")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance (m)")
    ax.legend(fontsize=8)
    ax.set_title("rough terrain: progress of every run")
    return save(fig, out_dir, "terrain.png")


def _name(height: str) -> str:
    return "flat" if float(height) == FLAT else f"{float(height) * 100:g} cm blocks"


def _colour(height: str) -> str:
    palette = {
        "0": "black",
        "0.02": "tab:green",
        "0.04": "tab:blue",
        "0.06": "tab:orange",
        "0.08": "tab:red",
    }
    return palette.get(height, "tab:gray")


EXPERIMENT = Experiment(
    "terrain", "rough blocks of several heights: success, speed, slip", jobs, analyse, table, plot
)
