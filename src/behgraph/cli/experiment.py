"""`beh experiment NAME`: reproduce the paper's results (and the comparison it could not make)."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

import click

from behgraph.cli.common import (
    EXIT_USAGE,
    Integer,
    Number,
    debugging,
    fail,
    failures_as_messages,
    message_of,
    override_options,
    prepare_output_dir,
    progress_options,
    report_compile_error,
    simulated_seconds_bar,
)
from behgraph.compiler.errors import CompileError
from behgraph.compiler.overrides import Overrides
from behgraph.robot.config import PRESETS

NAMES = ("rotation", "tripod", "terrain", "turn", "obstacle", "ramp", "compare", "all", "report")

EXAMPLE = """
\b
Examples:
  beh experiment rotation --out results/exp --seeds 3
  beh experiment tripod --seeds 10 --jobs 2
  beh experiment all --quick --out results/quick      (a few minutes)
  beh experiment all --out results/full               (the full report, results/full/report.md)
  beh experiment report --out results/full            (report.md again from the JSON files)
  beh experiment turn --quick -D STRIDE=0.12          (every run's graph with STRIDE = 0.12)
  beh experiment terrain --quick --robot-preset realistic   (with realistic sensor noise)
  beh experiment all --out docs/report --robot-preset default --robot-preset realistic --jobs 2
                                                      (the shipped report: noise-free and noisy)
"""


@click.command(epilog=EXAMPLE)
@click.argument("name", type=click.Choice(NAMES), metavar="NAME")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    help="write NAME.json and plots here (for `all`: also report.md)",
)
@click.option("--seeds", type=Integer(min=1), default=10, show_default=True)
@click.option(
    "--first-seed",
    type=Integer(min=0),
    default=0,
    show_default=True,
    help="terrain: the first terrain seed (new seeds for a measurement)",
)
@click.option(
    "--jobs", "workers", type=Integer(min=1), help="parallel runs (default: all cores)"
)
@click.option("--quick", is_flag=True, help="fewer seeds and shorter runs (minutes)")
@click.option(
    "--amplitude",
    "amplitude_deg",
    type=Number(0.5, 30.0),
    default=15.0,
    show_default=True,
    help="rotation: body yaw amplitude (deg)",
)
@click.option(
    "--actuators",
    type=click.Choice(list(PRESETS)),
    default="uneven",
    show_default=True,
    help="rotation: actuator setting (a robot preset, docs/robot.md)",
)
@click.option(
    "--robot-preset",
    "robot_presets",
    type=click.Choice(list(PRESETS)),
    multiple=True,
    help="every run (rotation: its sensors only, it keeps --actuators) on this robot preset, "
    "e.g. realistic: the sensor noise of real parts (docs/robot.md); repeat it to run on each "
    "(the first preset's results in --out, each further one's in --out/PRESET/, one report)",
)
@click.option("--debug", is_flag=True, help="show the traceback of an unexpected error")
@override_options
@progress_options
def experiment_command(
    name: str,
    out_dir: Path | None,
    seeds: int,
    first_seed: int,
    workers: int | None,
    quick: bool,
    amplitude_deg: float,
    actuators: str,
    robot_presets: tuple[str, ...],
    debug: bool,
    overrides: Overrides,
    progress_mode: str,
    progress_every: float,
) -> None:
    """Run experiment NAME (or all of them), print its table, write NAME.json and plots.

    NAME is one of: rotation, tripod, terrain, turn, obstacle, ramp, compare, all, report.

    `report` runs nothing: it rebuilds DIR/report.md from the NAME.json files in DIR.

    -D, --set and --rate are compiled into every run's graph; where an experiment varies the
    same constant or parameter itself (rotation: COORDINATED), its own value wins.
    """
    from rich.console import Console

    from behgraph.experiments.base import Options
    from behgraph.experiments.presets import NOISE_FREE, run_on_presets
    from behgraph.experiments.registry import NAMES as EXPERIMENTS
    from behgraph.experiments.report import write_report

    console = Console(stderr=True)
    options = Options(
        seeds=seeds,
        first_seed=first_seed,
        quick=quick,
        amplitude_deg=amplitude_deg,
        actuators=actuators,
        overrides=overrides,
    )
    if name == "report":
        _rebuild_report(out_dir, options, console)
        return
    names = list(EXPERIMENTS) if name == "all" else [name]
    if name == "all" and out_dir is None:
        out_dir = Path("results") / ("experiments-quick" if quick else "experiments")
    if out_dir is not None:
        prepare_output_dir(out_dir)  # before the first run: a bad --out loses no work
    started = time.monotonic()

    def run(each: str, opts: Any, out: Path | None, cache: dict) -> Any:
        try:
            progress = (progress_mode, progress_every)
            result = _run_with_progress(each, opts, out, workers, console, cache, progress)
        except CompileError as error:  # every graph variant compiles before any run
            report_compile_error(error, library_hint="; nothing was run")
        _print_table(result.table)
        return result

    with failures_as_messages(f"experiment {name}", debugging(debug)):
        sections = run_on_presets(names, options, robot_presets or (NOISE_FREE,), out_dir, run)
    minutes = (time.monotonic() - started) / 60.0
    if name == "all" and out_dir is not None:
        path = write_report(sections, options, out_dir)
        console.print(f"wrote {path} ({minutes:.1f} min)")
    elif out_dir is not None:
        for section in sections:
            where = out_dir / section.subdir if section.subdir else out_dir
            console.print(f"wrote {where}/{name}.json")


def _rebuild_report(out_dir: Path | None, options: Any, console: Any) -> None:
    from behgraph.experiments.report import load_sections, options_of, write_report

    if out_dir is None or not out_dir.is_dir():
        console.print("[red]error:[/] `beh experiment report` needs --out DIR of an earlier run")
        sys.exit(2)
    try:
        sections = load_sections(out_dir)
    except (ValueError, OSError) as error:  # a NAME.json that is not an experiment's result
        fail(f"error: {message_of(error)}", EXIT_USAGE)
    if not sections:
        console.print(f"[red]error:[/] {out_dir}: no experiment results (NAME.json) found")
        sys.exit(2)
    for section in sections:
        for result in section.results:
            _print_table(result.table)
    console.print(f"wrote {write_report(sections, options_of(sections, options), out_dir)}")


def _run_with_progress(
    name: str,
    options: Any,
    out_dir: Path | None,
    workers: int | None,
    console: Any,
    cache: dict,
    progress: tuple[str, float],
) -> Any:
    """The experiment's runs, with progress in simulated seconds over all of them."""
    from behgraph.experiments.session import run_experiment

    mode, every = progress
    with simulated_seconds_bar(
        console, f"experiment {name}", 1.0, decimals=0, mode=mode, every=every
    ) as report:
        return run_experiment(name, options, out_dir, workers, report, cache)


def _print_table(spec: Any) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(title=spec.title)
    for column in spec.columns:
        table.add_column(column)
    for row in spec.rows:
        table.add_row(*row)
    Console().print(table)
