"""Recordings survive anything: SIGKILL at a random instant (50 times) and a full disk during an
append both leave a file that loads and replays every chunk completed before."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from behgraph.runtime.recording import RecordingError, load_recording
from behgraph.runtime.replay import replay
from runtime_fixtures import make_registry

TESTS = Path(__file__).resolve().parent
SRC = TESTS.parent / "src"
CHUNK = 5
KILLS = 50

# A child that records a small graph as fast as it can, with a chunk every CHUNK cycles.
RECORD = """
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.runner import run
from runtime_fixtures import ScriptedPlant, make_registry
from test_recorder import recorded_graph


def record(path, cycles):
    plant = ScriptedPlant(lambda c: 0.5 * c)
    executor = Executor(recorded_graph(), plant, registry=make_registry())
    recorder = Recorder(path, executor, chunk_cycles={chunk})
    run(executor, plant, cycles, recorder=recorder)
    recorder.close()
"""

# Imports once, then forks one recording child per kill: the kill lands after a random delay.
KILLER = """
import os, random, signal, sys, time
out, kills, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
record(os.path.join(out, "warm-up.arrows"), 2 * {chunk})  # lazy imports before forking
rng = random.Random(seed)
for i in range(kills):
    delay = rng.uniform(0.0, 0.06)
    started, ready = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.write(ready, b"go")  # timing starts here, not at the (load-dependent) fork
        record(os.path.join(out, f"run{i}.arrows"), 10**8)
        os._exit(0)
    os.read(started, 2)
    time.sleep(delay)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    os.close(started)
    os.close(ready)
"""

# A file-size limit makes the append fail as a full disk does (SIGXFSZ ignored: EFBIG).
FULL_DISK = """
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (int(sys.argv[2]), int(sys.argv[2])))
from behgraph.runtime.recording import RecordingError
try:
    record(sys.argv[1], 10**6)
except RecordingError as error:
    print(error, file=sys.stderr)
    sys.exit(3)
"""


def _python(script: str, *args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    code = textwrap.dedent(RECORD) + textwrap.dedent(script)
    code = code.replace("{chunk}", str(CHUNK))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(SRC), str(TESTS)])}
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def _replays_identically(path: Path) -> int:
    recording = load_recording(path)
    assert recording.status == "cut short" and recording.cycles % CHUNK == 0
    assert recording.messages("plant.position") == [0.5 * c for c in range(recording.cycles)]
    report = replay(recording, registry=make_registry(), scope="all")
    assert report.identical and report.cycles == recording.cycles
    return recording.cycles


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork (POSIX)")
def test_a_recording_killed_at_a_random_instant_replays_its_completed_cycles(
    tmp_path: Path,
) -> None:
    result = _python(KILLER, str(tmp_path), str(KILLS), "16")
    assert result.returncode == 0, result.stderr
    kept = []
    for i in range(KILLS):
        path = tmp_path / f"run{i}.arrows"
        try:
            kept.append(_replays_identically(path))
        except RecordingError as error:  # killed before its first chunk was complete
            assert any(
                reason in str(error)
                for reason in ("no complete cycle", "no such file", "cut short before its schema",
                               "the file is empty")
            ), str(error)  # fmt: skip
            kept.append(0)
    assert sum(1 for cycles in kept if cycles > 0) >= KILLS // 3, kept
    assert len(set(kept)) > 5, kept  # the kills landed at many different moments


def test_a_full_disk_during_an_append_keeps_the_earlier_chunks(tmp_path: Path) -> None:
    path = tmp_path / "full.arrows"
    limit = 64 * 1024
    result = _python(FULL_DISK, str(path), str(limit))
    assert result.returncode == 3, result.stderr
    assert "cannot append to the recording" in result.stderr
    assert "Traceback" not in result.stderr
    assert path.stat().st_size <= limit
    assert _replays_identically(path) > 0
