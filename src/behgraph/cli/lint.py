"""`beh lint FILE...` (also `beh check`): check .beh files and print their diagnostics."""

from __future__ import annotations

import json
import sys

import click

from behgraph.compiler.diagnostics import Diagnostic
from behgraph.compiler.pipeline import CompileResult, compile_file

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2


def known_implementations() -> frozenset[str] | None:
    """The catalog names the checker validates `impl` against (None if discovery fails)."""
    try:
        from behgraph.catalogs import implementation_names

        return implementation_names()
    except Exception:  # a broken third-party catalog must not break linting
        return None


def print_diagnostics(result: CompileResult, color: bool | None = None) -> None:
    """Diagnostics to stderr, rustc-style; colour only on a terminal."""
    from rich.console import Console

    from behgraph.compiler.render import render

    console = Console(
        stderr=True, highlight=False, soft_wrap=True, force_terminal=color, no_color=color is False
    )
    for diag in result.diagnostics:
        console.print(render(diag, result.sources), end="")


def unreadable(result: CompileResult) -> bool:
    """True if the root file itself could not be read (a usage error, exit 2)."""
    return any(
        d.code in ("E108", "E109")
        and d.span is not None
        and d.span.line == 1
        and d.span.col == 1
        and d.span.end_col == 1
        for d in result.diagnostics
    )


def summary(diagnostics: list[Diagnostic], files: int) -> str:
    errors = sum(d.is_error for d in diagnostics)
    warnings = len(diagnostics) - errors
    return (
        f"{errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)} "
        f"in {files} file{'s' * (files != 1)}"
    )


@click.command(
    "lint",
    epilog="""\b
Examples:
  beh lint examples/hello.beh
  beh lint --strict --format json graphs/*.beh""",
)
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["text", "json"]),
    default="text",
    show_default=True,
    help="`json`: a JSON list of diagnostics on stdout.",
)
@click.option(
    "--color/--no-color", default=None, help="Colour the text output (default: only on a terminal)."
)
def lint(files: tuple[str, ...], strict: bool, fmt: str, color: bool | None) -> None:
    """Check .beh FILES: syntax, names, types, pass rules and lints, all in one pass.

    Exit status: 0 no errors (warnings allowed), 1 errors (or warnings with --strict),
    2 usage error or unreadable file.
    """
    impls = known_implementations()
    records: list[dict[str, object]] = []
    everything: list[Diagnostic] = []
    status = EXIT_OK
    for path in files:
        result = compile_file(path, known_impls=impls)
        everything.extend(result.diagnostics)
        if fmt == "json":
            records.extend(d.to_record() for d in result.diagnostics)
        else:
            print_diagnostics(result, color)
        if unreadable(result):
            status = EXIT_USAGE
        elif status == EXIT_OK and any(d.is_error or strict for d in result.diagnostics):
            status = EXIT_ERRORS
    if fmt == "json":
        click.echo(json.dumps(records, indent=2))
    elif everything or len(files) > 1:
        click.echo(summary(everything, len(files)), err=True)
    sys.exit(status)
