"""The one "did not compile" exception, and the one decision of when a compile failed.

    from behgraph.compiler.errors import CompileError, checked
    schedule = checked(compile_file(path), path)     # the Schedule, or CompileError

A `CompileError` carries the whole `CompileResult` (diagnostics and the sources they point into)
and renders them rustc-style: `str(error)` is a summary line followed by every diagnostic.
The CLI prints the same diagnostics in colour (`behgraph.cli.common.compile_or_exit`); runs,
experiments, replay and the Python API raise or catch this one type.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from behgraph.compiler.diagnostics import Diagnostic
    from behgraph.compiler.pipeline import CompileResult
    from behgraph.compiler.schedule import Schedule


class CompileError(ValueError):
    """A graph gave no runnable Schedule: it has errors, could not be read, or is a library."""

    def __init__(self, result: CompileResult, path: str) -> None:
        self.result = result
        self.path = path
        super().__init__(f"{self.summary}\n{self.render()}".rstrip())

    @property
    def diagnostics(self) -> list[Diagnostic]:
        return self.result.diagnostics

    @property
    def sources(self) -> dict[str, str]:
        return self.result.sources

    @property
    def errors(self) -> list[Diagnostic]:
        return self.result.errors

    @property
    def unreadable(self) -> bool:
        """The file itself could not be read (the CLI's exit 2, not 1)."""
        return self.result.unreadable

    @property
    def library(self) -> bool:
        """The file checked clean but declares no graph (`plant = ...`), so nothing can run."""
        return not self.result.errors and not self.result.unreadable

    @property
    def summary(self) -> str:
        if self.library:
            return f"{self.path}: a library file (no graph) has no schedule"
        count = len(self.errors)
        return f"{self.path} does not compile ({count} error{'s' * (count != 1)})"

    def render(self) -> str:
        """Every diagnostic, plain text, as `beh lint` prints it without a terminal."""
        from behgraph.compiler.render import render_plain

        return "".join(render_plain(d, self.result.sources) for d in self.result.diagnostics)


def checked(result: CompileResult, path: str) -> Schedule:
    """The result's Schedule, or CompileError when there is none or any error."""
    if result.schedule is None or result.errors:
        raise CompileError(result, path)
    return result.schedule
