"""`beh compile FILE -o OUT.json`: check a graph and write its Schedule as JSON."""

from __future__ import annotations

import click

from behgraph.cli.common import (
    EXIT_USAGE,
    compile_or_exit,
    fail,
    file_access_options,
    output_file,
)
from behgraph.compiler.file_access import FileAccess


@click.command(
    "compile",
    epilog="""\b
Examples:
  beh compile graphs/lauron.beh -o lauron.schedule.json
  beh compile - < draft.beh             (stdin, shown as <stdin>)""",
)
@click.argument("file", type=click.Path(dir_okay=False, allow_dash=True))
@click.option(
    "-o",
    "--output",
    help="Where to write the schedule (a file; default: stdout).",
)
@file_access_options
def compile_command(file: str, output: str | None, access: FileAccess) -> None:
    """Compile FILE (`-`: stdin) into a flat, deterministic schedule (docs/schedule.md).

    The same source always gives byte-identical JSON. Diagnostics go to stderr. Exit status:
    0 written, 1 errors (nothing written), 2 usage error or unreadable/unwritable file.
    """
    target = output_file(output) if output is not None else None
    text = compile_or_exit(file, access=access).schedule.to_json()  # type: ignore[union-attr]
    if target is None:
        click.echo(text, nl=False)
        return
    try:
        target.write_text(text, encoding="utf-8")
    except OSError as exc:
        fail(f"error: cannot write {target}: {exc.strerror or exc}", EXIT_USAGE)
