"""The run loop: read -> sense pass -> control pass -> write -> record -> hook -> advance.

    from behgraph.runtime.runner import run
    result = run(executor, plant, cycles=1000, recorder=recorder, on_cycle=progress)

Each cycle: `executor.cycle()` (plant read, both passes, plant write), then the recorder (if
any) stores every port, then `on_cycle(executor)` (metrics, progress; return True to stop
early), then `plant.advance(dt)` and `clock.advance()`. On a BehaviourFault (or any other
exception) the recorder is closed with the fault — it records the faulty cycle as far as it got
and names the fault in the log's header — and the exception propagates: the log on disk holds
every cycle up to and including the faulty one. Without a fault the caller closes the recorder
(or uses it as a context manager).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from behgraph.runtime.executor import Executor
from behgraph.runtime.plant import Plant


class CycleRecorder(Protocol):
    def record(self) -> None: ...

    def close(self, fault: BaseException | None = None) -> None: ...


# Called after each cycle's plant write; a true return value stops the run after this cycle.
CycleHook = Callable[[Executor], bool | None]


@dataclass(frozen=True)
class RunResult:
    cycles: int  # cycles completed
    t: float  # simulated time at the end (clock.t)
    stopped_early: bool  # on_cycle asked to stop


def run(
    executor: Executor,
    plant: Plant | None,
    cycles: int,
    *,
    on_cycle: CycleHook | None = None,
    recorder: CycleRecorder | None = None,
) -> RunResult:
    """Run `cycles` cycles of `executor` against `plant` (the one bound to the executor)."""
    if plant is not executor.plant:
        raise ValueError("run(): `plant` must be the Plant object the executor was bound to")
    clock = executor.clock
    dt = clock.dt
    completed = 0
    stopped = False
    try:
        for _ in range(cycles):
            executor.cycle()
            if recorder is not None:
                recorder.record()
            completed += 1
            if on_cycle is not None and on_cycle(executor):
                stopped = True
            if plant is not None:
                plant.advance(dt)
            clock.advance()
            if stopped:
                break
    except BaseException as exc:
        if recorder is not None:
            recorder.close(fault=exc)
        raise
    return RunResult(cycles=completed, t=clock.t, stopped_early=stopped)
