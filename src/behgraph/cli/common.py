"""What every `beh` verb shares: exit statuses, reading and compiling a file, option types.

Exit status of every verb (docs/language.md): 0 ok, 1 errors in the input, 2 a usage error
or a file that cannot be read or written.
"""

from __future__ import annotations

import functools
import math
import os
import sys
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar

import click

if TYPE_CHECKING:
    from behgraph.compiler.diagnostics import Diagnostic
    from behgraph.compiler.errors import CompileError
    from behgraph.compiler.file_access import FileAccess
    from behgraph.compiler.overrides import Overrides
    from behgraph.compiler.pipeline import CompileResult

Command = TypeVar("Command", bound=Callable[..., Any])

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2
STDIN = "-"
STDIN_NAME = "<stdin>"
DEBUG_ENV = "BEH_DEBUG"


def fail(message: str, status: int = EXIT_USAGE) -> NoReturn:
    """Print `message` to stderr and exit with `status`."""
    click.echo(message, err=True)
    sys.exit(status)


def debugging(flag: bool = False) -> bool:
    """True with `--debug` or BEH_DEBUG=1: unexpected errors are re-raised with a traceback."""
    return flag or os.environ.get(DEBUG_ENV, "") not in ("", "0")


def known_implementations() -> frozenset[str] | None:
    """The catalog names `impl` is checked against; None (with a warning) if they cannot load."""
    try:
        from behgraph.catalogs import implementation_names

        return implementation_names()
    except Exception as error:  # a broken third-party catalog must not break checking
        reason = str(error) or type(error).__name__
        click.echo(
            f"warning: the implementation catalogs could not be loaded ({reason}); "
            "implementation names are not checked (E110)",
            err=True,
        )
        return None


def read_stdin(name: str = STDIN_NAME) -> tuple[str | None, Diagnostic | None]:
    """Standard input as text, or the diagnostic (E004 invalid UTF-8 or NUL, E006 too large)."""
    from behgraph.compiler.parse import MAX_FILE_BYTES, decode_source

    return decode_source(sys.stdin.buffer.read(MAX_FILE_BYTES + 1), name)


def compile_path(
    path: str,
    known_impls: Iterable[str] | None,
    overrides: Overrides | None = None,
    access: FileAccess | None = None,
) -> CompileResult:
    """Compile a file, or standard input for `-` (shown as `<stdin>`; imports from the cwd);
    `access`: what imports may read (`file_access_options`)."""
    from behgraph.compiler.parse import MAX_FILE_BYTES
    from behgraph.compiler.pipeline import compile_bytes, compile_file

    if path != STDIN:
        return compile_file(path, known_impls=known_impls, overrides=overrides, access=access)
    data = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)  # bounded: E006 beyond the limit
    return compile_bytes(
        data, STDIN_NAME, known_impls=known_impls, overrides=overrides, access=access
    )


def override_options(command: Command) -> Command:
    """`-D/--define NAME=VALUE`, `--set PATH.PARAM=VALUE` (both repeatable) and `--rate HZ`,
    handed to the command as one keyword argument `overrides: Overrides` (docs/language.md,
    "Overrides"). A malformed NAME=VALUE is a usage error (exit 2); what the names and values
    mean is checked by the compiler, with located diagnostics (exit 1)."""

    @functools.wraps(command)
    def with_overrides(
        *args: Any,
        defines: tuple[str, ...],
        sets: tuple[str, ...],
        rate_hz: float | None,
        **kwargs: Any,
    ) -> Any:
        kwargs["overrides"] = overrides_from_options(defines, sets, rate_hz)
        return command(*args, **kwargs)

    options = [
        click.option(
            "-D",
            "--define",
            "defines",
            multiple=True,
            metavar="NAME=VALUE",
            help="Override the constant NAME (declared with `const`) by a .beh value: "
            "-D STRIDE=0.14, -D ROBOT='\"robots/x.yaml\"'. Repeatable.",
        ),
        click.option(
            "--set",
            "sets",
            multiple=True,
            metavar="PATH.PARAM=VALUE",
            help="Set a parameter of the instances PATH selects: drive.gain=2, "
            "'step[*].stride=0.14' (every element), step[2].stride=0.1, walk.step[0].stride=0.1 "
            "(inside the group instance walk). Beats arguments and defaults. Repeatable.",
        ),
        click.option(
            "--rate",
            "rate_hz",
            type=Number(),
            default=None,
            metavar="HZ",
            help="Compile for this base rate instead of the graph's `rate`: level divisors "
            "and timeouts follow it.",
        ),
    ]
    for option in reversed(options):
        with_overrides = option(with_overrides)
    return with_overrides  # type: ignore[return-value]


def overrides_from_options(
    defines: Iterable[str], sets: Iterable[str], rate_hz: float | None
) -> Overrides:
    """The option values of `override_options` as an Overrides; click usage error (exit 2)
    for an entry that is not NAME=VALUE or a name given twice."""
    from behgraph.compiler.overrides import Overrides

    return Overrides(
        defines=_assignments(defines, "-D", "NAME=VALUE"),
        sets=_assignments(sets, "--set", "PATH.PARAM=VALUE"),
        rate_hz=rate_hz,
    )


def _assignments(entries: Iterable[str], option: str, form: str) -> dict[str, str]:
    found: dict[str, str] = {}
    for entry in entries:
        name, equals, value = entry.partition("=")
        name = name.strip()
        if not equals or not name or not value.strip():
            raise click.BadParameter(
                f"{entry!r} is not {form}", ctx=_context(), param_hint=f"'{option}'"
            )
        if name in found:
            raise click.BadParameter(
                f"{name} is given twice ({option} {name}={found[name]}, {option} {entry})",
                ctx=_context(),
                param_hint=f"'{option}'",
            )
        found[name] = value.strip()
    return found


def _context() -> click.Context | None:
    return click.get_current_context(silent=True)


def file_access_options(command: Callable[..., Any]) -> Callable[..., Any]:
    """`-I/--include DIR` (repeatable) and `--allow-outside`, handed to the command as one
    `access: FileAccess` argument (the file-access policy of compiler/file_access.py)."""

    @functools.wraps(command)
    def with_access(
        *args: Any, include: tuple[str, ...], allow_outside: bool, **kwargs: Any
    ) -> Any:
        from behgraph.compiler.file_access import FileAccess

        return command(*args, access=FileAccess(tuple(include), allow_outside), **kwargs)

    with_access = click.option(
        "--allow-outside",
        is_flag=True,
        help="Let imports read absolute paths and files outside the graph's directory and -I.",
    )(with_access)
    return click.option(
        "-I",
        "--include",
        "include",
        multiple=True,
        metavar="DIR",
        type=click.Path(exists=True, file_okay=False),
        help="Also look for imports in DIR (repeatable; after the importing file's directory).",
    )(with_access)


def print_diagnostics(result: CompileResult, color: bool | None = None) -> None:
    """Diagnostics to stderr, rustc-style; colour only on a terminal (or with `color`), where
    the quoted source lines are highlighted by the .beh lexer.

    Not on a terminal, the plain text is written at once, byte for byte what rich would print.
    """
    from rich.console import Console

    from behgraph.compiler.render import render

    console = Console(
        stderr=True, highlight=False, soft_wrap=True, force_terminal=color, no_color=color is False
    )
    if not console.is_terminal:
        rendered = [render(diag, result.sources) for diag in result.diagnostics]
        plain = "".join(text.plain for text in rendered)
        if "\t" not in plain:  # rich expands tabs by cell width: leave those rare texts to it
            sys.stderr.write(plain)  # one write: rich's per-text printing is 4x the rendering
            sys.stderr.flush()
            return
    else:
        from behgraph.authoring.lexer import highlight_beh

        rendered = [render(d, result.sources, highlight_beh) for d in result.diagnostics]
    for text in rendered:
        console.print(text, end="")


def counts(diagnostics: Iterable[Diagnostic]) -> str:
    """`1 error, 2 warnings`; only the kinds found (`2 warnings`); `clean` when there are none."""
    found = list(diagnostics)
    errors = sum(d.is_error for d in found)
    warnings = len(found) - errors
    found_kinds = [(n, kind) for n, kind in ((errors, "error"), (warnings, "warning")) if n]
    return ", ".join(f"{n} {kind}{'s' * (n != 1)}" for n, kind in found_kinds) or "clean"


def compile_or_exit(
    path: str,
    *,
    check_impls: bool = True,
    color: bool | None = None,
    library_hint: str = "",
    overrides: Overrides | None = None,
    access: FileAccess | None = None,
) -> CompileResult:
    """Compile `path` (with `overrides`, if any) and print its diagnostics; exit unless it
    gives a schedule.

    Exit 2 if the file cannot be read, 1 on errors or for a library file (no graph). With
    warnings only, a count line follows them and the result is returned. `library_hint`
    ends the message for a library file (what to do instead).
    """
    from behgraph.compiler.errors import CompileError, checked

    impls = known_implementations() if check_impls else None
    result = compile_path(path, impls, overrides, access)
    shown = STDIN_NAME if path == STDIN else path
    try:
        checked(result, shown)
    except CompileError as error:
        report_compile_error(error, color, library_hint)
    print_diagnostics(result, color)
    if result.diagnostics:
        click.echo(f"{shown}: {counts(result.diagnostics)}", err=True)
    return result


def report_compile_error(
    error: CompileError, color: bool | None = None, library_hint: str = ""
) -> NoReturn:
    """Print a graph's diagnostics and exit: 2 unreadable, 1 errors or a library file."""
    print_diagnostics(error.result, color)
    if error.unreadable:
        sys.exit(EXIT_USAGE)
    if error.library:
        fail(f"{error.summary}{library_hint}", EXIT_ERRORS)
    fail(f"{error.path}: {counts(error.diagnostics)}", EXIT_ERRORS)


def expand_paths(paths: Iterable[str]) -> list[str]:
    """Directories become the .beh files below them (sorted; hidden directories skipped)."""
    files: list[str] = []
    for path in paths:
        root = Path(path)
        if path != STDIN and root.is_dir():
            files += sorted(
                str(p)
                for p in root.rglob("*.beh")
                if p.is_file() and not _hidden(p.relative_to(root))
            )
        else:
            files.append(path)
    return files


def _hidden(relative: Path) -> bool:
    return any(part.startswith(".") for part in relative.parts)


def output_file(path: str, option: str = "-o") -> Path:
    """An output file name, refused (exit 2) if it names a directory."""
    if path.endswith(("/", os.sep)) or Path(path).is_dir():
        fail(f"error: {option} {path}: is a directory; give a file name")
    return Path(path)


def prepare_output_dir(path: Path, option: str = "--out") -> None:
    """Create the output directory (and parents) now, before any work; exit 2 if impossible."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        fail(f"error: {option} {path}: exists and is not a directory")
    except OSError as error:
        fail(f"error: {option} {path}: cannot create the directory: {_reason(error)}")
    if not os.access(path, os.W_OK | os.X_OK):
        fail(f"error: {option} {path}: the directory is not writable")


def _reason(error: OSError) -> str:
    return error.strerror or str(error)


class Number(click.ParamType):
    """A finite float within bounds (`nan`, `inf` and out-of-range values are usage errors)."""

    name = "number"

    def __init__(
        self,
        minimum: float | None = None,
        maximum: float | None = None,
        *,
        min_open: bool = False,
    ) -> None:
        self.minimum, self.maximum, self.min_open = minimum, maximum, min_open

    def convert(
        self, value: Any, param: click.Parameter | None, ctx: click.Context | None
    ) -> float:
        try:
            number = float(value)
        except (TypeError, ValueError):
            self.fail(f"{value!r} is not a number", param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value!r} is not a finite number", param, ctx)
        low = self.minimum
        if low is not None and (number <= low if self.min_open else number < low):
            self.fail(f"{value} must be {'>' if self.min_open else '>='} {low:g}", param, ctx)
        if self.maximum is not None and number > self.maximum:
            self.fail(f"{value} must be <= {self.maximum:g}", param, ctx)
        return number


def parse_numbers(text: str, what: str, counts_allowed: range) -> tuple[float, ...]:
    """`1,2.5,-3` -> (1.0, 2.5, -3.0): finite numbers, as many as `counts_allowed` says."""
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise click.BadParameter(
            f"expected comma-separated numbers, got {text!r}", param_hint=what
        ) from None
    if not all(math.isfinite(v) for v in values):
        raise click.BadParameter(f"numbers must be finite, got {text!r}", param_hint=what)
    if len(values) not in counts_allowed:
        wanted = (
            f"{counts_allowed.start}"
            if len(counts_allowed) == 1
            else f"{counts_allowed.start} to {counts_allowed.stop - 1}"
        )
        raise click.BadParameter(f"expected {wanted} numbers, got {len(values)}", param_hint=what)
    return values


@contextmanager
def failures_as_messages(
    what: str, debug: bool, expected: tuple[type[BaseException], ...] = (ValueError, OSError)
) -> Iterator[None]:
    """Turn an exception inside the block into one line and exit 1, never a traceback.

    `expected` failures (a behaviour fault, a bad value, a file problem) are reported as such;
    anything else is a bug in behgraph and says so. With `debug` every exception is re-raised.
    """
    try:
        yield
    except expected as error:
        if debug:
            raise
        fail(f"error: {what} failed: {message_of(error)}", EXIT_ERRORS)
    except Exception as error:
        if debug:
            raise
        fail(
            f"error: {what} failed unexpectedly: {message_of(error)} (this is a bug in behgraph; "
            f"--debug or {DEBUG_ENV}=1 shows the traceback)",
            EXIT_ERRORS,
        )


def message_of(error: BaseException) -> str:
    """An exception as a user reads it: no class name, the file and reason for OS errors."""
    if isinstance(error, OSError) and error.strerror:
        where = f"{error.filename}: " if error.filename else ""
        return f"{where}{error.strerror}"
    return str(error) or "no message"


@contextmanager
def simulated_seconds_bar(
    console: Any, description: str, total: float, decimals: int
) -> Iterator[Callable[[float, float], None]]:
    """A transient bar of simulated seconds; yields its `progress(done, total)` callback."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    spec = f":.{decimals}f"
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn(f"{{task.completed{spec}}}/{{task.total{spec}}} s simulated"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task(description, total=total)

        def progress(done: float, total: float) -> None:
            bar.update(task, completed=done, total=total)

        yield progress


def text_or_json_option(dest: str, help: str | None = None) -> Callable[[Any], Any]:
    """The `--format text|json` option (default text) of the verbs that can print JSON."""
    return click.option(
        "--format",
        dest,
        type=click.Choice(["text", "json"]),
        default="text",
        show_default=True,
        help=help,
    )
