"""The recording format (an Arrow IPC stream) and its reader, which trusts nothing in the file.

A recording is one Apache Arrow IPC *stream* file (`recording.arrows`): the schema once, then one
record batch per chunk of cycles, appended and flushed as the run goes, so a kill or a full disk
at any instant loses at most the chunk being written. Any Arrow reader opens it:

    import pyarrow as pa
    table = pa.ipc.open_stream("recording.arrows").read_all()      # one row per cycle
    header = json.loads(table.schema.metadata[b"behgraph.header"])

Columns, in this order (one row per cycle):

- `cycle` (int64), `t` (float64, s);
- every port, named by its path (`plant.foot_force[0]`): bool, int64 or float64; vec3, pose and
  `T[n]` as nested fixed_size_list of those; null = no message that cycle;
- per arbiter `arbiter/<path>/winner` (int8: the index of the input that won, in the header's
  `arbiters[].inputs`; null = none) and, for suppressors and inhibitors, `arbiter/<path>/hold`
  (int32: the hold counter after the cycle);
- the extra sources' columns, `<source>/<name>` (the header's `columns`), e.g. `world/...`.

Schema metadata: `behgraph.header` (JSON: format, version, source, rate, dt, plant, meta, ports,
arbiters, extra columns, the sources' descriptions such as the terrain) and `behgraph.schedule`
(the schedule that ran, as JSON). Each batch carries `behgraph.chunk` (`first_cycle`, `cycles`);
the last one, written by `Recorder.close()`, also `behgraph.end` (`status` complete / fault /
interrupted, `fault`, `cycles`, `partial_last_cycle`). A file without an end batch was cut short.

`load_recording(path)` validates every field (header types, column types against the declared
port types, shapes within bounds, consecutive cycle numbers, at least one cycle, the end batch
against what was read) and raises one `RecordingError` naming the file and the problem, never
anything else (tests/test_recording_reader.py, tests/test_recording_fuzz.py).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pyarrow as pa
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from behgraph.compiler.schedule import PortType, Schedule
from behgraph.runtime.values import value_dtype, value_shape

RECORDING_FORMAT = "behgraph-recording"
RECORDING_VERSION = 2
RECORDING_NAME = "recording.arrows"  # what `beh run --record` writes in its --out directory
HEADER_KEY = b"behgraph.header"
SCHEDULE_KEY = b"behgraph.schedule"
CHUNK_KEY = b"behgraph.chunk"
END_KEY = b"behgraph.end"
MAX_ELEMENTS = 1 << 16  # elements of one message: a bound far above any real port
MAX_DIMENSION = 1 << 16

EndStatus = Literal["complete", "fault", "interrupted"]


class RecordingError(ValueError):
    """A file that is not a readable behgraph recording; the message names file and problem."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


class ColumnEntry(_Strict):
    """A typed column of the header: a port, or a column of an extra source (`world/...`)."""

    path: str = Field(min_length=1)
    base: Literal["bool", "int", "float", "vec3", "pose"]
    shape: tuple[int, ...] = ()
    unit: str | None = None

    @field_validator("shape")
    @classmethod
    def _bounded(cls, shape: tuple[int, ...]) -> tuple[int, ...]:
        if any(not 1 <= n <= MAX_DIMENSION for n in shape):
            raise ValueError(f"every dimension must be within 1..{MAX_DIMENSION}")
        if math.prod(shape) > MAX_ELEMENTS:
            raise ValueError(f"more than {MAX_ELEMENTS} elements per message")
        return shape

    @property
    def type(self) -> PortType:
        return PortType(base=self.base, shape=self.shape, unit=self.unit)


class PortEntry(ColumnEntry):
    id: int = Field(ge=0)
    owner: str
    name: str
    port_class: str = Field(alias="class")
    type_text: str = Field(alias="type")


class ArbiterEntry(_Strict):
    path: str = Field(min_length=1)
    kind: Literal["priority", "suppress", "inhibit"]
    inputs: list[str] = Field(min_length=1, max_length=1024)  # input names, e.g. step, contact


class FaultEntry(BaseModel):
    """A fault or an interruption; BehaviourFault adds path, pass_, cycle, t, port."""

    model_config = ConfigDict(extra="allow", frozen=True, strict=True)

    message: str
    type: str


class Header(_Strict):
    format: Literal["behgraph-recording"]
    version: int
    source: str | None
    base_rate_hz: float = Field(gt=0, allow_inf_nan=False)
    dt: float = Field(gt=0, allow_inf_nan=False)
    plant: str | None
    meta: dict[str, Any]
    ports: list[PortEntry]
    arbiters: list[ArbiterEntry]
    columns: list[ColumnEntry]  # the extra sources' columns
    sources: dict[str, dict[str, Any]]  # each extra source's description (the terrain ...)

    @field_validator("version", mode="before")
    @classmethod
    def _supported(cls, version: object) -> object:
        if version != RECORDING_VERSION:
            raise ValueError(
                f"recording version {version!r} is not supported "
                f"(this behgraph reads version {RECORDING_VERSION})"
            )
        return version


class ChunkEntry(_Strict):
    first_cycle: int = Field(ge=0)
    cycles: int = Field(ge=0)


class EndEntry(_Strict):
    status: EndStatus
    cycles: int = Field(ge=0)
    partial_last_cycle: bool
    fault: FaultEntry | None


def arrow_type(port_type: PortType) -> pa.DataType:
    """The Arrow type of a column of messages: nested fixed-size lists for vectors/arrays."""
    element = {"bool": pa.bool_(), "int": pa.int64()}.get(port_type.base, pa.float64())
    arrow: pa.DataType = element
    for size in reversed(value_shape(port_type)):
        arrow = pa.list_(arrow, size)
    return arrow


def winner_column(path: str) -> str:
    return f"arbiter/{path}/winner"


def hold_column(path: str) -> str:
    return f"arbiter/{path}/hold"


def expected_schema(header: Header) -> list[tuple[str, pa.DataType]]:
    """Every column a recording with this header has, in order, with its Arrow type."""
    fields: list[tuple[str, pa.DataType]] = [("cycle", pa.int64()), ("t", pa.float64())]
    fields += [(p.path, arrow_type(p.type)) for p in header.ports]
    for arbiter in header.arbiters:
        fields.append((winner_column(arbiter.path), pa.int8()))
        if arbiter.kind != "priority":
            fields.append((hold_column(arbiter.path), pa.int32()))
    fields += [(c.path, arrow_type(c.type)) for c in header.columns]
    return fields


# ---- the loaded recording ---------------------------------------------------------------------


@dataclass(frozen=True)
class Column:
    """One column as numpy: `values` (cycles, *shape), zeros where `present` is False."""

    values: np.ndarray
    present: np.ndarray


class Recording:
    """A recording loaded and validated: the header, cycle/t, and every column as numpy."""

    def __init__(
        self,
        path: Path,
        header: Header,
        schedule_json: str | None,
        columns: dict[str, Column],
        end: EndEntry | None,
        unreadable_tail: str | None,
    ) -> None:
        self.path = path
        self.header_model = header
        self.header: dict[str, Any] = header.model_dump(by_alias=True)
        self.schedule_json = schedule_json
        self._columns = columns
        self.cycle = columns["cycle"].values
        self.t = columns["t"].values
        self.end = end
        self.unreadable_tail = unreadable_tail  # why reading stopped early (None: it did not)
        self.ports: list[dict[str, Any]] = self.header["ports"]
        self.port_types = {p.path: p.type for p in header.ports}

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
    def status(self) -> str:
        """complete, fault, interrupted (Ctrl-C), or cut short (killed, disk full: no end)."""
        return self.end.status if self.end is not None else "cut short"

    @property
    def fault(self) -> dict[str, Any] | None:
        """How the recorded run ended early (a fault or an interruption), else None."""
        if self.end is None or self.end.fault is None:
            return None
        return self.end.fault.model_dump()

    @property
    def complete_cycles(self) -> int:
        """Cycles that ran to their end (a faulty or interrupted last cycle did not)."""
        partial = self.end is not None and self.end.partial_last_cycle
        return self.cycles - 1 if partial else self.cycles

    def has_port(self, port: str) -> bool:
        return port in self.port_types

    def column(self, name: str) -> Column:
        """Any column by name: a port path, `arbiter/<path>/winner`, `world/...`."""
        if name not in self._columns:
            raise KeyError(f"{self.path}: no column {name!r} in the recording")
        return self._columns[name]

    def column_names(self) -> list[str]:
        return list(self._columns)

    def values(self, port: str) -> np.ndarray:
        return self.column(self._known(port)).values

    def present(self, port: str) -> np.ndarray:
        return self.column(self._known(port)).present

    def messages(self, port: str) -> list[object]:
        """One Python message per cycle (None where there was none), as behaviours see them."""
        column = self.column(self._known(port))
        values, present = column.values, column.present
        rows = values.tolist() if values.ndim == 1 else list(values)
        return [row if here else None for row, here in zip(rows, present.tolist(), strict=True)]

    def winners(self, arbiter: str) -> list[str | None]:
        """Per cycle, the name of the input that won `arbiter` (None: none)."""
        entry = next((a for a in self.header_model.arbiters if a.path == arbiter), None)
        if entry is None:
            raise KeyError(f"{self.path}: no arbiter {arbiter!r} in the recording")
        column = self.column(winner_column(arbiter))
        return [
            entry.inputs[int(k)] if here else None
            for k, here in zip(column.values.tolist(), column.present.tolist(), strict=True)
        ]

    def _known(self, port: str) -> str:
        if port not in self.port_types:
            raise KeyError(f"{self.path}: no port {port!r} in the recording")
        return port


# ---- reading ----------------------------------------------------------------------------------


def load_recording(path: str | os.PathLike[str]) -> Recording:
    """Read and validate a recording; RecordingError (one clear message) for anything wrong."""
    path = Path(path)
    try:
        return _load(path)
    except RecordingError:
        raise
    except MemoryError as exc:
        raise RecordingError(f"{path}: the recording is too large to load") from exc
    except (OSError, ValueError, TypeError, KeyError, IndexError, pa.ArrowException) as exc:
        raise RecordingError(f"{path}: not a readable recording: {_first_line(exc)}") from exc


def _load(path: Path) -> Recording:
    if not path.is_file():
        what = "no such file" if not path.exists() else "not a regular file"
        raise RecordingError(f"{path}: {what}")
    with path.open("rb") as stream:
        magic = stream.read(4)
    if magic == b"PK\x03\x04":
        raise RecordingError(
            f"{path}: a .npz recording of an older behgraph; this one reads only Arrow "
            f"recordings ({RECORDING_NAME}): record the run again"
        )
    if not magic:
        raise RecordingError(f"{path}: not a readable recording: the file is empty")
    # A memory map: a length field claiming more than the file holds reads what is there,
    # never allocates what it claims.
    with pa.memory_map(str(path), "r") as source:
        try:
            reader = pa.ipc.open_stream(source)
        except (pa.ArrowException, OSError, ValueError) as exc:
            raise RecordingError(
                f"{path}: not a readable recording (not an Arrow IPC stream, or cut short "
                f"before its schema ended): {_first_line(exc)}"
            ) from exc
        header, schedule_json = _read_header(path, reader.schema)
        batches, end, tail = _read_batches(path, reader, header)
        columns = _columns(path, header, batches)
    recording = Recording(path, header, schedule_json, columns, end, tail)
    _check_cycles(recording)
    return recording


def _read_header(path: Path, schema: pa.Schema) -> tuple[Header, str | None]:
    metadata = schema.metadata or {}
    if HEADER_KEY not in metadata:
        raise RecordingError(f"{path}: not a behgraph recording (no {HEADER_KEY.decode()})")
    try:
        raw = json.loads(metadata[HEADER_KEY])
    except (ValueError, UnicodeDecodeError) as exc:
        raise RecordingError(f"{path}: the recording's header is not valid JSON: {exc}") from exc
    if not isinstance(raw, dict) or raw.get("format") != RECORDING_FORMAT:
        shown = raw.get("format") if isinstance(raw, dict) else type(raw).__name__
        raise RecordingError(f"{path}: not a behgraph recording (header format is {shown!r})")
    try:
        header = Header.model_validate_json(metadata[HEADER_KEY])
    except ValidationError as exc:
        raise RecordingError(f"{path}: bad recording header: {_validation_message(exc)}") from exc
    expected = expected_schema(header)
    actual = [(f.name, f.type) for f in schema]
    if actual != expected:
        raise RecordingError(f"{path}: {_schema_difference(expected, actual)}")
    schedule = metadata.get(SCHEDULE_KEY)
    try:
        return header, None if schedule is None else schedule.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{path}: the recorded schedule is not UTF-8") from exc


def _schema_difference(
    expected: list[tuple[str, pa.DataType]], actual: list[tuple[str, pa.DataType]]
) -> str:
    if len(expected) != len(actual):
        return (
            f"the header declares {len(expected)} columns, the file has {len(actual)} "
            "(columns and header do not match)"
        )
    for (name, want), (got_name, got) in zip(expected, actual, strict=True):
        if name != got_name:
            return f"column {got_name!r} where the header declares {name!r}"
        if want != got:
            return f"column {name!r} is {got}, the header declares {want}"
    return "columns and header do not match"


def _read_batches(
    path: Path, reader: pa.ipc.RecordBatchStreamReader, header: Header
) -> tuple[list[pa.RecordBatch], EndEntry | None, str | None]:
    """The complete batches up to the first unreadable one, the end entry, and why it stopped."""
    batches: list[pa.RecordBatch] = []
    next_cycle = 0
    for batch, metadata in _batches(reader):
        if isinstance(batch, str):
            return batches, None, batch
        chunk = _entry(path, ChunkEntry, (metadata or {}).get(CHUNK_KEY), "chunk")
        if chunk.first_cycle != next_cycle or chunk.cycles != batch.num_rows:
            raise RecordingError(
                f"{path}: inconsistent chunk: it says cycles {chunk.first_cycle}.."
                f"{chunk.first_cycle + chunk.cycles - 1} ({chunk.cycles} rows), but holds "
                f"{batch.num_rows} rows after {next_cycle} cycles"
            )
        next_cycle += batch.num_rows
        batches.append(batch)
        if metadata is not None and END_KEY in metadata:
            end = _entry(path, EndEntry, metadata[END_KEY], "end")
            if end.cycles != next_cycle:
                raise RecordingError(
                    f"{path}: inconsistent lengths: the end says {end.cycles} cycles, "
                    f"the chunks hold {next_cycle}"
                )
            rest = next(iter(_batches(reader)), None)
            if rest is not None and isinstance(rest[0], str):
                return batches, None, rest[0]  # cut inside the stream's end marker
            if rest is not None:
                raise RecordingError(f"{path}: data after the end of the recording")
            return batches, end, None
    return batches, None, None


def _batches(
    reader: pa.ipc.RecordBatchStreamReader,
) -> Iterator[tuple[pa.RecordBatch | str, dict[bytes, bytes] | None]]:
    """Each batch (fully validated) with its metadata; a string says why reading stopped."""
    while True:
        try:
            batch, metadata = reader.read_next_batch_with_custom_metadata()
            batch.validate(full=True)
        except StopIteration:
            return
        except (pa.ArrowException, OSError, ValueError) as exc:
            yield f"the rest is unreadable ({_first_line(exc)})", None
            return
        yield batch, None if metadata is None else dict(metadata)


def _entry(path: Path, model: type[Any], raw: bytes | None, what: str) -> Any:
    if raw is None:
        raise RecordingError(f"{path}: a chunk without its {what} metadata")
    try:
        return model.model_validate_json(raw)
    except ValidationError as exc:
        raise RecordingError(f"{path}: bad {what} metadata: {_validation_message(exc)}") from exc


def _columns(path: Path, header: Header, batches: list[pa.RecordBatch]) -> dict[str, Column]:
    if not batches or sum(b.num_rows for b in batches) == 0:
        raise RecordingError(f"{path}: the recording holds no complete cycle")
    table = pa.Table.from_batches(batches)
    types = {p.path: p.type for p in header.ports} | {c.path: c.type for c in header.columns}
    columns: dict[str, Column] = {}
    for name in table.column_names:
        array = table.column(name).combine_chunks()
        ptype = types.get(name)
        columns[name] = _numpy_column(path, name, array, ptype)
    return columns


def _numpy_column(path: Path, name: str, array: pa.Array, ptype: PortType | None) -> Column:
    # Copies throughout: nothing may point into the memory-mapped file once it is closed.
    present = np.array(array.is_valid().to_numpy(zero_copy_only=False), dtype=bool)
    if ptype is None:  # cycle, t, winner, hold
        return Column(np.array(array.fill_null(0).to_numpy(zero_copy_only=False)), present)
    shape = value_shape(ptype)
    leaves = array
    for _ in shape:
        leaves = leaves.flatten() if leaves.null_count == 0 else _all_slots(leaves)
    if shape and leaves.null_count:
        raise RecordingError(f"{path}: column {name!r} has missing elements inside messages")
    dtype = value_dtype(ptype)
    if not shape:
        values = array.fill_null(False if dtype is np.bool_ else 0).to_numpy(zero_copy_only=False)
        return Column(np.array(values, dtype=dtype), present)
    values = np.array(leaves.to_numpy(zero_copy_only=False), dtype=dtype)
    values = values.reshape((len(array), *shape))
    values[~present] = 0
    return Column(values, present)


def _all_slots(array: pa.FixedSizeListArray) -> pa.Array:
    """The child values of every slot, null slots included (flatten() drops those)."""
    size = array.type.list_size
    return array.values.slice(array.offset * size, len(array) * size)


def _check_cycles(recording: Recording) -> None:
    path, n = recording.path, recording.cycles
    if not np.array_equal(recording.cycle, np.arange(n)) or not recording.header_model.ports:
        raise RecordingError(
            f"{path}: the cycle column is not 0, 1, 2, ... (or the recording has no ports)"
        )
    if not all(bool(recording.column(name).present.all()) for name in ("cycle", "t")):
        raise RecordingError(f"{path}: cycle or t is missing in some rows")
    if not np.isfinite(recording.t).all():
        raise RecordingError(f"{path}: the t column holds non-finite times")
    if recording.complete_cycles < 1:
        raise RecordingError(f"{path}: the recording holds no complete cycle")
    for arbiter in recording.header_model.arbiters:
        winners = recording.column(winner_column(arbiter.path))
        chosen = winners.values[winners.present]
        if chosen.size and not (chosen.min() >= 0 and chosen.max() < len(arbiter.inputs)):
            raise RecordingError(
                f"{path}: arbiter {arbiter.path}: a winner index outside its "
                f"{len(arbiter.inputs)} inputs"
            )


def _validation_message(exc: ValidationError) -> str:
    first = exc.errors()[0]
    where = ".".join(str(part) for part in first["loc"]) or "header"
    more = f" (and {exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
    return f"{where}: {first['msg']}{more}"


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


# ---- reading a recording while it is written (behgraph.viewers.rerun_live) ----------------


def header_of(path: Path, schema: pa.Schema) -> Header:
    """The validated header of a recording's Arrow schema; RecordingError if it is not one."""
    return _read_header(path, schema)[0]


def chunk_columns(path: Path, header: Header, batch: pa.RecordBatch) -> dict[str, Column]:
    """One non-empty record batch of a recording as numpy columns, as `load_recording` reads."""
    return _columns(path, header, [batch])
