"""Running a compilation under a budget: a forked child with a wall-clock and a memory limit.

A hang or a blow-up trips the budget (10 s, 1 GB more than the test process already maps);
machine noise does not. The child returns plain data (codes and positions), so a diagnostic
that cannot be pickled or rendered fails the test too.
"""

from __future__ import annotations

import multiprocessing
import resource
import traceback
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

from behgraph.compiler.diagnostics import CODES
from behgraph.compiler.pipeline import CompileResult
from behgraph.compiler.render import render_plain

WALL_SECONDS = 10.0
MEMORY_BYTES = 1 << 30

Found = list[tuple[str, str, int, int, str]]  # code, file, line, col, rendered text


class BudgetExceeded(AssertionError):
    """The input took longer than WALL_SECONDS, more than MEMORY_BYTES, or raised."""


def within_budget(work: Callable[[], Any]) -> Any:
    """`work()` in a forked child under the budget; its (picklable) result."""
    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(work, sender))
    child.start()
    sender.close()
    try:
        if not receiver.poll(WALL_SECONDS):
            raise BudgetExceeded(f"more than {WALL_SECONDS:g} s")
        kind, value = receiver.recv()
    except EOFError:
        raise BudgetExceeded("the child died (memory?)") from None
    finally:
        child.kill()
        child.join()
    if kind != "ok":
        raise BudgetExceeded(value)
    return value


def _child(work: Callable[[], Any], sender: Connection) -> None:
    mapped = _mapped_bytes()
    resource.setrlimit(resource.RLIMIT_AS, (mapped + MEMORY_BYTES, mapped + MEMORY_BYTES))
    try:
        sender.send(("ok", work()))
    except MemoryError:
        sender.send(("error", f"more than {MEMORY_BYTES >> 20} MB"))
    except BaseException:
        sender.send(("error", traceback.format_exc()))


def _mapped_bytes() -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


def found(result: CompileResult) -> Found:
    """Every diagnostic as plain data, each rendered; asserts it is a clean one (no E999)."""
    out: Found = []
    for diag in result.diagnostics:
        assert diag.code in CODES and diag.code != "E999", diag
        span = diag.span
        text = render_plain(diag, result.sources)
        out.append(
            (
                diag.code,
                span.file if span else "",
                span.line if span else 0,
                span.col if span else 0,
                text,
            )
        )
    return out


def compiled(work: Callable[[], CompileResult]) -> Found:
    """The diagnostics of `work()` (a compile call), computed within the budget."""
    return within_budget(lambda: found(work()))  # type: ignore[no-any-return]
