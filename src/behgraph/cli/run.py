"""`beh run GRAPH`: compile a controller graph and walk the simulated LAURON with it."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click

EXAMPLE = """
\b
Example:
  beh run graphs/lauron.beh --terrain flat --seconds 20 --out results/walk
  beh run graphs/lauron.beh --turn-centre 0,1 --seconds 30 --out results/turn
  beh run graphs/lauron.beh --terrain rough --terrain-param height_range=0.06 --seed 3
  beh run graphs/balance_only.beh --initial-offset 0.03,-0.02,0,0,0,0.1 --seconds 5
"""

PHYSICS_HZ = 1000.0  # the simulation's 1 ms step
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


def _parse_floats(text: str | None, count: int | None, what: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise click.BadParameter(
            f"{what}: expected comma-separated numbers, got {text!r}"
        ) from None
    if count is not None and len(values) != count:
        raise click.BadParameter(f"{what}: expected {count} numbers, got {len(values)}")
    return values


def _parse_terrain_params(items: tuple[str, ...]) -> dict[str, float]:
    params: dict[str, float] = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            params[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise click.BadParameter(f"--terrain-param: expected NAME=NUMBER, got {item!r}")
    return params


def _check_terrain(kind: str, params: dict[str, float]) -> None:
    from pydantic import ValidationError

    from behgraph.sim.terrain import make_terrain

    try:
        make_terrain(kind, **params)
    except (ValidationError, ValueError, TypeError) as error:
        problems = error.errors() if isinstance(error, ValidationError) else None
        detail = "; ".join(f"{'.'.join(map(str, e['loc']))}: {e['msg']}" for e in problems or [])
        raise click.BadParameter(detail or str(error), param_hint="--terrain-param") from None


@click.command(epilog=EXAMPLE)
@click.argument("graph", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--terrain",
    type=click.Choice(["flat", "rough", "ramp", "obstacle"]),
    default="flat",
    show_default=True,
)
@click.option("--seed", type=int, default=0, show_default=True, help="terrain seed")
@click.option(
    "--terrain-param",
    "terrain_params",
    multiple=True,
    metavar="NAME=VALUE",
    help="terrain parameter, e.g. height_range=0.06 (rough) or angle_deg=15 (ramp); repeatable",
)
@click.option("--seconds", type=click.FloatRange(min=0.01), default=20.0, show_default=True)
@click.option("--turn-centre", "turn_centre", metavar="X,Y", help="turning centre (m, body frame)")
@click.option(
    "--rate", "rate_hz", type=click.FloatRange(min=1.0), help="controller rate (Hz, divides 1000)"
)
@click.option("--record", is_flag=True, help="write the port log (replay with `beh replay`)")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), help="output")
@click.option("--uncoordinated", is_flag=True, help="balance from measured feet, no waiting")
@click.option(
    "--initial-offset", metavar="X,Y,Z,R,P,Y", help="start with the body displaced (m, rad)"
)
@click.option("--robot", type=click.Path(dir_okay=False, path_type=Path), help="robot TOML")
@click.option("--no-animation", is_flag=True, help="skip the animation (faster)")
def run(
    graph: Path,
    terrain: str,
    seed: int,
    terrain_params: tuple[str, ...],
    seconds: float,
    turn_centre: str | None,
    rate_hz: float | None,
    record: bool,
    out_dir: Path | None,
    uncoordinated: bool,
    initial_offset: str | None,
    robot: Path | None,
    no_animation: bool,
) -> None:
    """Compile GRAPH and run it on the simulated LAURON III; print and save a summary.

    With --out DIR, DIR gets summary.json, gait.png, trajectory.png, an animation (walk.gif)
    and, with --record, the port log (ports.npz).
    """
    from rich.console import Console

    from behgraph.walking.session import GraphError, RunOptions

    console = Console(stderr=True)
    if not graph.is_file():
        console.print(f"[red]error:[/] {graph}: no such file")
        sys.exit(2)
    centre = _parse_floats(turn_centre, 2, "--turn-centre")
    offset = _parse_floats(initial_offset, None, "--initial-offset")
    if offset is not None and len(offset) > 6:
        raise click.BadParameter("--initial-offset: at most 6 numbers (x, y, z, roll, pitch, yaw)")
    _check_terrain(terrain, _parse_terrain_params(terrain_params))
    if rate_hz is not None and abs(PHYSICS_HZ / rate_hz - round(PHYSICS_HZ / rate_hz)) > 1e-9:
        raise click.BadParameter(
            f"{rate_hz:g} Hz does not divide the physics rate ({PHYSICS_HZ:g} Hz): "
            "use e.g. 50, 100, 200",
            param_hint="--rate",
        )
    if record and out_dir is None:
        out_dir = Path("results") / graph.stem
    options = RunOptions(
        graph=graph,
        terrain=terrain,
        seed=seed,
        seconds=seconds,
        turn_centre=centre,  # type: ignore[arg-type]
        rate_hz=rate_hz,
        record=(out_dir / "ports.npz") if record and out_dir else None,
        coordinated=False if uncoordinated else None,
        initial_offset=offset,
        robot=robot,
        snapshots=not no_animation and out_dir is not None,
        terrain_params=_parse_terrain_params(terrain_params),
    )
    try:
        result = _run_with_progress(options, console)
    except GraphError as error:
        sys.stderr.write(error.report.rstrip() + "\n")
        console.print(f"[red]{graph}: {error.count} error(s); nothing was run[/]")
        sys.exit(1)
    except Exception as error:  # a behaviour fault, a plant error: a message, not a traceback
        console.print(f"[red]run failed:[/] {type(error).__name__}: {error}")
        sys.exit(1)
    _print_summary(result.summary, console)
    if out_dir is not None:
        _write_outputs(result, out_dir, not no_animation, console)


def _run_with_progress(options: Any, console: Any) -> Any:
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    from behgraph.walking.session import run_session

    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed:.1f}/{task.total:.1f} s simulated"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task(f"running {options.graph.name}", total=options.seconds)

        def progress(done: float, total: float) -> None:
            bar.update(task, completed=done, total=total)

        return run_session(options, progress)


def _print_summary(summary: dict[str, Any], console: Any) -> None:
    from rich.table import Table

    table = Table(title=f"{summary['graph']} on {summary['terrain']} (seed {summary['seed']})")
    table.add_column("figure")
    table.add_column("value", justify="right")
    for key, label, fmt in SUMMARY_KEYS:
        value = summary.get(key)
        table.add_row(label, "–" if value is None else fmt.format(value))
    from rich.console import Console

    Console().print(table)


def _write_outputs(result: Any, out_dir: Path, animation: bool, console: Any) -> None:
    from behgraph.walking import plots

    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "summary.json").write_text(json.dumps(result.summary, indent=2) + "\n")
    plots.gait_diagram(result.trace, out_dir / "gait.png")
    plots.trajectory_plot(result.trace, out_dir / "trajectory.png")
    if animation:
        try:
            plots.animation(result, out_dir / "walk.gif")
        except Exception as error:  # the figures are written; the animation is a bonus
            console.print(f"[yellow]animation skipped:[/] {error}")
    console.print(f"wrote {out_dir}/")
