"""`ramp`: climbing and descending a slope — the adaptation level shifts and levels the body.

The slope starts at x = `START_M` and rises (or, descending, falls from a plateau) for
`LENGTH_M` (behgraph.sim.terrain.RampTerrain). Angles are signed: 20 is up, -20 down. A run
succeeds when the robot did not fall and its trunk got the whole length of the slope along it
(x ≥ `START_M` + `LENGTH_M`). The body
shift is where the trunk sits ahead of its feet: the trunk-frame x of the trunk's origin minus
the mean x of the feet, averaged over the climb (trunk between 0.2 m past the ramp's foot and
the top). Decentralised runs come in two variants: with the adaptation level's ramp shift
(the `posture` instance as shipped) and without it (`--set lower.adaptation.posture.ramp_shift=0`),
to show what it buys. The ramp itself has no seed: the seeds (`--first-seed`, `--seeds`) are the
sensor noise's, so on the noise-free robot every seed runs the same climb, and on the realistic
preset (`--robot-preset realistic`) each seed is another draw of the noise. Each angle's figures
are over its seeds (`success`: every seed walked the whole slope without a fall; `per_seed`:
each seed's); the `no_shift` variant runs the first seed only.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.compiler.overrides import Overrides
from behgraph.experiments.base import (
    DECENTRALISED,
    Experiment,
    Options,
    Table,
    by_controller,
    controller_jobs,
    fmt,
    split_label,
    walk_figures,
)
from behgraph.experiments.runs import Job, Outcome
from behgraph.runs import metrics
from behgraph.runs.session import RunOptions

ANGLES_DEG = (10.0, 15.0, 20.0, -10.0, -15.0, -20.0)  # signed: negative descends
QUICK_ANGLES_DEG = (10.0, -20.0)
START_M = 0.4
LENGTH_M = 1.5
QUICK_LENGTH_M = 0.5
NO_SHIFT = Overrides.of(sets={"lower.adaptation.posture.ramp_shift": 0.0})


def seeds(options: Options) -> list[int]:
    """The noise seeds of the `shift` runs (one when quick)."""
    return list(
        range(options.first_seed, options.first_seed + (1 if options.quick else options.seeds))
    )


def make_jobs(options: Options, graph: str) -> list[Job]:
    angles, seconds = (QUICK_ANGLES_DEG, 16.0) if options.quick else (ANGLES_DEG, 40.0)
    length = QUICK_LENGTH_M if options.quick else LENGTH_M
    variants: list[tuple[str, Overrides, list[int]]] = [("shift", Overrides(), seeds(options))]
    if graph == DECENTRALISED and not options.quick:
        variants.append(("no_shift", NO_SHIFT, seeds(options)[:1]))
    return [
        Job(
            graph=graph,
            options=RunOptions(
                seconds=seconds,
                terrain="ramp",
                terrain_params=(
                    ("angle_deg", abs(a)),
                    ("start", START_M),
                    ("length", length),
                    ("descending", float(a < 0.0)),
                ),
                seed=seed,
                overrides=overrides,
            ),
            label=f"{a:g}/{variant}",
        )
        for a in angles
        for variant, overrides, variant_seeds in variants
        for seed in variant_seeds
    ]


def jobs(options: Options) -> list[Job]:
    return controller_jobs(make_jobs, options, ["decentralised"])


def climb(outcome: Outcome) -> dict[str, Any]:
    trace = outcome.trace
    x = trace.trunk[:, 0]
    params = dict(outcome.job.options.terrain_params)
    length = params["length"]
    climbing = (x >= START_M + 0.2) & (x <= START_M + length)
    shift = -trace.feet_local[:, :, 0].mean(axis=1)
    margins = [
        metrics.stability_margin(trace.com[k, :2], trace.feet[k, trace.clearance[k] < 0.004, :2])
        for k in np.flatnonzero(climbing)[::5]
        if (trace.clearance[k] < 0.004).sum() >= 3
    ]
    figures = walk_figures(outcome)
    figures.update(
        {
            "seed": outcome.job.options.seed,
            "angle_deg": params["angle_deg"] * (-1.0 if params.get("descending") else 1.0),
            "length_m": length,
            "success": (not figures["fell"]) and bool((x >= START_M + length).any()),
            "body_shift_m": float(shift[climbing].mean()) if climbing.any() else None,
            "body_shift_flat_m": float(shift[: max(1, round(2.0 / trace.dt))].mean()),
            "body_shift_vs_flat_m": (
                float(shift[climbing].mean() - shift[: max(1, round(2.0 / trace.dt))].mean())
                if climbing.any()
                else None
            ),
            "min_margin_climbing_m": float(np.nanmin(margins)) if margins else None,
        }
    )
    return figures


def over_seeds(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """One angle's figures over its seeds: the first seed's, with every figure the table and
    the report show taken over all of them."""
    known = [r for r in runs if r["body_shift_m"] is not None]
    margins = [r["min_margin_climbing_m"] for r in runs if r["min_margin_climbing_m"] is not None]
    entry = dict(runs[0])
    entry.update(
        {
            "success": all(r["success"] for r in runs),
            "successes": sum(bool(r["success"]) for r in runs),
            "fell": any(r["fell"] for r in runs),
            "falls": sum(bool(r["fell"]) for r in runs),
            "mean_speed_mps": float(np.mean([r["mean_speed_mps"] for r in runs])),
            "body_shift_m": float(np.mean([r["body_shift_m"] for r in known])) if known else None,
            "body_shift_vs_flat_m": (
                float(np.mean([r["body_shift_vs_flat_m"] for r in known])) if known else None
            ),
            "min_margin_climbing_m": min(margins) if margins else None,
            "seeds": [r["seed"] for r in runs],
            "per_seed": list(runs),
        }
    )
    return entry


def figures(outcomes: Sequence[Outcome]) -> dict[str, Any]:
    runs: dict[str, dict[str, list[dict[str, Any]]]] = {}
    for outcome in outcomes:
        _, rest = split_label(outcome.job.label)
        angle, variant = rest.split("/")
        runs.setdefault(variant, {}).setdefault(angle, []).append(climb(outcome))
    return {
        variant: {angle: over_seeds(seeded) for angle, seeded in angles.items()}
        for variant, angles in runs.items()
    }


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    return {
        "start_m": START_M,
        "length_m": QUICK_LENGTH_M if options.quick else LENGTH_M,
        "variants": figures(by_controller(outcomes)["decentralised"]),
    }


def table(result: dict[str, Any]) -> Table:
    rows = [
        [
            f"{'down' if float(angle) < 0 else 'up'} {abs(float(angle)):g}°",
            variant,
            f"{e['successes']}/{len(e['per_seed'])}",
            fmt(e["body_shift_m"], "{:.3f}"),
            fmt(e["body_shift_vs_flat_m"], "{:+.3f}"),
            fmt(e["min_margin_climbing_m"], "{:.3f}"),
            fmt(e["mean_speed_mps"], "{:.3f}"),
        ]
        for variant, angles in result["variants"].items()
        for angle, e in angles.items()
    ]
    columns = [
        "ramp",
        "adaptation",
        "whole slope (seeds)",
        "body shift m",
        "vs flat m",
        "min margin m",
        "speed m/s",
    ]
    return Table(f"ramp: {result['length_m']} m of slope, up and down", columns, rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    fig, ax = plt.subplots(figsize=(7, 4))
    for outcome in outcomes:
        shift = -outcome.trace.feet_local[:, :, 0].mean(axis=1)
        window = max(1, round(1.0 / outcome.trace.dt))  # a one-second mean: one step cycle
        smooth = np.convolve(shift, np.ones(window) / window, mode="valid")
        x = outcome.trace.trunk[window - 1 :, 0]
        label = f"{outcome.job.label} (seed {outcome.job.options.seed})"
        ax.plot(x, smooth * 100, lw=1.0, label=label)
    ax.axvline(START_M, color="k", ls=":", lw=1)
    ax.set_xlabel("trunk x (m)")
    ax.set_ylabel("body ahead of the feet, 1 s mean (cm)")
    ax.set_title("body shift while climbing")
    ax.legend(fontsize=7)
    return save(fig, out_dir, "ramp.png")


EXPERIMENT = Experiment(
    "ramp", "climbing and descending a slope: success and body shift", jobs, analyse, table, plot
)
