"""`beh run GRAPH`: compile a controller graph and walk the simulated LAURON with it."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from behgraph import atomic
from behgraph.cli.common import (
    EXIT_USAGE,
    GivenPath,
    Integer,
    Number,
    compile_or_exit,
    debugging,
    fail,
    failures_as_messages,
    file_access_options,
    message_of,
    override_options,
    parse_numbers,
    prepare_output_dir,
    progress_options,
    simulated_seconds_bar,
)
from behgraph.cli.view import rerun_of_run
from behgraph.runs import MAX_SECONDS
from behgraph.runtime.recording import RECORDING_NAME
from behgraph.sim import time_step as sim_time_step

if TYPE_CHECKING:
    from behgraph.compiler.file_access import FileAccess
    from behgraph.compiler.overrides import Overrides

EXAMPLE = """
\b
Examples:
  beh run graphs/lauron.beh --terrain flat --seconds 20 --out results/walk
  beh run graphs/lauron.beh --turn-centre 0,1 --seconds 30 --out results/turn
  beh run graphs/lauron.beh --heading 30 --seconds 20      (turn to 30 deg left and hold it)
  beh run graphs/lauron.beh --waypoint 1.5,1 --seconds 30  (walk to x=1.5 m, y=1 m)
  beh run graphs/lauron.beh --terrain rough --terrain-param height_range=0.06 --seed 3
  beh run graphs/balance_only.beh --initial-offset 0.03,-0.02,0,0,0,0.1 --seconds 5
  beh run graphs/lauron.beh --set 'lower.walk.step[*].lift=0.05' -D WAIT_THRESHOLD=0.004
\b
Sugar (docs/controller.md): options that change the graph are overrides of constants the
walking graphs declare, compiled in like any -D:
  --turn-centre X,Y   = -D TURNING=true -D TURN_X=X -D TURN_Y=Y
  --heading DEG       = -D HEADING_HOLD=true -D HEADING_DEG=DEG
  --waypoint X,Y      = -D HEADING_HOLD=true -D TO_WAYPOINT=true -D WAYPOINT=[X, Y]
  --uncoordinated     = -D COORDINATED=false
  --robot FILE        = -D ROBOT="FILE", and the simulated robot is built from FILE
\b
Exit status: 0 the run finished (a fall is a result, not an error), 1 GRAPH has errors or
the run failed (a behaviour fault), 2 a usage error or a file that cannot be read or written.
Unexpected errors print a one-line message; --debug (or BEH_DEBUG=1) shows the traceback.
"""

PHYSICS_HZ = sim_time_step.PHYSICS_HZ  # a controller rate must divide the physics rate
MIN_TURN_RADIUS_M = 1e-6  # the drive cannot turn about the trunk's centre
MAX_WAYPOINT_M = 1e6  # far beyond any run's reach; the hold's arithmetic stays finite
SUMMARY_KEYS = (
    ("distance_m", "distance", "{:.3f} m"),
    ("mean_speed_mps", "mean speed", "{:.3f} m/s"),
    ("fell", "fell", "{}"),
    ("tripod_fraction", "tripod fraction", "{:.2f}"),
    ("max_stance_slip_m", "max stance slip", "{:.4f} m"),
    ("min_stability_margin_m", "min stability margin", "{:.3f} m"),
    ("turn_radius_m", "turn radius", "{:.3f} m"),
    ("real_time_factor", "real-time factor", "{:.1f}x"),
)


def _parse_terrain_params(items: tuple[str, ...]) -> dict[str, float]:
    params: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            params[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip() or not math.isfinite(params.get(name.strip(), 0.0)):
            raise click.BadParameter(
                f"expected NAME=NUMBER (a finite number), got {item!r}",
                param_hint="--terrain-param",
            )
    return params


def _check_terrain(kind: str, params: dict[str, float]) -> None:
    from pydantic import ValidationError

    from behgraph.sim.terrain import TERRAIN_KINDS, make_terrain

    try:
        make_terrain(kind, **params)
    except (ValidationError, ValueError, TypeError) as error:
        problems = error.errors() if isinstance(error, ValidationError) else None
        detail = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in problems or [])
        unknown = [str(e["loc"][0]) for e in problems or [] if e["type"] == "extra_forbidden"]
        if unknown:
            known = [name for name in TERRAIN_KINDS[kind].model_fields if name != "kind"]
            detail = f"the {kind} terrain has no parameter {', '.join(unknown)}; " + (
                f"its parameters are {', '.join(known)}" if known else "it takes none"
            )
        raise click.BadParameter(detail or str(error), param_hint="--terrain-param") from None


def _turn_centre(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    x, y = parse_numbers(text, "--turn-centre", range(2, 3))
    if math.hypot(x, y) < MIN_TURN_RADIUS_M:
        raise click.BadParameter(
            "the turning centre cannot be the trunk's centre (0,0): the robot cannot turn on "
            "the spot; give a centre off the body, e.g. 0,1 (1 m to the left)",
            param_hint="--turn-centre",
        )
    return x, y


def _waypoint(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    x, y = parse_numbers(text, "--waypoint", range(2, 3))
    if max(abs(x), abs(y)) > MAX_WAYPOINT_M:
        raise click.BadParameter(
            f"{x:g},{y:g} is more than {MAX_WAYPOINT_M:g} m away on an axis; a run walks a "
            f"few hundred metres at most (at most {MAX_SECONDS:g} s): give a nearer waypoint",
            param_hint="--waypoint",
        )
    return x, y


def _check_waypoint_reach(waypoint: tuple[float, float] | None, schedule: Any) -> None:
    """A waypoint within the compiled graph's reach of the start counts as reached at once."""
    from behgraph.runs.sugar import waypoint_reach

    reach = None if waypoint is None else waypoint_reach(schedule)
    if waypoint is None or reach is None or math.hypot(*waypoint) >= reach:
        return
    x, y = waypoint
    raise click.BadParameter(
        f"{x:g},{y:g} is within {reach:g} m of the start (the graph's waypoint reach), where "
        "the robot stands: it would count as reached at once and the robot walk straight on; "
        "give a waypoint further away, e.g. 1,0 (1 m ahead)",
        param_hint="--waypoint",
    )


def _initial_offset(text: str | None) -> tuple[float, ...] | None:
    return None if text is None else parse_numbers(text, "--initial-offset", range(1, 7))


def _check_rate(rate_hz: float | None) -> None:
    if rate_hz is None:
        return
    if rate_hz <= 0:
        raise click.BadParameter(f"{rate_hz:g} Hz: a rate must be > 0", param_hint="--rate")
    divisor = PHYSICS_HZ / rate_hz
    if rate_hz > PHYSICS_HZ or abs(divisor - round(divisor)) > 1e-9:
        raise click.BadParameter(
            f"{rate_hz:g} Hz does not divide the physics rate ({PHYSICS_HZ:g} Hz): "
            f"use a divisor of {PHYSICS_HZ:g}, e.g. 50 or 100",
            param_hint="--rate",
        )


def _load_robot(robot: Path | None) -> dict[str, Any] | None:
    """The robot TOML's overrides, checked now (a bad file is a usage error, exit 2)."""
    if robot is None:
        return None
    import tomllib

    from behgraph.robot.config import RobotConfigError
    from behgraph.robot.description import load_robot

    try:
        load_robot(robot)
    except RobotConfigError as error:
        fail(f"error: --robot: {error}", EXIT_USAGE)
    if robot.suffix.lower() == ".urdf":
        return {"urdf": str(robot)}
    return tomllib.loads(robot.read_text(encoding="utf-8"))


def _compile_graph(graph: Path, overrides: Any, access: FileAccess) -> Any:
    """Compile GRAPH (once) as `beh compile` does: its diagnostics, and exit unless it can run."""
    if graph.suffix == ".json":
        fail(
            f"error: {graph}: `beh run` takes a .beh graph, not a compiled schedule; "
            "run the .beh file (a compiled schedule can be replayed: `beh replay LOG "
            f"{graph}`)",
            EXIT_USAGE,
        )
    result = compile_or_exit(
        str(graph), library_hint="; nothing to run", overrides=overrides, access=access
    )
    return result.schedule


@click.command(epilog=EXAMPLE)
@click.argument("graph", type=GivenPath(dir_okay=False, path_type=Path))
@click.option(
    "--terrain",
    type=click.Choice(["flat", "rough", "ramp", "obstacle"]),
    default="flat",
    show_default=True,
)
@click.option(
    "--seed", type=Integer(min=0), default=0, show_default=True, help="terrain seed (>= 0)"
)
@click.option(
    "--terrain-param",
    "terrain_params",
    multiple=True,
    metavar="NAME=VALUE",
    help="terrain parameter, e.g. height_range=0.06 (rough) or angle_deg=15 (ramp); repeatable",
)
@click.option(
    "--seconds",
    type=Number(0.0, MAX_SECONDS, min_open=True),
    default=20.0,
    show_default=True,
    help=f"simulated time (s), at most {MAX_SECONDS:g}",
)
@click.option(
    "--turn-centre",
    "turn_centre",
    metavar="X,Y",
    help="turn about this point (m, body frame; +y left), not (0,0); "
    "= -D TURNING=true -D TURN_X=X -D TURN_Y=Y",
)
@click.option(
    "--heading",
    "heading_deg",
    type=Number(-3600.0, 3600.0),
    metavar="DEG",
    help="hold this heading (deg from the start heading, + = left) by gyro feedback; "
    "= -D HEADING_HOLD=true -D HEADING_DEG=DEG (graphs/lauron.beh holds 0 by default)",
)
@click.option(
    "--waypoint",
    metavar="X,Y",
    help="steer to this point (m, start frame: x forward, y left), then hold the heading; "
    "= -D HEADING_HOLD=true -D TO_WAYPOINT=true -D WAYPOINT=[X, Y]",
)
@click.option(
    "--record",
    is_flag=True,
    help="write the recording DIR/recording.arrows (replay with `beh replay`); "
    "without --out, DIR is ./results/<graph name>",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    metavar="DIR",
    help="write summary.json, plots and the animation here (created if needed)",
)
@click.option(
    "--uncoordinated",
    is_flag=True,
    help="balance from measured feet, no waiting; = -D COORDINATED=false",
)
@click.option(
    "--initial-offset",
    metavar="X,Y,Z,R,P,Y",
    help="start with the body displaced: 1 to 6 numbers (m, rad), the rest 0",
)
@click.option(
    "--robot",
    type=click.Path(dir_okay=False, path_type=Path),
    help="robot file: a .urdf, or a robot TOML (a preset and overrides, or urdf = FILE): the "
    'simulated robot, and -D ROBOT="FILE" for the controller',
)
@click.option(
    "--rerun",
    "rerun_file",
    metavar="FILE.rrd",
    help="write the run as a Rerun recording (implies recording; docs/viewing.md)",
)
@click.option(
    "--rerun-connect",
    metavar="ADDR",
    help="stream the run live to a Rerun viewer: HOST:PORT or its rerun+http:// URL",
)
@override_options
@file_access_options
@click.option("--no-animation", is_flag=True, help="skip the animation (faster)")
@click.option("--force", is_flag=True, help="replace another run's files in DIR")
@click.option("--debug", is_flag=True, help="show the traceback of an unexpected error")
@progress_options
def run(
    graph: Path,
    terrain: str,
    seed: int,
    terrain_params: tuple[str, ...],
    seconds: float,
    turn_centre: str | None,
    heading_deg: float | None,
    waypoint: str | None,
    record: bool,
    out_dir: Path | None,
    uncoordinated: bool,
    initial_offset: str | None,
    robot: Path | None,
    no_animation: bool,
    debug: bool,
    overrides: Overrides,
    access: FileAccess,
    force: bool,
    rerun_file: str | None,
    rerun_connect: str | None,
    progress_mode: str,
    progress_every: float,
) -> None:
    """Compile GRAPH and run it on the simulated LAURON III; print a summary table to stdout.

    GRAPH is a .beh file; a compiled schedule (.json) is refused (`beh replay` takes those).

    Nothing is saved unless --out DIR (or --record) is given: DIR gets summary.json (the
    figures and every option, enough to repeat the run), gait.png, trajectory.png, an
    animation (walk.gif) and, with --record, the recording (recording.arrows). A DIR that
    already holds another run's files is refused unless --force (which deletes those files).

    -D, --set and --rate are compiled into GRAPH (checked like source edits: a misspelt name
    is a located error, exit 1, before anything runs); so are --turn-centre, --heading,
    --waypoint, --uncoordinated and --robot, which are sugar for -D (below).
    """
    from behgraph.runs.session import RunOptions, graph_overrides_of

    params = _parse_terrain_params(terrain_params)
    _check_terrain(terrain, params)
    _check_rate(overrides.rate_hz)
    centre, offset = _turn_centre(turn_centre), _initial_offset(initial_offset)
    robot_overrides = _load_robot(robot)
    options = RunOptions(
        terrain=terrain,
        terrain_params=tuple(params.items()),
        seed=seed,
        seconds=seconds,
        robot=robot,
        initial_offset=offset,
        turn_centre=centre,
        coordinated=False if uncoordinated else None,
        heading_deg=heading_deg,
        waypoint=_waypoint(waypoint),
        overrides=overrides,
    )
    schedule = _compile_graph(graph, graph_overrides_of(options), access)
    _check_waypoint_reach(options.waypoint, schedule)
    out_dir = _output_dir(out_dir, record, graph, force)
    options = dataclasses.replace(
        options,
        record=out_dir / RECORDING_NAME if record and out_dir is not None else None,
        snapshots=not no_animation and out_dir is not None and not record,
    )
    kept = options.record  # --record's file (a --rerun alone records to a temporary one)
    with rerun_of_run(rerun_file, rerun_connect, kept) as record_path:
        options = dataclasses.replace(options, record=record_path)
        result = _run_or_exit(
            schedule, options, debugging(debug), (progress_mode, progress_every)
        )
    result.summary["robot_overrides"] = robot_overrides
    _print_summary(result.summary)
    if out_dir is not None:
        _write_outputs(result, out_dir, not no_animation, kept)


def _output_dir(out_dir: Path | None, record: bool, graph: Path, force: bool) -> Path | None:
    """--out DIR (for --record by default ./results/<graph name>), created before the run."""
    if record and out_dir is None:
        out_dir = Path("results") / graph.stem
    if out_dir is not None:
        prepare_output_dir(out_dir)
        try:
            atomic.claim_run_dir(out_dir, force)
        except (atomic.StaleRunError, OSError) as error:
            fail(f"error: --out {out_dir}: {message_of(error)}", EXIT_USAGE)
    return out_dir


def _run_or_exit(schedule: Any, options: Any, debug: bool, progress: tuple[str, float]) -> Any:
    """Run the session; a failure is a message and exit 1 (with `debug`, the traceback)."""
    from rich.console import Console

    from behgraph.runtime.faults import BehaviourFault

    console = Console(stderr=True, highlight=False)
    with failures_as_messages("the run", debug, (BehaviourFault, ValueError, OSError)):
        return _run_with_progress(schedule, options, console, progress)


def _run_with_progress(
    schedule: Any, options: Any, console: Any, progress: tuple[str, float]
) -> Any:
    from behgraph.runs import session

    description = f"running {Path(schedule.source).name}"
    mode, every = progress
    with simulated_seconds_bar(
        console, description, options.seconds, decimals=1, mode=mode, every=every
    ) as report:
        return session.run_session(schedule, options, report)


def _gif_from_recording(recording: Path, path: Path) -> None:
    from behgraph.runs.walk_gif import walk_gif
    from behgraph.runtime.recording import load_recording

    with atomic.atomic_path(path) as temporary:
        walk_gif(load_recording(recording), temporary)


def format_figure(value: Any, template: str) -> str:
    """A summary figure as shown: `–` when missing, and never `-0.000`."""
    if value is None:
        return "–"
    text = template.format(value)
    if text.startswith("-") and not any(c in "123456789" for c in text):
        text = text[1:]
    return text


def _print_summary(summary: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console(highlight=False)
    console.print(
        f"{summary['graph']} on {summary['terrain']} (seed {summary['seed']})", soft_wrap=True
    )
    table = Table()
    table.add_column("figure")
    table.add_column("value", justify="right")
    for key, label, template in SUMMARY_KEYS:
        table.add_row(label, format_figure(summary.get(key), template))
    console.print(table)


def _write_outputs(result: Any, out_dir: Path, animation: bool, recording: Path | None) -> None:
    """summary.json, the plots and walk.gif (drawn from the recording when there is one)."""
    from rich.console import Console

    from behgraph.runs import plots

    console = Console(stderr=True, highlight=False)
    try:
        atomic.write_text(out_dir / "summary.json", json.dumps(result.summary, indent=2) + "\n")
        plots.gait_diagram(result.trace, out_dir / "gait.png")
        plots.trajectory_plot(result.trace, out_dir / "trajectory.png")
    except OSError as error:
        fail(f"error: --out {out_dir}: cannot write: {message_of(error)}", EXIT_USAGE)
    if animation:
        try:
            if recording is not None:
                _gif_from_recording(recording, out_dir / "walk.gif")
            else:
                plots.animation(result, out_dir / "walk.gif")
        except Exception as error:  # the figures are written; the animation is a bonus
            console.print(f"[yellow]animation skipped:[/] {message_of(error)}")
    console.print(f"wrote {out_dir}/")
