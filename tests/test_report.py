"""The report of every experiment on both robot presets (noise-free and `realistic`): one command
runs them, each preset's results go to their own directory, report.md shows both and is rebuilt
from the JSON files alone. Real simulations, in the `--quick` form of the cheapest experiment."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.experiments.compare import speed_figures, speed_verdict
from behgraph.experiments.report import acceptance, load_sections
from behgraph.experiments.session import ExperimentResult

TWO_PRESETS = ["--robot-preset", "default", "--robot-preset", "realistic"]


@pytest.fixture(scope="module")
def two_presets(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report")
    command = ["experiment", "turn", "--quick", "--jobs", "2", "--out", str(out), *TWO_PRESETS]
    result = CliRunner().invoke(main, command)
    assert result.exit_code == 0, result.output
    return out


def test_each_preset_writes_its_results_in_its_own_directory(two_presets: Path) -> None:
    noise_free = json.loads((two_presets / "turn.json").read_text())
    realistic = json.loads((two_presets / "realistic" / "turn.json").read_text())
    assert noise_free["options"]["robot_preset"] is None
    assert realistic["options"]["robot_preset"] == "realistic"
    assert (two_presets / "turn.png").is_file() and (two_presets / "realistic/turn.png").is_file()
    # sensor noise changes the run: the same turn, walked differently
    assert noise_free["turns"] != realistic["turns"]


def test_the_report_shows_both_presets_and_is_rebuilt_from_the_json(two_presets: Path) -> None:
    rebuilt = CliRunner().invoke(main, ["experiment", "report", "--out", str(two_presets)])
    assert rebuilt.exit_code == 0, rebuilt.output
    text = (two_presets / "report.md").read_text()
    assert "### turn: noise-free (`default`)" in text
    assert "### turn: `realistic`" in text
    assert "![turn](turn.png)" in text and "![turn](realistic/turn.png)" in text
    assert "--robot-preset default --robot-preset realistic" in text  # the command that made it
    assert "--quick" in text  # the recorded options, not the rebuild's own defaults
    sections = load_sections(two_presets)
    assert [s.preset for s in sections] == ["default", "realistic"]


def _run(fell: bool, speed: float, slip: float) -> dict[str, object]:
    return {
        "fell": fell,
        "mean_speed_mps": speed,
        "distance_m": speed * 30.0,
        "max_stance_slip_m": slip,
    }


def test_useful_speed_counts_a_fall_as_no_progress() -> None:
    figures = speed_figures([_run(False, 0.08, 0.02), _run(True, 0.1, 0.15)])
    assert figures["falls"] == 1 and figures["runs"] == 2
    assert figures["speed_without_fall_mps"] == pytest.approx(0.08)
    assert figures["useful_speed_mps"] == pytest.approx(0.04)
    assert figures["worst_max_stance_slip_m"] == pytest.approx(0.15)


def test_the_speed_verdict_and_its_acceptance_line_name_the_slower_terrain() -> None:
    terrains = {
        "decentralised": {"0": {"useful_speed_mps": 0.1}, "0.04": {"useful_speed_mps": 0.07}},
        "centralised": {"0": {"useful_speed_mps": 0.09}, "0.04": {"useful_speed_mps": 0.08}},
    }
    verdict = speed_verdict(terrains)
    assert verdict["0"]["decentralised_not_slower"] is True
    assert verdict["0.04"]["decentralised_not_slower"] is False
    result = ExperimentResult("compare", {"speed_verdict": verdict}, None, [])  # type: ignore[arg-type]
    (line,) = acceptance([result])
    assert line.startswith("- ❌ compare") and "4 cm blocks 0.070 vs 0.080" in line
    assert line.endswith("not on 4 cm blocks")
