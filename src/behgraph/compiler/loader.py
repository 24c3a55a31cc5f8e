"""Reading .beh files and following their imports (relative to the importing file, then the
search path; the file-access policy of compiler/file_access.py decides what may be read)."""

from __future__ import annotations

import errno
import hashlib
import os
from collections import OrderedDict
from collections.abc import Iterator

from behgraph.compiler import ast
from behgraph.compiler.diagnostics import Diagnostic, Diagnostics, Label, error
from behgraph.compiler.file_access import (
    FileAccess,
    NotRegular,
    Refused,
    TooLarge,
    read_regular_prefix,
)
from behgraph.compiler.parse import MAX_FILE_BYTES, decode_source, parse_text
from behgraph.compiler.span import Span


def read_bytes(path: str) -> tuple[bytes | None, Diagnostic | None]:
    """The bytes of a file named on the command line (one byte past MAX_FILE_BYTES, for
    decode_source to call it too large), or the diagnostic saying why it cannot be read at all:
    a regular file only, opened without blocking (a FIFO or a device is refused, never waited
    on), as the file-access policy reads every file."""
    try:
        return read_regular_prefix(path, MAX_FILE_BYTES + 1), None
    except Refused as exc:
        where = Span(file=path, line=1, col=1, end_line=1, end_col=1)
        if os.path.isdir(path):
            return None, error("E108", f"`{path}` is a directory, not a .beh file", where)
        return None, error(
            "E108",
            f"cannot read `{path}`: {exc}",
            where,
            hint="name a .beh file (not a directory, FIFO or device); "
            "to read a graph from a pipe, pass `-`",
        )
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
            hint=_import_hint(span.file),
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


MAX_IMPORT_DEPTH = 100  # a chain of imports deeper than this is refused (E005) where it goes on


class Loader:
    """Parses a root text and every file it imports, transitively, each file once.

    Imports are followed depth first without recursion (an explicit stack), so a chain of
    thousands of files is one located E005, never a RecursionError; every path goes through the
    file-access policy (compiler/file_access.py)."""

    def __init__(
        self,
        diags: Diagnostics,
        cache: ParseCache | None = None,
        access: FileAccess | None = None,
    ) -> None:
        self.diags = diags
        self.cache = cache
        self.access = access or FileAccess()
        self.sources: dict[str, str] = {}
        self.imported: list[ast.Module] = []
        self.imported_from: dict[str, Span] = {}  # an imported file -> the import that read it
        self._loaded: set[str] = set()

    def load_root(self, text: str, path: str) -> ast.Module | None:
        self.access = self.access.rooted_at(path)
        self.sources[path] = text
        module = self._parse(text, path)
        if module is None:
            return None
        real = _real(path)
        self._loaded.add(real)
        self._follow(module, real, path)
        return module

    def _parse(self, text: str, path: str) -> ast.Module | None:
        module, problems = (self.cache or _NO_CACHE).parse(text, path)
        self.diags.items.extend(problems)
        return module

    def _follow(self, root: ast.Module, real: str, path: str) -> None:
        # Each frame: a module, the imports still to follow, and the chain (real, shown) to it.
        frames: list[tuple[ast.Module, Iterator[ast.Import], list[str], list[str]]] = [
            (root, iter(root.imports), [real], [path])
        ]
        while frames:
            module, pending, stack, shown = frames[-1]
            imp = next(pending, None)
            if imp is None:
                frames.pop()
                continue
            child = self._import(module, imp, stack, shown)
            if child is not None:
                module_path, child_real = child.file, _real(child.file)
                frames.append(
                    (child, iter(child.imports), [*stack, child_real], [*shown, module_path])
                )

    def _import(
        self, module: ast.Module, imp: ast.Import, stack: list[str], shown: list[str]
    ) -> ast.Module | None:
        if not imp.path.strip():  # it would resolve to the importing file's directory
            self.diags.error(
                "E108",
                "the import names no file (an empty path)",
                imp.span,
                label="an empty path",
                hint='write the path of a .beh file, relative to this one: `import "lib.beh";`',
            )
            return None
        base = os.path.dirname(module.file) if not module.file.startswith("<") else ""
        path = self.access.resolve(imp.path, base)
        real = _real(path)
        if real in stack:
            chain = " -> ".join(f"`{p}`" for p in [*shown[stack.index(real) :], path])
            self.diags.error(
                "E109",
                f"import cycle: {chain}",
                imp.span,
                hint="move the shared declarations into a file both import",
            )
            return None
        if real in self._loaded:
            return None
        if len(stack) > MAX_IMPORT_DEPTH:
            self.diags.error(
                "E005",
                f"imports nested too deeply (more than {MAX_IMPORT_DEPTH} files in a chain)",
                imp.span,
                hint="import the shared files from one place instead of each from the last",
            )
            return None
        self._loaded.add(real)
        child = self._load_file(path, imp)
        if child is not None:
            self.imported.append(child)
        return child

    def _load_file(self, path: str, imp: ast.Import) -> ast.Module | None:
        self.imported_from[path] = imp.span
        buffer = self.cache.buffer(path) if self.cache is not None else None
        data = b""
        try:
            if buffer is not None:  # an editor's unsaved text: held to the same policy
                self.access.check(imp.path, path)
            else:
                data = self.access.read(imp.path, path, MAX_FILE_BYTES)
        except TooLarge:
            self.diags.error(
                "E006",
                f"`{path}` is too large (more than {MAX_FILE_BYTES} bytes)",
                imp.span,
                label="imported here",
                hint=f"a .beh file may hold at most {MAX_FILE_BYTES} bytes",
            )
            return None
        except Refused as exc:
            self.diags.error(
                "E120",
                f"import of `{imp.path}` refused: {exc}",
                imp.span,
                label="imported here",
                hint=_refused_hint(exc),
            )
            return None
        except OSError as exc:
            self.diags.items.append(_unreadable(path, exc, imp.span))
            return None
        if buffer is not None:
            self.sources[path] = buffer
            return self._parse(buffer, path)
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


def _refused_hint(exc: Refused) -> str:
    if isinstance(exc, NotRegular):
        return "an import names a .beh file (not a directory, FIFO or device)"
    return (
        "imports stay inside the graph's directory; add a library directory with `-I DIR`, "
        "or pass `--allow-outside` to read files anywhere"
    )


def _import_hint(importer: str) -> str:
    if importer.startswith("<"):  # `<stdin>`: no file to be relative to
        return f"`{importer}` imports relative to the current directory (`{_cwd()}`)"
    return "an import is relative to the file that contains it"


def _cwd() -> str:
    try:
        return os.getcwd()
    except OSError:
        return "?"


def _missing_file_hint(path: str) -> str:
    folder = os.path.dirname(path) or "."
    if not os.path.isdir(folder):
        return f"the folder `{folder}` does not exist either; check the path"
    if os.path.isabs(path):
        return "check the file name"
    return f"check the path: it is relative to the current directory (`{_cwd()}`)"


def _real(path: str) -> str:
    if path.startswith("<"):
        return path
    try:
        return os.path.realpath(path)
    except (OSError, ValueError):
        return os.path.abspath(path)
