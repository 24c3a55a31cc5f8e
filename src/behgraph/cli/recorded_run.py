"""A recording (behgraph.runtime.recording) as the graph player's `RunRecording`
(authoring/replay_frames.py).

The recording holds every port and, per arbiter, the index of the input that won each cycle.
The player also shows when a suppressor's or inhibitor's timeout holds the subsumed input off:
the recorded winner is then the controlling input although it carried no message that cycle.
"""

from __future__ import annotations

from collections.abc import Sequence

from behgraph.authoring.replay_frames import HELD
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.recording import Recording


class RecordedRun:
    """A loaded Recording read through the player's interface."""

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
        try:
            names = self.recording.winners(arbiter)
        except KeyError:  # recorded by another graph
            return None
        if spec.kind == "priority":
            return names
        controlling = self.schedule.ports[spec.inputs[0]]
        if not self.recording.has_port(controlling.path):
            return names
        carried = self.recording.present(controlling.path).tolist()
        return [
            HELD if name == controlling.name and not here else name
            for name, here in zip(names, carried, strict=True)
        ]
