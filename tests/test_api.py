"""The Python API: behgraph.compile, behgraph.run -> Run (summary, trace DataFrame, schedule)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import behgraph
from behgraph.compiler.overrides import Overrides
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, run_session

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
BALANCE = GRAPHS / "balance_only.beh"


def test_importing_behgraph_loads_neither_the_runtime_nor_pandas() -> None:
    code = (
        "import sys, behgraph; "
        "print(sorted(m for m in ('pandas', 'behgraph.runs', 'behgraph.compiler.pipeline', "
        "'numpy') if m in sys.modules))"
    )
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert loaded.returncode == 0, loaded.stderr
    assert loaded.stdout.strip() == "[]"


def test_run_gives_the_figures_of_the_session_and_a_trace_frame() -> None:
    run = behgraph.run(BALANCE, seconds=0.1, initial_offset=(0.01,))
    same = run_session(
        compile_graph(BALANCE), RunOptions(seconds=0.1, initial_offset=(0.01,))
    ).summary
    figures = {
        k: v for k, v in run.summary.items() if k not in ("wall_seconds", "real_time_factor")
    }
    assert figures == {k: same[k] for k in figures}
    frame = run.trace
    assert len(frame) == 10 and frame["time"].is_monotonic_increasing
    assert {"trunk_x", "yaw", "com_z", "trunk_contact", "L1_x", "R3_z", "R3_clearance"} <= set(
        frame.columns
    )
    assert frame["trunk_x"].iloc[0] == pytest.approx(run.result.trace.trunk[0, 0])
    assert run.schedule.source == str(BALANCE)


def test_run_takes_a_compiled_schedule_and_probes() -> None:
    schedule = behgraph.compile(BALANCE)
    loaded = "body.standing.legs.contact[2].loaded"  # leg 2's contact, in balance_only.beh
    run = behgraph.run(schedule, seconds=0.05, probes=[loaded])
    assert run.schedule is schedule
    assert len(run.trace[loaded]) == 5


def test_a_schedule_cannot_take_graph_changing_arguments() -> None:
    schedule = behgraph.compile(BALANCE)
    with pytest.raises(ValueError, match="compile them in"):
        behgraph.run(schedule, seconds=0.05, coordinated=False)
    with pytest.raises(ValueError, match="compile them in"):
        behgraph.run(schedule, seconds=0.05, overrides=Overrides.of(defines={"X": 1}))


def test_compile_raises_the_one_compile_error_with_every_diagnostic(tmp_path: Path) -> None:
    bad = tmp_path / "bad.beh"
    bad.write_text("rate 100 Hz;\nlevels a;\nx = Nothing() at a;\ny = Neither() at a;\n")
    with pytest.raises(behgraph.CompileError) as caught:
        behgraph.compile(bad)
    error = caught.value
    assert len(error.errors) == 3 and not error.unreadable and not error.library  # no plant too
    text = str(error)
    assert text.startswith(f"{bad} does not compile (3 errors)")
    assert "Nothing" in text and "Neither" in text and "^" in text
    with pytest.raises(behgraph.CompileError) as library:
        behgraph.compile(GRAPHS / "plant.beh")
    assert library.value.library and "library file" in str(library.value)
    with pytest.raises(behgraph.CompileError) as missing:
        behgraph.compile(tmp_path / "none.beh")
    assert missing.value.unreadable
