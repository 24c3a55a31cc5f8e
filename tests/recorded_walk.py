"""A short LAURON walk recorded by `beh run --record` (the CLI, real DART physics), for the
tests of what is made from a recording afterwards (GIF, MCAP)."""

from __future__ import annotations

import os
from pathlib import Path

from click.testing import CliRunner

from behgraph.cli import main

ROOT = Path(__file__).resolve().parents[1]


def record_walk(out: Path, seconds: float, *extra: str) -> Path:
    """Run graphs/lauron.beh for `seconds` with --record into `out`; the run directory."""
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        result = CliRunner().invoke(
            main,
            ["run", "graphs/lauron.beh", "--seconds", str(seconds), "--record",
             "--out", str(out), *extra],
        )  # fmt: skip
    finally:
        os.chdir(cwd)
    assert result.exit_code == 0, result.output
    return out
