"""Every file `beh` writes appears whole or not at all, and a run directory holds one run.

    write_text(path, text)                  # schedules, summaries, reports, formatted sources
    with atomic_path(path) as temporary:    # for writers that want a path (matplotlib, GIFs,
        fig.savefig(temporary)              # Parquet): same directory, same suffix
    claim_run_dir(out_dir, force=False)     # before a run writes into --out

A write goes to a temporary file beside the target (`.<name>.<random>.tmp<suffix>`), is
flushed and fsynced, then renamed over the target (atomic on POSIX within one directory) and
the directory is fsynced. If anything fails — a full disk, a file-size limit, an exception in
the writer — the temporary file is removed and the previous file is untouched
(tests/test_atomic.py). A target that is a device or a FIFO (`-o /dev/null`, a named pipe) is
written straight into: a rename would put a regular file in the device node's place.
Recordings are the exception: they are appended, chunk by chunk, and stay readable up to the
last complete chunk (behgraph.runtime.recording).

A run directory: `claim_run_dir` refuses a directory that already holds another run's files
(RUN_FILES: summary.json, the plots, the animation, the recording) unless `force`, which
deletes exactly those files first — so a stale recording or walk.gif never sits beside a new
summary.json. Other files in the directory are never touched.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

RUN_FILES = (
    "summary.json",
    "gait.png",
    "trajectory.png",
    "walk.gif",
    "recording.arrows",
    "ports.npz",  # the recording of behgraph before recording.arrows
)


class StaleRunError(ValueError):
    """An output directory that holds another run's files; the message lists them."""


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], mode: int | None = None) -> Iterator[Path]:
    """A temporary path beside `path` to write to; renamed over `path` if the block succeeds.

    mode: the permission bits of the new file (default: as a new file would get).
    """
    target = Path(path)
    if _is_special(target):
        yield target
        return
    handle, name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}"
    )
    os.close(handle)
    temporary = Path(name)
    try:
        yield temporary
        _fsync(temporary)
        os.chmod(temporary, _umasked() if mode is None else mode)
        os.replace(temporary, target)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    _fsync_directory(target.parent)


def write_bytes(path: str | os.PathLike[str], data: bytes, mode: int | None = None) -> None:
    with atomic_path(path, mode) as temporary, temporary.open("wb") as stream:
        stream.write(data)


def write_text(path: str | os.PathLike[str], text: str, mode: int | None = None) -> None:
    """UTF-8, newlines written as given."""
    write_bytes(path, text.encode("utf-8"), mode)


def claim_run_dir(directory: Path, force: bool = False) -> list[Path]:
    """Make `directory` ready for a new run's files: refuse (StaleRunError) if another run's
    files are there, or with `force` delete them. Returns the files deleted."""
    stale = [directory / name for name in RUN_FILES if (directory / name).exists()]
    if stale and not force:
        names = ", ".join(p.name for p in stale)
        raise StaleRunError(
            f"{directory} already holds another run's files ({names}); choose another "
            "directory, or pass --force to replace them"
        )
    for path in stale:
        path.unlink()
    return stale


def _is_special(path: Path) -> bool:
    """A device, FIFO or socket: not a file that a rename may replace."""
    try:
        mode = path.stat().st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def _fsync(path: Path) -> None:
    with path.open("rb+") as stream:
        os.fsync(stream.fileno())


def _fsync_directory(directory: Path) -> None:
    """Make the rename itself durable (not possible on every system; then skipped)."""
    try:
        handle = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(handle)
    except OSError:
        pass
    finally:
        os.close(handle)


def _umasked() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask
