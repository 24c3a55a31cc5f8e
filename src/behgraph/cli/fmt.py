"""`beh fmt FILE... [--check] [--diff]`: rewrite .beh files in the one canonical layout."""

from __future__ import annotations

import difflib
import sys
from dataclasses import dataclass
from pathlib import Path

import click

from behgraph import atomic
from behgraph.authoring.formatter import FormatError, FormatterBug, format_text
from behgraph.cli.common import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, STDIN_NAME, GivenPath, read_stdin
from behgraph.compiler.diagnostics import Diagnostic


@dataclass
class _Outcome:
    path: str
    original: str | None = None
    formatted: str | None = None
    problem: str | None = None  # diagnostics text when the file could not be formatted
    unreadable: bool = False  # the file itself could not be read (exit 2)

    @property
    def changed(self) -> bool:
        return self.formatted is not None and self.formatted != self.original


@click.command(
    "fmt",
    epilog="""\b
Examples:
  beh fmt graphs examples               (rewrite every .beh file below them)
  beh fmt --check graphs                (write nothing; exit 1 if any file would change)
  beh fmt --diff graphs/lauron.beh
  beh fmt - < in.beh > out.beh          (stdin to stdout)""",
)
@click.argument("paths", nargs=-1, required=True, type=GivenPath(path_type=Path))
@click.option(
    "--check", is_flag=True, help="Write nothing; list the files that would change; exit 1 if any."
)
@click.option("--diff", "show_diff", is_flag=True, help="Write nothing; print the changes.")
def fmt(paths: tuple[Path, ...], check: bool, show_diff: bool) -> None:
    """Format .beh files (directories: every .beh file below them, hidden directories skipped;
    `-`: stdin to stdout).

    The layout is canonical and idempotent, comments stay where they were and the program is
    unchanged. A file with syntax errors is left untouched and its diagnostics are printed.

    Exit status: 0 done (with --check: nothing would change), 1 a file has syntax errors or
    (with --check) would change, 2 usage error or unreadable file.
    """
    if paths == (Path("-"),):
        sys.exit(_format_stdin(check))
    files = _expand(paths)
    if not files:  # as `beh check` says: "0 files unchanged" would hide a wrong directory
        click.echo(f"error: no .beh files in {', '.join(map(str, paths))}", err=True)
        sys.exit(EXIT_USAGE)
    outcomes = [_format_file(path) for path in files]
    changed = [o for o in outcomes if o.changed]
    for outcome in outcomes:
        if outcome.problem is not None:
            click.echo(outcome.problem, err=True)
    for outcome in changed:
        if show_diff:
            click.echo(_diff(outcome), nl=False)
        if check:
            click.echo(f"would reformat {outcome.path}")
        elif not show_diff and _written(outcome):
            click.echo(f"reformatted {outcome.path}", err=True)
    changed = [o for o in changed if o.problem is None]
    failed = [o for o in outcomes if o.problem is not None]
    click.echo(_summary(len(outcomes), len(changed), len(failed), check or show_diff), err=True)
    if any(o.unreadable for o in failed):
        sys.exit(EXIT_USAGE)
    if failed or (check and changed):
        sys.exit(EXIT_ERRORS)


def _expand(paths: tuple[Path, ...]) -> list[Path]:
    files: list[Path] = []
    for path in paths:
        if path.is_dir():
            files += sorted(
                p for p in path.rglob("*.beh") if p.is_file() and not _hidden(p.relative_to(path))
            )
        else:
            files.append(path)
    return files


def _hidden(relative: Path) -> bool:
    """Below a directory, skip hidden ones (`.git`, `.venv`, ...)."""
    return any(part.startswith(".") for part in relative.parts)


def _format_file(path: Path) -> _Outcome:
    from behgraph.compiler.loader import read_bytes
    from behgraph.compiler.parse import decode_source

    outcome = _Outcome(path=str(path))
    data, problem = read_bytes(str(path))
    text = None
    if data is not None:
        text, problem = decode_source(data, str(path))
    if text is None:
        outcome.problem = _render([problem] if problem else [], {})
        outcome.unreadable = data is None
        return outcome
    outcome.original = text
    try:
        outcome.formatted = format_text(text, str(path))
    except FormatError as error:
        outcome.problem = _syntax_diagnostics(text, str(path), error)
    except FormatterBug as bug:
        outcome.problem = f"{path}: error: not formatted, the formatter failed: {bug}"
    return outcome


def _syntax_diagnostics(text: str, path: str, error: FormatError) -> str:
    """The compiler's own diagnostics for the text, rendered with their source lines."""
    if not error.diagnostics:
        return f"{path}:{error.line}:{error.column}: error: {error}"
    return _render(error.diagnostics, {path: text})


def _render(diagnostics: list[Diagnostic], sources: dict[str, str]) -> str:
    """Rustc-style, as `beh lint` prints them; coloured only when stderr is a terminal."""
    from rich.console import Console

    from behgraph.compiler.render import render

    console = Console(stderr=True, highlight=False, soft_wrap=True)
    with console.capture() as captured:
        for diagnostic in diagnostics:
            console.print(render(diagnostic, sources), end="")
    return captured.get().rstrip("\n")


def _diff(outcome: _Outcome) -> str:
    lines = difflib.unified_diff(
        (outcome.original or "").splitlines(keepends=True),
        (outcome.formatted or "").splitlines(keepends=True),
        fromfile=f"{outcome.path} (original)",
        tofile=f"{outcome.path} (formatted)",
    )
    return "".join(lines)


def _written(outcome: _Outcome) -> bool:
    """Replace the file atomically, keeping its permissions; a file that cannot be written is
    reported (exit 2) and left as it was."""
    path = Path(outcome.path)
    try:
        atomic.write_text(path, outcome.formatted or "", mode=path.stat().st_mode & 0o7777)
    except OSError as error:
        outcome.problem = f"{path}: error: cannot write: {error.strerror or error}"
        outcome.unreadable = True
        click.echo(outcome.problem, err=True)
        return False
    return True


def _summary(total: int, changed: int, failed: int, dry_run: bool) -> str:
    verb = "would be reformatted" if dry_run else "reformatted"
    parts = [f"{changed} file{'s' * (changed != 1)} {verb}"]
    parts.append(f"{total - changed - failed} unchanged")
    if failed:
        parts.append(f"{failed} with errors left untouched")
    return ", ".join(parts)


def _format_stdin(check: bool) -> int:
    text, problem = read_stdin()
    if text is None:
        click.echo(_render([problem] if problem else [], {}), err=True)
        return EXIT_ERRORS
    try:
        formatted = format_text(text, STDIN_NAME)
    except FormatError as error:
        click.echo(_syntax_diagnostics(text, STDIN_NAME, error), err=True)
        return EXIT_ERRORS
    except FormatterBug as bug:
        click.echo(f"{STDIN_NAME}: error: not formatted, the formatter failed: {bug}", err=True)
        return EXIT_ERRORS
    if check:
        return int(formatted != text)
    click.echo(formatted, nl=False)
    return EXIT_OK
