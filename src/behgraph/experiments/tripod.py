"""`tripod`: from random initial leg positions on flat ground, how fast does a tripod emerge?

N seeds; seed k places each foot at its reference position moved by a uniform random offset
(±`SPREAD_X` along x, ±`SPREAD_Y` along y). Every swing is classified as `beh run` does
(behgraph.runs.metrics.tripod_fraction: it overlaps the swings of both other legs of its
tripod and none of the other tripod's). The gait has converged at the first swing from which
`WINDOW` consecutive swings (in order of lift-off) are all clean tripod swings;
`cycles_to_tripod` is the number of step cycles before it (swings before it / 6; None if it
never converges) and `tripod_fraction` the share of clean swings from there on. The paper: "a
fast convergence towards a tripod gait is observed when the robot advances on flat ground".
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.experiments.base import (
    DECENTRALISED,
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
from behgraph.runs import metrics
from behgraph.runs.session import RunOptions
from behgraph.walking.robot_model import kinematics

SPREAD_X = 0.05  # m
SPREAD_Y = 0.02  # m
WINDOW = 12  # consecutive clean swings = two step cycles
PAPER = "fast convergence to a tripod gait on flat ground (no figure given)"


def random_feet(seed: int) -> tuple[tuple[float, float, float], ...]:
    rng = np.random.default_rng(1000 + seed)
    feet = kinematics().reference_feet().copy()
    feet[:, 0] += rng.uniform(-SPREAD_X, SPREAD_X, size=len(feet))
    feet[:, 1] += rng.uniform(-SPREAD_Y, SPREAD_Y, size=len(feet))
    return tuple((float(x), float(y), float(z)) for x, y, z in feet)


def make_jobs(options: Options, graph: str) -> list[Job]:
    seeds = min(options.seeds, 3) if options.quick else options.seeds
    seconds = 14.0 if options.quick else 25.0
    return [
        Job(
            graph=graph,
            options=RunOptions(seconds=seconds, seed=seed, initial_feet=random_feet(seed)),
            label="tripod",
        )
        for seed in range(options.first_seed, options.first_seed + seeds)
    ]


def jobs(options: Options) -> list[Job]:
    return controller_jobs(make_jobs, options, ["decentralised"])


def swing_classes(trace: metrics.Trace) -> list[tuple[int, bool]]:
    """Every swing as (lift-off sample, clean tripod swing?), in order of lift-off."""
    stances = metrics.leg_stances(trace)
    swings = [metrics.swing_intervals(stances[leg], trace.count) for leg in range(metrics.LEGS)]
    out = []
    for tripod, other in (metrics.TRIPODS, metrics.TRIPODS[::-1]):
        for leg in tripod:
            mates = [m for m in tripod if m != leg]
            for swing in swings[leg]:
                with_mates = all(any(_overlaps(swing, s) for s in swings[m]) for m in mates)
                alone = not any(_overlaps(swing, s) for o in other for s in swings[o])
                out.append((swing[0], with_mates and alone))
    return sorted(out)


def _overlaps(a: tuple[int, int], b: tuple[int, int]) -> bool:
    return a[0] < b[1] and b[0] < a[1]


def convergence(trace: metrics.Trace) -> dict[str, Any]:
    classes = swing_classes(trace)
    clean = [c for _, c in classes]
    for start in range(len(clean) - WINDOW + 1):
        if all(clean[start : start + WINDOW]):
            after = clean[start:]
            return {
                "cycles_to_tripod": start / metrics.LEGS,
                "seconds_to_tripod": classes[start][0] * trace.dt,
                "tripod_fraction": sum(after) / len(after),
                "swings": len(clean),
            }
    return {
        "cycles_to_tripod": None,
        "seconds_to_tripod": None,
        "tripod_fraction": None,
        "swings": len(clean),
    }


def figures(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    runs = [{**walk_figures(o), **convergence(o.trace)} for o in outcomes]
    cycles = [r["cycles_to_tripod"] for r in runs]
    fractions = [r["tripod_fraction"] for r in runs if r["tripod_fraction"] is not None]
    return {
        "cycles_to_tripod": {"per_seed": cycles, "median": median(cycles)},
        "tripod_fraction": float(np.mean(fractions)) if fractions else None,
        "converged": sum(c is not None for c in cycles),
        "per_seed": runs,
    }


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    result = {
        "spread_m": [SPREAD_X, SPREAD_Y],
        "window_swings": WINDOW,
        "paper": PAPER,
        "graph": Path(DECENTRALISED).name,
    }
    result.update(figures(by_controller(outcomes)["decentralised"]))
    return result


def table(result: dict[str, Any]) -> Table:
    per_seed = result["cycles_to_tripod"]["per_seed"]
    rows = [
        ["median cycles to tripod", fmt(result["cycles_to_tripod"]["median"], "{:.1f}")],
        ["per seed", " ".join(fmt(c, "{:.1f}") for c in per_seed)],
        ["converged", f"{result['converged']}/{len(per_seed)}"],
        ["tripod fraction after convergence", fmt(result["tripod_fraction"], "{:.2f}")],
    ]
    return Table("tripod: random initial legs, flat ground", ["figure", "value"], rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.runs import plots

    name = "tripod_gait.png"
    seed = outcomes[0].job.options.seed
    plots.gait_diagram(
        outcomes[0].trace, out_dir / name, f"tripod: footfalls from random legs (seed {seed})"
    )
    return [name]


EXPERIMENT = Experiment(
    "tripod", "random initial legs on flat ground: cycles to a tripod", jobs, analyse, table, plot
)
