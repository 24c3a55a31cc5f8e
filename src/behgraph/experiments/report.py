"""The report of `beh experiment all`: every table and plot, the paper's figures beside ours.

    path = write_report(results, options, out_dir)      # out_dir/report.md

Markdown, so that it reads in a terminal, on GitHub and in any converter; plots are the PNG files
each experiment wrote beside it, tables are the ones the CLI prints.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from behgraph import atomic
from behgraph.experiments.base import Options, Table
from behgraph.experiments.session import ExperimentResult

PAPER_SAYS = {
    "rotation": "Body rotation about z from −15° to +15° with legs at their reference positions: "
    "foot slippage below 1 cm with leg coordination; 3 to 4 cm in FZI's implementation.",
    "tripod": '"A fast convergence towards a tripod gait is observed when the robot advances on '
    'flat ground" (no figure).',
    "terrain": '"The robot is able to reliably walk on irregular terrain. A free gait is '
    'generated" (no figure).',
    "turn": "The drive level steers by an instantaneous turning centre (no figure).",
    "obstacle": "The compliance level makes a leg that collides during a long horizontal move "
    "step higher; the adaptation level raises the body when an obstacle is detected below "
    "(no figure).",
    "ramp": "The adaptation level displaces the body forwards when the robot climbs a ramp "
    "(no figure); descending is not mentioned.",
    "compare": '"A full comparison between both implementations is not possible yet" — the '
    "paper compares only the rotation test.",
}


def markdown_table(table: Table) -> str:
    lines = [
        f"**{table.title}**",
        "",
        "| " + " | ".join(table.columns) + " |",
        "|" + "|".join("---" for _ in table.columns) + "|",
    ]
    lines += [
        "| " + " | ".join(cell.replace("|", "/") for cell in row) + " |" for row in table.rows
    ]
    return "\n".join(lines)


def acceptance(results: Sequence[ExperimentResult]) -> list[str]:
    """The issue's acceptance figures, checked against what was measured."""
    found = {r.name: r.figures for r in results}
    lines = []
    if "rotation" in found:
        rot = found["rotation"]
        coordinated = rot["coordinated"]["max_foot_slip_m"]
        uncoordinated = rot["uncoordinated"]["max_foot_slip_m"]
        reached = rot["coordinated"].get("completed")
        seeds = len(rot["coordinated"].get("per_seed", []))
        lines.append(
            _check(
                coordinated < 0.01 and uncoordinated >= 3 * coordinated,
                f"rotation: coordinated {coordinated * 1000:.1f} mm (< 10 mm), uncoordinated "
                f"{uncoordinated * 1000:.1f} mm (≥ 3×: {uncoordinated / coordinated:.1f}×); "
                f"the coordinated body reached +A in {int(reached or 0)}/{seeds} seeds",
            )
        )
    if "tripod" in found:
        tri = found["tripod"]
        cycles, fraction = tri["cycles_to_tripod"]["median"], tri["tripod_fraction"]
        ok = cycles is not None and cycles <= 5 and fraction is not None and fraction >= 0.9
        lines.append(
            _check(
                ok,
                f"tripod: median cycles {_num(cycles)} (≤ 5), tripod fraction "
                f"{_num(fraction)} (≥ 0.9), {len(tri['per_seed'])} seeds",
            )
        )
    if "terrain" in found and "0.04" in found["terrain"]["heights"]:
        entry = found["terrain"]["heights"]["0.04"]
        rate = entry["success_rate"]
        lines.append(
            _check(
                rate is not None and rate >= 0.9,
                f"terrain: success {rate:.0%} at 4 cm blocks (≥ 90 %), "
                f"{len(entry['per_seed'])} seeds",
            )
        )
    if "terrain" in found and "0.08" in found["terrain"]["heights"]:
        entry = found["terrain"]["heights"]["0.08"]
        no_fall, ratio = entry.get("no_fall_rate"), entry.get("speed_vs_flat")
        lines.append(
            _check(
                no_fall is not None and no_fall >= 0.9 and ratio is not None and ratio >= 0.6,
                f"terrain: 8 cm blocks, {_pct(no_fall)} without a fall (≥ 90 %), speed "
                f"{_pct(ratio)} of flat (≥ 60 %), {len(entry['per_seed'])} seeds",
            )
        )
    if "ramp" in found:
        angles = found["ramp"]["variants"].get("shift", {})
        for angle in ("20", "-20"):
            if angle in angles:
                entry = angles[angle]
                way = "up" if angle == "20" else "down"
                lines.append(
                    _check(
                        bool(entry["success"]),
                        f"ramp: 20° {way}, whole {entry['length_m']} m slope "
                        f"{'walked' if entry['success'] else 'not walked'}, "
                        f"{'a fall' if entry['fell'] else 'no fall'}",
                    )
                )
    if "obstacle" in found:
        heights = found["obstacle"]["heights"]
        tallest = max(heights, key=float)
        entry = heights[tallest]
        lines.append(
            _check(
                bool(entry["success"]),
                f"obstacle: {float(tallest) * 100:g} cm box (half the stance height in the "
                f"full run) {'crossed' if entry['success'] else 'not crossed'}",
            )
        )
    return lines


def _pct(value: float | None) -> str:
    return "–" if value is None else f"{value:.0%}"


def _check(ok: bool, text: str) -> str:
    return f"- {'✅' if ok else '❌'} {text}"


def _num(value: Any) -> str:
    return "–" if value is None else f"{value:.2f}"


def load_results(out_dir: Path) -> list[ExperimentResult]:
    """The results an earlier run wrote to `out_dir` (NAME.json and NAME*.png), in report order."""
    import json

    from behgraph.experiments.registry import NAMES, experiment

    results = []
    for name in NAMES:
        path = out_dir / f"{name}.json"
        if not path.is_file():
            continue
        figures = json.loads(path.read_text(encoding="utf-8"))
        plots = sorted(p.name for p in out_dir.glob(f"{name}*.png"))
        results.append(ExperimentResult(name, figures, experiment(name).table(figures), plots))
    return results


def write_report(results: Sequence[ExperimentResult], options: Options, out_dir: Path) -> Path:
    mode = "quick" if options.quick else "full"
    cap = " capped at 1–3 per setting by --quick" if options.quick else ""
    command = "beh experiment all" + (" --quick" if options.quick else "") + f" --out {out_dir}"
    if options.robot_preset is not None:
        command += f" --robot-preset {options.robot_preset}"
    parts = [
        "# behgraph experiments: the paper's results, and the comparison it could not make",
        "",
        f"Generated by `{command}` ({mode} run, --seeds {options.seeds}{cap}; rotation on "
        f"`{options.actuators}` actuators, ±{options.amplitude_deg:g}°). Every figure is also in "
        "`NAME.json` beside this file, with the parameters used. Definitions: docs/experiments.md.",
        "",
        "## Acceptance",
        "",
        *acceptance(results),
    ]
    for result in results:
        parts += ["", f"## {result.name}", "", f"*Paper:* {PAPER_SAYS.get(result.name, '–')}", ""]
        parts.append(markdown_table(result.table))
        for plot in result.plots:
            parts += ["", f"![{result.name}]({plot})"]
    path = out_dir / "report.md"
    atomic.write_text(path, "\n".join(parts) + "\n")
    return path
