"""`beh compile FILE -o OUT.json`: check a graph and write its Schedule as JSON."""

from __future__ import annotations

import click

from behgraph import atomic
from behgraph.cli.common import (
    EXIT_USAGE,
    GivenPath,
    compile_or_exit,
    fail,
    file_access_options,
    output_file,
    override_options,
)
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.overrides import Overrides


@click.command(
    "compile",
    epilog="""\b
Examples:
  beh compile graphs/lauron.beh -o lauron.schedule.json
  beh compile graphs/lauron.beh --rate 200 --set 'drive.stride=0.12' -o fast.json
  beh compile - < draft.beh             (stdin, shown as <stdin>)""",
)
@click.argument("file", type=GivenPath(dir_okay=False, allow_dash=True))
@click.option(
    "-o",
    "--output",
    help="Where to write the schedule (a file; default: stdout).",
)
@override_options
@file_access_options
def compile_command(
    file: str, output: str | None, overrides: Overrides, access: FileAccess
) -> None:
    """Compile FILE (`-`: stdin) into a flat, deterministic schedule (docs/schedule.md).

    The same source and overrides always give byte-identical JSON; the overrides applied are
    recorded in it (`overrides`). Diagnostics go to stderr. Exit status: 0 written, 1 errors
    (nothing written), 2 usage error or unreadable/unwritable file.
    """
    target = output_file(output) if output not in (None, "-") else None  # `-`: stdout
    schedule = compile_or_exit(file, overrides=overrides, access=access).schedule
    assert schedule is not None
    text = schedule.to_json()
    if target is None:
        click.echo(text, nl=False)
        return
    try:
        atomic.write_text(target, text)
    except OSError as exc:
        fail(f"error: cannot write {target}: {exc.strerror or exc}", EXIT_USAGE)
