"""The compiler's entry points: text or file in, diagnostics and (if clean) a Schedule out."""

from __future__ import annotations

import gc
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostic, Diagnostics
from behgraph.compiler.elaborate import Elaborator
from behgraph.compiler.expressions import Value
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.graph import Graph
from behgraph.compiler.lints import check_connections, check_priorities, check_unused
from behgraph.compiler.loader import Loader, ParseCache, read_bytes
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.overrides_read import COMMAND_LINE, OverrideInputs, read_overrides
from behgraph.compiler.parse import decode_source
from behgraph.compiler.passes import check_cycles, check_directions, dependencies
from behgraph.compiler.paths import PathParams
from behgraph.compiler.plan import build_schedule
from behgraph.compiler.schedule import Schedule
from behgraph.compiler.span import Span


@dataclass
class CompileResult:
    schedule: Schedule | None
    diagnostics: list[Diagnostic]
    sources: dict[str, str] = field(default_factory=dict)  # file -> text, for rendering
    module: ast.Module | None = None  # the root file's AST (None on a syntax error)
    graph: Graph | None = None
    unreadable: bool = False  # the root file itself could not be read (not: was not text)
    imported: list[ast.Module] = field(default_factory=list)  # the imports' ASTs, as loaded
    constants: dict[str, Value | None] = field(default_factory=dict)  # None: did not evaluate

    @property
    def ok(self) -> bool:
        return self.schedule is not None and not any(d.is_error for d in self.diagnostics)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]


def compile_text(
    text: str,
    path: str = "<string>",
    *,
    known_impls: Iterable[str] | None = None,
    overrides: Overrides | None = None,
    cache: ParseCache | None = None,
    access: FileAccess | None = None,
) -> CompileResult:
    """Check and plan a graph given as text; imports are relative to `path`'s directory, and
    `access` (default: the graph's directory only) says which files imports may read. `cache`
    (an editor's) reuses the parses of unchanged files and supplies unsaved buffers."""
    diags = Diagnostics()
    loader = Loader(diags, cache, access)
    impls = frozenset(known_impls) if known_impls is not None else None
    try:
        with _no_garbage_collection():
            return _compile(text, path, impls, diags, loader, overrides)
    except RecursionError:
        diags.error("E005", "input nested too deeply", _start(path))
    except Exception as exc:  # the last line of defence: report, never a traceback
        diags.error(
            "E999",
            f"internal compiler error: {type(exc).__name__}: {exc}",
            _start(path),
            hint="this is a bug in behgraph; please report it with the file that caused it",
        )
    return CompileResult(None, _finish(diags, loader), loader.sources)


def compile_file(
    path: str,
    *,
    known_impls: Iterable[str] | None = None,
    overrides: Overrides | None = None,
    access: FileAccess | None = None,
) -> CompileResult:
    """Compile the file `path`; `access` is the file-access policy of its imports (`-I DIR`,
    `--allow-outside`: compiler/file_access.py)."""
    data, problem = read_bytes(path)
    if data is None:
        return CompileResult(None, [problem] if problem else [], unreadable=True)
    return compile_bytes(data, path, known_impls=known_impls, overrides=overrides, access=access)


def compile_bytes(
    data: bytes,
    name: str = "<stdin>",
    *,
    known_impls: Iterable[str] | None = None,
    overrides: Overrides | None = None,
    access: FileAccess | None = None,
) -> CompileResult:
    """Compile raw bytes shown as `name` (a file's path, or `<stdin>`): invalid UTF-8 or a NUL
    byte is E004 and too much is E006; imports are relative to `name`'s directory (for
    `<stdin>`, the current directory)."""
    text, problem = decode_source(data, name)
    if problem is not None:
        return CompileResult(None, [problem])
    assert text is not None
    return compile_text(text, name, known_impls=known_impls, overrides=overrides, access=access)


def _compile(
    text: str,
    path: str,
    impls: frozenset[str] | None,
    diags: Diagnostics,
    loader: Loader,
    overrides: Overrides | None,
) -> CompileResult:
    inputs = _read_overrides(overrides, diags, loader)
    before_loading = len(diags.items)
    root = loader.load_root(text, path)
    if root is None:
        return CompileResult(None, _finish(diags, loader), loader.sources)
    if any(d.is_error for d in diags.items[before_loading:]) and not loader.imported:
        return CompileResult(None, _finish(diags, loader), loader.sources, root, imported=[])
    if _is_empty(root):
        diags.warning(
            "W001",
            "the file declares nothing",
            _start(path),
            hint="a .beh file holds declarations, instances and edges; see docs/language.md",
        )
    paths = PathParams(loader.access, diags)
    elaborator = Elaborator(root, loader.imported, diags, impls, inputs, paths)
    graph = elaborator.run()
    if elaborator.too_large:  # nothing was built: the lints would only repeat that
        return CompileResult(
            None,
            _finish(diags, loader),
            loader.sources,
            root,
            imported=loader.imported,
            constants=elaborator.const_values,
        )
    check_connections(graph, diags)
    check_priorities(graph, diags)
    check_unused(root, elaborator.used_names, diags, elaborator.is_graph)
    deps = dependencies(graph)
    check_directions(graph, deps, diags)
    orders = check_cycles(graph, deps, diags)
    schedule = None
    if not diags.has_errors and elaborator.is_graph:
        if elaborator.overrides is not None:
            graph.overrides = elaborator.overrides.applied(graph.base_rate_hz)
        schedule = build_schedule(graph, orders)
    return CompileResult(
        schedule,
        _finish(diags, loader),
        loader.sources,
        root,
        graph,
        imported=loader.imported,
        constants=elaborator.const_values,
    )


def _read_overrides(
    overrides: Overrides | None, diags: Diagnostics, loader: Loader
) -> OverrideInputs | None:
    """The overrides as the pseudo-file `<command line>`, shown before the root file."""
    if overrides is None or overrides.empty:
        return None
    inputs = read_overrides(overrides, diags)
    loader.sources[COMMAND_LINE] = inputs.text
    return inputs


@contextmanager
def _no_garbage_collection() -> Iterator[None]:
    """The compiler builds many small objects that all stay alive until it returns; the cyclic
    collector would only rescan them again and again (it doubled the time of large graphs).

    On the way out they are handed to the oldest generation (freeze, then unfreeze) instead of
    being traversed all at once by the first young collection: the compiler makes no reference
    cycles, so what it drops is freed by reference counting anyway. Skipped if the program has
    frozen objects of its own (unfreezing would release them too)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()


def _is_empty(module: ast.Module) -> bool:
    parts = (
        module.imports,
        module.rates,
        module.levels,
        module.consts,
        module.behaviours,
        module.groups,
        module.instances,
        module.edges,
        module.table_edges,
        module.priorities,
    )
    return not any(parts)


def _finish(diags: Diagnostics, loader: Loader) -> list[Diagnostic]:
    """Deduplicated; errors before warnings, each in reading order (the root file first, then
    its imports as loaded). A diagnostic in an imported file notes the import that read it."""
    rank = {file: k for k, file in enumerate(loader.sources)}

    def key(diag: Diagnostic) -> tuple[bool, int, str, int, int, str]:
        span = diag.span
        if span is None:
            return (not diag.is_error, -1, "", 0, 0, diag.code)
        where = (rank.get(span.file, len(rank)), span.file, span.line, span.col)
        return (not diag.is_error, *where, diag.code)

    unique: dict[tuple[str, object, str], Diagnostic] = {}
    for diag in sorted(diags.items, key=key):
        span = diag.span  # as a tuple: a Span hashes in Python, slow for 100,000 diagnostics
        where = (
            None if span is None else (span.file, span.line, span.col, span.end_line, span.end_col)
        )
        unique.setdefault((diag.code, where, diag.message), diag)
    for diag in unique.values():
        _note_import(diag, loader.imported_from)
    return list(unique.values())


def _note_import(diag: Diagnostic, imported_from: dict[str, Span]) -> None:
    file = diag.span.file if diag.span is not None else None
    seen: set[str] = set()
    while file in imported_from and file not in seen:
        seen.add(file)
        via = imported_from[file]
        diag.notes.append(f"imported from {via.file}:{via.line}")
        file = via.file


def _start(path: str) -> Span:
    return Span(file=path, line=1, col=1, end_line=1, end_col=2)
