"""The report of a sweep: `report.md` with its summary table, and a plot per figure.

    write_report(rows, axes=("lower.walk.step[*].stride", "terrain"), out_dir=out, title=...)

The summary table has one line per setting of the varying axes: the number of runs, falls and
faults, and the mean ± standard deviation over seeds of the main figures. `plots/<figure>.png`
shows one figure against each varying axis: the mean over seeds with the spread (± one standard
deviation) as error bars, one line per setting of the other axes (pooled when there are more
than MAX_LINES). Faulted runs have no figures and count only in the table's fault column.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from behgraph import atomic
from behgraph.sweeps.execute import FAULT, FELL, KEY, REASON, RUN_COLUMNS, STATUS

MAIN_FIGURES = (
    "distance_m",
    "mean_speed_mps",
    "min_stability_margin_m",
    "max_stance_slip_m",
    "tripod_fraction",
)
MAX_LINES = 6
PLOTS_DIR = "plots"


def figure_columns(frame: Any, settings: set[str]) -> list[str]:
    """The numeric figure columns (not a setting, the key, status or reason)."""
    skip = settings | {KEY, STATUS, REASON, *RUN_COLUMNS}
    return [
        name
        for name in frame.columns
        if name not in skip and frame[name].dtype.kind in "fiu" and frame[name].notna().any()
    ]


def _numeric(values: list[str]) -> list[float] | None:
    try:
        return [float(v) for v in values]
    except ValueError:
        return None


def _mean_sd(series: Any) -> str:
    values = series.dropna()
    if values.empty:
        return "–"
    mean = float(values.mean())
    sd = float(values.std(ddof=1)) if len(values) > 1 else 0.0
    return f"{mean:.4g} ± {sd:.2g}"


def summary_table(frame: Any, axes: list[str], figures: list[str]) -> str:
    shown = [f for f in MAIN_FIGURES if f in figures]
    header = [*axes, "runs", "fell", "faults", *shown]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    groups = frame.groupby(axes, sort=False, dropna=False) if axes else [((), frame)]
    for values, group in groups:
        setting = values if isinstance(values, tuple) else (values,)
        cells = [str(v) for v in setting]
        cells += [str(len(group)), str(int((group[STATUS] == FELL).sum()))]
        cells.append(str(int((group[STATUS] == FAULT).sum())))
        cells += [_mean_sd(group[f]) for f in shown]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot_figure(frame: Any, figure: str, axes: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, panels = plt.subplots(1, len(axes), figsize=(4.2 * len(axes), 3.4), squeeze=False)
    for panel, axis in zip(panels[0], axes, strict=True):
        _plot_against(panel, frame, figure, axis, [a for a in axes if a != axis])
    fig.tight_layout()
    with atomic.atomic_path(path) as temporary:
        fig.savefig(temporary, dpi=90)
    plt.close(fig)


def _plot_against(panel: Any, frame: Any, figure: str, axis: str, others: list[str]) -> None:
    levels = list(dict.fromkeys(frame[axis].astype(str)))
    numbers = _numeric(levels)
    positions = numbers if numbers is not None else list(range(len(levels)))
    combos = frame.groupby(others, sort=False, dropna=False) if others else [("all", frame)]
    if others and frame.groupby(others).ngroups > MAX_LINES:
        combos = [("pooled", frame)]
    for label, group in combos:
        stats = group.groupby(group[axis].astype(str))[figure].agg(["mean", "std"])
        stats = stats.reindex(levels)
        name = label if isinstance(label, str) else ", ".join(map(str, _as_tuple(label)))
        panel.errorbar(
            positions,
            stats["mean"],
            yerr=stats["std"].fillna(0.0),
            marker="o",
            capsize=3,
            label=name,
        )
    if numbers is None:
        panel.set_xticks(positions, levels)
    panel.set_xlabel(axis)
    panel.set_ylabel(figure)
    if others:
        panel.legend(fontsize="small", title=", ".join(others), title_fontsize="small")


def _as_tuple(value: Any) -> tuple[Any, ...]:
    return value if isinstance(value, tuple) else (value,)


def plot_name(figure: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", figure) + ".png"


def write_report(
    rows: list[dict[str, Any]], axes: list[str], out_dir: Path, title: str
) -> list[str]:
    """report.md and its plots in `out_dir`; returns the plot files written."""
    import pandas as pd

    frame = pd.DataFrame(rows)
    varying = [a for a in axes if frame[a].astype(str).nunique() > 1]
    figures = figure_columns(frame, set(axes))
    plots: list[str] = []
    if varying:
        (out_dir / PLOTS_DIR).mkdir(exist_ok=True)
        ok = frame[frame[STATUS] != FAULT]
        for figure in figures if not ok.empty else []:
            name = f"{PLOTS_DIR}/{plot_name(figure)}"
            plot_figure(ok, figure, varying, out_dir / name)
            plots.append(name)
    atomic.write_text(out_dir / "report.md", _markdown(frame, varying, figures, plots, title))
    return plots


def _markdown(frame: Any, axes: list[str], figures: list[str], plots: list[str], title: str) -> str:
    seeds = frame["seed"].nunique()
    counts = frame[STATUS].value_counts().to_dict()
    status = ", ".join(f"{counts[s]} {s}" for s in sorted(counts))
    parts = [
        f"# {title}",
        "",
        f"{len(frame)} runs ({status}); axes: {', '.join(axes) or 'none'}; {seeds} seed(s) "
        "each. Figures: mean ± standard deviation over seeds. Every row: runs.parquet, runs.csv.",
        "",
        summary_table(frame, axes, figures),
    ]
    faults = frame[frame[STATUS] == FAULT]
    if not faults.empty:
        parts += ["", "## Faulted runs", ""]
        parts += [f"- {_setting(row, axes)}: {row[REASON]}" for _, row in faults.iterrows()]
    if plots:
        parts += ["", "## Figures against each axis", ""]
        parts += [f"![{Path(p).stem}]({p})" for p in plots]
    return "\n".join(parts) + "\n"


def _setting(row: Any, axes: list[str]) -> str:
    values = [f"{a}={row[a]}" for a in [*axes, "seed"]]
    return ", ".join(values)
