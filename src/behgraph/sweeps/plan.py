"""The plan of a sweep: every run it makes, each a point of its axes and a seed.

    spec = SweepSpec(graph="graphs/lauron.beh", axes=(stride, terrain), seeds=3, seconds=5)
    points = plan(spec)          # 2 x 2 x 3 = 12 points, in a fixed order
    variants(points)             # each distinct (graph, overrides): compiled once, before runs

The axes combine as their full product, or, with `zip`, element by element (all of equal
length); the seeds are crossed with either, so every setting is run on every seed. Each point
is one call of the one run pipeline: its graph and its `RunOptions` (the axis overrides on top
of the sweep's base overrides; the terrain, robot, seed and seconds). The order is the axes'
order, the last axis fastest, seeds innermost (tests/test_sweep_axes.py).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

from behgraph.compiler.overrides import Overrides
from behgraph.runs.compile import CacheKey, cache_key
from behgraph.runs.session import RunOptions, graph_overrides_of
from behgraph.runs.sugar import combined
from behgraph.sweeps.axes import Axis, AxisError

SEED = "seed"
MAX_RUNS = 100_000  # a sweep larger than this is a typo (`--seeds 100000000` planned forever)


@dataclass(frozen=True)
class SweepSpec:
    graph: str
    axes: tuple[Axis, ...] = ()
    seeds: int = 1
    first_seed: int = 0
    seconds: float = 5.0
    zip: bool = False
    base: RunOptions = field(default_factory=RunOptions)  # everything no axis sets

    def __post_init__(self) -> None:
        if self.seeds < 1:
            raise AxisError(f"--seeds {self.seeds}: at least one seed")
        names = [axis.name for axis in self.axes]
        twice = sorted({name for name in names if names.count(name) > 1})
        if twice:
            raise AxisError(f"the axis {twice[0]} is given twice")
        if self.zip:
            lengths = {axis.name: len(axis.values) for axis in self.axes if axis.varies}
            if len(set(lengths.values())) > 1:
                shown = ", ".join(f"{name} ({n})" for name, n in lengths.items())
                raise AxisError(f"--zip needs axes of one length; got {shown}")
        if self.runs > MAX_RUNS:
            raise AxisError(
                f"{self.runs:,} runs ({self.seeds:,} seed(s) x {self.runs // self.seeds:,} "
                f"setting(s)): at most {MAX_RUNS:,} in one sweep; split it, or use fewer seeds"
            )

    @property
    def runs(self) -> int:
        """How many runs the sweep makes (its settings times its seeds)."""
        lengths = [len(axis.values) for axis in self.axes]
        settings = max(lengths, default=1) if self.zip else math.prod(lengths)
        return settings * self.seeds

    @property
    def columns(self) -> tuple[str, ...]:
        """The axis columns of the table, in axis order, then the seed."""
        return (*(axis.column for axis in self.axes), SEED)


@dataclass(frozen=True)
class Point:
    index: int
    graph: str
    values: tuple[tuple[str, str], ...]  # (axis column, value), in axis order, then the seed
    options: RunOptions

    @property
    def overrides(self) -> Overrides:
        """What the point's graph is compiled with (its overrides and sugar)."""
        return graph_overrides_of(self.options)

    @property
    def variant(self) -> CacheKey:
        return cache_key(self.graph, self.overrides)


def plan(spec: SweepSpec) -> list[Point]:
    """Every run of the sweep, in order."""
    settings = _settings(spec)
    seeds = range(spec.first_seed, spec.first_seed + spec.seeds)
    points: list[Point] = []
    for setting, seed in itertools.product(settings, seeds):
        values = (*setting, (SEED, str(seed)))
        options = _options(spec, dict(zip(spec.axes, (v for _, v in setting), strict=True)), seed)
        points.append(Point(len(points), spec.graph, values, options))
    return points


def _settings(spec: SweepSpec) -> list[tuple[tuple[str, str], ...]]:
    choices = [[(axis.column, value) for value in axis.values] for axis in spec.axes]
    if not spec.zip:
        return list(itertools.product(*choices))
    length = max((len(c) for c in choices), default=1)
    stretched = [c * length if len(c) == 1 else c for c in choices]  # a fixed axis: every run
    return list(zip(*stretched, strict=False)) if choices else [()]


def _options(spec: SweepSpec, chosen: dict[Axis, str], seed: int) -> RunOptions:
    defines = {a.name: v for a, v in chosen.items() if a.kind == "define"}
    sets = {a.name: v for a, v in chosen.items() if a.kind == "set"}
    options = spec.base
    axis_overrides = Overrides(defines=defines, sets=sets)
    changes: dict[str, object] = {
        "seed": seed,
        "seconds": spec.seconds,
        "overrides": combined(options.overrides, axis_overrides),
    }
    for axis, value in chosen.items():
        if axis.kind == "terrain":
            changes["terrain"] = value
        elif axis.kind == "robot":
            changes["robot"] = Path(value)
    return dataclasses.replace(options, **changes)  # type: ignore[arg-type]


def variants(points: list[Point]) -> dict[CacheKey, tuple[str, Overrides]]:
    """Each distinct (graph, overrides) of the points, in first-use order."""
    found: dict[CacheKey, tuple[str, Overrides]] = {}
    for point in points:
        found.setdefault(point.variant, (point.graph, point.overrides))
    return found
