"""The recording reader trusts nothing: every crafted or damaged file is one clear RecordingError
(and exit 2 from `beh replay`, never a traceback, never "identical")."""

from __future__ import annotations

import json
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.runtime.recording import (
    CHUNK_KEY,
    END_KEY,
    HEADER_KEY,
    RecordingError,
    load_recording,
)
from test_recorder import record_run

Batches = list[tuple[pa.RecordBatch, dict[bytes, bytes] | None]]


@pytest.fixture
def valid(tmp_path: Path) -> Path:
    path = tmp_path / "valid.arrows"
    record_run(path, 10, chunk_cycles=4)
    return path


def read_parts(path: Path) -> tuple[pa.Schema, Batches]:
    reader = pa.ipc.open_stream(path)
    parts: Batches = []
    while True:
        try:
            batch, metadata = reader.read_next_batch_with_custom_metadata()
        except StopIteration:
            return reader.schema, parts
        parts.append((batch, None if metadata is None else dict(metadata)))


def write_parts(path: Path, schema: pa.Schema, parts: Batches) -> Path:
    with pa.OSFile(str(path), "wb") as sink, pa.ipc.new_stream(sink, schema) as writer:
        for batch, metadata in parts:
            writer.write_batch(batch.replace_schema_metadata(None), custom_metadata=metadata)
    return path


def crafted(
    valid: Path,
    header: Callable[[dict[str, Any]], None] | None = None,
    parts: Callable[[Batches], Batches] | None = None,
    schema: Callable[[pa.Schema], pa.Schema] | None = None,
) -> Path:
    old_schema, old_parts = read_parts(valid)
    meta = dict(old_schema.metadata)
    decoded = json.loads(meta[HEADER_KEY])
    if header is not None:
        header(decoded)
    meta[HEADER_KEY] = json.dumps(decoded).encode()
    new_schema = old_schema.with_metadata(meta)
    if schema is not None:
        new_schema = schema(new_schema)
    new_parts = [(b.cast(new_schema) if schema is None else b, m) for b, m in old_parts]
    if parts is not None:
        new_parts = parts(new_parts)
    return write_parts(valid.with_name("crafted.arrows"), new_schema, new_parts)


def refused(path: Path, match: str) -> None:
    with pytest.raises(RecordingError, match=match):
        load_recording(path)
    result = CliRunner().invoke(main, ["replay", str(path)])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and "identical" not in result.output
    assert result.output.startswith("error: ")


def _set(key: str, value: object) -> Callable[[dict[str, Any]], None]:
    return lambda header: header.__setitem__(key, value)


def _port(field: str, value: object, index: int = -1) -> Callable[[dict[str, Any]], None]:
    return lambda header: header["ports"][index].__setitem__(field, value)


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (_set("base_rate_hz", "fast"), "bad recording header: base_rate_hz"),
        (_set("base_rate_hz", -100), "base_rate_hz"),
        (_set("dt", None), "dt"),
        (_set("version", 99), "version 99 is not supported"),
        (_set("format", "something-else"), "header format is 'something-else'"),
        (_set("ports", "all of them"), "ports"),
        (_set("meta", [1, 2]), "meta"),
        (_set("surprise", 1), "surprise"),
        (lambda h: h.pop("arbiters"), "arbiters"),
        (_port("shape", [10**13]), "dimension"),
        (_port("shape", [4096, 4096]), "elements per message"),
        (_port("shape", [2]), "column 'vec.out' is fixed_size_list"),
        (_port("base", "quaternion"), "base"),
        (_port("id", -1), "id"),
        (_port("path", "other.port"), "column 'vec.out' where the header declares 'other.port'"),
    ],
)
def test_bad_header_fields_are_refused(
    valid: Path, edit: Callable[[dict[str, Any]], None], match: str
) -> None:
    refused(crafted(valid, header=edit), match)


def _chunk(parts: Batches, index: int, **entry: object) -> Batches:
    batch, metadata = parts[index]
    metadata = dict(metadata or {})
    metadata[CHUNK_KEY] = json.dumps(entry).encode()
    return [*parts[:index], (batch, metadata), *parts[index + 1 :]]


def test_a_chunk_claiming_other_lengths_is_refused(valid: Path) -> None:
    refused(
        crafted(valid, parts=lambda p: _chunk(p, 1, first_cycle=4, cycles=3)), "inconsistent chunk"
    )
    refused(
        crafted(valid, parts=lambda p: _chunk(p, 1, first_cycle=5, cycles=4)), "inconsistent chunk"
    )


def test_an_end_disagreeing_with_the_chunks_is_refused(valid: Path) -> None:
    def lie(parts: Batches) -> Batches:
        batch, metadata = parts[-1]
        end = json.loads(metadata[END_KEY])  # type: ignore[index]
        end["cycles"] = 11
        return [*parts[:-1], (batch, {**(metadata or {}), END_KEY: json.dumps(end).encode()})]

    refused(crafted(valid, parts=lie), "inconsistent lengths: the end says 11 cycles")


def test_a_batch_without_chunk_metadata_is_refused(valid: Path) -> None:
    refused(crafted(valid, parts=lambda p: [(p[0][0], None), *p[1:]]), "without its chunk")


def test_zero_cycles_are_refused(valid: Path) -> None:
    refused(crafted(valid, parts=lambda p: []), "no complete cycle")
    end = {"status": "complete", "cycles": 0, "partial_last_cycle": False, "fault": None}

    def only_the_end(parts: Batches) -> Batches:
        batch, _ = parts[-1]
        chunk = json.dumps({"first_cycle": 0, "cycles": 0}).encode()
        return [(batch, {CHUNK_KEY: chunk, END_KEY: json.dumps(end).encode()})]

    refused(crafted(valid, parts=only_the_end), "no complete cycle")


def test_a_recording_whose_only_cycle_is_a_faulty_one_is_refused(valid: Path) -> None:
    def only_cycle(parts: Batches) -> Batches:
        first, _ = parts[0]
        end = {"status": "fault", "cycles": 1, "partial_last_cycle": True,
               "fault": {"message": "boom", "type": "BehaviourFault"}}  # fmt: skip
        return [
            (first.slice(0, 1), {CHUNK_KEY: b'{"first_cycle": 0, "cycles": 1}'}),
            (first.slice(0, 0), {CHUNK_KEY: b'{"first_cycle": 1, "cycles": 0}',
                                 END_KEY: json.dumps(end).encode()}),
        ]  # fmt: skip

    refused(crafted(valid, parts=only_cycle), "no complete cycle")


def test_cycle_numbers_must_count_from_zero(valid: Path) -> None:
    def shift(parts: Batches) -> Batches:
        batch, metadata = parts[0]
        cycles = pa.array(np.arange(1, batch.num_rows + 1), pa.int64())
        return [(batch.set_column(0, "cycle", cycles), metadata), *parts[1:]]

    refused(crafted(valid, parts=shift), "cycle column is not 0, 1, 2")


def test_missing_elements_inside_a_vector_message_are_refused(valid: Path) -> None:
    def hole(parts: Batches) -> Batches:
        batch, metadata = parts[0]
        index = batch.schema.get_field_index("vec.out")
        holed = pa.FixedSizeListArray.from_arrays(
            pa.array([None] + [1.0] * (3 * batch.num_rows - 1), pa.float64()), 3
        )
        return [(batch.set_column(index, "vec.out", holed), metadata), *parts[1:]]

    refused(crafted(valid, parts=hole), "missing elements inside messages")


def test_non_finite_times_are_refused(valid: Path) -> None:
    def nan_time(parts: Batches) -> Batches:
        batch, metadata = parts[0]
        times = pa.array([float("nan")] * batch.num_rows, pa.float64())
        return [(batch.set_column(1, "t", times), metadata), *parts[1:]]

    refused(crafted(valid, parts=nan_time), "non-finite")


def test_a_column_the_header_does_not_declare_is_refused(valid: Path) -> None:
    def extra(schema: pa.Schema) -> pa.Schema:
        return schema.append(pa.field("intruder", pa.int64()))

    def add(parts: Batches) -> Batches:
        return [
            (b.append_column("intruder", pa.array(np.zeros(b.num_rows, np.int64))), m)
            for b, m in parts
        ]

    refused(crafted(valid, schema=extra, parts=add), "declares 8 columns, the file has 9")


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (b"", "the file is empty"),
        (b"garbage, not a recording at all", "not a readable recording"),
        (bytes(range(256)) * 8, "not a readable recording"),
    ],
)
def test_random_bytes_are_refused(tmp_path: Path, content: bytes, match: str) -> None:
    path = tmp_path / "bad.arrows"
    path.write_bytes(content)
    refused(path, match)


def test_an_arrow_stream_that_is_not_a_recording_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "table.arrows"
    table = pa.table({"x": [1, 2, 3]})
    with pa.OSFile(str(path), "wb") as sink, pa.ipc.new_stream(sink, table.schema) as writer:
        writer.write_table(table)
    refused(path, "not a behgraph recording")


def test_an_old_npz_recording_is_named_as_such(tmp_path: Path) -> None:
    path = tmp_path / "ports.npz"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("header.npy", b"x")
    refused(path, "a .npz recording of an older behgraph")


def test_a_directory_or_a_missing_file_is_refused(tmp_path: Path) -> None:
    refused(tmp_path, "not a regular file")
    refused(tmp_path / "nothing.arrows", "no such file")


def test_a_cut_inside_the_end_of_stream_marker_keeps_every_cycle(valid: Path) -> None:
    """The last 8 bytes end the Arrow stream; a cut inside them is cut short, not "data after
    the end" (a regression: the file was refused)."""
    data = valid.read_bytes()
    for missing in range(1, 8):
        valid.with_name("cut.arrows").write_bytes(data[:-missing])
        recording = load_recording(valid.with_name("cut.arrows"))
        assert (recording.status, recording.cycles) == ("cut short", 10)


def test_every_truncation_keeps_the_complete_chunks_before_it(valid: Path) -> None:
    data = valid.read_bytes()
    kept: list[int] = []
    for cut in range(0, len(data), max(1, len(data) // 300)):
        valid.with_name("cut.arrows").write_bytes(data[:cut])
        try:
            recording = load_recording(valid.with_name("cut.arrows"))
        except RecordingError:
            kept.append(0)
            continue
        assert recording.status == "cut short"
        assert recording.cycles in (4, 8, 10)  # whole chunks only
        assert recording.messages("plant.position") == [0.5 * c for c in range(recording.cycles)]
        kept.append(recording.cycles)
    assert kept == sorted(kept) and {4, 8} <= set(kept)
    assert load_recording(valid).status == "complete"
