"""Progress off a terminal (cli/common.py `simulated_seconds_bar`): `beh run` / `beh experiment`
print a line every few simulated seconds (time, distance so far, falls), or JSON lines with
`--progress json`; on a terminal a rich bar. CliRunner's streams are not a terminal."""

from __future__ import annotations

import io
import json
import os
import re
from contextlib import redirect_stderr
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner
from rich.console import Console

from behgraph.cli import main
from behgraph.cli.common import ProgressLines, simulated_seconds_bar

ROOT = Path(__file__).resolve().parents[1]
LINE = re.compile(
    r"running lauron\.beh: ([\d.]+)/([\d.]+) s simulated · distance (-?[\d.]+) m · falls (\d)"
)


def _run(*args: str) -> Any:
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        return CliRunner().invoke(
            main, ["run", "graphs/lauron.beh", "--no-animation", *args], catch_exceptions=False
        )
    finally:
        os.chdir(cwd)


def test_a_run_off_a_terminal_prints_a_line_every_few_simulated_seconds() -> None:
    result = _run("--seconds", "1.2", "--progress-every", "0.4")
    assert result.exit_code == 0, result.output
    lines = [LINE.fullmatch(line) for line in result.stderr.splitlines() if "simulated" in line]
    assert lines and all(lines), result.stderr
    times = [float(m[1]) for m in lines if m]
    assert times[1:] == [0.4, 0.8, 1.2] and all(float(m[2]) == 1.2 for m in lines if m)
    assert all(m[4] == "0" for m in lines if m)  # no fall on flat ground
    summary = re.search(r"distance\s+│\s+(-?[\d.]+) m", result.stdout)
    assert summary is not None
    last = lines[-1]
    assert last is not None and float(last[3]) == pytest.approx(float(summary[1]), abs=1e-3)


def test_progress_json_prints_json_lines() -> None:
    result = _run("--seconds", "0.6", "--progress", "json", "--progress-every", "0.2")
    assert result.exit_code == 0, result.output
    records = [json.loads(line) for line in result.stderr.splitlines() if line.startswith("{")]
    assert [r["t"] for r in records][1:] == [0.2, 0.4, 0.6]
    for record in records:
        assert record["progress"] == "running lauron.beh" and record["total"] == 0.6
        assert set(record) == {"progress", "t", "total", "distance_m", "falls"}
        assert record["falls"] == 0 and isinstance(record["distance_m"], float)


def test_by_default_lines_come_every_five_simulated_seconds() -> None:
    report = ProgressLines("running x", 1, as_json=False, every=5.0)
    captured = io.StringIO()
    with redirect_stderr(captured):
        for cycle in range(1, 2001):
            report(cycle / 100, 20.0, {"distance_m": cycle / 1000, "falls": 0.0})
    shown = re.findall(
        r": ([\d.]+)/20.0 s simulated · distance ([\d.]+) m · falls 0", captured.getvalue()
    )
    assert [t for t, _ in shown] == ["0.0", "5.0", "10.0", "15.0", "20.0"]
    assert shown[-1][1] == "2.000"


def test_a_long_experiment_prints_at_most_about_a_hundred_lines() -> None:
    report = ProgressLines("experiment terrain", 0, as_json=True, every=5.0)
    captured = io.StringIO()
    with redirect_stderr(captured):
        for done in range(0, 4001):
            report(float(done), 4000.0)  # an experiment gives no figures
    records = [json.loads(line) for line in captured.getvalue().splitlines()]
    assert 90 <= len(records) <= 102 and records[-1]["t"] == 4000.0
    assert set(records[0]) == {"progress", "t", "total"}


def test_on_a_terminal_it_is_a_bar_and_prints_no_lines(capsys: pytest.CaptureFixture[str]) -> None:
    terminal = Console(file=io.StringIO(), force_terminal=True)
    with simulated_seconds_bar(terminal, "running x", 10.0, decimals=1) as report:
        assert not isinstance(report, ProgressLines)
        report(5.0, 10.0, {"distance_m": 0.1})
    assert capsys.readouterr().err == ""
    off = Console(file=io.StringIO(), force_terminal=False)
    with simulated_seconds_bar(off, "running x", 10.0, decimals=1) as report:
        assert isinstance(report, ProgressLines)
    with simulated_seconds_bar(terminal, "running x", 10.0, decimals=1, mode="json") as report:
        assert isinstance(report, ProgressLines) and report.as_json


def test_experiment_takes_the_progress_options() -> None:
    result = CliRunner().invoke(main, ["experiment", "--help"])
    assert (
        "--progress [auto|bar|lines|json]" in result.output and "--progress-every" in result.output
    )
    bad = CliRunner().invoke(main, ["run", "graphs/lauron.beh", "--progress", "loud"])
    assert bad.exit_code == 2 and "loud" in bad.output


@pytest.mark.parametrize("every", ["nan", "inf", "-1", "abc"])
def test_a_progress_interval_that_is_not_a_finite_positive_number_is_a_usage_error(
    every: str,
) -> None:
    result = _run("--seconds", "0.1", "--progress-every", every)
    assert result.exit_code == 2, result.output  # before: nan ran and failed (exit 1)
    assert "--progress-every" in result.stderr and "Traceback" not in result.output
