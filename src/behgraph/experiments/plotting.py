"""Matplotlib, headless (Agg), for every experiment's plots, and how a plot is written."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from behgraph.runs.plots import save_figure

__all__ = ["plt", "save"]


def save(fig: Figure, out_dir: Path, name: str) -> list[str]:
    """Lay out `fig`, write it to out_dir/name, close it; the plot names an experiment returns."""
    save_figure(fig, out_dir / name)
    return [name]
