"""`beh lint PATH...` (also `beh check`): check .beh files and print their diagnostics."""

from __future__ import annotations

import json
import sys

import click

from behgraph.cli.common import (
    EXIT_ERRORS,
    EXIT_OK,
    EXIT_USAGE,
    GivenPath,
    compile_path,
    counts,
    expand_paths,
    fail,
    file_access_options,
    known_implementations,
    override_options,
    print_diagnostics,
    text_or_json_option,
)
from behgraph.compiler.diagnostics import Diagnostic
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.pipeline import CompileResult

__all__ = ["EXIT_ERRORS", "EXIT_OK", "EXIT_USAGE", "lint", "summary"]


def summary(diagnostics: list[Diagnostic], files: int) -> str:
    """`checked 3 files: 0 errors, 2 warnings`"""
    return f"checked {files} file{'s' * (files != 1)}: {counts(diagnostics)}"


@click.command(
    "lint",
    epilog="""\b
Examples:
  beh lint examples/hello.beh
  beh lint graphs                       (every .beh file below graphs/)
  beh lint --strict --format json graphs/*.beh
  beh lint graphs/lauron.beh -D STRIDE=0.14 --rate 200
  beh lint - < draft.beh                (stdin, shown as <stdin>)""",
)
@click.argument("paths", nargs=-1, required=True, type=GivenPath())
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
@text_or_json_option("fmt", help="`json`: a JSON list of diagnostics on stdout.")
@click.option(
    "--color/--no-color", default=None, help="Colour the text output (default: only on a terminal)."
)
@click.option("-q", "--quiet", is_flag=True, help="No summary line.")
@override_options
@file_access_options
def lint(
    paths: tuple[str, ...],
    strict: bool,
    fmt: str,
    color: bool | None,
    quiet: bool,
    overrides: Overrides,
    access: FileAccess,
) -> None:
    """Check .beh files: syntax, names, types, pass rules and lints, all in one pass.

    PATHS are files, directories (every .beh file below them, hidden directories skipped) or
    `-` for stdin. A summary line goes to stderr unless --quiet or --format json. Overrides
    (-D, --set, --rate) apply to every file and are checked like an edit of it.

    Exit status: 0 no errors (warnings allowed), 1 errors (or warnings with --strict),
    2 usage error or unreadable file.
    """
    files = expand_paths(paths)
    if not files:
        fail(f"error: no .beh files in {', '.join(paths)}", EXIT_USAGE)
    impls = known_implementations()
    records: list[dict[str, object]] = []
    everything: list[Diagnostic] = []
    status = EXIT_OK
    for path in files:
        result = compile_path(path, impls, overrides, access)
        everything.extend(result.diagnostics)
        if fmt == "json":
            records.extend(d.to_record() for d in result.diagnostics)
        else:
            print_diagnostics(result, color)
        status = max(status, _status(result, strict))
    if fmt == "json":
        click.echo(json.dumps(records, indent=2))
    elif not quiet:
        click.echo(summary(everything, len(files)), err=True)
    sys.exit(status)


def _status(result: CompileResult, strict: bool) -> int:
    if result.unreadable:
        return EXIT_USAGE
    if any(d.is_error or strict for d in result.diagnostics):
        return EXIT_ERRORS
    return EXIT_OK
