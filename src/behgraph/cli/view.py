"""`beh view LOG -o FILE.rrd`: a recording as a Rerun recording; `beh run --rerun` and
`--rerun-connect`."""

from __future__ import annotations

import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import click

from behgraph.cli.common import EXIT_USAGE, GivenPath, fail, output_file
from behgraph.runtime.recording import RECORDING_NAME

if TYPE_CHECKING:
    from behgraph.runtime.recording import Recording
    from behgraph.viewers.rerun_live import LiveStream

INSTALL_HINT = "install it with `pip install 'behgraph[viewer]'` (or `pip install rerun-sdk`)"


@click.command(
    "view",
    epilog="""\b
Open FILE.rrd with the Rerun viewer (`rerun FILE.rrd`, from `pip install rerun-sdk`): the robot
over the terrain in 3D, foot forces, the trunk's path, every port as a time series on the
sim_time timeline, each arbiter's winner in the state timeline, the gait (docs/viewing.md).
Exit status: 0 written, 2 a bad recording, an unwritable FILE or no rerun-sdk.
\b
Examples:
  beh run graphs/lauron.beh --seconds 10 --record --out results/walk
  beh view results/walk/recording.arrows -o walk.rrd && rerun walk.rrd""",
)
@click.argument("log", type=GivenPath(path_type=Path))
@click.option("-o", "--output", "output_name", required=True, metavar="FILE.rrd", help="write here")
def view_command(log: Path, output_name: str) -> None:
    """Write LOG (a recording of `beh run --record`) as a Rerun recording (.rrd)."""
    from behgraph.runtime.recording import RecordingError, load_recording

    output = output_file(output_name)
    require_rerun("beh view")
    try:
        recording = load_recording(log)
    except RecordingError as error:
        fail(f"error: {error}", EXIT_USAGE)
    write_rrd(recording, output)


def require_rerun(what: str) -> None:
    """Exit 2 with how to install it when rerun-sdk is missing."""
    try:
        import rerun  # noqa: F401
    except ImportError:
        fail(f"error: {what} needs the Rerun SDK (rerun-sdk), not installed; {INSTALL_HINT}")


def write_rrd(recording: Recording, output: Path) -> None:
    """The recording as OUTPUT.rrd (atomically: a failed write leaves no half file)."""
    from behgraph import atomic
    from behgraph.viewers.rerun_log import WorldDescriptionError, save_rrd

    try:
        with atomic.atomic_path(output) as temporary:
            save_rrd(recording, temporary)
    except WorldDescriptionError as error:
        fail(f"error: {recording.path}: {error}", EXIT_USAGE)
    except OSError as error:
        fail(f"error: cannot write {output}: {error.strerror or error}", EXIT_USAGE)
    click.echo(f"wrote {output} ({recording.cycles} cycles)", err=True)


@contextmanager
def rerun_of_run(
    rrd: str | None, connect: str | None, record: Path | None
) -> Iterator[Path | None]:
    """Around a `beh run`: yields where the run records (`record`, or with --rerun or
    --rerun-connect and no --record a temporary file), streams that recording live to the
    viewer at CONNECT while it is written, and writes it as RRD once the run has ended."""
    if rrd is None and connect is None:
        yield record
        return
    require_rerun("--rerun" if rrd is not None else "--rerun-connect")
    output = None if rrd is None else output_file(rrd, "--rerun")
    if output is not None and not output.resolve().parent.is_dir():
        fail(f"error: --rerun {rrd}: no directory {output.parent} to write it in")
    with tempfile.TemporaryDirectory(prefix="beh-rerun-") as scratch:
        path = record if record is not None else Path(scratch) / RECORDING_NAME
        live = _start_live(connect, path)
        try:
            yield path
        finally:
            if live is not None:
                live.finish()
        if live is not None and live.error is not None:
            click.echo(f"warning: --rerun-connect {connect}: {live.error}", err=True)
        if output is not None:
            _write_run_rrd(path, output)


def _start_live(connect: str | None, path: Path) -> LiveStream | None:
    if connect is None:
        return None
    from behgraph.viewers.rerun_live import LiveStream, grpc_url, listening

    url = grpc_url(connect)
    if not listening(url):
        fail(
            f"error: --rerun-connect {connect}: no Rerun viewer listens at {url}; start one "
            "(`rerun`, it listens on 127.0.0.1:9876) or give its address"
        )
    live = LiveStream(url, path)
    live.start()
    return live


def _write_run_rrd(path: Path, output: Path) -> None:
    from behgraph.runtime.recording import RecordingError, load_recording

    try:
        recording = load_recording(path)
    except RecordingError as error:
        fail(f"error: --rerun {output}: the run's recording is unreadable: {error}", EXIT_USAGE)
    write_rrd(recording, output)
