"""What a .beh file may make `beh` read: the one file-access policy for every path it names.

Imports, and `path` parameters (compiler/paths.py: the `robot` file), go through here:

- only regular files: the kind is checked with `stat` before opening and again with `fstat` on
  a descriptor opened with O_NONBLOCK, so a FIFO, a device or a directory is refused and never
  blocks;
- read with a size bound (the caller's limit; one byte more is read to tell "too large");
- inside the graph's root directory or a directory of the search path (`-I DIR`), symlinks
  followed; an absolute path or a `..` that leads out of those directories is refused unless
  `allow_outside` (`--allow-outside`). The root is the project the graph belongs to: the
  nearest directory holding the graph file, or above it, that has one of ROOT_MARKERS (a
  checkout: `.git`, `pyproject.toml`); without one, the graph file's own directory.

A refused file is named, never quoted: nothing of its content reaches a message.
docs/language.md ("Limits" and "Imports") states the rules; tests/test_file_access.py pins them.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass

ROOT_MARKERS = (".git", "pyproject.toml")


class Refused(Exception):
    """A path the policy does not let `beh` read; the message says why, never what it holds."""


class TooLarge(Refused):
    """A regular file beyond the size bound."""


class NotRegular(Refused):
    """A directory, FIFO, device or socket where a file was named."""


@dataclass(frozen=True)
class FileAccess:
    """Where named files may be: `roots` (the graph's directory first, then the search path)."""

    search_path: tuple[str, ...] = ()  # `-I DIR`, in the order given
    allow_outside: bool = False  # `--allow-outside`: absolute paths and `..` escapes allowed
    root: str | None = None  # the graph's root directory; None: the current directory

    def rooted_at(self, graph_file: str) -> FileAccess:
        """The same policy with the root directory of the graph `graph_file` (`<stdin>`: from
        the current directory)."""
        folder = "" if graph_file.startswith("<") else os.path.dirname(graph_file)
        return FileAccess(self.search_path, self.allow_outside, project_root(folder or "."))

    @property
    def roots(self) -> tuple[str, ...]:
        return (self.root or _real("."), *(_real(d) for d in self.search_path))

    def resolve(self, name: str, base: str) -> str:
        """The path `name` (written in a file in directory `base`) stands for: relative to `base`
        if it exists there, else the first search-path directory holding it, else the path
        relative to `base` (which then fails to open: "no such file")."""
        local = os.path.normpath(os.path.join(base, name))
        if os.path.isabs(name) or os.path.lexists(local):
            return local
        for folder in self.search_path:
            candidate = os.path.normpath(os.path.join(folder, name))
            if os.path.lexists(candidate):
                return candidate
        return local

    def check(self, name: str, path: str) -> None:
        """Refused if `path` (what `name` resolved to) lies outside every root."""
        if self.allow_outside:
            return
        real = _real(path)
        if not any(_inside(real, root) for root in self.roots):
            what = "an absolute path" if os.path.isabs(name) else "the path"
            raise Refused(f"{what} leads outside the graph's directory and the search path")

    def read(self, name: str, path: str, limit: int) -> bytes:
        """The bytes of `path` (checked as above), at most `limit` (TooLarge beyond)."""
        self.check(name, path)
        return read_regular(path, limit)


UNRESTRICTED = FileAccess(allow_outside=True)


def graph_root(graph_file: str) -> str:
    """The root directory of the graph `graph_file` (a Schedule's `source`): what its `path`
    parameters are recorded against (compiler/paths.py), found again by the runtime."""
    return FileAccess().rooted_at(graph_file).roots[0]


def rooted_path(root: str, recorded: str) -> str:
    """The file a Schedule's recorded `path` parameter names: relative to `root` (the graph's
    root, `graph_root`), or absolute as recorded (compiler/paths.py)."""
    return os.path.normpath(os.path.join(root, recorded))


def project_root(folder: str) -> str:
    """The nearest of `folder` and its parents holding a ROOT_MARKERS entry, else `folder`."""
    start = _real(folder)
    current = start
    while True:
        if any(os.path.lexists(os.path.join(current, marker)) for marker in ROOT_MARKERS):
            return current
        parent = os.path.dirname(current)
        if parent == current:
            return start
        current = parent


def read_regular(path: str, limit: int) -> bytes:
    """The bytes of a regular file, at most `limit`; Refused for anything else (never blocks).
    OSError (missing, permission, symlink loop) passes through for the caller to word."""
    data = read_regular_prefix(path, limit + 1)
    if len(data) > limit:
        raise TooLarge(f"larger than {limit} bytes")
    return data


def read_regular_prefix(path: str, count: int) -> bytes:
    """At most the first `count` bytes of a regular file (Refused, as above, for anything else):
    for a caller that words "too large" itself."""
    refuse_irregular(os.stat(path).st_mode)
    flags = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    descriptor = os.open(path, flags)
    with os.fdopen(descriptor, "rb") as handle:
        refuse_irregular(os.fstat(descriptor).st_mode)  # swapped between stat and open
        return handle.read(count)


def refuse_irregular(mode: int) -> None:
    if stat.S_ISREG(mode):
        return
    raise NotRegular(f"not a regular file (a {_kind(mode)})")


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "directory"
    if stat.S_ISFIFO(mode):
        return "FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "device"
    if stat.S_ISSOCK(mode):
        return "socket"
    return "special file"


def _inside(path: str, root: str) -> bool:
    return path == root or path.startswith(root.rstrip(os.sep) + os.sep)


def _real(path: str) -> str:
    try:
        return os.path.realpath(path)
    except (OSError, ValueError):
        return os.path.abspath(path)
