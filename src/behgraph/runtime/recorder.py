"""Recording every port every cycle to one numpy `.npz` file, and reading it back.

The file is a zip of `.npy` arrays that `numpy.load` opens without behgraph:

    data = numpy.load("run.npz")
    header = json.loads(str(data["header"]))        # ports, rate, source, fault, meta
    data["cycle"], data["t"]                          # (n,) cycle numbers, simulated times
    data["value/leg[0].gc.foot_target"]               # (n, 3): the message, zeros where none
    data["present/leg[0].gc.foot_target"]             # (n,) bool: was there a message
    Schedule.from_json(str(data["schedule"]))         # the schedule that ran, as bound

While a run is going the file holds the header and the cycles so far in chunks
(`chunk/00000/value/<port>` ...), appended every `chunk_cycles` cycles, so a killed run still
leaves a readable file (`load_recording` reads both layouts). `close()` rewrites it as the
column layout above (write to a temporary file, then rename). A run that stopped on a fault
records the faulty cycle as far as it got and names the fault in the header.

Files are byte-identical for identical runs: members have a fixed timestamp and order, and the
header holds no wall-clock time.
"""

from __future__ import annotations

import json
import os
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import numpy.lib.format as npy_format

from behgraph.compiler.schedule import Port as PortSpec
from behgraph.compiler.schedule import PortType, Schedule
from behgraph.runtime.behaviour import Port
from behgraph.runtime.executor import Executor
from behgraph.runtime.faults import BehaviourFault
from behgraph.runtime.values import conforms, value_dtype, value_shape, zero_value

RECORDING_FORMAT = "behgraph-recording"
RECORDING_VERSION = 1
_FIXED_TIME = (1980, 1, 1, 0, 0, 0)


class RecordingError(ValueError):
    """A file that is not a readable behgraph recording."""


def port_header(spec: PortSpec) -> dict[str, Any]:
    return {
        "id": spec.id,
        "path": spec.path,
        "owner": spec.owner,
        "name": spec.name,
        "class": str(spec.port_class),
        "type": str(spec.type),
        "base": spec.type.base,
        "shape": list(spec.type.shape),
        "unit": spec.type.unit,
    }


def _port_type(entry: dict[str, Any]) -> PortType:
    return PortType(base=entry["base"], shape=tuple(entry["shape"]), unit=entry["unit"])


class _ScalarColumn:
    """A bool/int/float port: messages kept as Python objects, converted when a chunk is written."""

    __slots__ = ("dtype", "port", "type", "values", "zero")

    def __init__(self, port: Port, port_type: PortType) -> None:
        self.port = port
        self.type = port_type
        self.values: list[object] = []
        self.dtype = value_dtype(port_type)
        self.zero = zero_value(port_type)

    def take_lenient(self) -> None:
        value = self.port.value
        self.values.append(value if value is None or conforms(value, self.type) else None)

    def arrays(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        present = np.fromiter((v is not None for v in self.values), bool, n)
        zero = self.zero
        data: np.ndarray = np.array(
            [zero if v is None else v for v in self.values], dtype=self.dtype
        )
        self.values = []
        return data, present


class _ArrayColumn:
    """A vector/array port: each message is copied into a preallocated chunk buffer."""

    __slots__ = ("chunk", "data", "port", "present", "shape", "type")

    def __init__(self, port: Port, port_type: PortType, chunk: int) -> None:
        self.port = port
        self.type = port_type
        self.chunk = chunk
        self.shape = value_shape(port_type)
        self._reset()

    def _reset(self) -> None:
        self.data: np.ndarray = np.zeros((self.chunk, *self.shape), dtype=value_dtype(self.type))
        self.present = np.zeros(self.chunk, dtype=bool)

    def take_lenient(self, k: int) -> None:
        value = self.port.value
        if value is not None and conforms(value, self.type):
            self.data[k] = value
            self.present[k] = True

    def arrays(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        data, present = self.data[:n].copy(), self.present[:n].copy()
        self._reset()
        return data, present


class Recorder:
    """Records every port of `executor` after each cycle (call `record()`; the runner does)."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        executor: Executor,
        *,
        chunk_cycles: int = 500,
        meta: dict[str, Any] | None = None,
    ) -> None:
        if chunk_cycles < 1:
            raise ValueError("chunk_cycles must be at least 1")
        self.path = Path(path)
        self._executor = executor
        self._schedule = executor.schedule
        self._chunk = chunk_cycles
        self._meta = dict(meta or {})
        self._columns, self._column_of = self._make_columns(executor, chunk_cycles)
        self._bind_hot_loops()
        self._cycle: list[int] = []
        self._t: list[float] = []
        self._chunks_written = 0
        self._cycles_recorded = 0
        self._last_cycle = -1
        self._closed = False
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._schedule_json = executor.schedule.to_json()
        with zipfile.ZipFile(self.path, "w") as archive:
            _write_array(archive, "header", np.array(self._header_json(layout="chunks")))
            _write_array(archive, "schedule", np.array(self._schedule_json), zipfile.ZIP_DEFLATED)

    # ---- recording ----------------------------------------------------------------------------

    @staticmethod
    def _make_columns(
        executor: Executor, chunk: int
    ) -> tuple[list[_ScalarColumn | _ArrayColumn], list[int]]:
        """One column per distinct Port object (an aliased edge shares its source's column);
        `column_of[port id]` is the column a schedule port is written from."""
        columns: list[_ScalarColumn | _ArrayColumn] = []
        by_object: dict[int, int] = {}
        column_of: list[int] = []
        for spec in executor.schedule.ports:
            port = executor.ports[spec.id]
            if id(port) not in by_object:
                by_object[id(port)] = len(columns)
                scalar = value_shape(spec.type) == ()
                columns.append(
                    _ScalarColumn(port, spec.type)
                    if scalar
                    else _ArrayColumn(port, spec.type, chunk)
                )
            column_of.append(by_object[id(port)])
        return columns, column_of

    def _bind_hot_loops(self) -> None:
        """The (port, buffer) tuples `record()` walks; rebuilt when a chunk starts."""
        self._scalar_hot = tuple(
            (c.port, c.values) for c in self._columns if isinstance(c, _ScalarColumn)
        )
        self._array_hot = tuple(
            (c.port, c.data, c.present) for c in self._columns if isinstance(c, _ArrayColumn)
        )

    def record(self) -> None:
        """Store every port's current message as the current clock cycle."""
        if self._closed:
            raise RecordingError(f"{self.path}: the recorder is closed")
        port: Port | None
        for port, values in self._scalar_hot:
            values.append(port.value)
        k = len(self._cycle)
        port = None
        try:
            for port, data, present in self._array_hot:  # after a raise, `port` names it
                value = port.value
                if value is not None:
                    data[k] = value
                    present[k] = True
        except (ValueError, TypeError) as exc:
            raise RecordingError(f"cannot record {port.name if port else '?'}: {exc}") from exc
        self._end_cycle()

    def _record_lenient(self) -> None:
        """The faulty cycle: messages that are not valid are recorded as absent."""
        k = len(self._cycle)
        for column in self._columns:
            if isinstance(column, _ScalarColumn):
                column.take_lenient()
            else:
                column.take_lenient(k)
        self._end_cycle()

    def _end_cycle(self) -> None:
        clock = self._executor.clock
        self._cycle.append(clock.cycle)
        self._t.append(clock.t)
        self._last_cycle = clock.cycle
        self._cycles_recorded += 1
        if len(self._cycle) >= self._chunk:
            self.flush()

    def flush(self) -> None:
        """Append the cycles recorded since the last flush to the file."""
        if not self._cycle:
            return
        prefix = f"chunk/{self._chunks_written:05d}/"
        with zipfile.ZipFile(self.path, "a") as archive:
            for name, array in self._chunk_arrays():
                _write_array(archive, prefix + name, array)
        self._chunks_written += 1

    def _chunk_arrays(self) -> Iterator[tuple[str, np.ndarray]]:
        n = len(self._cycle)
        yield "cycle", np.array(self._cycle, dtype=np.int64)
        yield "t", np.array(self._t, dtype=np.float64)
        self._cycle, self._t = [], []
        arrays = [column.arrays(n) for column in self._columns]
        self._bind_hot_loops()
        for spec, column in zip(self._schedule.ports, self._column_of, strict=True):
            data, present = arrays[column]
            yield f"value/{spec.path}", data
            yield f"present/{spec.path}", present

    def close(self, fault: BaseException | None = None) -> None:
        """Flush, then rewrite the file in the column layout. With a fault: record the faulty
        cycle as far as it got (messages that are not valid are recorded as absent) and name
        the fault in the header."""
        if self._closed:
            return
        if fault is not None and self._last_cycle != self._executor.clock.cycle:
            self._record_lenient()
        self.flush()
        self._closed = True
        recording = load_recording(self.path)
        header = json.loads(self._header_json(layout="columns", fault=fault))
        header["cycles"] = recording.cycles
        _write_columns(self.path, header, self._schedule_json, recording)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type: object, exc: BaseException | None, tb: object) -> None:
        self.close(fault=exc)

    def _header_json(self, layout: str, fault: BaseException | None = None) -> str:
        schedule: Schedule = self._schedule
        plant = next((i.path for i in schedule.instances if i.is_plant), None)
        header = {
            "format": RECORDING_FORMAT,
            "version": RECORDING_VERSION,
            "layout": layout,
            "source": schedule.source,
            "base_rate_hz": schedule.base_rate_hz,
            "dt": self._executor.clock.dt,
            "plant": plant,
            "cycles": self._cycles_recorded,
            "fault": _fault_header(fault),
            "meta": self._meta,
            "ports": [port_header(s) for s in schedule.ports],
        }
        return json.dumps(header, indent=1, sort_keys=True)


def _fault_header(fault: BaseException | None) -> dict[str, Any] | None:
    if fault is None:
        return None
    entry: dict[str, Any] = {"message": str(fault), "type": type(fault).__name__}
    if isinstance(fault, BehaviourFault):
        entry.update(
            path=fault.path, pass_=fault.pass_, cycle=fault.cycle, t=fault.t, port=fault.port
        )
    return entry


# ---- the file -------------------------------------------------------------------------------


def _write_array(
    archive: zipfile.ZipFile, name: str, array: np.ndarray, compress: int = zipfile.ZIP_STORED
) -> None:
    info = zipfile.ZipInfo(name + ".npy", date_time=_FIXED_TIME)
    info.compress_type = compress
    info.external_attr = 0o644 << 16
    with archive.open(info, "w", force_zip64=True) as stream:
        npy_format.write_array(stream, np.asanyarray(array), allow_pickle=False)


def _write_columns(
    path: Path, header: dict[str, Any], schedule_json: str, recording: Recording
) -> None:
    temporary = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(temporary, "w") as archive:
        _write_array(archive, "header", np.array(json.dumps(header, indent=1, sort_keys=True)))
        _write_array(archive, "cycle", recording.cycle)
        _write_array(archive, "t", recording.t)
        _write_array(archive, "schedule", np.array(schedule_json), zipfile.ZIP_DEFLATED)
        for entry in header["ports"]:
            port = entry["path"]
            _write_array(archive, f"value/{port}", recording.values(port), zipfile.ZIP_DEFLATED)
            _write_array(archive, f"present/{port}", recording.present(port), zipfile.ZIP_DEFLATED)
    os.replace(temporary, path)


class Recording:
    """A recording loaded into memory: header, cycle/t columns, and per-port values."""

    def __init__(
        self,
        path: Path,
        header: dict[str, Any],
        cycle: np.ndarray,
        t: np.ndarray,
        values: dict[str, np.ndarray],
        present: dict[str, np.ndarray],
    ) -> None:
        self.path = path
        self.header = header
        self.cycle = cycle
        self.t = t
        self._values = values
        self._present = present
        self.ports: list[dict[str, Any]] = header["ports"]
        self.port_types = {p["path"]: _port_type(p) for p in self.ports}
        self.schedule_json: str | None = None  # the schedule that ran (None in foreign files)

    def schedule(self) -> Schedule | None:
        """The schedule the recorded run executed, as it was bound (rate overrides included)."""
        if self.schedule_json is None:
            return None
        try:
            return Schedule.from_json(self.schedule_json)
        except ValueError as exc:
            raise RecordingError(f"{self.path}: the recorded schedule is unreadable") from exc

    @property
    def cycles(self) -> int:
        return len(self.cycle)

    @property
    def fault(self) -> dict[str, Any] | None:
        return self.header.get("fault")

    def has_port(self, port: str) -> bool:
        return port in self._values

    def values(self, port: str) -> np.ndarray:
        return self._values[self._known(port)]

    def present(self, port: str) -> np.ndarray:
        return self._present[self._known(port)]

    def messages(self, port: str) -> list[object]:
        """One Python message per cycle (None where there was none), as behaviours see them."""
        values, present = self.values(port), self.present(port)
        rows = values.tolist() if values.ndim == 1 else list(values)
        return [row if here else None for row, here in zip(rows, present.tolist(), strict=True)]

    def _known(self, port: str) -> str:
        if port not in self._values:
            raise KeyError(f"{self.path}: no port {port!r} in the recording")
        return port


def load_recording(path: str | os.PathLike[str]) -> Recording:
    """Read a recording in either layout; RecordingError for anything that is not one."""
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            members = {name.removesuffix(".npy"): name for name in archive.namelist()}
            header = _read_header(path, archive, members)
            if header["layout"] == "columns":
                recording = _read_columns(path, archive, members, header)
            else:
                recording = _read_chunks(path, archive, members, header)
            if "schedule" in members:
                recording.schedule_json = str(_read_array(archive, members["schedule"]))
            return recording
    except FileNotFoundError as exc:
        raise RecordingError(f"{path}: no such file") from exc
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise RecordingError(f"{path}: not a readable recording (.npz) file: {exc}") from exc


def _read_header(path: Path, archive: zipfile.ZipFile, members: dict[str, str]) -> dict[str, Any]:
    if "header" not in members:
        raise RecordingError(f"{path}: not a behgraph recording (no header array)")
    try:
        header = json.loads(str(_read_array(archive, members["header"])))
    except (ValueError, TypeError) as exc:
        raise RecordingError(f"{path}: the recording's header is not valid JSON: {exc}") from exc
    if not isinstance(header, dict) or header.get("format") != RECORDING_FORMAT:
        raise RecordingError(
            f"{path}: not a behgraph recording (header format is "
            f"{header.get('format') if isinstance(header, dict) else header!r})"
        )
    if header.get("version") != RECORDING_VERSION:
        raise RecordingError(
            f"{path}: recording version {header.get('version')} is not "
            f"supported (this behgraph reads version {RECORDING_VERSION})"
        )
    return header


def _read_array(archive: zipfile.ZipFile, member: str) -> np.ndarray:
    with archive.open(member) as stream:
        return npy_format.read_array(stream, allow_pickle=False)


def _read_columns(
    path: Path, archive: zipfile.ZipFile, members: dict[str, str], header: dict[str, Any]
) -> Recording:
    def get(name: str) -> np.ndarray:
        if name not in members:
            raise RecordingError(f"{path}: the recording lacks the array {name!r}")
        return _read_array(archive, members[name])

    ports = [p["path"] for p in header["ports"]]
    return Recording(
        path,
        header,
        get("cycle"),
        get("t"),
        {p: get(f"value/{p}") for p in ports},
        {p: get(f"present/{p}") for p in ports},
    )


def _read_chunks(
    path: Path, archive: zipfile.ZipFile, members: dict[str, str], header: dict[str, Any]
) -> Recording:
    chunk_ids = sorted({name.split("/")[1] for name in members if name.startswith("chunk/")})
    ports = [p["path"] for p in header["ports"]]
    parts: dict[str, list[np.ndarray]] = {}
    names = ["cycle", "t"] + [f"value/{p}" for p in ports] + [f"present/{p}" for p in ports]
    for chunk in chunk_ids:
        for name in names:
            member = members.get(f"chunk/{chunk}/{name}")
            if member is None:  # a chunk cut short by a crash: keep the complete ones
                break
            parts.setdefault(name, []).append(_read_array(archive, member))
    counts = {len(v) for v in parts.values()}
    complete = min(counts) if counts else 0

    def joined(name: str, entry: dict[str, Any] | None = None) -> np.ndarray:
        chunks = parts.get(name, [])[:complete]
        if chunks:
            return np.concatenate(chunks)
        if entry is None:
            return np.zeros(0, dtype=np.int64 if name == "cycle" else np.float64)
        ptype = _port_type(entry)
        if name.startswith("present/"):
            return np.zeros(0, dtype=bool)
        return np.zeros((0, *value_shape(ptype)), dtype=value_dtype(ptype))

    by_path = {p["path"]: p for p in header["ports"]}
    return Recording(
        path,
        header,
        joined("cycle"),
        joined("t"),
        {p: joined(f"value/{p}", by_path[p]) for p in ports},
        {p: joined(f"present/{p}", by_path[p]) for p in ports},
    )
