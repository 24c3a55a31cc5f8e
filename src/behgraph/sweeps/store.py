"""Where a sweep keeps its finished runs: one small JSON file per run, append-only.

    store = RunStore(out_dir)
    store.done()                  # {run key: row} of every run finished before
    store.add(row)                # DIR/runs/<key>.json, written atomically
    write_table(rows, out_dir)    # DIR/runs.parquet and DIR/runs.csv

A run's key is a hash of its compiled schedule (as JSON) and its run options (`run_key`), so
a rerun of the same sweep finds every run it finished and runs only the rest; a changed graph,
override, seed or option is a new key. A file is written whole or not at all
(behgraph.atomic), so a sweep killed mid-write leaves no half row; a stray temporary file is
ignored (tests/test_sweep_resume.py).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path
from typing import Any

from behgraph import atomic
from behgraph.compiler.schedule import Schedule
from behgraph.runs.session import RunOptions

RUNS_DIR = "runs"
TABLE_NAMES = ("runs.parquet", "runs.csv")


def options_json(options: RunOptions) -> str:
    """The run options as canonical JSON (sorted keys, paths as text)."""
    record: dict[str, Any] = {}
    for item in dataclasses.fields(options):
        value = getattr(options, item.name)
        record[item.name] = value.model_dump() if item.name == "overrides" else value
    return json.dumps(record, sort_keys=True, default=str)


def run_key(schedule: Schedule, options: RunOptions) -> str:
    digest = hashlib.sha256(schedule.model_dump_json().encode())
    digest.update(b"\0")
    digest.update(options_json(options).encode())
    return digest.hexdigest()[:24]


class RunStore:
    def __init__(self, out_dir: Path) -> None:
        self.directory = out_dir / RUNS_DIR
        self.directory.mkdir(parents=True, exist_ok=True)

    def path(self, key: str) -> Path:
        return self.directory / f"{key}.json"

    def done(self) -> dict[str, dict[str, Any]]:
        rows: dict[str, dict[str, Any]] = {}
        for path in sorted(self.directory.glob("*.json")):
            if path.name.startswith("."):
                continue  # a temporary file of a write that never finished
            row = json.loads(path.read_text(encoding="utf-8"))
            rows[row["key"]] = row
        return rows

    def add(self, row: dict[str, Any]) -> None:
        atomic.write_text(self.path(row["key"]), json.dumps(row, sort_keys=True) + "\n")


def write_table(rows: list[dict[str, Any]], out_dir: Path) -> None:
    """One row per run, in plan order, as Parquet and CSV."""
    import pandas as pd

    frame = pd.DataFrame(rows)
    parquet, csv = (out_dir / name for name in TABLE_NAMES)
    with atomic.atomic_path(parquet) as temporary:
        frame.to_parquet(temporary, index=False)
    atomic.write_text(csv, frame.to_csv(index=False))
