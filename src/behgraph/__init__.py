"""behgraph: a declarative language for robot behaviour graphs, its compiler and its runtime.

    import behgraph
    schedule = behgraph.compile("graphs/lauron.beh")
    run = behgraph.run(schedule, seconds=10)       # run.summary, run.trace (a DataFrame)

`compile`, `run`, `Run`, `Overrides`, `CompileError` and `load_recording` are loaded on first
use, so importing behgraph stays cheap (docs/python.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from behgraph.api import Run, compile, run
    from behgraph.compiler.errors import CompileError
    from behgraph.compiler.overrides import Overrides
    from behgraph.runtime.recording_table import load_frame as load_recording

__version__ = "0.1.0"
__all__ = ["CompileError", "Overrides", "Run", "compile", "load_recording", "run"]

_HOMES = {  # name -> (module, attribute)
    "compile": ("behgraph.api", "compile"),
    "run": ("behgraph.api", "run"),
    "Run": ("behgraph.api", "Run"),
    "CompileError": ("behgraph.compiler.errors", "CompileError"),
    "Overrides": ("behgraph.compiler.overrides", "Overrides"),
    "load_recording": ("behgraph.runtime.recording_table", "load_frame"),  # -> pandas DataFrame
}


def __getattr__(name: str) -> Any:
    """Lazy exports: `import behgraph` stays cheap."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'behgraph' has no attribute {name!r}")
    import importlib

    module, attribute = home
    return getattr(importlib.import_module(module), attribute)
