"""behgraph: a declarative language for robot behaviour graphs, its compiler and its runtime.

    import behgraph
    schedule = behgraph.compile("graphs/lauron.beh")
    run = behgraph.run(schedule, seconds=10)       # run.summary, run.trace (a DataFrame)

`compile`, `run`, `Run`, `Overrides` and `CompileError` are loaded on first use, so importing
behgraph stays cheap (docs/python.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from behgraph.api import Run, compile, run
    from behgraph.compiler.errors import CompileError
    from behgraph.compiler.overrides import Overrides

__version__ = "0.1.0"
__all__ = ["CompileError", "Overrides", "Run", "compile", "run"]

_HOMES = {
    "compile": "behgraph.api",
    "run": "behgraph.api",
    "Run": "behgraph.api",
    "CompileError": "behgraph.compiler.errors",
    "Overrides": "behgraph.compiler.overrides",
}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'behgraph' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(home), name)
