"""Replaying a recording through a graph: feed the recorded plant outputs, compare the rest.

`replay(recording, schedule)` binds the schedule to a `LogPlant` — a plant whose sensor outputs
are the recorded ones, cycle by cycle — runs as many cycles as the recording completed, and
compares, after every cycle, the replayed messages with the recorded ones:

- scope "commands" (default): the plant's control inputs, i.e. what the controller commanded;
- scope "all": every port that both the recording and the schedule have, except the plant's
  sensor outputs (they are fed, not compared).

It stops at the first cycle where a compared port differs and reports that cycle and every
differing port in it, in schedule (port id) order. Without a schedule, the one the recording
holds (the schedule that ran) is replayed; with one, the report also lists how it differs from
the recorded schedule (rate, instances, implementations, parameters, divisors, arbiters).
Equal means: both empty, or both present and equal (NaN equals NaN), within `tolerance` for
float data.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from behgraph.compiler.schedule import PortClass, Schedule
from behgraph.runtime.behaviour import Port
from behgraph.runtime.executor import Executor
from behgraph.runtime.faults import BehaviourFault
from behgraph.runtime.plant import Plant
from behgraph.runtime.recording import Recording
from behgraph.runtime.registry import Registry
from behgraph.runtime.runner import run
from behgraph.runtime.validation import describe_value

Scope = Literal["commands", "all"]


class ReplayError(ValueError):
    """The recording and the graph do not fit together (rate, plant, plant ports)."""


class LogPlant(Plant):
    """A plant that replays recorded sensor outputs; it ignores commands and time."""

    def __init__(self, recording: Recording) -> None:
        self.recording = recording
        self._feeds: list[tuple[Port, list[object]]] = []

    def setup(self) -> None:
        for name, bound in vars(self.o).items():
            ports = bound if isinstance(bound, list) else [bound]
            for k, port in enumerate(ports):
                suffix = f"[{k}]" if isinstance(bound, list) else ""
                path = f"{self.path}.{name}{suffix}"
                if not self.recording.has_port(path):
                    raise ReplayError(
                        f"{self.recording.path}: the recording has no plant "
                        f"output {path}, which the graph reads"
                    )
                self._feeds.append((port, self.recording.messages(path)))

    def sense(self) -> None:
        cycle = self.clock.cycle
        for port, messages in self._feeds:
            port.value = messages[cycle]


@dataclass(frozen=True)
class PortDifference:
    port: str
    recorded: str  # described, e.g. "float 0.25" or "no message"
    replayed: str
    largest: float | None = None  # largest absolute difference, for numeric messages


@dataclass(frozen=True)
class ReplayReport:
    cycles: int  # cycles replayed
    compared: list[str]  # port paths compared each cycle
    first_cycle: int | None = None  # first cycle with a difference; None = identical
    t: float | None = None
    differences: list[PortDifference] = field(default_factory=list)
    fault: str | None = None  # the replay itself stopped on a BehaviourFault
    recording_fault: dict[str, Any] | None = None  # the recorded run ended with this fault
    recording_status: str = "complete"  # or fault, interrupted, cut short (Recording.status)
    graph_changes: list[str] = field(default_factory=list)  # vs the recorded schedule

    @property
    def identical(self) -> bool:
        return self.first_cycle is None


def replay(
    recording: Recording,
    schedule: Schedule | None = None,
    *,
    registry: Registry | None = None,
    scope: Scope = "commands",
    tolerance: float = 0.0,
) -> ReplayReport:
    schedule, changes = _schedule_to_replay(recording, schedule)
    _check_compatible(recording, schedule)
    plant = LogPlant(recording)
    executor = Executor(schedule, plant, registry=registry)
    compared = _compared_ports(recording, schedule, scope)
    comparison = _Comparison(executor, recording, compared, tolerance)
    identical = ReplayReport(
        cycles=_complete_cycles(recording),
        compared=[path for _, path in compared],
        recording_fault=recording.fault,
        recording_status=recording.status,
        graph_changes=changes,
    )
    try:
        run(executor, plant, identical.cycles, on_cycle=comparison.differs)
    except BehaviourFault as fault:
        return replace(
            identical, cycles=fault.cycle, first_cycle=fault.cycle, t=fault.t, fault=str(fault)
        )
    if not comparison.found:
        return identical
    cycle = executor.clock.cycle - 1  # the runner advanced the clock past the differing cycle
    return replace(
        identical,
        cycles=cycle + 1,
        first_cycle=cycle,
        t=cycle * executor.clock.dt,
        differences=comparison.found,
    )


def _schedule_to_replay(
    recording: Recording, schedule: Schedule | None
) -> tuple[Schedule, list[str]]:
    """The schedule to run (the recorded one if none is given) and how it differs from it."""
    ran = recording.schedule()
    if schedule is None:
        if ran is None:
            raise ReplayError(f"{recording.path}: the recording holds no schedule; give a graph")
        schedule = ran
    return schedule, schedule_differences(ran, schedule) if ran is not None else []


class _Comparison:
    """After each cycle: the compared ports against the recording (differences in `found`)."""

    def __init__(
        self,
        executor: Executor,
        recording: Recording,
        compared: list[tuple[int, str]],
        tolerance: float,
    ) -> None:
        self._columns = [
            (executor.ports[pid], path, recording.messages(path)) for pid, path in compared
        ]
        self._tolerance = tolerance
        self.found: list[PortDifference] = []

    def differs(self, executor: Executor) -> bool:
        """The runner's on_cycle hook: True (stop) once a compared port differs."""
        cycle = executor.clock.cycle
        for port, path, messages in self._columns:
            recorded = messages[cycle]
            if not _equal(recorded, port.value, self._tolerance):
                self.found.append(
                    PortDifference(
                        path,
                        _describe(recorded),
                        _describe(port.value),
                        _largest_difference(recorded, port.value),
                    )
                )
        return bool(self.found)


def schedule_differences(recorded: Schedule, graph: Schedule, limit: int = 12) -> list[str]:
    """What changed from the recorded schedule to `graph`, one readable line each."""
    changes: list[str] = []
    if recorded.base_rate_hz != graph.base_rate_hz:
        changes.append(f"base rate {recorded.base_rate_hz:g} Hz -> {graph.base_rate_hz:g} Hz")
    before = {inst.path: inst for inst in recorded.instances}
    after = {inst.path: inst for inst in graph.instances}
    changes += [f"instance {path} removed" for path in before if path not in after]
    changes += [f"instance {path} added" for path in after if path not in before]
    for path, old in before.items():
        new = after.get(path)
        if new is None:
            continue
        if old.impl != new.impl:
            changes.append(f"{path}: implementation {old.impl} -> {new.impl}")
        if old.divisor != new.divisor:
            changes.append(f"{path}: every {old.divisor} -> every {new.divisor}")
        for name in sorted(set(old.params) | set(new.params)):
            if old.params.get(name) != new.params.get(name):
                changes.append(
                    f"{path}: {name} = {old.params.get(name)!r} -> {new.params.get(name)!r}"
                )
    old_arbiters = {a.path: a for a in recorded.arbiters}
    for arbiter in graph.arbiters:
        old_arbiter = old_arbiters.pop(arbiter.path, None)
        if old_arbiter is None:
            changes.append(f"arbiter {arbiter.path} added")
        elif (old_arbiter.kind, old_arbiter.timeout) != (arbiter.kind, arbiter.timeout):
            changes.append(f"arbiter {arbiter.path} changed")
    changes += [f"arbiter {path} removed" for path in old_arbiters]
    if len(changes) > limit:
        changes = [*changes[:limit], f"... and {len(changes) - limit} more"]
    return changes


def _check_compatible(recording: Recording, schedule: Schedule) -> None:
    rate = recording.header.get("base_rate_hz")
    if rate != schedule.base_rate_hz:
        raise ReplayError(
            f"{recording.path}: recorded at {rate} Hz, but the graph runs at "
            f"{schedule.base_rate_hz} Hz (if the run overrode the rate, replay with --rate {rate})"
        )
    plants = [inst.path for inst in schedule.instances if inst.is_plant]
    recorded_plant = recording.header.get("plant")
    if plants != ([recorded_plant] if recorded_plant else []):
        raise ReplayError(
            f"{recording.path}: the recording's plant is {recorded_plant!r}, "
            f"the graph's is {plants[0] if plants else None!r}"
        )
    for spec in schedule.ports:
        if spec.owner not in plants:
            continue
        if not recording.has_port(spec.path):
            if spec.port_class is PortClass.SENSOR_OUT:
                raise ReplayError(
                    f"{recording.path}: the recording has no plant output "
                    f"{spec.path}, which the graph reads"
                )
        else:
            recorded_type = recording.port_types[spec.path]
            if (recorded_type.base, recorded_type.shape) != (spec.type.base, spec.type.shape):
                raise ReplayError(
                    f"{recording.path}: plant port {spec.path} was recorded as "
                    f"{recorded_type}, the graph declares {spec.type}"
                )


def _compared_ports(
    recording: Recording, schedule: Schedule, scope: Scope
) -> list[tuple[int, str]]:
    plants = {inst.path for inst in schedule.instances if inst.is_plant}
    compared = []
    for spec in schedule.ports:
        if not recording.has_port(spec.path):
            continue
        is_plant = spec.owner in plants
        if is_plant and spec.port_class is PortClass.SENSOR_OUT:
            continue
        if scope == "commands" and not (is_plant and spec.port_class is PortClass.CONTROL_IN):
            continue
        compared.append((spec.id, spec.path))
    return compared


def _complete_cycles(recording: Recording) -> int:
    """Cycles to replay: a faulty or interrupted last cycle was recorded only as far as it got
    (load_recording refuses a recording without a complete cycle: nothing is "identical")."""
    return recording.complete_cycles


def _equal(recorded: object, replayed: object, tolerance: float) -> bool:
    if recorded is None or replayed is None:
        return recorded is None and replayed is None
    a = np.asarray(recorded)
    b = np.asarray(replayed)
    if a.shape != b.shape:
        return False
    if a.dtype.kind == "f" or b.dtype.kind == "f":
        return bool(np.allclose(a, b, rtol=0.0, atol=tolerance, equal_nan=True))
    return bool(np.array_equal(a, b))


def _describe(value: object) -> str:
    """Full precision (shortest round-trip repr), so that tiny differences show."""
    if value is None:
        return "no message"
    if isinstance(value, np.ndarray):
        if value.size <= 24:
            return repr(value.tolist())
        return np.array2string(value, separator=", ", threshold=12)
    return describe_value(value)


def _largest_difference(recorded: object, replayed: object) -> float | None:
    if recorded is None or replayed is None:
        return None
    try:
        a = np.asarray(recorded, dtype=np.float64)
        b = np.asarray(replayed, dtype=np.float64)
        return float(np.max(np.abs(a - b))) if a.shape == b.shape and a.size else None
    except (TypeError, ValueError):
        return None
