"""`beh run`: options, outputs, and clean failures."""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

from behgraph.cli import main

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
KEYS = {
    "distance_m",
    "mean_speed_mps",
    "fell",
    "sim_seconds",
    "wall_seconds",
    "real_time_factor",
    "max_stance_slip_m",
    "mean_stance_slip_m",
    "min_stability_margin_m",
    "duty_factor",
    "tripod_fraction",
    "turn_radius_m",
    "graph",
    "seed",
    "terrain",
}


def test_run_writes_the_summary_and_plots(tmp_path: Path) -> None:
    out = tmp_path / "walk"
    result = CliRunner().invoke(
        main,
        [
            "run",
            str(GRAPHS / "lauron.beh"),
            "--seconds",
            "1.5",
            "--out",
            str(out),
            "--record",
            "--no-animation",
        ],
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) >= KEYS
    assert summary["sim_seconds"] == 1.5 and summary["terrain"] == "flat"
    assert len(summary["duty_factor"]) == 6
    for name in ("gait.png", "trajectory.png", "ports.npz"):
        assert (out / name).stat().st_size > 1000, name


def test_turn_centre_sets_the_drive_and_fits_a_radius(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        main,
        [
            "run",
            str(GRAPHS / "lauron.beh"),
            "--seconds",
            "1",
            "--turn-centre",
            "0,1",
            "--out",
            str(tmp_path),
            "--no-animation",
        ],
    )
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["turn_centre"] == [0.0, 1.0]
    assert summary["turn_radius_m"] is None or summary["turn_radius_m"] > 0


def test_a_bad_graph_gives_diagnostics_and_exit_1_not_a_traceback(tmp_path: Path) -> None:
    bad = tmp_path / "bad.beh"
    text = (GRAPHS / "balance_only.beh").read_text().replace("BalanceDof(", "BalanceDoff(")
    bad.write_text(text.replace('import "', f'import "{GRAPHS}/'))
    result = CliRunner().invoke(main, ["run", str(bad), "--seconds", "1"])
    assert result.exit_code == 1
    assert "E101" in result.output and "BalanceDoff" in result.output
    assert "Traceback" not in result.output


def test_missing_graph_and_bad_options_exit_2(tmp_path: Path) -> None:
    result = CliRunner().invoke(main, ["run", str(tmp_path / "none.beh")])
    assert result.exit_code == 2
    result = CliRunner().invoke(main, ["run", str(GRAPHS / "lauron.beh"), "--turn-centre", "x"])
    assert result.exit_code == 2 and "Traceback" not in result.output
    result = CliRunner().invoke(main, ["run", str(GRAPHS / "lauron.beh"), "--rate", "7"])
    assert result.exit_code == 2 and "divide" in result.output


def test_terrain_parameters_are_validated_before_running() -> None:
    graph = str(GRAPHS / "lauron.beh")
    for bad in ("bogus=1", "height_range=x", "height_range=5"):
        result = CliRunner().invoke(
            main, ["run", graph, "--terrain", "rough", "--terrain-param", bad]
        )
        assert result.exit_code == 2, bad
        assert "Traceback" not in result.output
