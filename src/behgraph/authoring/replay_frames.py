"""What the graph page's player shows, cycle by cycle, from any recording of a run.

The player reads a recording only through `RunRecording`, three members:

    cycles                  the number of cycles recorded
    port(path)              per cycle the port's message (None: no message), or None if the
                            recording does not hold that port
    winner(arbiter)         per cycle the name of the input that won the arbiter (a priority
                            slot's port name, the suppressor / inhibitor or subsumed input's
                            name, "held" while a suppressor's or inhibitor's timeout blocks the
                            subsumed input), None where nothing won; or None if not recorded

`replay_frames(schedule, recording)` turns that into compact JSON-ready data: every port and
every arbiter as a list of changes `[cycle, value]` (a value is kept until the next change), so
a port that holds one value for a thousand cycles costs one entry. Floats are rounded to
`SIGNIFICANT` digits, the precision the page shows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Protocol

from behgraph.compiler.schedule import Schedule

SIGNIFICANT = 4
HELD = "held"  # the subsumed input is blocked by a running suppressor / inhibitor timeout


class RunRecording(Protocol):
    """A recorded run as the player reads it (see the module docstring)."""

    @property
    def cycles(self) -> int: ...

    def port(self, path: str) -> Sequence[object] | None: ...

    def winner(self, arbiter: str) -> Sequence[str | None] | None: ...


Changes = list[list[Any]]  # [[cycle, value], ...], cycles increasing


def replay_frames(schedule: Schedule, recording: RunRecording) -> dict[str, Any]:
    """Per port path and per arbiter path, the cycles where its value changes."""
    ports: dict[str, Changes] = {}
    for spec in schedule.ports:
        messages = recording.port(spec.path)
        if messages is not None:
            ports[spec.path] = changes(compact(m) for m in messages)
    winners: dict[str, Changes] = {}
    for arbiter in schedule.arbiters:
        won = recording.winner(arbiter.path)
        if won is not None:
            winners[arbiter.path] = changes(won)
    return {
        "cycles": recording.cycles,
        "rate_hz": schedule.base_rate_hz,
        "ports": ports,
        "winners": winners,
    }


def changes(values: Any) -> Changes:
    """`[a, a, b, b, a]` -> `[[0, a], [2, b], [4, a]]`."""
    found: Changes = []
    previous: object = object()
    for cycle, value in enumerate(values):
        if cycle == 0 or value != previous:
            found.append([cycle, value])
            previous = value
    return found


def compact(value: object) -> object:
    """A message as JSON: floats to SIGNIFICANT digits, sequences (and numpy arrays) as lists."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if math.isnan(value) or math.isinf(value):
            return str(value)
        return float(f"{value:.{SIGNIFICANT}g}")
    tolist = getattr(value, "tolist", None)
    if tolist is not None:
        return compact(tolist())
    if isinstance(value, Sequence):
        return [compact(item) for item in value]
    return str(value)
