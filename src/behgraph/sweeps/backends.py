"""Where the runs of a sweep (or an experiment) execute: this machine's cores, or Ray.

    backend = LocalBackend(jobs=4)            # the standard library's process pool (spawn)
    backend = RayBackend(address="auto")      # Ray tasks: a local instance or a cluster
    backend.run(call, items, schedules, on_result, on_progress)

`call(item, report)` is a module-level function (so it can be sent to another process) run once
per item; `on_result(index, result)` is called here, in this process, as each one finishes (in
any order); `on_progress(index, seconds)` as a worker reports simulated seconds done (the local
backend only). `schedules` are the compiled graphs, compiled once in this process before
anything runs and installed in every worker (behgraph.runs.compile.install), so no worker
compiles. Workers are started with `spawn` (no state of this process leaks in) and ignore
Ctrl-C: on an interrupt this process stops them and raises KeyboardInterrupt; what finished
has been handed to `on_result` already. A worker whose parent is killed outright ends itself
within a second (no orphan runs on). A run raising in `call` raises here (the sweep's call
never raises: behgraph.sweeps.execute).

Both backends give the same results for the same items (tests/test_sweep_ray.py).
"""

from __future__ import annotations

import contextlib
import functools
import multiprocessing
import os
import queue
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Protocol

from behgraph.compiler.schedule import Schedule
from behgraph.runs.compile import CacheKey, install

Report = Callable[[float], None]
Call = Callable[[Any, Report | None], Any]
OnResult = Callable[[int, Any], None]
OnProgress = Callable[[int, float], None]
Schedules = dict[CacheKey, Schedule]
RAY_HINT = "pip install 'behgraph[ray]' (or: pip install 'ray[default]')"


class BackendUnavailable(RuntimeError):
    """A backend that cannot run here; the message says what to install or check."""


class Backend(Protocol):
    name: str

    @property
    def workers(self) -> int: ...

    def run(
        self,
        call: Call,
        items: Sequence[Any],
        schedules: Schedules,
        on_result: OnResult,
        on_progress: OnProgress | None = None,
    ) -> None: ...


def default_workers() -> int:
    return os.cpu_count() or 1


class LocalBackend:
    """`jobs` spawned processes of this machine (1: serially, in this process)."""

    name = "local"

    def __init__(self, jobs: int | None = None) -> None:
        self.jobs = default_workers() if jobs is None else max(1, jobs)

    @property
    def workers(self) -> int:
        return self.jobs

    def run(
        self,
        call: Call,
        items: Sequence[Any],
        schedules: Schedules,
        on_result: OnResult,
        on_progress: OnProgress | None = None,
    ) -> None:
        if self.jobs == 1 or len(items) <= 1:
            install(schedules)
            for index, item in enumerate(items):
                report = None if on_progress is None else functools.partial(on_progress, index)
                on_result(index, call(item, report))
            return
        self._run_pool(call, items, schedules, on_result, on_progress)

    def _run_pool(
        self,
        call: Call,
        items: Sequence[Any],
        schedules: Schedules,
        on_result: OnResult,
        on_progress: OnProgress | None,
    ) -> None:
        context = multiprocessing.get_context("spawn")
        updates = context.Queue() if on_progress is not None else None
        pool = ProcessPoolExecutor(
            min(self.jobs, len(items)),
            mp_context=context,
            initializer=_start_worker,
            initargs=(schedules, updates, os.getpid()),
        )
        try:
            pending: dict[Future[Any], int] = {
                pool.submit(_call_in_worker, call, index, item): index
                for index, item in enumerate(items)
            }
            while pending:
                finished, _ = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                _drain(updates, on_progress)
                for future in finished:
                    on_result(pending.pop(future), future.result())
        except BaseException:
            _stop(pool)
            raise
        pool.shutdown()


_UPDATES: Any = None  # in a worker: the queue its progress reports go to (or None)
PARENT_CHECK_SECONDS = 1.0


def _start_worker(schedules: Schedules, updates: Any, parent: int) -> None:
    global _UPDATES
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides what Ctrl-C stops
    _UPDATES = updates
    install(schedules)
    threading.Thread(target=_exit_with, args=(parent,), daemon=True).start()


def _exit_with(parent: int) -> None:
    """End this worker when its parent is gone (killed outright, it cannot stop us)."""
    while os.getppid() == parent:
        time.sleep(PARENT_CHECK_SECONDS)
    os._exit(1)


def _call_in_worker(call: Call, index: int, item: Any) -> Any:
    updates = _UPDATES
    report = None if updates is None else (lambda done: updates.put((index, done)))
    return call(item, report)


def _drain(updates: Any, on_progress: OnProgress | None) -> None:
    if updates is None or on_progress is None:
        return
    while True:
        try:
            index, done = updates.get_nowait()
        except queue.Empty:
            return
        on_progress(index, done)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and end the running workers now."""
    processes = list(getattr(pool, "_processes", None) or {})
    pool.shutdown(wait=False, cancel_futures=True)
    for pid in processes:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGTERM)


class RayBackend:
    """Every item a Ray task: on a local Ray instance (all cores), or on the cluster at
    `address` (`ray start --head` prints it; "auto" finds a running one). A Ray instance
    already started in this process (`ray.init(...)`) is used as it is."""

    name = "ray"

    def __init__(self, address: str | None = None) -> None:
        self.address = address
        self.ray = _import_ray()

    @property
    def workers(self) -> int:
        self._connect()
        return int(self.ray.cluster_resources().get("CPU", 1))

    def _connect(self) -> None:
        if not self.ray.is_initialized():
            self.ray.init(address=self.address, log_to_driver=False, include_dashboard=False)

    def run(
        self,
        call: Call,
        items: Sequence[Any],
        schedules: Schedules,
        on_result: OnResult,
        on_progress: OnProgress | None = None,
    ) -> None:
        ray = self.ray
        self._connect()
        task = ray.remote(num_cpus=1)(_call_in_ray)
        shared = ray.put(schedules)
        pending = {task.remote(shared, call, item): index for index, item in enumerate(items)}
        try:
            while pending:
                finished, _ = ray.wait(list(pending), num_returns=1, timeout=0.5)
                for ref in finished:
                    on_result(pending.pop(ref), ray.get(ref))
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise


def _call_in_ray(schedules: Schedules, call: Call, item: Any) -> Any:
    install(schedules)
    return call(item, None)


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as error:
        raise BackendUnavailable(
            f"the ray backend needs the ray package, which is not importable here "
            f"({error}); install it: {RAY_HINT}"
        ) from None
    return ray


def make_backend(name: str, jobs: int | None = None, address: str | None = None) -> Backend:
    if name == "ray":
        return RayBackend(address)
    if name == "local":
        return LocalBackend(jobs)
    raise BackendUnavailable(f"unknown backend {name!r}; choose local or ray")
