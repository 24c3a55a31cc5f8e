"""Recording a run: every port, every arbiter's winner and extra sources (the world), per cycle.

    recorder = Recorder("out/recording.arrows", executor, meta={"seed": 1}, sources=[world])
    run(executor, plant, cycles, recorder=recorder)   # the runner calls record() every cycle
    recorder.close()                                   # or: with Recorder(...) as recorder

The file is an Arrow IPC stream (behgraph.runtime.recording describes every column and the
header): the schema is written when the recorder is made, then every `chunk_cycles` cycles one
record batch is appended and flushed to the operating system, so a kill or a full disk at any
moment keeps every chunk written before it. Nothing is ever rewritten. `close(fault)` appends
the cycles still in memory and an end batch saying how the run ended: complete, a fault (its
message, path, pass, cycle) or an interruption (Ctrl-C). After a failed write the recorder
writes nothing more (a later append could not follow a half-written batch) and raises
RecordingError. Identical runs give byte-identical files (no wall-clock time anywhere).

Extra columns come from `ColumnSource` objects (behgraph.sim.world_sampler.WorldSampler is the
world): each declares its columns once, describes itself once (into the header) and gives one
value per column per cycle.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, Protocol

import numpy as np
import pyarrow as pa

from behgraph.compiler.schedule import ArbitrateStep, PortType, Schedule
from behgraph.compiler.schedule import Port as PortSpec
from behgraph.runtime.arbiters import Inhibitor, Suppressor, winner
from behgraph.runtime.behaviour import Port
from behgraph.runtime.executor import Executor
from behgraph.runtime.faults import BehaviourFault
from behgraph.runtime.recording import (
    CHUNK_KEY,
    END_KEY,
    HEADER_KEY,
    RECORDING_FORMAT,
    RECORDING_VERSION,
    SCHEDULE_KEY,
    EndStatus,
    RecordingError,
    arrow_type,
    hold_column,
    winner_column,
)
from behgraph.runtime.values import conforms, value_dtype, value_shape

DEFAULT_CHUNK_CYCLES = 100


@dataclass(frozen=True)
class ExtraColumn:
    """A column a ColumnSource gives every cycle: `name` such as "world/trunk_position"."""

    name: str
    type: PortType


class ColumnSource(Protocol):
    """Extra per-cycle columns beside the ports (the simulated world, ...)."""

    name: str  # the prefix of its columns and its key in the header's `sources`

    def columns(self) -> Sequence[ExtraColumn]: ...

    def description(self) -> dict[str, Any]: ...  # once, into the header (JSON values)

    def sample(self) -> Sequence[object]: ...  # this cycle: one value per column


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


def _column_header(column: ExtraColumn) -> dict[str, Any]:
    ptype = column.type
    return {"path": column.name, "base": ptype.base, "shape": list(ptype.shape), "unit": ptype.unit}


def to_arrow(values: np.ndarray, present: np.ndarray, port_type: PortType) -> pa.Array:
    """A numpy column (cycles, *shape) with a presence mask as an Arrow array (nulls: absent)."""
    shape = value_shape(port_type)
    if not shape:
        return pa.array(values, type=arrow_type(port_type), mask=~present)
    child: pa.Array = pa.array(values.reshape(-1))
    for k, size in enumerate(reversed(shape)):
        outer = k == len(shape) - 1
        child = pa.FixedSizeListArray.from_arrays(
            child, size, mask=pa.array(~present) if outer else None
        )
    return child


class _ScalarColumn:
    """A bool/int/float port: messages kept as Python objects, converted when a chunk is written."""

    __slots__ = ("arrow", "port", "type", "values")

    def __init__(self, port: Port, port_type: PortType) -> None:
        self.port = port
        self.type = port_type
        self.arrow = arrow_type(port_type)
        self.values: list[object] = []

    def take_lenient(self, k: int) -> None:
        value = self.port.value
        self.values.append(value if value is None or conforms(value, self.type) else None)

    def chunk(self, n: int) -> pa.Array:
        values, self.values = self.values, []
        return pa.array(values, type=self.arrow)


class _ArrayColumn:
    """A vector/array column: each message is copied into a preallocated chunk buffer."""

    __slots__ = ("data", "port", "present", "rows", "shape", "type")

    def __init__(self, port: Port | None, port_type: PortType, rows: int) -> None:
        self.port = port
        self.type = port_type
        self.rows = rows
        self.shape = value_shape(port_type)
        self._reset()

    def _reset(self) -> None:
        self.data: np.ndarray = np.zeros((self.rows, *self.shape), dtype=value_dtype(self.type))
        self.present: np.ndarray = np.zeros(self.rows, dtype=bool)

    def put_lenient(self, k: int, value: object) -> None:
        if value is not None and conforms(value, self.type):
            self.data[k] = value
            self.present[k] = True

    def take_lenient(self, k: int) -> None:
        self.put_lenient(k, self.port.value if self.port is not None else None)

    def chunk(self, n: int) -> pa.Array:
        array = to_arrow(self.data[:n].copy(), self.present[:n].copy(), self.type)
        self._reset()
        return array


class _Arbitration:
    """Per arbiter and cycle: the winning input (arbiters.winner) and the hold counter."""

    def __init__(self, executor: Executor, rows: int) -> None:
        schedule = executor.schedule
        divisors = {
            schedule.arbiters[s.arbiter].path: s.divisor
            for s in schedule.steps
            if isinstance(s, ArbitrateStep)
        }
        self._clock = executor.clock
        self.entries = [
            (arbiter.path, executor.arbiters[arbiter.path], divisors.get(arbiter.path, 1))
            for arbiter in schedule.arbiters
        ]
        self._holds = [getattr(bound, "hold", 0) for _, bound, _ in self.entries]
        self._rows = rows
        self._reset()

    def _reset(self) -> None:
        n = len(self.entries)
        self.winner = np.zeros((n, self._rows), dtype=np.int8)
        self.won = np.zeros((n, self._rows), dtype=bool)
        self.hold = np.zeros((n, self._rows), dtype=np.int32)

    def take(self, k: int) -> None:
        cycle = self._clock.cycle
        for a, (_, bound, divisor) in enumerate(self.entries):
            hold = getattr(bound, "hold", 0)
            chosen = winner(bound, self._holds[a]) if cycle % divisor == 0 else None
            if chosen is not None:
                self.winner[a, k] = chosen
                self.won[a, k] = True
            self.hold[a, k] = hold
            self._holds[a] = hold

    def chunk(self, n: int) -> list[pa.Array]:
        arrays: list[pa.Array] = []
        for a, (_, bound, _) in enumerate(self.entries):
            arrays.append(pa.array(self.winner[a, :n], type=pa.int8(), mask=~self.won[a, :n]))
            if isinstance(bound, Suppressor | Inhibitor):
                arrays.append(pa.array(self.hold[a, :n], type=pa.int32()))
        self._reset()
        return arrays


class Recorder:
    """Records every port of `executor` after each cycle (call `record()`; the runner does)."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        executor: Executor,
        *,
        chunk_cycles: int = DEFAULT_CHUNK_CYCLES,
        meta: dict[str, Any] | None = None,
        sources: Sequence[ColumnSource] = (),
    ) -> None:
        if chunk_cycles < 1:
            raise ValueError("chunk_cycles must be at least 1")
        self.path = Path(path)
        self._executor = executor
        self._schedule: Schedule = executor.schedule
        self._chunk = chunk_cycles
        self._columns, self._column_of = self._make_columns(executor, chunk_cycles)
        self._arbitration = _Arbitration(executor, chunk_cycles)
        self._sources = list(sources)
        self._extra = [
            (column, _ArrayColumn(None, column.type, chunk_cycles))
            for source in self._sources
            for column in source.columns()
        ]
        self._bind_hot_loops()
        self._cycle: list[int] = []
        self._t: list[float] = []
        self._cycles_written = 0
        self._last_cycle = -1
        self._closed = False
        self._broken = False
        self.schema = self._make_schema(dict(meta or {}))
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file: IO[bytes] = self.path.open("wb", buffering=0)
        self._sink = _PendingBytes()
        self._writer: pa.ipc.RecordBatchStreamWriter | None = None
        self._append(lambda: self._open_stream())

    # ---- the columns --------------------------------------------------------------------------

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
            (c.port, c.data, c.present)
            for c in self._columns
            if isinstance(c, _ArrayColumn) and c.port is not None
        )
        self._extra_hot = tuple((c.data, c.present) for _, c in self._extra)

    def _make_schema(self, meta: dict[str, Any]) -> pa.Schema:
        schedule = self._schedule
        plant = next((i.path for i in schedule.instances if i.is_plant), None)
        header = {
            "format": RECORDING_FORMAT,
            "version": RECORDING_VERSION,
            "source": schedule.source,
            "base_rate_hz": schedule.base_rate_hz,
            "dt": self._executor.clock.dt,
            "plant": plant,
            "meta": meta,
            "ports": [port_header(s) for s in schedule.ports],
            "arbiters": [
                {
                    "path": a.path,
                    "kind": a.kind,
                    "inputs": [schedule.ports[i].name for i in a.inputs],
                }
                for a in schedule.arbiters
            ],
            "columns": [_column_header(column) for column, _ in self._extra],
            "sources": {source.name: source.description() for source in self._sources},
        }
        fields = [pa.field("cycle", pa.int64()), pa.field("t", pa.float64())]
        fields += [pa.field(s.path, arrow_type(s.type)) for s in schedule.ports]
        for path, bound, _ in self._arbitration.entries:
            fields.append(pa.field(winner_column(path), pa.int8()))
            if isinstance(bound, Suppressor | Inhibitor):
                fields.append(pa.field(hold_column(path), pa.int32()))
        fields += [pa.field(column.name, arrow_type(column.type)) for column, _ in self._extra]
        metadata = {
            HEADER_KEY: json.dumps(header, sort_keys=True, allow_nan=False),
            SCHEDULE_KEY: schedule.to_json(),
        }
        return pa.schema(fields, metadata=metadata)

    # ---- recording ----------------------------------------------------------------------------

    def record(self) -> None:
        """Store every port's current message as the current clock cycle."""
        if self._closed:
            raise RecordingError(f"{self.path}: the recorder is closed")
        for scalar, values in self._scalar_hot:
            values.append(scalar.value)
        k = len(self._cycle)
        try:
            for port, data, present in self._array_hot:
                value = port.value
                if value is not None:
                    data[k] = value
                    present[k] = True
            for (data, present), value in zip(self._extra_hot, self._samples(), strict=True):
                data[k] = value
                present[k] = True
        except (ValueError, TypeError) as exc:
            raise RecordingError(f"cannot record {self._unrecordable()}: {exc}") from exc
        self._arbitration.take(k)
        self._end_cycle()

    def _unrecordable(self) -> str:
        """The first array port holding a message of the wrong shape or type (error path)."""
        for column in self._columns:
            port = column.port
            if port is not None and not conforms(port.value, column.type):
                return port.name
        return "an extra column"

    def _samples(self) -> list[object]:
        return [value for source in self._sources for value in source.sample()]

    def _record_lenient(self) -> None:
        """The faulty cycle: messages that are not valid are recorded as absent."""
        k = len(self._cycle)
        for column in self._columns:
            column.take_lenient(k)
        try:
            samples: list[object] = self._samples()
        except Exception:
            samples = [None] * len(self._extra)
        for (_, column), value in zip(self._extra, samples, strict=True):
            column.put_lenient(k, value)
        self._arbitration.take(k)
        self._end_cycle()

    def _end_cycle(self) -> None:
        clock = self._executor.clock
        self._cycle.append(clock.cycle)
        self._t.append(clock.t)
        self._last_cycle = clock.cycle
        if len(self._cycle) >= self._chunk:
            self.flush()

    def flush(self) -> None:
        """Append the cycles recorded since the last flush to the file, as one record batch."""
        if not self._cycle or self._broken:
            return
        batch, first = self._batch(), self._cycles_written
        self._append(lambda: self._write(batch, {CHUNK_KEY: _chunk_json(first, batch.num_rows)}))
        self._cycles_written += batch.num_rows

    def _batch(self) -> pa.RecordBatch:
        n = len(self._cycle)
        cycle, t = pa.array(self._cycle, pa.int64()), pa.array(self._t, pa.float64())
        self._cycle, self._t = [], []
        try:
            chunks = [column.chunk(n) for column in self._columns]
        except (pa.ArrowException, OverflowError, TypeError, ValueError) as exc:
            raise RecordingError(f"{self.path}: a message cannot be recorded: {exc}") from exc
        ports = [chunks[column] for column in self._column_of]
        extra = [column.chunk(n) for _, column in self._extra]
        self._bind_hot_loops()
        arrays = [cycle, t, *ports, *self._arbitration.chunk(n), *extra]
        return pa.RecordBatch.from_arrays(arrays, schema=self.schema)

    def _open_stream(self) -> None:
        self._writer = pa.ipc.new_stream(self._sink, self.schema)
        self._sink.drain_to(self._file)

    def _write(self, batch: pa.RecordBatch, metadata: dict[bytes, str]) -> None:
        assert self._writer is not None
        self._writer.write_batch(batch, custom_metadata=metadata)
        self._sink.drain_to(self._file)

    def _end_stream(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._sink.drain_to(self._file)

    def _append(self, write: Any) -> None:
        """Run one write; after any failure (a full disk, a signal) never write again."""
        if self._broken:
            return
        try:
            write()
        except BaseException as exc:
            self._broken = True
            if isinstance(exc, OSError | pa.ArrowException):
                raise RecordingError(
                    f"{self.path}: cannot append to the recording ({_reason(exc)}); the "
                    f"{self._cycles_written} cycle(s) written before are kept"
                ) from exc
            raise

    def close(self, fault: BaseException | None = None) -> None:
        """Append what is still in memory and the end batch. With a fault (or an interruption):
        record the cycle it stopped in as far as it got (messages that are not valid are
        recorded as absent) and say how the run ended."""
        if self._closed:
            return
        self._closed = True
        partial = fault is not None and self._last_cycle != self._executor.clock.cycle
        try:
            if partial and not self._broken:
                self._record_lenient()
            self.flush()
            end = _end_entry(fault, self._cycles_written, partial)
            empty = pa.RecordBatch.from_pylist([], schema=self.schema)
            metadata = {CHUNK_KEY: _chunk_json(self._cycles_written, 0), END_KEY: end}
            self._append(lambda: self._write(empty, metadata))
            self._append(self._end_stream)
        except RecordingError:
            if fault is None:  # with a fault, that fault is what the caller reports
                raise
        finally:
            self._file.close()

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type: object, exc: BaseException | None, tb: object) -> None:
        self.close(fault=exc)


class _PendingBytes:
    """The Arrow writer's sink: it collects one batch's bytes, which then go to the file in
    one unbuffered write (nothing lingers in a buffer that a later close could flush)."""

    closed = False

    def __init__(self) -> None:
        self._pending: list[bytes] = []
        self._position = 0

    def write(self, data: bytes) -> int:
        self._pending.append(bytes(data))
        self._position += len(data)
        return len(data)

    def tell(self) -> int:
        return self._position

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass

    def writable(self) -> bool:
        return True

    def drain_to(self, file: IO[bytes]) -> None:
        view = memoryview(b"".join(self._pending))
        self._pending.clear()
        while view:
            written = file.write(view)
            if not written:
                raise OSError("the recording file took no bytes")
            view = view[written:]


def _chunk_json(first_cycle: int, cycles: int) -> str:
    return json.dumps({"first_cycle": first_cycle, "cycles": cycles})


def _end_entry(fault: BaseException | None, cycles: int, partial: bool) -> str:
    status: EndStatus = "complete"
    if isinstance(fault, KeyboardInterrupt):
        status = "interrupted"
    elif fault is not None:
        status = "fault"
    entry = {
        "status": status,
        "cycles": cycles,
        "partial_last_cycle": partial,
        "fault": fault_entry(fault, cycles),
    }
    return json.dumps(entry, sort_keys=True, default=str)


def fault_entry(fault: BaseException | None, cycles: int) -> dict[str, Any] | None:
    """How a run ended early, with a message that always says something."""
    if fault is None:
        return None
    if isinstance(fault, KeyboardInterrupt):
        message = f"interrupted (Ctrl-C) after {cycles} recorded cycle(s)"
    else:
        message = str(fault) or f"{type(fault).__name__} (no message)"
    entry: dict[str, Any] = {"message": message, "type": type(fault).__name__}
    if isinstance(fault, BehaviourFault):
        entry.update(
            path=fault.path, pass_=fault.pass_, cycle=fault.cycle, t=fault.t, port=fault.port
        )
    return entry


def _reason(error: BaseException) -> str:
    if isinstance(error, OSError) and error.strerror:
        return error.strerror
    return str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
