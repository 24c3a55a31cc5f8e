"""Experiments on several robot presets: the same experiments, one result directory per preset.

    sections = run_on_presets(["tripod", "compare"], options, ("default", "realistic"), out)

The first preset's results go to `out` itself, every further preset's to `out/PRESET/`, so that
a run on one preset writes where it always did. `default` is the robot as shipped (noise-free);
it runs as no preset at all, so its jobs are those of a plain run (and shared with it).
Identical jobs of two presets run once (rotation keeps its own actuator setting and takes only
a preset's sensors, so a preset without sensor settings, e.g. `strong`, does not change its runs).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from behgraph.experiments.base import Options
from behgraph.experiments.runs import Job, Outcome
from behgraph.experiments.session import ExperimentResult, run_experiment

NOISE_FREE = "default"  # the robot preset of the shipped robot (behgraph.robot.config.PRESETS)

# One experiment on one preset: (name, options, out_dir, cache) -> its result. The CLI passes
# one that shows a progress bar; the default runs it on all cores.
RunOne = Callable[[str, Options, Path | None, dict[Job, Outcome]], ExperimentResult]


@dataclass
class PresetSection:
    """The results of the experiments on one robot preset, and where they were written."""

    preset: str  # a name of behgraph.robot.config.PRESETS; "default": noise-free
    results: list[ExperimentResult]
    subdir: str  # relative to the report's directory ("" for the first preset)

    @property
    def label(self) -> str:
        return "noise-free (`default`)" if self.preset == NOISE_FREE else f"`{self.preset}`"


def preset_option(name: str) -> str | None:
    """The Options.robot_preset that runs on preset `name` (`default`: none)."""
    return None if name == NOISE_FREE else name


def subdir(index: int, preset: str) -> str:
    """Where the results of the index-th preset go, relative to the output directory."""
    return "" if index == 0 else preset


def run_on_presets(
    names: Sequence[str],
    options: Options,
    presets: Sequence[str],
    out_dir: Path | None,
    run: RunOne | None = None,
    workers: int | None = None,
) -> list[PresetSection]:
    """Every experiment of `names` on every preset of `presets`, in that order."""
    if run is None:

        def run(
            name: str, opts: Options, out: Path | None, cache: dict[Job, Outcome]
        ) -> ExperimentResult:
            return run_experiment(name, opts, out, workers, None, cache)

    cache: dict[Job, Outcome] = {}
    sections = []
    for index, preset in enumerate(dict.fromkeys(presets)):
        where = subdir(index, preset)
        out = None if out_dir is None else out_dir / where if where else out_dir
        on_preset = dataclasses.replace(options, robot_preset=preset_option(preset))
        results = [run(name, on_preset, out, cache) for name in names]
        sections.append(PresetSection(preset, results, where))
    return sections
