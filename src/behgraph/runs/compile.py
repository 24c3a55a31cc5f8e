"""Compiling a graph for a run: once, checked against the catalogs, or CompileError.

    schedule = compile_graph("graphs/lauron.beh", Overrides.of(defines={"COORDINATED": False}))
    schedule = compiled("graphs/lauron.beh", overrides)   # the same, cached for this process

`compiled` keeps one Schedule per distinct (graph, overrides) in the process, so an experiment
of many runs compiles each of its graph variants once (a parallel worker is handed its parent's
with `install`).
"""

from __future__ import annotations

from pathlib import Path

from behgraph.compiler.errors import checked
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.schedule import Schedule

CacheKey = tuple[str, str]
_CACHE: dict[CacheKey, Schedule] = {}


def compile_graph(graph: str | Path, overrides: Overrides | None = None) -> Schedule:
    """The graph's Schedule with `overrides` compiled in (CompileError if it has none)."""
    from behgraph.catalogs import implementation_names
    from behgraph.compiler.pipeline import compile_file

    result = compile_file(str(graph), known_impls=implementation_names(), overrides=overrides)
    return checked(result, str(graph))


def cache_key(graph: str | Path, overrides: Overrides | None) -> CacheKey:
    return str(graph), (overrides or Overrides()).model_dump_json()


def compiled(graph: str | Path, overrides: Overrides | None = None) -> Schedule:
    """`compile_graph`, once per (graph, overrides) in this process."""
    key = cache_key(graph, overrides)
    if key not in _CACHE:
        _CACHE[key] = compile_graph(graph, overrides)
    return _CACHE[key]


def install(schedules: dict[CacheKey, Schedule]) -> None:
    """Use these compiled schedules (a parallel worker gets its parent's, compiled once)."""
    _CACHE.update(schedules)
