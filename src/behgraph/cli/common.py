"""What every `beh` verb shares: exit statuses, reading and compiling a file, option types.

Exit status of every verb (docs/language.md): 0 ok, 1 errors in the input, 2 a usage error
or a file that cannot be read or written.
"""

from __future__ import annotations

import functools
import json
import math
import os
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn, Protocol, TypeVar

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
            help="Set a parameter of the instances PATH selects: drive.stride=0.12, "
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
    """An output file name, refused (exit 2) if it names a directory, or is `-` (standard
    output: only `beh compile` writes there, without -o)."""
    if path == STDIN:
        fail(f"error: {option} -: give a file name (this verb writes a file, not to stdout)")
    if not path:
        fail(f"error: {option} '': an empty path names no file; give a file name")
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


class GivenPath(click.Path):
    """click.Path without the empty path, which pathlib reads as `.`: `beh fmt "$FILE"` with an
    unset FILE rewrote every .beh file below the current directory."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if value == "":
            self.fail("an empty path names no file; give a file or directory", param, ctx)
        return super().convert(value, param, ctx)


class Integer(click.IntRange):
    """A whole number within bounds: `'abc' is not a valid integer` (click's IntRange says
    "not a valid integer range")."""

    name = "integer"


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
    if isinstance(error, UnicodeDecodeError):
        return f"not UTF-8 text (byte {error.start}); is this a binary file?"
    return str(error) or "no message"


PROGRESS_MODES = ("auto", "bar", "lines", "json")
PROGRESS_EVERY_S = 5.0  # simulated seconds between progress lines off a terminal
MAX_PROGRESS_LINES = 100  # a long experiment prints at most about this many lines


class ProgressCallback(Protocol):
    """`progress(done, total, figures)`: simulated seconds done and in total, and optionally
    the figures so far (`distance_m`, `falls`, ...)."""

    def __call__(
        self, done: float, total: float, figures: Mapping[str, float] | None = None
    ) -> None: ...


def progress_options(command: Command) -> Command:
    """`--progress auto|bar|lines|json` and `--progress-every S` of the long-running verbs."""
    command = click.option(
        "--progress-every",
        "progress_every",
        type=Number(0.01, 1e6),
        default=PROGRESS_EVERY_S,
        show_default=True,
        metavar="S",
        help="simulated seconds between progress lines (--progress lines / json)",
    )(command)
    return click.option(
        "--progress",
        "progress_mode",
        type=click.Choice(PROGRESS_MODES),
        default="auto",
        show_default=True,
        help="auto: a bar on a terminal, else a line every few simulated seconds; "
        "json: those lines as JSON (on stderr)",
    )(command)


@contextmanager
def simulated_seconds_bar(
    console: Any,
    description: str,
    total: float,
    decimals: int,
    mode: str = "auto",
    every: float = PROGRESS_EVERY_S,
) -> Iterator[ProgressCallback]:
    """Progress in simulated seconds; yields its `progress(done, total, figures)` callback.

    On a terminal (mode auto) a transient rich bar; off one (CI, a pipe) or with mode lines /
    json, a line on stderr each time another `every` simulated seconds are done (at most about
    MAX_PROGRESS_LINES in all) and at the end, with the figures so far:

        running lauron.beh: 5.0/20.0 s simulated · distance 0.213 m · falls 0
        {"progress": "running lauron.beh", "t": 5.0, "total": 20.0, "distance_m": 0.213, ...}
    """
    if mode == "auto":
        mode = "bar" if console.is_terminal else "lines"
    if mode != "bar":
        yield ProgressLines(description, decimals, as_json=mode == "json", every=every)
        return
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

        def progress(done: float, total: float, figures: Mapping[str, float] | None = None) -> None:
            bar.update(task, completed=done, total=total)

        yield progress


class ProgressLines:
    """The progress callback off a terminal: a text or JSON line now and then (see above)."""

    def __init__(self, description: str, decimals: int, as_json: bool, every: float) -> None:
        self.description = description
        self.decimals = max(decimals, _decimals_of(every))
        self.as_json = as_json
        self.every = every
        self.next_at = 0.0  # print when this many simulated seconds are done
        self.finished = False

    def __call__(
        self, done: float, total: float, figures: Mapping[str, float] | None = None
    ) -> None:
        at_end = done >= total - 1e-9
        if self.finished or (done < self.next_at and not at_end):
            return
        step = max(self.every, total / MAX_PROGRESS_LINES)
        self.next_at = (math.floor(done / step + 1e-9) + 1) * step
        self.finished = at_end
        click.echo(self.line(done, total, dict(figures or {})), err=True)

    def line(self, done: float, total: float, figures: dict[str, float]) -> str:
        if "falls" in figures:
            figures["falls"] = int(figures["falls"])
        if self.as_json:
            rounded = {k: round(v, 4) if isinstance(v, float) else v for k, v in figures.items()}
            record = {"progress": self.description, "t": round(done, 3), "total": round(total, 3)}
            return json.dumps(record | rounded)
        text = f"{self.description}: {done:.{self.decimals}f}/{total:.{self.decimals}f} s simulated"
        if "distance_m" in figures:
            distance = round(figures["distance_m"], 3) + 0.0  # never -0.000
            text += f" · distance {distance:.3f} m"
        for name, value in figures.items():
            if name != "distance_m":
                text += f" · {name.replace('_', ' ')} {value}"
        return text


def _decimals_of(value: float) -> int:
    """The decimals that show `value` exactly (0.25 -> 2), at most 6."""
    return next((k for k in range(7) if abs(round(value, k) - value) < 1e-9), 6)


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
