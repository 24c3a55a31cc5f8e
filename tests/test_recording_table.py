"""A recording as a table: `behgraph.load_recording` (pandas) and `beh export --to parquet|csv`,
read back with pandas' and pyarrow's own readers; the world and the arbiters are in it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.csv as pa_csv
import pyarrow.parquet as pq
import pytest
from click.testing import CliRunner

import behgraph
from behgraph.cli import main
from behgraph.compiler.pipeline import compile_file
from behgraph.runtime.executor import Executor
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.recording import load_recording
from behgraph.runtime.runner import run
from test_recorder import record_run

GRAPHS = Path(__file__).resolve().parents[1] / "graphs"
CYCLES = 40
FOOT_TARGET_0 = "lower.body.target[0]"  # leg 0's priority module: ground contact > balance


@pytest.fixture(scope="module")
def lauron_log(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """0.4 s of the LAURON controller on the DART plant, recorded with the world."""
    from behgraph.sim.plant import LauronPlant
    from behgraph.sim.world_sampler import WorldSampler

    result = compile_file(str(GRAPHS / "lauron.beh"))
    assert result.schedule is not None
    plant = LauronPlant()
    executor = Executor(result.schedule, plant)
    path = tmp_path_factory.mktemp("lauron") / "recording.arrows"
    with Recorder(path, executor, sources=[WorldSampler(plant.sim)]) as recorder:
        run(executor, plant, CYCLES, recorder=recorder)
    return path


def test_the_frame_has_a_row_per_cycle_and_every_element_a_column(lauron_log: Path) -> None:
    frame = behgraph.load_recording(lauron_log)
    recording = load_recording(lauron_log)
    assert len(frame) == CYCLES and frame["cycle"].tolist() == list(range(CYCLES))
    forces = recording.values("plant.foot_force[0]")
    assert frame["plant.foot_force[0].z"].to_numpy(dtype=float) == pytest.approx(forces[:, 2])
    angles = recording.values("plant.joint_angles[2]")
    assert frame["plant.joint_angles[2][1]"].to_numpy(dtype=float) == pytest.approx(angles[:, 1])
    ports = {p["path"] for p in recording.ports}
    schedule = compile_file(str(GRAPHS / "lauron.beh")).schedule
    assert schedule is not None
    assert ports == {port.path for port in schedule.ports}  # every port of the graph
    for port in ports:  # every port is there, as itself or expanded
        assert (
            port in frame.columns or f"{port}.x" in frame.columns or f"{port}[0]" in frame.columns
        )


def test_no_message_is_missing_in_the_frame_not_zero(tmp_path: Path) -> None:
    record_run(tmp_path / "r.arrows", 4)
    frame = behgraph.load_recording(tmp_path / "r.arrows")
    assert frame["src.out"].isna().tolist() == [False, True, False, True]
    assert frame["vec.out.y"].isna().tolist() == [False, True, False, True]
    assert frame["vec.out.y"][2] == 2.5


def test_the_world_and_the_arbiters_are_in_the_frame(lauron_log: Path) -> None:
    frame = behgraph.load_recording(lauron_log)
    recording = load_recording(lauron_log)
    terrain = recording.header["sources"]["world"]["terrain"]
    assert terrain["kind"] == "flat" and terrain["boxes"]
    z = frame["world/trunk_position.z"].to_numpy(dtype=float)
    assert z.min() > 0.05 and z.max() < 0.3  # the trunk stands above the ground
    quaternion = frame[[f"world/trunk_orientation[{k}]" for k in range(4)]].to_numpy(float)
    assert np.linalg.norm(quaternion, axis=1) == pytest.approx(1.0)
    loaded = frame["world/foot_in_contact[0]"].to_numpy(dtype=bool)
    point_z = frame["world/foot_contact_point[0].z"].to_numpy(dtype=float)
    assert np.isnan(point_z[~loaded]).all() and (np.abs(point_z[loaded]) < 0.02).all()
    assert (frame["world/foot_force[0].z"].to_numpy(dtype=float)[loaded] > 0).any()
    winners = frame[f"arbiter/{FOOT_TARGET_0}/winner"]
    assert set(winners.dropna()) <= {"contact", "balance"} and winners.notna().all()
    assert winners.tolist() == recording.winners(FOOT_TARGET_0)


def test_export_to_parquet_and_csv_reads_back_with_their_readers(
    lauron_log: Path, tmp_path: Path
) -> None:
    frame = behgraph.load_recording(lauron_log)
    for target in ("parquet", "csv"):
        out = tmp_path / f"walk.{target}"
        result = CliRunner().invoke(
            main, ["export", str(lauron_log), "--to", target, "-o", str(out)]
        )
        assert result.exit_code == 0, result.output
        table = pq.read_table(out) if target == "parquet" else pa_csv.read_csv(out)
        assert table.num_rows == CYCLES and table.column_names == list(frame.columns)
        assert table["plant.foot_force[0].z"].to_pylist() == pytest.approx(
            frame["plant.foot_force[0].z"].to_numpy(dtype=float)
        )
    again = pd.read_parquet(tmp_path / "walk.parquet")
    assert again.shape == frame.shape
    csv = pd.read_csv(tmp_path / "walk.csv")
    assert (
        csv[f"arbiter/{FOOT_TARGET_0}/winner"].tolist()
        == frame[f"arbiter/{FOOT_TARGET_0}/winner"].astype(str).tolist()
    )


def test_export_of_a_bad_log_is_exit_2_and_writes_nothing(tmp_path: Path) -> None:
    log = tmp_path / "bad.arrows"
    log.write_bytes(b"nonsense")
    out = tmp_path / "x.parquet"
    result = CliRunner().invoke(main, ["export", str(log), "--to", "parquet", "-o", str(out)])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert "not a readable recording" in result.output and not out.exists()


def test_import_behgraph_does_not_import_pandas_or_pyarrow() -> None:
    code = "import sys, behgraph; print('pandas' in sys.modules, 'pyarrow' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]
