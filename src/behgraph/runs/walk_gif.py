"""walk.gif drawn from a recording (`beh run --record` draws it so; `beh export LOG --to gif`
draws it after the fact): the renderer's poses (sim/render.py) from the recorded world
(sim/recorded_world.py), headed by the graph, terrain and seed the run recorded."""

from __future__ import annotations

from pathlib import Path

from behgraph.runtime.recording import Recording
from behgraph.sim.recorded_world import recorded_world
from behgraph.sim.render import render_animation


def gif_title(recording: Recording) -> str:
    """`graphs/lauron.beh · flat terrain · seed 0`, from the recording's header."""
    meta = recording.header["meta"]
    world = recording.header["sources"].get("world", {})
    terrain = meta.get("terrain") or world.get("terrain", {}).get("kind", "?")
    seed = meta.get("seed", world.get("terrain", {}).get("seed", "?"))
    graph = meta.get("graph") or recording.header.get("source") or "?"
    return f"{graph} · {terrain} terrain · seed {seed}"


def walk_gif(recording: Recording, path: str | Path, *, max_frames: int = 80) -> Path:
    """Write the GIF of the recorded run to `path` (at most `max_frames` frames); its path.
    RecordingError if the recording holds no world state."""
    world = recorded_world(recording)
    return render_animation(
        world.poses(),
        world.geometry,
        path,
        robot=world.robot.config,
        title=gif_title(recording),
        max_frames=max_frames,
    )
