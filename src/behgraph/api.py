"""The Python API for notebooks and scripts: compile a graph, run it, get a DataFrame.

    import behgraph
    schedule = behgraph.compile("graphs/lauron.beh")                     # CompileError if not
    run = behgraph.run(schedule, terrain="rough", seed=3, seconds=10)
    run.summary["distance_m"]                    # the figures of `beh run`'s summary.json
    run.trace                                    # pandas DataFrame, one row per cycle
    run = behgraph.run("graphs/lauron.beh", turn_centre=(0, 1), overrides=Overrides.of(
        sets={"drive.stride": 0.12}))

`run` takes what `beh run` takes (docs/python.md lists every argument) and runs it through the
same pipeline (`behgraph.runs.session.run_session`), so the same arguments give the same figures
as the command line. Everything that changes the graph (`overrides`, and the sugar
`turn_centre`, `coordinated`, `robot`, `heading_deg`, `waypoint`) is compiled in: given a
path, `run` compiles with them; given a compiled Schedule, compile it with them first
(`compile(path, overrides=..., turn_centre=..., robot=...)`) — `run` refuses graph-changing
arguments for a Schedule, except `robot`, which then builds the simulated robot only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

from behgraph.compiler.overrides import Overrides
from behgraph.compiler.schedule import Schedule
from behgraph.robot.config import LEG_NAMES
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, RunResult, graph_overrides_of, run_session
from behgraph.runs.sugar import graph_overrides

if TYPE_CHECKING:
    import pandas as pd


def compile(
    path: str | Path,
    overrides: Overrides | None = None,
    *,
    turn_centre: tuple[float, float] | None = None,
    coordinated: bool | None = None,
    robot: str | Path | None = None,
    heading_deg: float | None = None,
    waypoint: tuple[float, float] | None = None,
) -> Schedule:
    """The graph's Schedule with the overrides (and sugar) compiled in; CompileError if none.

    Raises `behgraph.compiler.errors.CompileError` (its message renders every diagnostic)."""
    sugar = graph_overrides(
        overrides,
        turn_centre=turn_centre,
        coordinated=coordinated,
        robot=robot,
        heading_deg=heading_deg,
        waypoint=waypoint,
    )
    return compile_graph(path, sugar)


@dataclass
class Run:
    """One finished run: `summary` (dict), `trace` (DataFrame), `schedule`, `probes`."""

    result: RunResult

    @property
    def summary(self) -> dict[str, Any]:
        return self.result.summary

    @property
    def schedule(self) -> Schedule:
        return self.result.schedule

    @property
    def probes(self) -> dict[str, Any]:
        return self.result.probes

    @cached_property
    def trace(self) -> pd.DataFrame:
        """One row per cycle: time, trunk position and attitude, centre of mass, trunk contact,
        every foot in the world (`L1_x` ...) and its clearance above the ground, then probes."""
        return trace_frame(self.result)


def run(
    graph: Schedule | str | Path,
    *,
    terrain: str = "flat",
    terrain_params: Mapping[str, float] | None = None,
    seed: int = 0,
    seconds: float = 20.0,
    robot: str | Path | None = None,
    overrides: Overrides | None = None,
    turn_centre: tuple[float, float] | None = None,
    coordinated: bool | None = None,
    heading_deg: float | None = None,
    waypoint: tuple[float, float] | None = None,
    initial_offset: Sequence[float] | None = None,
    initial_feet: Sequence[Sequence[float]] | None = None,
    actuators: str | None = None,
    actuator_seed: int | None = None,
    probes: Sequence[str] = (),
    stop_port: str | None = None,
    stop_delay: float = 0.0,
    record: str | Path | None = None,
) -> Run:
    """Run a graph (a path, compiled here, or a compiled Schedule) on the simulated LAURON."""
    options = RunOptions(
        terrain=terrain,
        terrain_params=tuple((terrain_params or {}).items()),
        seed=seed,
        seconds=seconds,
        robot=None if robot is None else Path(robot),
        actuators=actuators,
        actuator_seed=actuator_seed,
        initial_offset=None if initial_offset is None else tuple(initial_offset),
        initial_feet=None
        if initial_feet is None
        else tuple((float(x), float(y), float(z)) for x, y, z in initial_feet),
        turn_centre=None if turn_centre is None else (turn_centre[0], turn_centre[1]),
        coordinated=coordinated,
        heading_deg=heading_deg,
        waypoint=None if waypoint is None else (waypoint[0], waypoint[1]),
        overrides=overrides or Overrides(),
        probes=tuple(probes),
        stop_port=stop_port,
        stop_delay=stop_delay,
        record=None if record is None else Path(record),
    )
    if isinstance(graph, Schedule):
        sugar = (turn_centre, coordinated, heading_deg, waypoint)
        if overrides or any(value is not None for value in sugar):
            raise ValueError(
                "a compiled Schedule cannot take overrides, turn_centre, coordinated, "
                "heading_deg or waypoint: "
                "compile them in with behgraph.compile(path, ...), or pass the path"
            )
        schedule = graph
    else:  # the run's own overrides and sugar, mapped where `beh run` maps them
        schedule = compile_graph(graph, graph_overrides_of(options))
    return Run(run_session(schedule, options))


def trace_frame(result: RunResult) -> pd.DataFrame:
    """The run's ground-truth trace (and probes) as a DataFrame, one row per cycle."""
    import pandas as pd

    trace = result.trace
    columns: dict[str, Any] = {"time": trace.time}
    for k, axis in enumerate("xyz"):
        columns[f"trunk_{axis}"] = trace.trunk[:, k]
    for k, angle in enumerate(("roll", "pitch", "yaw")):
        columns[angle] = trace.tilt[:, k]
    for k, axis in enumerate("xyz"):
        columns[f"com_{axis}"] = trace.com[:, k]
    columns["trunk_contact"] = trace.trunk_contact
    for leg, name in enumerate(LEG_NAMES):
        for k, axis in enumerate("xyz"):
            columns[f"{name}_{axis}"] = trace.feet[:, leg, k]
        columns[f"{name}_clearance"] = trace.clearance[:, leg]
    for name, values in result.probes.items():
        columns[name] = values[: trace.count]
    return pd.DataFrame(columns)
