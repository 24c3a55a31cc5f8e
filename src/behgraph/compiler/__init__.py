"""The .beh compiler: parse, check and plan. `compile_file` / `compile_text` / `compile_bytes`
(raw bytes such as standard input) are the entry points.

Imports are lazy so that `behgraph.compiler.schedule` (the runtime's contract) stays cheap to
import and never pulls in lark.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from behgraph.compiler.diagnostics import Diagnostic, Severity
    from behgraph.compiler.pipeline import (
        CompileResult,
        compile_bytes,
        compile_file,
        compile_text,
    )

__all__ = [
    "CompileResult",
    "Diagnostic",
    "Severity",
    "compile_bytes",
    "compile_file",
    "compile_text",
]

_HOMES = {
    "CompileResult": "behgraph.compiler.pipeline",
    "compile_bytes": "behgraph.compiler.pipeline",
    "compile_file": "behgraph.compiler.pipeline",
    "compile_text": "behgraph.compiler.pipeline",
    "Diagnostic": "behgraph.compiler.diagnostics",
    "Severity": "behgraph.compiler.diagnostics",
}


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'behgraph.compiler' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(home), name)
