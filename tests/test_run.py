"""`beh run`: options, outputs, and clean failures."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.runtime.recording import load_recording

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
    for name in ("gait.png", "trajectory.png", "recording.arrows"):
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
    shutil.copytree(GRAPHS, tmp_path / "graphs")  # imports stay inside the graph's directory
    bad = tmp_path / "graphs" / "bad.beh"
    text = (GRAPHS / "balance_only.beh").read_text().replace("BalanceOnly(", "BalanceOnlee(")
    bad.write_text(text)
    result = CliRunner().invoke(main, ["run", str(bad), "--seconds", "1"])
    assert result.exit_code == 1
    assert "E101" in result.output and "BalanceOnlee" in result.output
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


def test_an_unknown_terrain_parameter_names_the_terrains_parameters() -> None:
    """It said pydantic's "height: Extra inputs are not permitted"."""
    graph = str(GRAPHS / "lauron.beh")
    rough = CliRunner().invoke(
        main, ["run", graph, "--terrain", "rough", "--terrain-param", "heigth_range=0.1"]
    )
    assert rough.exit_code == 2, rough.output
    assert "the rough terrain has no parameter heigth_range; its parameters are " in rough.stderr
    assert "height_range" in rough.stderr.split("its parameters are ")[1]
    flat = CliRunner().invoke(main, ["run", graph, "--terrain-param", "height=-1"])
    assert flat.exit_code == 2, flat.output
    assert "the flat terrain has no parameter height; it takes none" in flat.stderr


def _run(*args: str, env: dict[str, str] | None = None) -> Any:
    return CliRunner().invoke(main, ["run", str(GRAPHS / "lauron.beh"), *args], env=env)


def test_an_output_directory_that_cannot_be_made_fails_before_the_run(tmp_path: Path) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("")
    for out in (blocker / "sub", Path("/proc/behgraph-test")):
        result = _run("--seconds", "3600", "--record", "--out", str(out), "--no-animation")
        assert result.exit_code == 2, result.output
        assert "cannot create the directory" in result.stderr
        assert "Traceback" not in result.output
        assert "s simulated" not in result.output  # refused before simulating


@pytest.mark.parametrize(
    ("option", "value"),
    [
        ("--turn-centre", "nan,1"),
        ("--turn-centre", "1,inf"),
        ("--turn-centre", "0,0"),
        ("--turn-centre", "1,2,3"),
        ("--seconds", "nan"),
        ("--seconds", "inf"),
        ("--seconds", "1e12"),
        ("--seconds", "0"),
        ("--seconds", "-1"),
        ("--rate", "nan"),
        ("--rate", "inf"),
        ("--rate", "0"),
        ("--rate", "2000"),
        ("--initial-offset", "1,2,3,4,5,6,7"),
        ("--initial-offset", "nan"),
        ("--seed", "-1"),
    ],
)
def test_non_finite_and_out_of_range_options_are_usage_errors(option: str, value: str) -> None:
    result = _run("--seconds", "0.05", option, value)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert option in result.stderr


def test_turning_on_the_spot_is_refused_with_a_reason() -> None:
    result = _run("--turn-centre", "0,0")
    assert result.exit_code == 2 and "turn on the spot" in result.stderr


def test_a_bad_robot_file_is_a_usage_error(tmp_path: Path) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text("garbage = [\n")
    result = _run("--seconds", "0.05", "--robot", str(robot))
    assert result.exit_code == 2
    assert "--robot" in result.stderr and "invalid TOML" in result.stderr
    assert "RobotConfigError" not in result.output


def test_a_library_file_says_why_nothing_was_run() -> None:
    result = CliRunner().invoke(main, ["run", str(GRAPHS / "plant.beh")])
    assert result.exit_code == 1
    assert "a library file (no graph) has no schedule" in result.stderr


def test_a_compiled_schedule_is_refused_with_a_pointer(tmp_path: Path) -> None:
    schedule = tmp_path / "lauron.json"
    schedule.write_text("{}")
    result = CliRunner().invoke(main, ["run", str(schedule)])
    assert result.exit_code == 2
    assert "not a compiled schedule" in result.stderr and "beh replay" in result.stderr


def test_the_outputs_hold_every_option_needed_to_repeat_the_run(tmp_path: Path) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text('preset = "uneven"\n')
    out = tmp_path / "walk"
    result = _run(
        "--seconds", "0.05", "--rate", "50", "--terrain", "rough", "--terrain-param",
        "height_range=0.02", "--robot", str(robot), "--uncoordinated", "--initial-offset",
        "0.01,0", "--record", "--out", str(out), "--no-animation",
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    assert f"{GRAPHS / 'lauron.beh'} on rough (seed 0)\n" in result.stdout  # one line, unwrapped
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rate_hz"] == 50.0 and summary["seconds"] == 0.05
    assert summary["terrain_params"] == {"height_range": 0.02}
    assert summary["robot"] == str(robot) and summary["robot_overrides"] == {"preset": "uneven"}
    assert summary["uncoordinated"] is True and summary["initial_offset"] == [0.01, 0.0]
    meta = load_recording(out / "recording.arrows").header["meta"]
    for key in ("graph", "terrain", "terrain_params", "seed", "seconds", "rate_hz", "robot"):
        assert meta[key] == summary[key], key
    assert meta["uncoordinated"] is True and meta["initial_offset"] == [0.01, 0.0]


def test_the_summary_never_shows_negative_zero() -> None:
    from behgraph.cli.run import format_figure

    assert format_figure(-0.0001, "{:.3f} m") == "0.000 m"
    assert format_figure(-0.0021, "{:.3f} m") == "-0.002 m"
    assert format_figure(None, "{:.3f} m") == "–"


def test_an_unexpected_error_is_a_message_and_debug_shows_the_traceback(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import behgraph.runs.session

    def broken(*args: object, **kwargs: object) -> None:
        raise KeyError("boom")

    monkeypatch.setattr(behgraph.runs.session, "run_session", broken)
    result = _run("--seconds", "0.05")
    assert result.exit_code == 1 and isinstance(result.exception, SystemExit)
    assert "boom" in result.stderr and "KeyError" not in result.stderr
    assert "--debug" in result.stderr
    assert isinstance(_run("--seconds", "0.05", "--debug").exception, KeyError)
    assert isinstance(_run("--seconds", "0.05", env={"BEH_DEBUG": "1"}).exception, KeyError)


def test_run_help_says_where_outputs_go() -> None:
    text = " ".join(CliRunner().invoke(main, ["run", "--help"]).output.split())
    assert "Nothing is saved unless --out DIR" in text
    assert "./results/<graph name>" in text and "1 to 6 numbers" in text
