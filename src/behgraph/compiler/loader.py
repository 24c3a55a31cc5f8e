"""Reading .beh files and following their imports (relative to the importing file)."""

from __future__ import annotations

import errno
import hashlib
import os
from collections import OrderedDict

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostic, Diagnostics, Label, error
from behgraph.compiler.parse import MAX_FILE_BYTES, decode_source, parse_text
from behgraph.compiler.span import Span


def read_bytes(path: str) -> tuple[bytes | None, Diagnostic | None]:
    """The bytes of a file, or the diagnostic saying why it cannot be read at all."""
    try:
        with open(path, "rb") as handle:
            return handle.read(MAX_FILE_BYTES + 1), None  # bounded: the path may be a device
    except OSError as exc:
        return None, _unreadable(path, exc, None)


def read_source(path: str) -> tuple[str | None, Diagnostic | None]:
    """The text of a file, or the diagnostic saying why it cannot be read or is not text."""
    data, problem = read_bytes(path)
    if data is None:
        return None, problem
    return decode_source(data, path)


def _unreadable(path: str, exc: OSError, span: Span | None) -> Diagnostic:
    where = span or Span(file=path, line=1, col=1, end_line=1, end_col=1)
    if exc.errno == errno.ELOOP:
        return error(
            "E109",
            f"`{path}` is a symlink loop",
            where,
            hint="the link points (through other links) back at itself",
        )
    if isinstance(exc, FileNotFoundError):
        if span is None:  # the file asked for by name, not an import
            return error(
                "E108",
                f"no such file `{path}`",
                where,
                hint=_missing_file_hint(path),
            )
        return error(
            "E108",
            f"no such file `{path}`",
            where,
            label="imported here",
            hint="an import is relative to the file that contains it",
        )
    if isinstance(exc, IsADirectoryError):
        return error("E108", f"`{path}` is a directory, not a .beh file", where)
    reason = exc.strerror or type(exc).__name__
    return error("E108", f"cannot read `{path}`: {reason}", where)


class ParseCache:
    """What an editor keeps between compilations: the parsed files by path and content hash
    (a re-check after an edit parses only the changed file) and the texts of unsaved buffers,
    read instead of the files on disk. The cached modules are shared: the compiler never
    changes an AST."""

    def __init__(self, max_files: int = 256) -> None:
        self.buffers: dict[str, str] = {}  # normalised path -> the editor's text
        self._parsed: OrderedDict[tuple[str, bytes], tuple[ast.Module | None, list[Diagnostic]]]
        self._parsed = OrderedDict()
        self._max_files = max_files

    def buffer(self, path: str) -> str | None:
        return self.buffers.get(os.path.normpath(path)) if self.buffers else None

    def parse(self, text: str, path: str) -> tuple[ast.Module | None, list[Diagnostic]]:
        key = (path, hashlib.blake2b(text.encode(), digest_size=16).digest())
        found = self._parsed.get(key)
        if found is None:
            found = parse_text(text, path)
            self._parsed[key] = found
            if len(self._parsed) > self._max_files:
                self._parsed.popitem(last=False)
        else:
            self._parsed.move_to_end(key)
        module, problems = found
        return module, [problem.model_copy(deep=True) for problem in problems]


class Loader:
    """Parses a root text and every file it imports, transitively, each file once."""

    def __init__(self, diags: Diagnostics, cache: ParseCache | None = None) -> None:
        self.diags = diags
        self.cache = cache
        self.sources: dict[str, str] = {}
        self.imported: list[ast.Module] = []
        self.imported_from: dict[str, Span] = {}  # an imported file -> the import that read it
        self._loaded: set[str] = set()

    def load_root(self, text: str, path: str) -> ast.Module | None:
        self.sources[path] = text
        module = self._parse(text, path)
        if module is None:
            return None
        real = _real(path)
        self._loaded.add(real)
        self._follow(module, [real], [path])
        return module

    def _parse(self, text: str, path: str) -> ast.Module | None:
        module, problems = (self.cache or _NO_CACHE).parse(text, path)
        self.diags.items.extend(problems)
        return module

    def _follow(self, module: ast.Module, stack: list[str], shown: list[str]) -> None:
        base = os.path.dirname(module.file) if not module.file.startswith("<") else ""
        for imp in module.imports:
            path = os.path.normpath(os.path.join(base, imp.path))
            real = _real(path)
            if real in stack:
                chain = " -> ".join(f"`{p}`" for p in [*shown[stack.index(real) :], path])
                self.diags.error(
                    "E109",
                    f"import cycle: {chain}",
                    imp.span,
                    hint="move the shared declarations into a file both import",
                )
                continue
            if real in self._loaded:
                continue
            self._loaded.add(real)
            child = self._load_file(path, imp)
            if child is not None:
                self.imported.append(child)
                self._follow(child, [*stack, real], [*shown, path])

    def _load_file(self, path: str, imp: ast.Import) -> ast.Module | None:
        self.imported_from[path] = imp.span
        buffer = self.cache.buffer(path) if self.cache is not None else None
        if buffer is not None:
            self.sources[path] = buffer
            return self._parse(buffer, path)
        try:
            with open(path, "rb") as handle:
                data = handle.read(MAX_FILE_BYTES + 1)  # bounded: the path may be a device
        except OSError as exc:
            self.diags.items.append(_unreadable(path, exc, imp.span))
            return None
        text, problem = decode_source(data, path)
        if problem is not None:
            problem.labels.append(Label(span=imp.span, message="imported here"))
            self.diags.items.append(problem)
            return None
        assert text is not None
        self.sources[path] = text
        return self._parse(text, path)


class _Uncached:
    def parse(self, text: str, path: str) -> tuple[ast.Module | None, list[Diagnostic]]:
        return parse_text(text, path)


_NO_CACHE = _Uncached()


def _missing_file_hint(path: str) -> str:
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        return f"the folder `{folder}` does not exist either; check the path"
    if os.path.isabs(path):
        return "check the file name"
    try:
        cwd = os.getcwd()
    except OSError:
        cwd = "?"
    return f"check the path: it is relative to the current directory (`{cwd}`)"


def _real(path: str) -> str:
    if path.startswith("<"):
        return path
    try:
        return os.path.realpath(path)
    except (OSError, ValueError):
        return os.path.abspath(path)
