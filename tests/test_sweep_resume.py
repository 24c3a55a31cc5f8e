"""A killed or interrupted sweep keeps what finished; a rerun runs only the rest (real runs)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from behgraph.cli import main

ROOT = Path(__file__).resolve().parent.parent
STRIDE = "lower.walk.step[*].stride"
ARGS = [
    "sweep", "graphs/lauron.beh", "--set", f"{STRIDE}=0.10,0.14", "--terrain", "flat,rough",
    "--seeds", "3", "--seconds", "0.2",
]  # fmt: skip


# The Ctrl-C test's sweep: long enough that it cannot finish between the second finished run and
# the signal, even on a loaded machine (with ARGS' 12 runs it sometimes did).
INTERRUPTED_RUNS = 32
INTERRUPTED_ARGS = [*ARGS[:-4], "--seeds", str(INTERRUPTED_RUNS // 4), *ARGS[-2:]]


def _start(out: Path, jobs: int, args: list[str] = ARGS) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    command = [sys.executable, "-m", "behgraph", *args, "--jobs", str(jobs), "--out", str(out)]
    return subprocess.Popen(
        command, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _wait_for_runs(out: Path, count: int, process: subprocess.Popen[str]) -> list[Path]:
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        found = [p for p in (out / "runs").glob("*.json") if not p.name.startswith(".")]
        if len(found) >= count:
            return found
        time.sleep(0.05)
    raise AssertionError(f"the sweep ended or stalled before {count} runs: {process.poll()}")


def _stamps(out: Path) -> dict[str, tuple[int, int]]:
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (out / "runs").glob("*")}


def _rerun(out: Path, args: list[str] = ARGS) -> str:
    result = CliRunner().invoke(main, [*args, "--jobs", "1", "--out", str(out)])
    assert result.exit_code == 0, result.output
    return result.output


def test_a_killed_sweep_resumes_with_only_the_runs_not_done(tmp_path: Path) -> None:
    out = tmp_path / "s"
    process = _start(out, jobs=1)
    _wait_for_runs(out, 3, process)
    process.kill()  # SIGKILL: no clean-up at all
    process.wait()
    before = _stamps(out)
    done = len(before)
    assert 3 <= done < 12
    output = _rerun(out)
    assert f"{done} done already, {12 - done} to run" in output
    assert f"12 runs ({12 - done} run now, {done} done before" in output
    after = _stamps(out)
    assert {name: after[name] for name in before} == before  # the finished runs untouched
    assert len(pd.read_parquet(out / "runs.parquet")) == 12


@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_stops_the_pool_keeps_what_finished_and_says_how_to_resume(
    tmp_path: Path, stop: signal.Signals
) -> None:
    out = tmp_path / "s"
    process = _start(out, jobs=2, args=INTERRUPTED_ARGS)
    _wait_for_runs(out, 2, process)
    process.send_signal(stop)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "rerun the same command" in stderr
    assert "Traceback" not in stderr
    done = len(list((out / "runs").glob("*.json")))
    assert 2 <= done < INTERRUPTED_RUNS
    assert len(pd.read_parquet(out / "runs.parquet")) == done  # the table of what finished
    output = _rerun(out, INTERRUPTED_ARGS)
    assert f"{done} done already, {INTERRUPTED_RUNS - done} to run" in output


def _children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc (Linux)")
def test_the_workers_of_a_killed_sweep_end_themselves(tmp_path: Path) -> None:
    out = tmp_path / "s"
    process = _start(out, jobs=2)
    _wait_for_runs(out, 1, process)
    workers = _children(process.pid)
    assert len(workers) >= 2  # the pool's workers (and the resource tracker)
    process.kill()
    process.wait()
    deadline = time.monotonic() + 15
    while any(_running(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in workers if _running(pid)]
