"""Plots of a walking run (matplotlib, Agg: headless): the footfall diagram and the trunk path."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from behgraph.atomic import atomic_path
from behgraph.robot.config import LEG_NAMES
from behgraph.runs import metrics

DPI = 110


def save_figure(fig: Figure, path: Path) -> None:
    """Lay out `fig`, write it to `path` and close it (every plot of a run or experiment)."""
    fig.tight_layout()
    try:
        with atomic_path(path) as temporary:
            fig.savefig(temporary, dpi=DPI)
    finally:
        plt.close(fig)


def gait_diagram(trace: metrics.Trace, path: Path, title: str = "") -> None:
    """Six rows (L1 at the top), a bar for every stance; tripods coloured alike."""
    stances = metrics.leg_stances(trace)
    colours = {leg: "tab:blue" for leg in metrics.TRIPODS[0]}
    colours.update({leg: "tab:orange" for leg in metrics.TRIPODS[1]})
    fig, ax = plt.subplots(figsize=(10, 3.2))
    for row, leg in enumerate(range(metrics.LEGS)):
        bars = [(start * trace.dt, (end - start) * trace.dt) for start, end in stances[leg]]
        ax.broken_barh(bars, (row - 0.4, 0.8), color=colours[leg])
    ax.set_yticks(range(metrics.LEGS), LEG_NAMES)
    ax.invert_yaxis()
    ax.set_xlim(0, trace.count * trace.dt)
    ax.set_xlabel("time (s)")
    ax.set_title(title or "footfall diagram (bars: stance)")
    save_figure(fig, path)


def trajectory_plot(trace: metrics.Trace, path: Path, title: str = "") -> None:
    """The trunk's path from above, with every foot's touch-down points."""
    stances = metrics.leg_stances(trace)
    fig, ax = plt.subplots(figsize=(7, 5))
    for leg in range(metrics.LEGS):
        touch = [trace.feet[start, leg, :2] for start, _ in stances[leg]]
        if touch:
            xs, ys = zip(*touch, strict=True)
            ax.plot(xs, ys, ".", ms=4, label=LEG_NAMES[leg])
    ax.plot(trace.trunk[:, 0], trace.trunk[:, 1], "k-", lw=1.5, label="trunk")
    ax.plot(trace.trunk[0, 0], trace.trunk[0, 1], "go", label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or "trunk path and foot contacts (from above)")
    ax.legend(fontsize=7, loc="best")
    save_figure(fig, path)


def animation(result: Any, path: Path) -> Path:
    """A GIF of the run from its ground-truth snapshots (the simulator's headless renderer),
    headed by the graph, terrain and seed."""
    from behgraph.sim.render import pose_of, render_animation

    robot = result.sim.description
    poses = [pose_of(snapshot, robot.config) for snapshot in result.snapshots]
    summary = result.summary
    title = f"{summary.get('graph', '')} · {summary.get('terrain', '')} terrain · seed "
    title += str(summary.get("seed", ""))
    with atomic_path(path) as temporary:
        render_animation(poses, result.sim.geometry, temporary, robot=robot, title=title)
    return path
