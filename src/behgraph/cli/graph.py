"""`beh graph FILE [-o OUT.dot|.svg|.png|.html] [--replay LOG]`: draw a behaviour graph as the
paper draws it; the HTML page, optionally a player over a recorded run."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from behgraph import atomic
from behgraph.authoring.draw_dot import to_dot
from behgraph.authoring.drawing import Drawing, UnknownLevel, build_drawing
from behgraph.authoring.graphviz import GraphvizFailed, GraphvizMissing, render
from behgraph.cli.common import (
    EXIT_ERRORS,
    EXIT_USAGE,
    GivenPath,
    Integer,
    compile_or_exit,
    fail,
    file_access_options,
    output_file,
)
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.schedule import Schedule

FORMATS = ("dot", "svg", "png", "html")


@click.command(
    "graph",
    epilog="""\b
Examples:
  beh graph graphs/lauron.beh -o lauron.svg
  beh graph graphs/lauron.beh --level balance --expand -o balance.html
  beh graph graphs/lauron.beh --replay results/walk/recording.arrows -o replay.html
  beh graph examples/hello.beh | dot -Tpng > hello.png""",
)
@click.argument("file", type=GivenPath(dir_okay=False, allow_dash=True))
@click.option(
    "-o",
    "--output",
    "output_name",
    help="Write here; the suffix (.dot .svg .png .html) picks the format. Default: DOT on stdout.",
)
@click.option("--format", "output_format", type=click.Choice(FORMATS), help="Overrides the suffix.")
@click.option("--level", help="Draw only this level and the nodes wired to it.")
@click.option(
    "--depth",
    type=Integer(min=1),
    help="Collapse instances nested deeper than N path components into their group.",
)
@click.option("--expand", is_flag=True, help="Draw every element of instance and port arrays.")
@click.option(
    "--replay",
    "replay_log",
    type=click.Path(dir_okay=False),
    help="A recording (`beh run --record`): the HTML page becomes a player over its cycles.",
)
@file_access_options
def graph(
    file: str,
    output_name: str | None,
    output_format: str | None,
    level: str | None,
    depth: int | None,
    expand: bool,
    access: FileAccess,
    replay_log: str | None,
) -> None:
    """Draw FILE: levels as bands from the plant (bottom) to the top level, behaviours with their
    sensor ports left and control ports right, priority modules with numbered slots,
    suppression and inhibition as circled S and I with their timeouts, arrays folded as `leg[6]`.

    DOT and HTML need nothing else (the page is laid out in Python); SVG and PNG need
    Graphviz's `dot` program. With --replay LOG the HTML page is a player: a slider over the
    recorded cycles, wires that carried a message solid, each arbiter's winning input lit, each
    node's port values on hover. FILE `-` reads stdin. Exit status: 0 drawn, 1 errors in FILE
    (or Graphviz failed), 2 usage error or unreadable/unwritable file.
    """
    output = output_file(output_name) if output_name is not None else None
    chosen = output_format or _format_from_suffix(output)
    if replay_log is not None and chosen != "html":
        fail(f"error: --replay draws an HTML page; give an .html output, not {chosen}")
    schedule, drawing = _drawing(file, level=level, depth=depth, expand=expand, access=access)
    try:
        if replay_log is not None:
            content = _player(drawing, schedule, replay_log)
        else:
            content = _render(drawing, chosen)
    except (GraphvizMissing, GraphvizFailed) as problem:
        fail(f"error: {problem}", EXIT_ERRORS)
    if output is None:
        _write_stdout(content)
        return
    try:
        atomic.write_bytes(output, content)
    except OSError as problem:
        fail(f"{output}: error: cannot write: {problem.strerror or problem}", EXIT_USAGE)
    click.echo(f"wrote {output} ({chosen})", err=True)


def _format_from_suffix(output: Path | None) -> str:
    if output is None:
        return "dot"
    suffix = output.suffix.lower().lstrip(".")
    if suffix == "gv":
        return "dot"
    if suffix not in FORMATS:
        fail(
            f"error: cannot tell the format from {output.name!r}; "
            "use a .dot, .svg, .png or .html name, or --format"
        )
    return suffix


def _drawing(
    file: str, *, level: str | None, depth: int | None, expand: bool, access: FileAccess
) -> tuple[Schedule, Drawing]:
    # Implementation names are not checked: a graph can be drawn before its behaviours exist.
    schedule = compile_or_exit(
        file,
        check_impls=False,
        library_hint="; nothing to draw: draw a graph that imports it",
        access=access,
    ).schedule
    assert schedule is not None
    try:
        return schedule, build_drawing(schedule, expand=expand, level=level, depth=depth)
    except UnknownLevel as problem:
        fail(f"error: --level: {problem}", EXIT_USAGE)


def _render(drawing: Drawing, output_format: str) -> bytes:
    if output_format == "dot":
        return to_dot(drawing).encode("utf-8")
    if output_format == "html":
        from behgraph.authoring.draw_html import to_html

        return to_html(drawing).encode("utf-8")
    return render(to_dot(drawing), output_format)


def _player(drawing: Drawing, schedule: Schedule, log: str) -> bytes:
    from behgraph.authoring.draw_html import to_html
    from behgraph.authoring.replay_frames import replay_frames
    from behgraph.cli.recorded_run import RecordedRun
    from behgraph.runtime.recording import RecordingError, load_recording

    try:
        recording = load_recording(log)
    except RecordingError as problem:
        fail(f"error: --replay: {problem}", EXIT_USAGE)
    if recording.cycles == 0:
        fail(f"error: --replay: {log}: the recording holds no complete cycle", EXIT_ERRORS)
    frames = replay_frames(schedule, RecordedRun(recording, schedule))
    missing = len(schedule.ports) - len(frames["ports"])
    if missing:
        click.echo(
            f"warning: {log}: {missing} of the graph's {len(schedule.ports)} ports are not in "
            "the recording (was it made by another graph?); the page shows them as not recorded",
            err=True,
        )
    return to_html(drawing, schedule=schedule, frames=frames).encode("utf-8")


def _write_stdout(content: bytes) -> None:
    sys.stdout.buffer.write(content)
    sys.stdout.buffer.flush()
