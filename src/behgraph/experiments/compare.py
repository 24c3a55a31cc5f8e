"""`compare`: the decentralised controller against the centralised one, on the same ground.

The comparison the paper could not make yet. Both graphs (graphs/lauron.beh and
graphs/centralised.beh) drive the same plant with the same sensors through the same legs and
drive levels; every walking experiment (tripod, terrain, turn, obstacle, ramp) runs its jobs for
both, with the same terrains and seeds, and is measured by the same functions. The rotation
test needs a balance level, which the centralised controller does not have; its stand-in is the
`no_wait` variant of graphs/rotation.beh — the body motion executed as a precomputed trajectory
of every foot, without monitoring the legs, as a centrally planned controller does it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from behgraph.experiments import obstacle, ramp, rotation, terrain, tripod, turn
from behgraph.experiments.base import (
    Experiment,
    Options,
    Table,
    by_controller,
    controller_jobs,
    fmt,
    mean,
)
from behgraph.experiments.runs import Job, Outcome

CONTROLLERS = ("decentralised", "centralised")
WALKING = {
    "tripod": tripod,
    "terrain": terrain,
    "turn": turn,
    "obstacle": obstacle,
    "ramp": ramp,
}
ROTATION_STAND_INS = {"decentralised": "coordinated", "centralised": "no_wait"}


def _sections(options: Options) -> list[tuple[str, list[Job]]]:
    sections = [
        (name, controller_jobs(module.make_jobs, options, CONTROLLERS))
        for name, module in WALKING.items()
    ]
    wanted = set(ROTATION_STAND_INS.values())
    sections.append(("rotation", [j for j in rotation.jobs(options) if j.label in wanted]))
    return sections


def jobs(options: Options) -> list[Job]:
    return [job for _, section in _sections(options) for job in section]


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    result: dict[str, Any] = {"controllers": list(CONTROLLERS)}
    start = 0
    for name, section in _sections(options):
        part = outcomes[start : start + len(section)]
        start += len(section)
        result[name] = _analyse_section(name, part, options)
    return result


def _analyse_section(name: str, part: Sequence[Outcome], options: Options) -> dict[str, Any]:
    if name == "rotation":
        out = {}
        for controller, variant in ROTATION_STAND_INS.items():
            runs = [rotation.foot_slip(o) for o in part if o.job.label == variant]
            out[controller] = {
                "variant": variant,
                "max_foot_slip_m": max(r["max_foot_slip_m"] for r in runs),
            }
        return out
    groups = by_controller(part)
    if name == "terrain":
        goal = terrain.settings(options)[3]
        return {c: terrain.figures(groups[c], goal) for c in CONTROLLERS}
    return {c: WALKING[name].figures(groups[c]) for c in CONTROLLERS}


def rows(result: dict[str, Any]) -> list[list[str]]:
    out: list[list[str]] = []

    def add(experiment: str, figure: str, values: list[str]) -> None:
        out.append([experiment, figure, *values])

    tri = result["tripod"]
    add(
        "tripod",
        "median cycles to tripod",
        [fmt(tri[c]["cycles_to_tripod"]["median"], "{:.1f}") for c in CONTROLLERS],
    )
    add(
        "tripod", "tripod fraction", [fmt(tri[c]["tripod_fraction"], "{:.2f}") for c in CONTROLLERS]
    )
    flat_slip = [mean([r["max_stance_slip_m"] for r in tri[c]["per_seed"]]) for c in CONTROLLERS]
    add("tripod", "flat: max stance slip mm", [_mm(v) for v in flat_slip])
    for height in result["terrain"]["decentralised"]:
        cells = [result["terrain"][c].get(height, {}) for c in CONTROLLERS]
        label = "flat" if float(height) == 0.0 else f"{float(height) * 100:g} cm blocks"
        add("terrain", f"{label}: success", [fmt(e.get("success_rate"), "{:.0%}") for e in cells])
        add(
            "terrain",
            f"{label}: speed m/s",
            [fmt(e.get("mean_speed_mps"), "{:.3f}") for e in cells],
        )
        slip = [e.get("mean_max_stance_slip_m") for e in cells]
        add(
            "terrain",
            f"{label}: max slip mm",
            [fmt(None if s is None else s * 1000, "{:.1f}") for s in slip],
        )
        add(
            "terrain",
            f"{label}: min margin m",
            [fmt(e.get("mean_min_stability_margin_m"), "{:.3f}") for e in cells],
        )
    for k, entry in enumerate(result["turn"]["decentralised"]):
        cells = [result["turn"][c][k] for c in CONTROLLERS]
        add(
            "turn",
            f"radius (commanded {entry['commanded_radius_m']:.2f} m)",
            [fmt(e["fitted_radius_m"], "{:.2f}") for e in cells],
        )
    for height in result["obstacle"]["decentralised"]:
        cells = [result["obstacle"][c].get(height, {}) for c in CONTROLLERS]
        add(
            "obstacle",
            f"{float(height) * 100:g} cm box: crossed",
            [fmt(e.get("success")) for e in cells],
        )
    for angle in result["ramp"]["decentralised"]["shift"]:
        cells = [result["ramp"][c]["shift"].get(angle, {}) for c in CONTROLLERS]
        way = f"{'down' if float(angle) < 0 else 'up'} {abs(float(angle)):g}°"
        add("ramp", f"{way}: whole slope", [fmt(e.get("success")) for e in cells])
        add("ramp", f"{way}: speed m/s", [fmt(e.get("mean_speed_mps"), "{:.3f}") for e in cells])
        add(
            "ramp",
            f"{way}: min margin m",
            [fmt(e.get("min_margin_climbing_m"), "{:.3f}") for e in cells],
        )
    rot = result["rotation"]
    add(
        "rotation",
        "max foot slip mm",
        [fmt(rot[c]["max_foot_slip_m"] * 1000, "{:.1f}") for c in CONTROLLERS],
    )
    return out


def _mm(value: float | None) -> str:
    return fmt(None if value is None else value * 1000, "{:.1f}")


def table(result: dict[str, Any]) -> Table:
    return Table(
        "compare: decentralised (lauron.beh) vs centralised (centralised.beh)",
        ["experiment", "figure", *CONTROLLERS],
        rows(result),
    )


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    heights = list(result["terrain"]["decentralised"])
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for c, controller in enumerate(CONTROLLERS):
        entries = [result["terrain"][controller][h] for h in heights]
        x = [k + 0.38 * c for k in range(len(heights))]
        axes[0].bar(x, [e["success_rate"] or 0 for e in entries], width=0.38, label=controller)
        axes[1].bar(x, [e["mean_speed_mps"] or 0 for e in entries], width=0.38, label=controller)
    for ax, ylabel in zip(axes, ("success rate", "mean speed (m/s)"), strict=True):
        ax.set_xticks(
            [k + 0.19 for k in range(len(heights))], [f"{float(h) * 100:g} cm" for h in heights]
        )
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=8)
    axes[0].set_title("rough terrain: success")
    axes[1].set_title("rough terrain: speed")
    return save(fig, out_dir, "compare_terrain.png")


EXPERIMENT = Experiment(
    "compare", "decentralised vs centralised on every experiment", jobs, analyse, table, plot
)
