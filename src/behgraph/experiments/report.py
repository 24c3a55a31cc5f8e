"""The report of `beh experiment all`: every table and plot, the paper's figures beside ours.

    path = write_report(sections, options, out_dir)     # out_dir/report.md
    path = write_report(load_sections(out_dir), options_of(...), out_dir)   # again, from JSON

One section per robot preset (behgraph.experiments.presets: the noise-free robot's results in
out_dir, a further preset's in out_dir/PRESET/); each experiment shows its table and plots on
every preset, one after the other, and the acceptance is checked per preset. Markdown, so that
it reads in a terminal, on GitHub and in any converter; plots are the PNG files each experiment
wrote beside its JSON, tables are the ones the CLI prints.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from behgraph import atomic
from behgraph.experiments.base import Options, Table
from behgraph.experiments.compare import terrain_name
from behgraph.experiments.presets import NOISE_FREE, PresetSection
from behgraph.experiments.rotation import coordination_pays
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


PRESET_NOTES = {
    "rotation": "rotation keeps its own actuator setting (`--actuators`) and takes only the "
    "preset's sensors (its noise).",
}


def acceptance(results: Sequence[ExperimentResult], preset: str = NOISE_FREE) -> list[str]:
    """The issue's acceptance figures, checked against what was measured on `preset`."""
    found = {r.name: r.figures for r in results}
    lines = []
    if "rotation" in found:
        rot = found["rotation"]
        coordinated = rot["coordinated"]["max_foot_slip_m"]
        uncoordinated = rot["uncoordinated"]["max_foot_slip_m"]
        reached = rot["coordinated"].get("completed")
        seeds = len(rot["coordinated"].get("per_seed", []))
        unc_reached = rot["uncoordinated"].get("completed")
        lines.append(
            _check(
                coordination_pays(rot),
                f"rotation: coordinated {coordinated * 1000:.1f} mm (< 10 mm), uncoordinated "
                f"{uncoordinated * 1000:.1f} mm (≥ 3×: {uncoordinated / coordinated:.1f}×, or "
                f"stuck: it reached +A in {int(unc_reached or 0)}/{seeds} seeds); "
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
                        f"{'a fall' if entry['fell'] else 'no fall'}"
                        f" ({entry.get('successes', int(entry['success']))}/"
                        f"{len(entry.get('per_seed', [entry]))} seeds)",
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
    if "compare" in found and "speed_verdict" in found["compare"]:
        lines.append(_speed_check(found["compare"]["speed_verdict"]))
    if preset == "realistic" and "terrain" in found:
        lines += _noise_checks(found["terrain"]["heights"])
    return lines


def _speed_check(verdict: dict[str, dict[str, Any]]) -> str:
    cells = [
        f"{terrain_name(h)} {_speed(v['decentralised_mps'])} vs {_speed(v['centralised_mps'])}"
        for h, v in verdict.items()
    ]
    slower = [terrain_name(h) for h, v in verdict.items() if not v["decentralised_not_slower"]]
    exceptions = f" — not on {', '.join(slower)}" if slower else ""
    return _check(
        not slower,
        "compare: decentralised useful speed (a run that fell counts 0) ≥ centralised on every "
        f"terrain, m/s: {'; '.join(cells)}{exceptions}",
    )


def _noise_checks(heights: dict[str, dict[str, Any]]) -> list[str]:
    lines = []
    if "0" in heights:
        (flat,) = heights["0"]["per_seed"]
        tripod, slip = flat["tripod_fraction"], flat["max_stance_slip_m"]
        lines.append(
            _check(
                tripod is not None and tripod >= 0.9 and slip is not None and slip < 0.02,
                f"noise: flat ground, tripod fraction {_num(tripod)} (≥ 0.9), max stance slip "
                f"{_mm(slip)} mm (< 20 mm)",
            )
        )
    if "0.04" in heights:
        entry = heights["0.04"]
        lines.append(
            _check(
                entry["falls"] == 0,
                f"noise: 4 cm blocks, {entry['falls']} falls in {len(entry['per_seed'])} seeds "
                "(none)",
            )
        )
    return lines


def _speed(value: float | None) -> str:
    return "–" if value is None else f"{value:.3f}"


def _mm(value: float | None) -> str:
    return "–" if value is None else f"{value * 1000:.1f}"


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
        try:
            figures = json.loads(path.read_text(encoding="utf-8"))
            table = experiment(name).table(figures)
        except (ValueError, KeyError, TypeError, AttributeError) as error:
            reason = f"missing {error}" if isinstance(error, KeyError) else str(error)
            raise ValueError(
                f"{path}: not a result of `beh experiment {name}` ({reason})"
            ) from None
        plots = sorted(p.name for p in out_dir.glob(f"{name}*.png"))
        results.append(ExperimentResult(name, figures, table, plots))
    return results


def load_sections(out_dir: Path) -> list[PresetSection]:
    """The results of an earlier run in `out_dir`: its own, then those of each preset's
    directory out_dir/PRESET/ (empty if there are none)."""
    from behgraph.robot.config import PRESETS

    sections = []
    own = load_results(out_dir)
    if own:
        sections.append(PresetSection(_preset_of(own), own, ""))
    for name in sorted(PRESETS):
        results = load_results(out_dir / name) if (out_dir / name).is_dir() else []
        if results:
            sections.append(PresetSection(name, results, name))
    return sections


def _preset_of(results: Sequence[ExperimentResult]) -> str:
    recorded = results[0].figures.get("options", {}).get("robot_preset")
    return NOISE_FREE if recorded is None else str(recorded)


def options_of(sections: Sequence[PresetSection], fallback: Options) -> Options:
    """The options the results were made with (as each NAME.json records them)."""
    for section in sections:
        for result in section.results:
            record = result.figures.get("options")
            if isinstance(record, dict):
                return Options(
                    seeds=int(record.get("seeds", fallback.seeds)),
                    first_seed=int(record.get("first_seed", 0)),
                    quick=bool(record.get("quick", False)),
                    amplitude_deg=float(record.get("amplitude_deg", fallback.amplitude_deg)),
                    actuators=str(record.get("actuators", fallback.actuators)),
                )
    return fallback


def command_line(sections: Sequence[PresetSection], options: Options, out_dir: Path) -> str:
    """The `beh experiment all` command that makes this report."""
    words = ["beh experiment all", f"--out {out_dir}", f"--seeds {options.seeds}"]
    if options.first_seed:
        words.append(f"--first-seed {options.first_seed}")
    if options.quick:
        words.append("--quick")
    if len(sections) > 1 or (sections and sections[0].preset != NOISE_FREE):
        words += [f"--robot-preset {section.preset}" for section in sections]
    return " ".join(words)


def write_report(sections: Sequence[PresetSection], options: Options, out_dir: Path) -> Path:
    mode = "quick" if options.quick else "full"
    cap = " capped at 1–3 per setting by --quick" if options.quick else ""
    several = len(sections) > 1
    parts = [
        "# behgraph experiments: the paper's results, and the comparison it could not make",
        "",
        f"Generated by `{command_line(sections, options, out_dir)}` ({mode} run, --seeds "
        f"{options.seeds}{cap}; rotation on `{options.actuators}` actuators, "
        f"±{options.amplitude_deg:g}°). Every figure is also in `NAME.json` beside this file, "
        "with the parameters used. Definitions: docs/experiments.md.",
    ]
    if several:
        where = ", ".join(f"{s.label}: `{s.subdir or '.'}/`" for s in sections)
        parts += ["", f"Robot presets, each experiment on each ({where}; docs/robot.md)."]
    parts += ["", "## Acceptance"]
    for section in sections:
        if several:
            parts += ["", f"### {section.label}"]
        parts += ["", *acceptance(section.results, section.preset)]
    for name in dict.fromkeys(r.name for s in sections for r in s.results):
        parts += ["", f"## {name}", "", f"*Paper:* {PAPER_SAYS.get(name, '–')}"]
        for section in sections:
            parts += _experiment_part(name, section, several)
    path = out_dir / "report.md"
    atomic.write_text(path, "\n".join(parts) + "\n")
    return path


def _experiment_part(name: str, section: PresetSection, several: bool) -> list[str]:
    found = [r for r in section.results if r.name == name]
    if not found:
        return []
    (result,) = found
    parts = [""]
    if several:
        parts += [f"### {name}: {section.label}", ""]
        if section.preset != NOISE_FREE and name in PRESET_NOTES:
            parts += [f"*Note:* {PRESET_NOTES[name]}", ""]
    parts.append(markdown_table(result.table))
    prefix = f"{section.subdir}/" if section.subdir else ""
    for plot in result.plots:
        parts += ["", f"![{name}]({prefix}{plot})"]
    return parts
