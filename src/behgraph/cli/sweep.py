"""`beh sweep GRAPH`: many runs over axes of overrides, terrains, robots, seeds (docs/sweeps.md)."""

from __future__ import annotations

import json
import signal
import sys
import tomllib
from pathlib import Path
from types import FrameType
from typing import Any

import click

from behgraph.cli.common import (
    EXIT_ERRORS,
    EXIT_USAGE,
    GivenPath,
    Integer,
    Number,
    compile_or_exit,
    fail,
    file_access_options,
    message_of,
    prepare_output_dir,
    simulated_seconds_bar,
)

EXAMPLE = """
\b
Examples:
  beh sweep graphs/lauron.beh -D STRIDE=0.10,0.14 \\
      --terrain flat,rough --seeds 3 --seconds 10 --out results/stride
  beh sweep graphs/lauron.beh -D WAIT_THRESHOLD=0.002:0.010:5 --terrain rough --out s
  beh sweep --file study.toml --backend ray --address auto
\b
An axis with several values varies; with one value it is a setting of every run. Axes
combine as their full product (or element by element with --zip); every setting runs on
every seed. A rerun of the same sweep into the same --out runs only what is not done yet.
\b
Exit status: 0 the sweep finished (falls and faults are rows of the table), 1 GRAPH has
errors with these overrides or every run faulted, 2 a usage error, 130 interrupted by Ctrl-C or
SIGTERM (rerun to resume).
"""
TERRAINS = ("flat", "rough", "ramp", "obstacle")


@click.command("sweep", epilog=EXAMPLE)
@click.argument("graph", required=False, type=GivenPath(dir_okay=False))
@click.option(
    "-D",
    "--define",
    "defines",
    multiple=True,
    metavar="NAME=VALUES",
    help="A constant axis: a list a,b,c or a range start:stop:count. Repeatable.",
)
@click.option(
    "--set",
    "sets",
    multiple=True,
    metavar="PATH.PARAM=VALUES",
    help="A parameter axis, e.g. 'drive.drive.stride=0.10,0.12' or "
    "'lower.walk.step[*].lift=0.03,0.05'. Repeatable.",
)
@click.option("--terrain", "terrains", default=None, metavar="A,B", help="terrains (default flat)")
@click.option("--robot", "robots", default=None, metavar="A,B", help="robot files (TOML, URDF)")
@click.option("--seeds", type=Integer(min=1), default=None, help="seeds 0..N-1 (default 1)")
@click.option("--seconds", type=Number(), default=None, help="simulated seconds per run (5)")
@click.option("--zip", "zipped", is_flag=True, default=None, help="axes element by element")
@click.option(
    "--file",
    "sweep_file",
    type=click.Path(exists=True, dir_okay=False),
    help="a TOML sweep file (the same axes; options given here win)",
)
@click.option("--out", "out_dir", type=click.Path(file_okay=False), help="output directory")
@click.option(
    "--jobs", type=Integer(min=1), default=None, help="local processes (default: all cores)"
)
@click.option("--backend", type=click.Choice(["local", "ray"]), default="local")
@click.option("--address", default=None, help="Ray cluster address (ray start --head; 'auto')")
@click.option("--keep-runs", is_flag=True, help="keep each run's summary and recording")
@file_access_options
def sweep_command(graph: str | None, sweep_file: str | None, **given: Any) -> None:
    """Run GRAPH over every point of its axes and tabulate every figure of every run."""
    from behgraph.sweeps.axes import AxisError

    try:
        settings = _settings(sweep_file, given)
        graph = graph or settings.pop("graph", None)
        if graph is None:
            raise AxisError("no GRAPH: give it as an argument or as `graph` in --file")
        spec = _spec(str(graph), settings)
    except AxisError as error:
        fail(f"error: {error}", EXIT_USAGE)
    if settings.get("address") is not None and settings.get("backend") != "ray":
        fail("error: --address is a Ray cluster's address: give it with --backend ray", EXIT_USAGE)
    if settings.get("out_dir") is None:
        fail("error: --out DIR is required (where the table, report and runs go)", EXIT_USAGE)
    out_dir = Path(settings["out_dir"])
    prepare_output_dir(out_dir)
    _run(spec, out_dir, settings)


FILE_KEYS = {"graph", "define", "set", "terrain", "robot", "seeds", "seconds", "zip", "out"}


def _check_robot(path: str) -> None:
    """A robot file of the axis exists (what is in it is each run's: a bad one is a faulted
    row, as any run's fault is)."""
    from behgraph.sweeps.axes import AxisError

    if not Path(path).is_file():
        what = "not a file (a directory)" if Path(path).is_dir() else "no such file"
        raise AxisError(f"--robot {path}: {what}")


def _settings(sweep_file: str | None, given: dict[str, Any]) -> dict[str, Any]:
    """The options, on top of the sweep file's (an option given on the command line wins)."""
    from behgraph.sweeps.axes import AxisError

    settings: dict[str, Any] = {}
    if sweep_file is not None:
        try:
            table = tomllib.loads(Path(sweep_file).read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError, OSError) as error:
            raise AxisError(f"{sweep_file}: {message_of(error)}") from None
        unknown = sorted(set(table) - FILE_KEYS)
        if unknown:
            known = ", ".join(sorted(FILE_KEYS))
            raise AxisError(f"{sweep_file}: unknown key {unknown[0]!r} (known: {known})")
        settings = _from_file(table, sweep_file)
    for name, value in given.items():
        if value not in (None, ()) or name not in settings:
            settings[name] = value
    return settings


def _from_file(table: dict[str, Any], where: str) -> dict[str, Any]:
    from behgraph.sweeps.axes import AxisError

    def entries(key: str) -> tuple[str, ...]:
        section = table.get(key, {})
        if not isinstance(section, dict):
            raise AxisError(f"{where}: [{key}] must be a table of NAME = values")
        return tuple(f"{name}={_values_text(value)}" for name, value in section.items())

    _check_types(table, where)
    settings: dict[str, Any] = {"defines": entries("define"), "sets": entries("set")}
    for key, name in (("terrain", "terrains"), ("robot", "robots")):
        if key in table:
            settings[name] = _values_text(table[key])
    for key, name in (("seeds", "seeds"), ("seconds", "seconds"), ("zip", "zipped")):
        if key in table:
            settings[name] = table[key]
    if "graph" in table:
        settings["graph"] = str(table["graph"])
    if "out" in table:
        settings["out_dir"] = str(table["out"])
    return settings


def _check_types(table: dict[str, Any], where: str) -> None:
    """Each key of the sweep file holds what its option takes (`seeds = "3"` was a traceback,
    `seeds = 2.7` two seeds, `zip = "no"` a zip)."""
    from behgraph.sweeps.axes import AxisError

    def is_whole(value: Any) -> bool:
        return isinstance(value, int) and not isinstance(value, bool)

    def is_number(value: Any) -> bool:
        return isinstance(value, (int, float)) and not isinstance(value, bool)

    def is_names(value: Any) -> bool:
        return isinstance(value, str) or (
            isinstance(value, list) and bool(value) and all(isinstance(v, str) for v in value)
        )

    expected = {
        "graph": (lambda v: isinstance(v, str), 'a path string, e.g. graph = "graphs/lauron.beh"'),
        "out": (lambda v: isinstance(v, str), 'a directory string, e.g. out = "results/study"'),
        "seeds": (is_whole, "a whole number of seeds, e.g. seeds = 3"),
        "seconds": (is_number, "a number of simulated seconds, e.g. seconds = 5"),
        "zip": (lambda v: isinstance(v, bool), "true or false"),
        "terrain": (is_names, 'a name or a list of names, e.g. terrain = ["flat", "rough"]'),
        "robot": (is_names, 'a file or a list of files, e.g. robot = ["robots/realistic.toml"]'),
    }
    for key, (fits, what) in expected.items():
        if key in table and not fits(table[key]):
            raise AxisError(f"{where}: `{key}` must be {what}; got {json.dumps(table[key])}")


def _values_text(value: Any) -> str:
    """A TOML value as axis text: a list -> a,b,c; a string as it is (a list or a range)."""
    if isinstance(value, list):
        return ",".join(_values_text(v) for v in value)
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _spec(graph: str, settings: dict[str, Any]) -> Any:
    from behgraph.runs import MAX_SECONDS
    from behgraph.sweeps.axes import Axis, AxisError
    from behgraph.sweeps.plan import SweepSpec

    axes = [Axis.parse("define", text) for text in settings.get("defines", ())]
    axes += [Axis.parse("set", text) for text in settings.get("sets", ())]
    # a value given is the value meant: '' is no terrain, 0 no seconds (not the defaults)
    if settings.get("terrains") is not None:
        terrain = Axis.of_list("terrain", "terrain", settings["terrains"])
        bad = [t for t in terrain.values if t not in TERRAINS]
        if bad:
            raise AxisError(f"--terrain {bad[0]!r}: not a terrain; choose {', '.join(TERRAINS)}")
        axes.append(terrain)
    if settings.get("robots") is not None:
        robot = Axis.of_list("robot", "robot", settings["robots"])
        for path in robot.values:
            _check_robot(str(path))
        axes.append(robot)
    seeds = 1 if settings.get("seeds") is None else int(settings["seeds"])
    if seeds < 1:
        raise AxisError(f"seeds = {seeds}: at least 1 seed")
    given_seconds = settings.get("seconds")
    seconds = 5.0 if given_seconds is None else float(given_seconds)
    if not 0 < seconds <= MAX_SECONDS:
        raise AxisError(f"--seconds {seconds:g}: must be > 0 and at most {MAX_SECONDS:g}")
    return SweepSpec(
        graph=graph,
        axes=tuple(axes),
        seeds=seeds,
        seconds=seconds,
        zip=bool(settings.get("zipped")),
    )


def _run(spec: Any, out_dir: Path, settings: dict[str, Any]) -> None:
    from rich.console import Console

    from behgraph.sweeps.backends import BackendUnavailable, make_backend
    from behgraph.sweeps.engine import run_sweep
    from behgraph.sweeps.plan import plan, variants
    from behgraph.sweeps.report import write_report

    points = plan(spec)
    schedules = {  # every variant compiles (or fails, located) before anything runs
        key: compile_or_exit(graph, overrides=overrides, access=settings["access"]).schedule
        for key, (graph, overrides) in variants(points).items()
    }
    try:
        backend = make_backend(settings["backend"], settings.get("jobs"), settings.get("address"))
    except BackendUnavailable as error:
        fail(f"error: --backend {settings['backend']}: {error}", EXIT_USAGE)
    console = Console(stderr=True)

    def started(done: int, todo: int) -> None:
        click.echo(
            f"{len(points)} runs ({len(schedules)} compiled graph(s)): {done} done already, "
            f"{todo} to run on {backend.name}",
            err=True,
        )

    total = len(points) * spec.seconds
    signal.signal(signal.SIGTERM, _stop_on_term)  # `kill` stops as cleanly as Ctrl-C
    try:
        with simulated_seconds_bar(console, "sweep", total, 1) as progress:
            outcome = run_sweep(
                points,
                schedules,
                out_dir,
                backend,
                settings.get("keep_runs", False),
                progress,
                started,
            )
    except KeyboardInterrupt:
        click.echo(
            f"interrupted: the finished runs are kept in {out_dir}; rerun the same command to "
            "run the rest",
            err=True,
        )
        sys.exit(130)
    axes = [axis.column for axis in spec.axes]
    write_report(outcome.rows, axes, out_dir, f"Sweep of {spec.graph}")
    faults = sum(row["status"] == "fault" for row in outcome.rows)
    click.echo(
        f"{outcome.total} runs ({outcome.ran} run now, {outcome.skipped} done before, "
        f"{faults} faulted) -> {out_dir}/runs.parquet, runs.csv, report.md"
    )
    if faults and faults == outcome.total:
        sys.exit(EXIT_ERRORS)


def _stop_on_term(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt
