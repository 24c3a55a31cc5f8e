"""Run-option sugar: the few run options that change the graph, as the overrides they stand for.

    --turn-centre X,Y   ->  -D TURNING=true -D TURN_X=X -D TURN_Y=Y
    --heading DEG       ->  -D HEADING_HOLD=true -D HEADING_DEG=DEG
    --waypoint X,Y      ->  -D HEADING_HOLD=true -D TO_WAYPOINT=true -D WAYPOINT=[X, Y]
    --uncoordinated     ->  -D COORDINATED=false
    --robot FILE        ->  -D ROBOT="FILE"   (and the simulated robot is built from FILE)

This is the one place that maps them (the CLI's `beh run` and the Python API `behgraph.run`
both call `graph_overrides`). The names are constants the walking graphs declare, never
implementation or parameter names: a graph that does not declare one gets the compiler's
located diagnostic for an unknown constant (E113), worded by `name_the_options` to name the
option the user typed (`--robot: the graph declares no constant ROBOT, ...`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from behgraph.compiler.diagnostics import Diagnostic
from behgraph.compiler.overrides import Overrides, OverrideValue
from behgraph.compiler.overrides_read import COMMAND_LINE
from behgraph.compiler.pipeline import CompileResult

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
    for _, option_defines in _sugar(turn_centre, coordinated, robot, heading_deg, waypoint):
        defines.update(option_defines)
    return defines


def sugar_options(
    turn_centre: tuple[float, float] | None = None,
    coordinated: bool | None = None,
    robot: Path | str | None = None,
    heading_deg: float | None = None,
    waypoint: tuple[float, float] | None = None,
) -> dict[str, str]:
    """The option each of those constants comes from (constant -> `--robot`, ...)."""
    options: dict[str, str] = {}
    for option, option_defines in _sugar(turn_centre, coordinated, robot, heading_deg, waypoint):
        options.update(dict.fromkeys(option_defines, option))
    return options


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


def name_the_options(result: CompileResult, options: Mapping[str, str]) -> None:
    """Reword each E113 (`-D NAME` names no declared constant) whose NAME a sugar option set
    (`options`: constant -> option, from `sugar_options`) to name the option the user typed;
    the code, span and caret stay."""
    for index, diagnostic in enumerate(result.diagnostics):
        name = _define_name(diagnostic, result.sources)
        option = options.get(name or "")
        if diagnostic.code != "E113" or name is None or option is None:
            continue
        result.diagnostics[index] = diagnostic.model_copy(
            update={
                "message": f"{option}: the graph declares no constant `{name}`, which "
                f"{option} sets (it stands for the -D shown here)",
                "hint": f"{option} works on a graph built on the walking levels, which declare "
                f"`const {name}` (graphs/lauron.beh, graphs/centralised.beh); this graph "
                "does not",
            }
        )


def _define_name(diagnostic: Diagnostic, sources: Mapping[str, str]) -> str | None:
    """The constant name under a diagnostic's caret on the `<command line>` (else None)."""
    span = diagnostic.span
    if span is None or span.file != COMMAND_LINE or span.line != span.end_line:
        return None
    lines = sources.get(COMMAND_LINE, "").splitlines()
    if not 0 < span.line <= len(lines):
        return None
    return lines[span.line - 1][span.col - 1 : span.end_col - 1]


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
