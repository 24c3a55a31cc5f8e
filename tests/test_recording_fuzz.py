"""Fuzzing the recording reader: mutated valid recordings (bytes, header values) either load as a
consistent recording or give one RecordingError — never another exception, never a hang."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pyarrow as pa
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from behgraph.runtime.recording import HEADER_KEY, RecordingError, load_recording
from test_recorder import record_run
from test_recording_reader import read_parts, write_parts

FUZZ = settings(
    max_examples=150,
    deadline=10_000,  # ms per input: a hang or a blow-up trips it, machine noise does not
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)


def _valid(directory: Path) -> Path:
    path = directory / "valid.arrows"
    if not path.exists():
        record_run(path, 9, chunk_cycles=4)
    return path


def _check(path: Path) -> None:
    try:
        recording = load_recording(path)
    except RecordingError as error:
        assert str(error).startswith(str(path))
        return
    assert recording.cycles >= 1 and recording.complete_cycles >= 1
    for name in recording.column_names():
        column = recording.column(name)
        assert len(column.values) == len(column.present) == recording.cycles


# Half the positions in the first 4 KiB: the schema and the first batch's flatbuffer.
position = st.integers(0, 4096) | st.integers(0, 1 << 20)
mutation = st.one_of(
    st.tuples(st.just("flip"), position, st.integers(1, 255)),
    st.tuples(st.just("write"), position, st.binary(min_size=1, max_size=16)),
    st.tuples(st.just("cut"), position, st.just(b"")),
    st.tuples(st.just("insert"), position, st.binary(min_size=1, max_size=16)),
)


def _mutate(data: bytearray, kind: str, at: int, arg: Any) -> bytearray:
    if not data:
        return data
    at %= len(data)
    if kind == "flip":
        data[at] ^= arg
    elif kind == "write":
        data[at : at + len(arg)] = arg
    elif kind == "cut":
        del data[at:]
    else:
        data[at:at] = arg
    return data


@FUZZ
@given(mutations=st.lists(mutation, min_size=1, max_size=4))
def test_mutated_bytes_load_or_give_a_recording_error(
    tmp_path: Path, mutations: list[tuple[str, int, Any]]
) -> None:
    data = bytearray(_valid(tmp_path).read_bytes())
    for kind, at, arg in mutations:
        data = _mutate(data, kind, at, arg)
    path = tmp_path / "mutated.arrows"
    path.write_bytes(bytes(data))
    _check(path)


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-(2**70), 2**70) | st.floats() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner),
    max_leaves=8,
)


def _paths(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    paths = [prefix]
    if isinstance(value, dict):
        for key, item in value.items():
            paths += _paths(item, (*prefix, key))
    elif isinstance(value, list):
        for index, item in enumerate(value[:3]):
            paths += _paths(item, (*prefix, index))
    return paths


@FUZZ
@given(data=st.data(), replacement=json_values)
def test_mutated_header_values_load_or_give_a_recording_error(
    tmp_path: Path, data: st.DataObject, replacement: Any
) -> None:
    schema, parts = read_parts(_valid(tmp_path))
    header = json.loads(schema.metadata[HEADER_KEY])
    where = data.draw(st.sampled_from(_paths(header)[1:]))
    target = header
    for key in where[:-1]:
        target = target[key]
    target[where[-1]] = replacement
    text = json.dumps(header, allow_nan=True).encode()
    path = write_parts(
        tmp_path / "mutated.arrows", schema.with_metadata({**schema.metadata, HEADER_KEY: text}),
        parts,
    )  # fmt: skip
    _check(path)


def test_the_fuzz_starts_from_a_recording_that_loads(tmp_path: Path) -> None:
    recording = load_recording(_valid(tmp_path))
    assert recording.cycles == 9 and isinstance(pa.ipc.open_stream(_valid(tmp_path)).schema,
                                                pa.Schema)  # fmt: skip
