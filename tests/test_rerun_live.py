"""`beh run --rerun-connect`: a run streamed live to a Rerun gRPC server, chunk by chunk.

The server is rerun's own (`python -m rerun --port P --save FILE`: a gRPC server without a
viewer, which writes what it receives to FILE); what it received must equal the `.rrd` the same
run writes with --rerun.
"""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import main

pytest.importorskip("rerun", reason="rerun-sdk (the `viewer` extra) is not installed")

from behgraph.viewers.rerun_live import grpc_url
from test_rerun_export import GRAPH, Rrd

STARTUP_SECONDS = 30.0


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _wait_for(port: int, server: subprocess.Popen[bytes]) -> None:
    deadline = time.monotonic() + STARTUP_SECONDS
    while time.monotonic() < deadline:
        assert server.poll() is None, "the rerun server exited"
        with socket.socket() as probe:
            if probe.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise AssertionError(f"the rerun server did not listen on {port}")


@pytest.fixture
def server(tmp_path: Path) -> Iterator[tuple[int, Path]]:
    port, saved = _free_port(), tmp_path / "received.rrd"
    command = [sys.executable, "-m", "rerun", "--port", str(port), "--save", str(saved)]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_for(port, process)
        yield port, saved
    finally:
        process.send_signal(signal.SIGINT)  # the server finishes FILE and exits
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()


def test_a_run_streamed_live_is_the_run_written_to_a_file(
    tmp_path: Path, server: tuple[int, Path]
) -> None:
    port, saved = server
    written = tmp_path / "written.rrd"
    arguments = ["run", str(GRAPH), "--seconds", "1.5", "--rerun", str(written)]
    arguments += ["--rerun-connect", f"127.0.0.1:{port}"]
    result = CliRunner().invoke(main, arguments)
    assert result.exit_code == 0, result.output
    assert "warning" not in result.output
    received = _received(saved)
    offline = Rrd(written).rows()
    # Live, the trunk's path is one strip per chunk of the recording (100 cycles).
    assert sorted(e for e in received if e.startswith("world/trunk_path/")) == [
        "world/trunk_path/0",
        "world/trunk_path/100",
    ]
    assert _without_paths(received) == _without_paths(offline)
    assert received["world/robot"] == 150


def _received(saved: Path) -> dict[str, int]:
    """What the server wrote, once it has written the whole run (it writes as it receives)."""
    deadline = time.monotonic() + 20
    rows: dict[str, int] = {}
    while time.monotonic() < deadline:
        if saved.exists():
            with warnings.catch_warnings():  # a file still being written has no footer yet
                warnings.simplefilter("ignore")
                rows = Rrd(saved).rows()
            if rows.get("world/robot") == 150:
                return rows
        time.sleep(0.2)
    return rows


def _without_paths(rows: dict[str, int]) -> dict[str, int]:
    return {e: n for e, n in rows.items() if not e.startswith(("world/trunk_path/", "__"))}


@pytest.mark.parametrize(
    ("address", "url"),
    [
        ("127.0.0.1:9000", "rerun+http://127.0.0.1:9000/proxy"),
        (":9000", "rerun+http://127.0.0.1:9000/proxy"),
        ("viewer.local", "rerun+http://viewer.local:9876/proxy"),
        ("rerun+http://h:1/proxy", "rerun+http://h:1/proxy"),
    ],
)
def test_the_address_is_a_grpc_proxy_url(address: str, url: str) -> None:
    assert grpc_url(address) == url
