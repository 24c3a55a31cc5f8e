"""A run streamed live to a Rerun viewer, one recording chunk at a time.

    live = LiveStream("rerun+http://127.0.0.1:9876/proxy", Path("out/recording.arrows"))
    live.start()          # before the run: waits for the recording to appear
    ...                   # the run writes its recording (behgraph.runtime.recorder)
    live.finish()         # after it: sends what is left, disconnects

A background thread follows the recording file as the run appends to it (an Arrow IPC stream,
one record batch per `DEFAULT_CHUNK_CYCLES` cycles, flushed as soon as it is complete) and logs
each batch with behgraph.viewers.rerun_log, the same code `beh view` uses. The viewer therefore
lags the run by at most one chunk (100 cycles, 1 s of simulated time at 100 Hz) and the run's own
loop does no Rerun work at all; what the viewer finally holds equals the `.rrd` of the run.
"""

from __future__ import annotations

import socket
import threading
import time
import urllib.parse
from pathlib import Path
from typing import BinaryIO

import pyarrow as pa
import rerun as rr

from behgraph.runtime.recording import RecordingError, chunk_columns, header_of
from behgraph.viewers.rerun_log import log_cycles, log_static, new_stream

POLL_SECONDS = 0.05
FLUSH_SECONDS = 5.0  # after the run, how long to wait for the viewer to take what is left
DEFAULT_PORT = 9876


def grpc_url(address: str) -> str:
    """`HOST:PORT` (or `:PORT`, or a full `rerun+http://...` URL) as a Rerun gRPC proxy URL."""
    if "://" in address:
        return address
    host, _, port = address.rpartition(":")
    if not port.isdigit():
        host, port = address, str(DEFAULT_PORT)
    return f"rerun+http://{host or '127.0.0.1'}:{port}/proxy"


def listening(url: str, timeout: float = 2.0) -> bool:
    """Whether something accepts connections at the gRPC URL's host and port."""
    parts = urllib.parse.urlsplit(url)
    try:
        port = parts.port or DEFAULT_PORT
        with socket.create_connection((parts.hostname or "127.0.0.1", port), timeout=timeout):
            return True
    except (OSError, ValueError):
        return False


class _Follower:
    """A file being appended to, read as if it were complete: `read` waits for more bytes
    until the writer is done (then it returns what is there, as at the end of a file)."""

    def __init__(self, path: Path, done: threading.Event) -> None:
        self.path = path
        self.done = done
        self._file: BinaryIO | None = None
        self.closed = False

    def _open(self) -> BinaryIO | None:
        while self._file is None:
            if self.path.exists():
                self._file = self.path.open("rb")
            elif self.done.is_set():
                return None
            else:
                time.sleep(POLL_SECONDS)
        return self._file

    def read(self, size: int = -1) -> bytes:
        file = self._open()
        if file is None:
            return b""
        if size < 0:
            self.done.wait()
            return file.read()
        parts: list[bytes] = []
        while size > 0:
            data = file.read(size)
            if not data and self.done.is_set():
                data = file.read(size)  # the writer is done: what is there is all there is
                if not data:
                    break
            if not data:
                time.sleep(POLL_SECONDS)
            parts.append(data)
            size -= len(data)
        return b"".join(parts)

    def readable(self) -> bool:
        return True

    def close(self) -> None:
        self.closed = True
        if self._file is not None:
            self._file.close()


class LiveStream:
    """Streams the recording at `recording_path`, while it is written, to the viewer at `url`."""

    def __init__(self, url: str, recording_path: Path) -> None:
        self.url = url
        self.recording_path = recording_path
        self.error: str | None = None  # why streaming stopped early (None: it did not)
        self.chunks = 0
        self._done = threading.Event()
        self._thread = threading.Thread(target=self._stream, name="rerun-live", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def finish(self) -> None:
        """The run has ended: send the rest of the recording, then disconnect."""
        self._done.set()
        self._thread.join()

    def _stream(self) -> None:
        follower = _Follower(self.recording_path, self._done)
        stream: rr.RecordingStream | None = None
        try:
            reader = pa.ipc.open_stream(pa.PythonFile(follower, mode="r"))
            header = header_of(self.recording_path, reader.schema)
            stream = new_stream(header)
            stream.connect_grpc(self.url)
            log_static(stream, header)
            winners: dict[str, int] = {}
            for batch in reader:
                if batch.num_rows:
                    columns = chunk_columns(self.recording_path, header, batch)
                    log_cycles(stream, header, columns, winners)
                    self.chunks += 1
        except (pa.ArrowException, OSError, RecordingError, ValueError) as error:
            self.error = str(error).splitlines()[0] if str(error) else type(error).__name__
        finally:
            follower.close()
            if stream is not None:
                stream.flush(timeout_sec=FLUSH_SECONDS)
                stream.disconnect()
