"""Today's `.npz` recording as the graph player's `RunRecording` (authoring/replay_frames.py).

The `.npz` holds every port every cycle but not which input won each arbiter. Which one did is
read off the recorded messages, not decided again: an arbiter's output carries the message of
the input that won, so

- priority: the output holds a message -> the first slot holding one won; else none won;
- suppress / inhibit: the controlling input holds a message -> it won; else the output holds
  one -> the subsumed input won; else the subsumed input holds one -> it is held (blocked by the
  timeout); else none.

When the recording stores the winners itself, its loader implements `winner` directly and this
adapter goes.
"""

from __future__ import annotations

from collections.abc import Sequence

from behgraph.authoring.replay_frames import HELD
from behgraph.compiler.schedule import Arbiter, Schedule
from behgraph.runtime.recorder import Recording


class NpzRunRecording:
    """A loaded `.npz` Recording read through the player's interface."""

    def __init__(self, recording: Recording, schedule: Schedule) -> None:
        self.recording = recording
        self.schedule = schedule
        self._arbiters = {arbiter.path: arbiter for arbiter in schedule.arbiters}

    @property
    def cycles(self) -> int:
        return self.recording.cycles

    def port(self, path: str) -> Sequence[object] | None:
        if not self.recording.has_port(path):
            return None
        return self.recording.messages(path)

    def winner(self, arbiter: str) -> Sequence[str | None] | None:
        spec = self._arbiters.get(arbiter)
        if spec is None:
            return None
        paths = [self.schedule.ports[i].path for i in (*spec.inputs, spec.output)]
        if not all(self.recording.has_port(path) for path in paths):
            return None
        names = [self.schedule.ports[i].name for i in spec.inputs]
        present = [self.recording.present(path).tolist() for path in paths]
        *inputs, output = present
        return [_winner(spec, names, [i[c] for i in inputs], output[c]) for c in range(self.cycles)]


def _winner(spec: Arbiter, names: list[str], inputs: list[bool], output: bool) -> str | None:
    if spec.kind == "priority":
        if not output:
            return None
        return next((name for name, here in zip(names, inputs, strict=True) if here), None)
    controlling, subsumed = inputs
    if controlling:
        return names[0]
    if output:
        return names[1]
    return HELD if subsumed else None
