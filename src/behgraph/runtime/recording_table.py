"""A recording as one flat table, one row per cycle: for pandas, Parquet and CSV.

    import behgraph
    frame = behgraph.load_recording("results/walk/recording.arrows")   # a pandas DataFrame
    frame["plant.foot_force[0].z"], frame["arbiter/foot_target[0]/winner"]

Column names (tests/test_recording_table.py):

- `cycle`, `t` (s);
- a port by its path; a vector or array message is expanded to one column per element: an
  array index as `[i]`, the components of vec3 as `.x .y .z` and of pose as
  `.x .y .z .roll .pitch .yaw` — `plant.foot_force[0].x`, `plant.joint_angles[2][1]`,
  `world/foot_force[3].z`, `world/joint_positions[0][2]`;
- `arbiter/<path>/winner`: the name of the input that won (`step`, `suppressor`, ...), empty
  (null / <NA>) when none did; `arbiter/<path>/hold` for suppressors and inhibitors;
- the extra sources' columns (`world/...`), expanded like ports.

A cycle without a message on a port is null in every column of that port (pandas: <NA> in a
nullable Float64 / Int64 / boolean column, so a NaN message and no message stay apart).
"""

from __future__ import annotations

import itertools
import json
import os
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from behgraph.compiler.schedule import PortType
from behgraph.runtime.recording import (
    HEADER_KEY,
    Recording,
    load_recording,
    winner_column,
)

if TYPE_CHECKING:
    import pandas as pd

_COMPONENTS = {"vec3": (".x", ".y", ".z"), "pose": (".x", ".y", ".z", ".roll", ".pitch", ".yaw")}


def element_names(name: str, port_type: PortType) -> Iterator[tuple[str, tuple[int, ...]]]:
    """(column name, numpy index into one message) for every element of a message."""
    components = _COMPONENTS.get(port_type.base, ())
    for index in itertools.product(*(range(n) for n in port_type.shape)):
        prefix = name + "".join(f"[{i}]" for i in index)
        if components:
            for k, component in enumerate(components):
                yield prefix + component, (*index, k)
        else:
            yield prefix, index


def recording_table(recording: Recording) -> pa.Table:
    """The recording flattened: one row per cycle, one column per element (see the module)."""
    header = recording.header_model
    columns: dict[str, pa.Array] = {
        "cycle": pa.array(recording.cycle, pa.int64()),
        "t": pa.array(recording.t, pa.float64()),
    }
    for port in header.ports:
        columns.update(_expanded(recording, port.path, port.type))
    for arbiter in header.arbiters:
        winners = recording.column(winner_column(arbiter.path))
        indices = pa.array(winners.values.astype(np.int8), mask=~winners.present)
        columns[winner_column(arbiter.path)] = pa.DictionaryArray.from_arrays(
            indices, pa.array(arbiter.inputs, pa.string())
        )
        if arbiter.kind != "priority":
            name = f"arbiter/{arbiter.path}/hold"
            columns[name] = pa.array(recording.column(name).values, pa.int32())
    for extra in header.columns:
        columns.update(_expanded(recording, extra.path, extra.type))
    metadata = {HEADER_KEY: json.dumps(recording.header, sort_keys=True, default=list)}
    return pa.table(columns, metadata=metadata)


def _expanded(recording: Recording, name: str, port_type: PortType) -> dict[str, pa.Array]:
    column = recording.column(name)
    absent = ~column.present
    if not port_type.shape and port_type.base not in _COMPONENTS:
        return {name: pa.array(column.values, mask=absent)}
    columns: dict[str, pa.Array] = {}
    for element, index in element_names(name, port_type):
        key: tuple[slice | int, ...] = (slice(None), *index)
        columns[element] = pa.array(column.values[key], mask=absent)
    return columns


def load_frame(path: str | os.PathLike[str]) -> pd.DataFrame:
    """`behgraph.load_recording`: a validated recording as a pandas DataFrame, one row per cycle.

    Raises behgraph.runtime.recording.RecordingError for a file that is not a valid recording.
    """
    try:
        import pandas as pd
    except ImportError as exc:
        raise ImportError(
            "behgraph.load_recording needs pandas: pip install 'behgraph[tables]'"
        ) from exc

    nullable: dict[Any, Any] = {
        pa.float64(): pd.Float64Dtype(),
        pa.int64(): pd.Int64Dtype(),
        pa.int32(): pd.Int32Dtype(),
        pa.bool_(): pd.BooleanDtype(),
    }
    table = recording_table(load_recording(path))
    return table.to_pandas(types_mapper=nullable.get)
