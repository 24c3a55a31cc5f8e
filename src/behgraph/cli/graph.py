"""`beh graph FILE [-o OUT.dot|.svg|.png|.html]`: draw a behaviour graph as the paper draws it."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import NoReturn

import click

from behgraph.authoring.draw_dot import to_dot
from behgraph.authoring.drawing import Drawing, UnknownLevel, build_drawing
from behgraph.authoring.graphviz import GraphvizFailed, GraphvizMissing, render

FORMATS = ("dot", "svg", "png", "html")


@click.command("graph")
@click.argument("file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Write here; the suffix (.dot .svg .png .html) picks the format. Default: DOT on stdout.",
)
@click.option("--format", "output_format", type=click.Choice(FORMATS), help="Overrides the suffix.")
@click.option("--level", help="Draw only this level and the nodes wired to it.")
@click.option(
    "--depth",
    type=click.IntRange(min=1),
    help="Collapse instances nested deeper than N path components into their group.",
)
@click.option("--expand", is_flag=True, help="Draw every element of instance and port arrays.")
def graph(
    file: Path,
    output: Path | None,
    output_format: str | None,
    level: str | None,
    depth: int | None,
    expand: bool,
) -> None:
    """Draw FILE: levels as bands from the plant (bottom) to the top level, behaviours with their
    sensor ports left and control ports right, priority modules with numbered slots,
    suppression and inhibition as circled S and I with their timeouts, arrays folded as `leg[6]`.

    DOT needs nothing else; SVG, PNG and HTML need Graphviz's `dot` program.
    """
    chosen = output_format or _format_from_suffix(output)
    drawing = _drawing(file, level=level, depth=depth, expand=expand)
    try:
        content = _render(drawing, chosen)
    except (GraphvizMissing, GraphvizFailed) as problem:
        _fail(f"error: {problem}")
    if output is None:
        _write_stdout(content)
        return
    try:
        output.write_bytes(content)
    except OSError as problem:
        _fail(f"{output}: error: cannot write: {problem.strerror or problem}")
    click.echo(f"wrote {output} ({chosen})", err=True)


def _format_from_suffix(output: Path | None) -> str:
    if output is None:
        return "dot"
    suffix = output.suffix.lower().lstrip(".")
    if suffix == "gv":
        return "dot"
    if suffix not in FORMATS:
        _fail(
            f"error: cannot tell the format from {output.name!r}; "
            "use a .dot, .svg, .png or .html name, or --format"
        )
    return suffix


def _drawing(file: Path, *, level: str | None, depth: int | None, expand: bool) -> Drawing:
    from behgraph.cli.lint import print_diagnostics
    from behgraph.compiler.pipeline import compile_file

    result = compile_file(str(file))
    schedule = result.schedule
    if result.errors:
        print_diagnostics(result)
        _fail(f"{file}: not drawn: the graph has errors")
    if schedule is None:
        _fail(
            f"{file}: nothing to draw: a library file (declarations only, no `rate`, `levels` or "
            "instances); draw a graph that imports it"
        )
    try:
        return build_drawing(schedule, expand=expand, level=level, depth=depth)
    except UnknownLevel as problem:
        _fail(f"error: {problem}")


def _render(drawing: Drawing, output_format: str) -> bytes:
    if output_format == "dot":
        return to_dot(drawing).encode("utf-8")
    if output_format == "html":
        from behgraph.authoring.draw_html import to_html

        svg = render(to_dot(drawing, tooltips=False), "svg").decode("utf-8")
        return to_html(drawing, svg).encode("utf-8")
    return render(to_dot(drawing), output_format)


def _write_stdout(content: bytes) -> None:
    sys.stdout.buffer.write(content)
    sys.stdout.buffer.flush()


def _fail(message: str) -> NoReturn:
    click.echo(message, err=True)
    sys.exit(1)
