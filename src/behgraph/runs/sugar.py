"""Run-option sugar: the few run options that change the graph, as the overrides they stand for.

    --turn-centre X,Y   ->  -D TURNING=true -D TURN_X=X -D TURN_Y=Y
    --heading DEG       ->  -D HEADING_HOLD=true -D HEADING_DEG=DEG
    --waypoint X,Y      ->  -D HEADING_HOLD=true -D TO_WAYPOINT=true -D WAYPOINT=[X, Y]
    --uncoordinated     ->  -D COORDINATED=false
    --robot FILE        ->  -D ROBOT="FILE"   (and the simulated robot is built from FILE)

This is the one place that maps them (the CLI's `beh run` and the Python API `behgraph.run`
both call `graph_overrides`). The names are constants the walking graphs declare, never
implementation or parameter names: a graph that does not declare one gets the compiler's
located diagnostic for an unknown constant, like any `-D` would.
"""

from __future__ import annotations

from pathlib import Path

from behgraph.compiler.overrides import Overrides, OverrideValue

TURNING, TURN_X, TURN_Y = "TURNING", "TURN_X", "TURN_Y"
HEADING_HOLD, HEADING_DEG = "HEADING_HOLD", "HEADING_DEG"
TO_WAYPOINT, WAYPOINT = "TO_WAYPOINT", "WAYPOINT"
COORDINATED = "COORDINATED"
ROBOT = "ROBOT"


def sugar_defines(
    turn_centre: tuple[float, float] | None = None,
    coordinated: bool | None = None,
    robot: Path | str | None = None,
    heading_deg: float | None = None,
    waypoint: tuple[float, float] | None = None,
) -> dict[str, OverrideValue]:
    """The constants the sugar options stand for (only those given)."""
    defines: dict[str, OverrideValue] = {}
    if turn_centre is not None:
        defines.update(
            {TURNING: True, TURN_X: float(turn_centre[0]), TURN_Y: float(turn_centre[1])}
        )
    if heading_deg is not None:
        defines.update({HEADING_HOLD: True, HEADING_DEG: float(heading_deg)})
    if waypoint is not None:
        defines.update(
            {
                HEADING_HOLD: True,
                TO_WAYPOINT: True,
                WAYPOINT: [float(waypoint[0]), float(waypoint[1])],
            }
        )
    if coordinated is not None:
        defines[COORDINATED] = coordinated
    if robot is not None:
        defines[ROBOT] = str(robot)
    return defines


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
    base = overrides or Overrides()
    defines = sugar_defines(turn_centre, coordinated, robot, heading_deg, waypoint)
    sugar = Overrides.of(defines=defines)
    return combined(base, sugar)


def combined(*layers: Overrides) -> Overrides:
    """Overrides layered left to right: later defines, sets and rate win."""
    defines: dict[str, str] = {}
    sets: dict[str, str] = {}
    rate_hz: float | None = None
    for layer in layers:
        defines.update(layer.defines)
        sets.update(layer.sets)
        rate_hz = layer.rate_hz if layer.rate_hz is not None else rate_hz
    return Overrides(defines=defines, sets=sets, rate_hz=rate_hz)


def turning(overrides: Overrides) -> bool:
    """The overrides make the drive turn (the run's summary then fits a turn radius)."""
    return overrides.defines.get(TURNING) == "true"
