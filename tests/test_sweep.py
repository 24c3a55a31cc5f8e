"""`beh sweep`: one row per run, every variant compiled first, faults as rows (real runs)."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
import pytest
from click.testing import CliRunner

from behgraph.cli import main

STRIDE = "lower.walk.step[*].stride"
GRAPH = "graphs/lauron.beh"


def sweep(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(main, ["sweep", GRAPH, *args])
    return result.exit_code, result.output


def test_stride_by_terrain_by_three_seeds_is_twelve_rows(tmp_path: Path) -> None:
    out = tmp_path / "s"
    code, output = sweep(
        "--set", f"{STRIDE}=0.10,0.14", "--terrain", "flat,rough", "--seeds", "3",
        "--seconds", "0.2", "--jobs", "1", "--out", str(out),
    )  # fmt: skip
    assert code == 0, output
    table = pd.read_parquet(out / "runs.parquet")
    assert len(table) == 12
    assert pd.read_csv(out / "runs.csv").shape == table.shape
    settings = set(zip(table[STRIDE], table["terrain"], table["seed"], strict=True))
    assert len(settings) == 12  # every point once
    assert set(table["status"]) == {"ok"}
    assert {"distance_m", "min_stability_margin_m", "fell", "reason", "key"} <= set(table)
    assert (table["seconds"] == 0.2).all()
    # seeds change the rough ground (and so the run), not the flat one
    rough = table[(table["terrain"] == "rough") & (table[STRIDE] == "0.10")]
    assert rough["max_stance_slip_m"].nunique() == 3
    report = (out / "report.md").read_text()
    assert "| lower.walk.step[*].stride | terrain | runs |" in report
    assert (out / "plots" / "distance_m.png").stat().st_size > 0
    assert len(list((out / "runs").glob("*.json"))) == 12


def test_a_misspelt_axis_is_a_located_diagnostic_before_any_run(tmp_path: Path) -> None:
    out = tmp_path / "s"
    code, output = sweep(
        "--set", "lower.walk.stepp[*].stride=0.10,0.14", "--seconds", "0.2", "--out", str(out),
    )  # fmt: skip
    assert code == 1
    assert "stepp" in output and "error" in output
    assert not (out / "runs").exists() or not list((out / "runs").iterdir())


def test_a_faulting_run_is_a_row_with_its_reason(tmp_path: Path) -> None:
    broken = tmp_path / "broken.toml"
    broken.write_text("nonsense = 3\n")
    out = tmp_path / "s"
    code, output = sweep(
        "--robot", f"robots/lauron/lauron.toml,{broken}", "--seconds", "0.2", "--jobs", "1",
        "--out", str(out),
    )  # fmt: skip
    assert code == 0, output
    table = pd.read_csv(out / "runs.csv").set_index("robot")
    assert table.loc["robots/lauron/lauron.toml", "status"] == "ok"
    assert table.loc[str(broken), "status"] == "fault"
    assert "invalid robot configuration" in str(table.loc[str(broken), "reason"])
    assert "## Faulted runs" in (out / "report.md").read_text()


def test_a_sweep_file_gives_the_same_runs_as_the_options(tmp_path: Path) -> None:
    study = tmp_path / "study.toml"
    study.write_text(
        f'graph = "{GRAPH}"\nseconds = 0.2\nseeds = 2\nterrain = ["flat", "rough"]\n'
        f'[set]\n"{STRIDE}" = [0.10]\n'
    )
    from_file, from_options = tmp_path / "f", tmp_path / "o"
    result = CliRunner().invoke(
        main, ["sweep", "--file", str(study), "--jobs", "1", "--out", str(from_file)]
    )
    assert result.exit_code == 0, result.output
    code, output = sweep(
        "--set", f"{STRIDE}=0.1", "--terrain", "flat,rough", "--seeds", "2", "--seconds", "0.2",
        "--jobs", "1", "--out", str(from_options),
    )  # fmt: skip
    assert code == 0, output
    pd.testing.assert_frame_equal(
        pd.read_parquet(from_file / "runs.parquet"), pd.read_parquet(from_options / "runs.parquet")
    )


def test_bad_sweep_options_are_usage_errors(tmp_path: Path) -> None:
    out = str(tmp_path / "s")
    assert sweep("--terrain", "flat,lava", "--out", out)[0] == 2
    assert sweep("-D", "WAIT_THRESHOLD=0:1:x", "--out", out)[0] == 2
    study = tmp_path / "study.toml"
    study.write_text("seeds = 2\nterrian = ['flat']\n")
    result = CliRunner().invoke(main, ["sweep", GRAPH, "--file", str(study), "--out", out])
    assert result.exit_code == 2 and "unknown key 'terrian'" in result.output


def test_keep_runs_gives_each_run_its_own_directory(tmp_path: Path) -> None:
    out = tmp_path / "s"
    code, output = sweep("--seeds", "2", "--seconds", "0.2", "--jobs", "1", "--keep-runs",
                         "--out", str(out))  # fmt: skip
    assert code == 0, output
    keys = pd.read_csv(out / "runs.csv")["key"]
    for key in keys:
        assert (out / "kept" / key / "summary.json").is_file()
        assert (out / "kept" / key / "recording.arrows").stat().st_size > 0


def test_the_ray_backend_without_ray_is_a_clear_usage_error(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails as if not installed
    code, output = sweep("--backend", "ray", "--seconds", "0.2", "--out", str(tmp_path / "s"))
    assert code == 2
    assert "pip install 'behgraph[ray]'" in output and "Traceback" not in output


def test_a_robot_directory_or_a_binary_sweep_file_is_a_usage_error(tmp_path: Path) -> None:
    """A directory as robot file was "no such file"; a binary --file named Python's codec."""
    out = tmp_path / "s"
    code, output = sweep("--robot", str(tmp_path), "--seconds", "0.1", "--out", str(out))
    assert code == 2 and f"--robot {tmp_path}: not a file (a directory)" in output, output
    binary = tmp_path / "study.toml"
    binary.write_bytes(b"\x00\xff\xfe binary")
    code, output = sweep("--file", str(binary), "--out", str(out))
    assert code == 2 and "not UTF-8 text (byte 1)" in output and "codec" not in output, output


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ('seeds = "3"', '`seeds` must be a whole number of seeds, e.g. seeds = 3; got "3"'),
        ("seeds = 2.7", "`seeds` must be a whole number of seeds, e.g. seeds = 3; got 2.7"),
        ("seeds = true", "`seeds` must be a whole number"),
        (
            'seconds = "x"',
            '`seconds` must be a number of simulated seconds, e.g. seconds = 5; got "x"',
        ),
        ("seconds = [1]", "`seconds` must be a number"),
        ('zip = "no"', '`zip` must be true or false; got "no"'),
        ("terrain = []", "`terrain` must be a name or a list of names"),
        ('graph = ["a.beh"]', "`graph` must be a path string"),
        ("out = 5", "`out` must be a directory string"),
    ],
)
def test_a_sweep_file_value_of_the_wrong_type_names_its_key(
    line: str, message: str, tmp_path: Path
) -> None:
    """`seeds = "3"` and `seconds = "x"` were tracebacks; `seeds = 2.7` ran 2 seeds and
    `zip = "no"` zipped."""
    study = tmp_path / "study.toml"
    study.write_text(f"{line}\n")
    result = CliRunner().invoke(
        main, ["sweep", GRAPH, "--file", str(study), "--out", str(tmp_path / "s")]
    )
    assert result.exit_code == 2, result.output
    assert f"{study}: {message}" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "s" / "runs.csv").exists()


@pytest.mark.parametrize(
    ("args", "runs"),
    [
        (["--seeds", "100000000"], "100,000,000 runs"),
        (
            ["-D", "STRIDE=0.1:0.2:10000", "-D", "WAIT_THRESHOLD=0.001:0.01:10000"],
            "100,000,000 runs",
        ),
    ],
)
def test_a_sweep_beyond_the_run_limit_is_refused_before_planning(
    args: list[str], runs: str, tmp_path: Path
) -> None:
    """`--seeds 100000000` planned its runs for minutes before anything ran."""
    code, output = sweep(*args, "--out", str(tmp_path / "s"))
    assert code == 2 and runs in output and "at most 100,000 in one sweep" in output, output


def test_an_address_without_the_ray_backend_is_a_usage_error(tmp_path: Path) -> None:
    code, output = sweep("--address", "auto", "--seconds", "0.1", "--out", str(tmp_path / "s"))
    assert code == 2 and "--address is a Ray cluster's address" in output, output


def test_an_empty_terrain_or_robot_list_and_zero_seconds_are_refused_not_defaulted(
    tmp_path: Path,
) -> None:
    """`--terrain ''` ran flat, `--robot ''` the default robot, `--seconds 0` five seconds and
    `seeds = 0` in a sweep file one seed: a value given is the value meant, so each is an error
    naming its option."""
    out = str(tmp_path / "s")
    code, output = sweep("--terrain", "", "--out", out)
    assert code == 2 and "--terrain" in output
    code, output = sweep("--robot", "", "--out", out)
    assert code == 2 and "--robot" in output
    code, output = sweep("--seconds", "0", "--out", out)
    assert code == 2 and "--seconds 0" in output
    study = tmp_path / "study.toml"
    study.write_text("seeds = 0\n")
    code, output = sweep("--file", str(study), "--out", out)
    assert code == 2 and "seeds = 0" in output
    assert not (tmp_path / "s").exists()
