"""Run-option sugar: the few run options that change the graph, as the overrides they stand for.

    --turn-centre X,Y   ->  -D TURNING=true -D TURN_X=X -D TURN_Y=Y
    --heading DEG       ->  -D HEADING_HOLD=true -D HEADING_DEG=DEG
    --waypoint X,Y      ->  -D HEADING_HOLD=true -D TO_WAYPOINT=true -D WAYPOINT=[X, Y]
    --uncoordinated     ->  -D COORDINATED=false
    --robot FILE        ->  -D ROBOT="FILE"   (and the simulated robot is built from FILE)

This is the one place that maps them (the CLI's `beh run` and the Python API `behgraph.run`
both call `graph_overrides`). The names are constants the walking graphs declare, never
implementation or parameter names. Each define carries the option it came from
(`Overrides.origins`), so the compiler's diagnostics name the option the user typed: a graph
that does not declare ROBOT gets `error[E113]: --robot (-D ROBOT): the graph declares no
constant `ROBOT``, located on the -D it stands for.
"""

from __future__ import annotations

from pathlib import Path

from behgraph.compiler.overrides import Overrides, OverrideValue
from behgraph.compiler.schedule import Schedule

TURNING, TURN_X, TURN_Y = "TURNING", "TURN_X", "TURN_Y"
HEADING_HOLD, HEADING_DEG = "HEADING_HOLD", "HEADING_DEG"
TO_WAYPOINT, WAYPOINT = "TO_WAYPOINT", "WAYPOINT"
COORDINATED = "COORDINATED"
ROBOT = "ROBOT"


def _sugar(
    turn_centre: tuple[float, float] | None,
    coordinated: bool | None,
    robot: Path | str | None,
    heading_deg: float | None,
    waypoint: tuple[float, float] | None,
) -> list[tuple[str, dict[str, OverrideValue]]]:
    """(option, the constants it stands for), for each sugar option given, in this order."""
    given: list[tuple[str, dict[str, OverrideValue]]] = []
    if turn_centre is not None:
        given.append(
            (
                "--turn-centre",
                {TURNING: True, TURN_X: float(turn_centre[0]), TURN_Y: float(turn_centre[1])},
            )
        )
    if heading_deg is not None:
        given.append(("--heading", {HEADING_HOLD: True, HEADING_DEG: float(heading_deg)}))
    if waypoint is not None:
        given.append(
            (
                "--waypoint",
                {
                    HEADING_HOLD: True,
                    TO_WAYPOINT: True,
                    WAYPOINT: [float(waypoint[0]), float(waypoint[1])],
                },
            )
        )
    if coordinated is not None:
        given.append(("--uncoordinated", {COORDINATED: coordinated}))
    if robot is not None:
        given.append(("--robot", {ROBOT: str(robot)}))
    return given


def graph_overrides(
    overrides: Overrides | None = None,
    *,
    turn_centre: tuple[float, float] | None = None,
    coordinated: bool | None = None,
    robot: Path | str | None = None,
    heading_deg: float | None = None,
    waypoint: tuple[float, float] | None = None,
) -> Overrides:
    """`overrides` with the sugar's constants added (a sugar option wins over a `-D` of the
    same constant, as the later option on a command line would)."""
    given = _sugar(turn_centre, coordinated, robot, heading_deg, waypoint)
    sugar = [Overrides.of(defines=defines, origin=option) for option, defines in given]
    return combined(overrides or Overrides(), *sugar)


def combined(*layers: Overrides) -> Overrides:
    """Overrides layered left to right: later defines (with their origins), sets and rate win."""
    defines: dict[str, str] = {}
    origins: dict[str, str] = {}
    sets: dict[str, str] = {}
    rate_hz: float | None = None
    for layer in layers:
        for name, text in layer.defines.items():
            defines[name] = text
            origins.pop(name, None)
            if name in layer.origins:
                origins[name] = layer.origins[name]
        sets.update(layer.sets)
        rate_hz = layer.rate_hz if layer.rate_hz is not None else rate_hz
    return Overrides(defines=defines, sets=sets, rate_hz=rate_hz, origins=origins)


def waypoint_reach(schedule: Schedule) -> float | None:
    """How close the compiled graph counts a waypoint as reached (m): the smallest `reach` of
    the instances WAYPOINT steers (`to_waypoint` true; in the walking graphs the drive level's
    `hold`, whose `reach` a `--set drive.hold.reach=...` changes); None if none steers to one."""
    reaches = [
        float(value)
        for inst in schedule.instances
        if inst.params.get("to_waypoint") is True
        and isinstance(value := inst.params.get("reach"), int | float)
    ]
    return min(reaches, default=None)


def turning(overrides: Overrides) -> bool:
    """The overrides make the drive turn (the run's summary then fits a turn radius)."""
    return overrides.defines.get(TURNING) == "true"
