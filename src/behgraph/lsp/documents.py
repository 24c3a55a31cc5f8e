"""The server's state: the open files' texts, one analysis (a compilation and its symbol
table) per open file, and the parse cache that makes a re-check after an edit cheap: only the
changed file is parsed again, unchanged imports are reused, unsaved buffers are read instead of
the files on disk."""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

from behgraph.compiler import ast
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.loader import ParseCache
from behgraph.compiler.parse import parse_recovering
from behgraph.compiler.pipeline import CompileResult, compile_text
from behgraph.compiler.symbols import SymbolIndex, build_index

# With syntax errors, the broken statements are missing from what is checked: these may only
# say so (an unknown name declared there, an input wired there left unconnected, …).
MAYBE_FROM_MISSING_STATEMENTS = frozenset(
    ("W001", "E101", "E102", "E103", "E104", "E105", "E107", "E111", "E305", "E307", "E311",
     "W101", "W102", "W103", "W301", "W303")
)  # fmt: skip


@dataclass
class Analysis:
    path: str
    text: str
    result: CompileResult

    @cached_property
    def index(self) -> SymbolIndex:
        """Built on the first query, not for diagnostics: a check after an edit skips it."""
        return build_index(self.modules, self.result.sources)

    @property
    def modules(self) -> list[ast.Module]:
        root = self.result.module
        return [root, *self.result.imported] if root is not None else []

    def module_of(self, path: str) -> ast.Module | None:
        return next((m for m in self.modules if m.file == path), None)

    @property
    def files(self) -> set[str]:
        return set(self.result.sources)


class OpenFiles:
    def __init__(self, known_impls: Iterable[str] | None = None) -> None:
        self.cache = ParseCache()
        self.known_impls = frozenset(known_impls) if known_impls is not None else None
        self.analyses: dict[str, Analysis] = {}  # the latest, per open file
        self.parsed: dict[str, Analysis] = {}  # the latest whose root parsed: for queries

    @property
    def texts(self) -> dict[str, str]:
        return self.cache.buffers

    def open(self, path: str, text: str) -> None:
        self.texts[os.path.normpath(path)] = text

    def close(self, path: str) -> None:
        path = os.path.normpath(path)
        self.texts.pop(path, None)
        self.analyses.pop(path, None)
        self.parsed.pop(path, None)

    def check(self, path: str) -> Analysis:
        path = os.path.normpath(path)
        text = self.texts.get(path, "")
        result = compile_text(text, path, known_impls=self.known_impls, cache=self.cache)
        if result.module is None and not result.unreadable:
            result = self._check_the_rest(text, path, result)
        analysis = Analysis(path, text, result)
        self.analyses[path] = analysis
        if result.module is not None:
            self.parsed[path] = analysis
        return analysis

    def _check_the_rest(self, text: str, path: str, broken: CompileResult) -> CompileResult:
        """A file with syntax errors: its syntax errors, and what checking the statements that
        parse can still find, except what may follow from the broken ones being missing."""
        _, _, rest = parse_recovering(text, path)
        if rest is None:
            return broken
        checked = compile_text(rest, path, known_impls=self.known_impls, cache=self.cache)
        if checked.module is None:
            return broken
        kept = [d for d in checked.diagnostics if d.code not in MAYBE_FROM_MISSING_STATEMENTS]
        sources = {**checked.sources, path: text}
        return dataclasses.replace(
            checked, schedule=None, diagnostics=[*broken.diagnostics, *kept], sources=sources
        )

    def affected_by(self, path: str) -> list[str]:
        """`path` (if open) and every open file whose last check read it."""
        path = os.path.normpath(path)
        found = [path] if path in self.texts else []
        for other, analysis in self.analyses.items():
            if other != path and other in self.texts and path in analysis.files:
                found.append(other)
        return found

    def for_queries(self, path: str) -> Analysis | None:
        """The latest analysis of `path` with a syntax tree: while a line is half typed, the
        names, types and ports of the last version that parsed."""
        path = os.path.normpath(path)
        return self.parsed.get(path) or self.analyses.get(path)

    def all_indexes(self) -> list[SymbolIndex]:
        return [analysis.index for analysis in self.parsed.values()]

    def readers_of(self, declared_in: str, roots: Iterable[str]) -> list[SymbolIndex]:
        """The symbol tables of the .beh files below `roots` (open or not) that read
        `declared_in`: what a rename of a name declared there must edit too."""
        found: list[SymbolIndex] = []
        folders = tuple(roots)
        workspace = FileAccess(search_path=folders)  # imports may reach across the workspace
        for path in _beh_files(folders):
            analysis = self.for_queries(path)
            if analysis is None:
                try:
                    text = Path(path).read_text(encoding="utf-8")
                except (OSError, UnicodeDecodeError):
                    continue
                result = compile_text(
                    text, path, known_impls=self.known_impls, cache=self.cache, access=workspace
                )
                analysis = Analysis(path, text, result)
            if declared_in in analysis.files:
                found.append(analysis.index)
        return found


_SKIPPED_FOLDERS = frozenset({".git", ".venv", "node_modules", "__pycache__", "results", "build"})
MAX_WORKSPACE_FILES = 500


def _beh_files(roots: Iterable[str]) -> list[str]:
    found: list[str] = []
    for root in roots:
        for folder, subfolders, names in os.walk(root):
            subfolders[:] = sorted(d for d in subfolders if d not in _SKIPPED_FOLDERS)
            found += [os.path.join(folder, n) for n in sorted(names) if n.endswith(".beh")]
            if len(found) >= MAX_WORKSPACE_FILES:
                return found[:MAX_WORKSPACE_FILES]
    return found
