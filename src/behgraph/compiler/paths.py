"""`path` parameters: a string that names a file, resolved and checked when the graph compiles.

A behaviour (or group) declares `param robot: path = "";`. The string a `path` parameter gets is

- resolved like an import, relative to the directory of the file whose string literal wrote it
  (the file of the argument or default, or of the constant the argument names), else the first
  search-path directory (`-I DIR`) holding it. A string from the command line (`-D`, `--set`,
  `--robot`) is the user's own: relative to the current directory, and allowed anywhere;
- checked by the file-access policy of compiler/file_access.py: a regular file (never opened
  if not: no FIFO, device or directory), at most MAX_PATH_FILE_BYTES, inside the graph's root
  directory or the search path unless `--allow-outside` (E121 refused, E122 missing, unreadable
  or too large), named in the message but never read, let alone quoted;
- recorded (a PathValue) relative to the graph's root directory with `/` separators
  (`robots/arachne/arachne.urdf`: the same schedule from every checkout), or as an absolute
  path when the file lies outside the root (a `-I` directory elsewhere, `--allow-outside`, the
  command line). The Schedule lists the instance's path parameters (`Instance.paths`) and the
  runtime joins them to the root again (file_access.graph_root).

"" is no file: it stays "" and is not checked (the walking behaviours read it as the built-in
robot). docs/language.md ("Path parameters") states the rule; tests/test_path_params.py pins it.
"""

from __future__ import annotations

import os

from behgraph.compiler.diagnostics import Diagnostics, Label
from behgraph.compiler.expressions import Text, Value
from behgraph.compiler.file_access import FileAccess, NotRegular, Refused, read_regular_prefix
from behgraph.compiler.overrides_read import COMMAND_LINE
from behgraph.compiler.span import Span

MAX_PATH_FILE_BYTES = 16 * 1024 * 1024  # the largest file a behaviour reads (a URDF)

_REFUSED_HINT = (
    "a path parameter names a file inside the graph's directory; add a directory with `-I DIR`, "
    "or pass `--allow-outside` to read files anywhere"
)


class PathValue(str):
    """A resolved `path` parameter, as the Schedule records it: passed on unchanged through a
    group's `path` parameter (it is not resolved twice)."""


class PathParams:
    """Resolves the `path` parameters of one compilation under its file-access policy; every
    refusal is reported to `diags` once per parameter value."""

    def __init__(self, access: FileAccess, diags: Diagnostics) -> None:
        self.access = access
        self.diags = diags
        self.root = access.roots[0]
        # by the literal that wrote the value: the instances of an array (`kin[6]`) share one
        self._resolved: dict[tuple[str, Span], PathValue] = {}

    def resolve(self, value: Value, param: str, where: Span) -> PathValue:
        """The PathValue of the string `value` (already checked to be a string) given to the
        parameter `param` at `where`. A refused or missing file is reported at the literal that
        wrote it (each literal once) and kept as written, so that nothing cascades from it."""
        assert isinstance(value, str)
        if isinstance(value, PathValue) or value == "":
            return PathValue(value)
        written = value.span if isinstance(value, Text) else where
        key = (str(value), written)
        if key not in self._resolved:
            self._resolved[key] = self._checked(value, param, written, where)
        return self._resolved[key]

    def _checked(self, value: str, param: str, written: Span, where: Span) -> PathValue:
        try:
            path = self._locate(value, written.file)
            if written.file != COMMAND_LINE:
                self.access.check(value, path)
            _check_file(path)
        except Refused as exc:
            problem, hint = f"refused: {exc}", _refused_hint(exc)
            self._report("E121", param, value, problem, written, where, hint)
            return PathValue(value)
        except OSError as exc:
            hint = _missing_hint(written.file)
            self._report("E122", param, value, _unreadable(exc), written, where, hint)
            return PathValue(value)
        return PathValue(self._recorded(path))

    def _locate(self, name: str, origin: str) -> str:
        if origin.startswith("<"):  # the command line, or a graph given as text: the cwd
            return os.path.normpath(name)
        return self.access.resolve(name, os.path.dirname(origin))

    def _recorded(self, path: str) -> str:
        real = os.path.realpath(path)
        if real == self.root or not real.startswith(self.root.rstrip(os.sep) + os.sep):
            return real
        return os.path.relpath(real, self.root).replace(os.sep, "/")

    def _report(
        self, code: str, param: str, name: str, problem: str, written: Span, where: Span, hint: str
    ) -> None:
        given = [Label(span=where, message=f"given to `{param}` here")] if where != written else []
        self.diags.error(
            code,
            f"path parameter: the file `{name}` {problem}",
            written,
            label="a path",
            labels=given,
            hint=hint,
        )


def _check_file(path: str) -> None:
    """A regular file of at most MAX_PATH_FILE_BYTES that opens (never blocking; not read)."""
    read_regular_prefix(path, 0)
    if os.stat(path).st_size > MAX_PATH_FILE_BYTES:
        raise _TooLarge


class _TooLarge(OSError):
    strerror = f"is larger than {MAX_PATH_FILE_BYTES} bytes"


def _unreadable(exc: OSError) -> str:
    if isinstance(exc, _TooLarge):
        return str(exc.strerror)
    if isinstance(exc, FileNotFoundError):
        return "does not exist"
    return f"cannot be read ({exc.strerror or type(exc).__name__})"


def _refused_hint(exc: Refused) -> str:
    if isinstance(exc, NotRegular):
        return "a path parameter names a file (not a directory, FIFO or device)"
    return _REFUSED_HINT


def _missing_hint(origin: str) -> str:
    if origin.startswith("<"):
        return "a path given on the command line is relative to the current directory"
    return "a path is relative to the file that writes it, like an import (then `-I` dirs)"
