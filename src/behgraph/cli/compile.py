"""`beh compile FILE -o OUT.json`: check a graph and write its Schedule as JSON."""

from __future__ import annotations

import sys

import click

from behgraph.cli.lint import (
    EXIT_ERRORS,
    EXIT_USAGE,
    known_implementations,
    print_diagnostics,
    unreadable,
)
from behgraph.compiler.pipeline import compile_file


@click.command(
    "compile",
    epilog="""\b
Example:
  beh compile graphs/lauron.beh -o lauron.schedule.json""",
)
@click.argument("file", type=click.Path(dir_okay=False))
@click.option(
    "-o",
    "--output",
    type=click.Path(dir_okay=False, writable=True),
    help="Where to write the schedule (default: stdout).",
)
def compile_command(file: str, output: str | None) -> None:
    """Compile FILE into a flat, deterministic schedule (docs/schedule.md).

    The same source always gives byte-identical JSON. Diagnostics go to stderr; with any
    error nothing is written and the exit status is 1.
    """
    result = compile_file(file, known_impls=known_implementations())
    print_diagnostics(result)
    if unreadable(result):
        sys.exit(EXIT_USAGE)
    if not result.ok or result.schedule is None:
        if not result.errors:
            click.echo(f"{file}: a library file (no graph) has no schedule", err=True)
        sys.exit(EXIT_ERRORS)
    text = result.schedule.to_json()
    if output is None:
        click.echo(text, nl=False)
        return
    try:
        with open(output, "w", encoding="utf-8") as handle:
            handle.write(text)
    except OSError as exc:
        click.echo(f"cannot write {output}: {exc.strerror}", err=True)
        sys.exit(EXIT_USAGE)
