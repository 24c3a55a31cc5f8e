"""Atomic outputs: a failed write (a full disk, an error in the writer) leaves the previous file
whole and no temporary behind; `beh run --out` refuses another run's files unless --force."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph import atomic
from behgraph.cli import main

ROOT = Path(__file__).resolve().parents[1]
HELLO = ROOT / "examples" / "hello.beh"


def _leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if ".tmp" in p.name)


def test_a_write_replaces_the_file_whole(tmp_path: Path) -> None:
    target = tmp_path / "schedule.json"
    target.write_text("old")
    atomic.write_text(target, "new ✓")
    assert target.read_text(encoding="utf-8") == "new ✓" and _leftovers(tmp_path) == []


def test_an_error_in_the_writer_leaves_the_previous_file(tmp_path: Path) -> None:
    target = tmp_path / "plot.png"
    target.write_bytes(b"the good plot")
    with pytest.raises(RuntimeError), atomic.atomic_path(target) as temporary:
        temporary.write_bytes(b"half a plo")
        raise RuntimeError("matplotlib failed")
    assert target.read_bytes() == b"the good plot" and _leftovers(tmp_path) == []


def test_the_temporary_file_keeps_the_suffix_for_writers_that_infer_the_format(
    tmp_path: Path,
) -> None:
    with atomic.atomic_path(tmp_path / "gait.png") as temporary:
        assert temporary.suffix == ".png" and temporary.parent == tmp_path
        temporary.write_bytes(b"png")


def test_a_given_mode_is_kept(tmp_path: Path) -> None:
    target = tmp_path / "graph.beh"
    atomic.write_text(target, "x", mode=0o640)
    assert stat.S_IMODE(target.stat().st_mode) == 0o640


# `beh compile -o` under a file-size limit (SIGXFSZ ignored: writes fail with EFBIG, as on a
# full disk): the schedule is larger than the limit.
FULL_DISK = """
import resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (2000, 2000))
from behgraph.cli import main
main(sys.argv[1:])
"""


def test_a_full_disk_during_beh_compile_keeps_the_good_schedule(tmp_path: Path) -> None:
    target = tmp_path / "hello.json"
    good = CliRunner().invoke(main, ["compile", str(HELLO), "-o", str(target)])
    assert good.exit_code == 0, good.output
    before = target.read_bytes()
    assert len(before) > 2000
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    result = subprocess.run(
        [
            sys.executable,
            "-c",
            textwrap.dedent(FULL_DISK),
            "compile",
            str(HELLO),
            "-o",
            str(target),
        ],
        env=env,
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert result.returncode == 2, result.stderr
    assert "cannot write" in result.stderr and "Traceback" not in result.stderr
    assert target.read_bytes() == before and _leftovers(tmp_path) == []


def test_claiming_a_directory_with_another_runs_files(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    assert atomic.claim_run_dir(tmp_path) == []  # other files are no obstacle
    (tmp_path / "summary.json").write_text("{}")
    (tmp_path / "walk.gif").write_bytes(b"GIF")
    with pytest.raises(atomic.StaleRunError, match=r"summary.json, walk.gif.*--force"):
        atomic.claim_run_dir(tmp_path)
    removed = atomic.claim_run_dir(tmp_path, force=True)
    assert sorted(p.name for p in removed) == ["summary.json", "walk.gif"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_beh_run_refuses_an_out_dir_of_another_run_unless_forced(tmp_path: Path) -> None:
    out = tmp_path / "walk"
    out.mkdir()
    (out / "summary.json").write_text('{"old": true}')
    (out / "walk.gif").write_bytes(b"old animation")
    args = ["run", str(ROOT / "graphs" / "lauron.beh"), "--seconds", "0.05", "--out", str(out)]
    refused = CliRunner().invoke(main, [*args, "--no-animation"])
    assert refused.exit_code == 2 and "--force" in refused.output
    assert (out / "summary.json").read_text() == '{"old": true}'
    forced = CliRunner().invoke(main, [*args, "--no-animation", "--force"])
    assert forced.exit_code == 0, forced.output
    assert not (out / "walk.gif").exists()  # no stale animation beside the new summary
    assert '"old"' not in (out / "summary.json").read_text()


def test_a_fifo_as_the_target_is_written_into_and_stays_a_fifo(tmp_path: Path) -> None:
    """`-o PIPE` put a regular file where the FIFO was (and `-o /dev/full`, run as root,
    replaced the device node): a device or FIFO is written straight into, never renamed over."""
    import threading

    pipe = tmp_path / "schedule.pipe"
    os.mkfifo(pipe)
    received: list[bytes] = []
    reader = threading.Thread(target=lambda: received.append(pipe.read_bytes()))
    reader.start()
    result = CliRunner().invoke(main, ["compile", str(HELLO), "-o", str(pipe)])
    reader.join(timeout=30)
    assert result.exit_code == 0, result.output
    assert stat.S_ISFIFO(pipe.stat().st_mode)
    assert received and b'"base_rate_hz"' in received[0]
    assert _leftovers(tmp_path) == []


@pytest.mark.skipif(
    not (os.path.exists("/dev/full") and stat.S_ISCHR(os.stat("/dev/full").st_mode)),
    reason="needs Linux's /dev/full",
)
def test_a_write_to_a_full_device_is_an_error_and_the_device_stays() -> None:
    result = CliRunner().invoke(main, ["compile", str(HELLO), "-o", "/dev/full"])
    assert result.exit_code == 2, result.output
    assert "cannot write /dev/full: No space left on device" in result.output
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)
