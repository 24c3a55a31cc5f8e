"""`compare`: the decentralised controller against the centralised one, on the same ground.

The comparison the paper could not make yet. Both graphs (graphs/lauron.beh and
graphs/centralised.beh) drive the same plant with the same sensors through the same legs and
drive levels; every walking experiment (tripod, terrain, turn, obstacle, ramp) runs its jobs for
both, with the same terrains and seeds, and is measured by the same functions. The rotation
test needs a balance level, which the centralised controller does not have; its stand-in is the
`no_wait` variant of graphs/rotation.beh — the body motion executed as a precomputed trajectory
of every foot, without monitoring the legs, as a centrally planned controller does it.

Speed alone does not say which controller walks better: a controller that keeps its clock
whatever its feet do covers ground while dragging them, and falls. Per terrain, besides the mean
speed, compare reports the falls, the speed of the runs without a fall, the *useful speed* (the
mean over all runs of the run's speed, a run that fell counted as 0: the robot is down), the
mean and worst of the runs' largest stance slip and the tripod fraction; `speed_verdict` says,
per terrain, whether the decentralised controller's useful speed is at least the centralised
one's (issue 15's acceptance).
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
    result["speed_verdict"] = speed_verdict(result["terrain"])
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
        return {c: _with_speed(terrain.figures(groups[c], goal)) for c in CONTROLLERS}
    return {c: WALKING[name].figures(groups[c]) for c in CONTROLLERS}


def _with_speed(heights: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    return {
        height: {**entry, **speed_figures(entry["per_seed"])} for height, entry in heights.items()
    }


def speed_figures(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """What one terrain's runs (walk_figures of each) say about speed beyond the mean: the
    falls, the speed of the runs that did not fall, the useful speed (a fall counts as 0), the
    worst stance slip."""
    standing = [r for r in runs if not r["fell"]]
    slips = [r["max_stance_slip_m"] for r in runs if r["max_stance_slip_m"] is not None]
    return {
        "runs": len(runs),
        "falls": len(runs) - len(standing),
        "mean_distance_m": mean([r["distance_m"] for r in runs]),
        "speed_without_fall_mps": mean([r["mean_speed_mps"] for r in standing]),
        "useful_speed_mps": mean([0.0 if r["fell"] else r["mean_speed_mps"] for r in runs]),
        "worst_max_stance_slip_m": max(slips) if slips else None,
    }


def speed_verdict(terrains: dict[str, dict[str, dict[str, Any]]]) -> dict[str, dict[str, Any]]:
    """Per terrain: both controllers' useful speed, and whether the decentralised one is at
    least as fast (`terrains`: the compare result's "terrain" part)."""
    out: dict[str, dict[str, Any]] = {}
    for height, entry in terrains["decentralised"].items():
        mine = entry["useful_speed_mps"]
        theirs = terrains["centralised"].get(height, {}).get("useful_speed_mps")
        not_slower = None if mine is None or theirs is None else bool(mine >= theirs)
        out[height] = {
            "decentralised_mps": mine,
            "centralised_mps": theirs,
            "decentralised_not_slower": not_slower,
        }
    return out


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
        label = terrain_name(height)
        figures = (
            ("success", "success_rate", "{:.0%}"),
            ("distance m", "mean_distance_m", "{:.2f}"),
            ("speed m/s", "mean_speed_mps", "{:.3f}"),
            ("speed without a fall m/s", "speed_without_fall_mps", "{:.3f}"),
            ("useful speed m/s", "useful_speed_mps", "{:.3f}"),
            ("tripod fraction", "mean_tripod_fraction", "{:.2f}"),
            ("min margin m", "mean_min_stability_margin_m", "{:.3f}"),
        )
        add("terrain", f"{label}: falls", [_falls(e) for e in cells])
        for figure, key, spec in figures:
            add("terrain", f"{label}: {figure}", [fmt(e.get(key), spec) for e in cells])
        add(
            "terrain",
            f"{label}: max stance slip mm, mean / worst",
            [
                f"{_mm(e.get('mean_max_stance_slip_m'))} / {_mm(e.get('worst_max_stance_slip_m'))}"
                for e in cells
            ],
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
        add(
            "obstacle", f"{float(height) * 100:g} cm box: fell", [fmt(e.get("fell")) for e in cells]
        )
    for angle in result["ramp"]["decentralised"]["shift"]:
        cells = [result["ramp"][c]["shift"].get(angle, {}) for c in CONTROLLERS]
        way = f"{'down' if float(angle) < 0 else 'up'} {abs(float(angle)):g}°"
        add("ramp", f"{way}: whole slope", [fmt(e.get("success")) for e in cells])
        add("ramp", f"{way}: fell", [fmt(e.get("fell")) for e in cells])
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


def _falls(entry: dict[str, Any]) -> str:
    return "–" if "runs" not in entry else f"{entry['falls']}/{entry['runs']}"


def terrain_name(height: str) -> str:
    return "flat" if float(height) == 0.0 else f"{float(height) * 100:g} cm blocks"


def table(result: dict[str, Any]) -> Table:
    return Table(
        "compare: decentralised (lauron.beh) vs centralised (centralised.beh); useful speed: "
        "a run that fell counts 0",
        ["experiment", "figure", *CONTROLLERS],
        rows(result),
    )


TERRAIN_PANELS = (
    ("useful_speed_mps", "useful speed (m/s, a fall counts 0)", 1.0),
    ("falls", "falls (of the runs)", 1.0),
    ("worst_max_stance_slip_m", "worst stance slip (mm)", 1000.0),
    ("mean_tripod_fraction", "tripod fraction", 1.0),
)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from matplotlib.ticker import MaxNLocator

    from behgraph.experiments.plotting import plt, save

    heights = list(result["terrain"]["decentralised"])
    fig, axes = plt.subplots(1, len(TERRAIN_PANELS), figsize=(14, 3.8))
    for ax, (key, ylabel, scale) in zip(axes, TERRAIN_PANELS, strict=True):
        for c, controller in enumerate(CONTROLLERS):
            entries = [result["terrain"][controller].get(h, {}) for h in heights]
            values = [(e.get(key) or 0.0) * scale for e in entries]
            x = [k + 0.38 * c for k in range(len(heights))]
            ax.bar(x, values, width=0.38, label=controller)
        ax.set_xticks(
            [k + 0.19 for k in range(len(heights))],
            [terrain_name(h).replace(" blocks", "") for h in heights],
        )
        ax.set_title(ylabel, fontsize=10)
    runs = max(e.get("runs", 1) for c in CONTROLLERS for e in result["terrain"][c].values())
    axes[1].set_ylim(0, runs)
    axes[1].yaxis.set_major_locator(MaxNLocator(integer=True))
    axes[1].legend(fontsize=8, loc="upper left")
    fig.suptitle("rough terrain, decentralised vs centralised (same terrains and seeds)")
    return save(fig, out_dir, "compare_terrain.png")


EXPERIMENT = Experiment(
    "compare", "decentralised vs centralised on every experiment", jobs, analyse, table, plot
)
