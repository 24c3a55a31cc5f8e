"""The Ray backend gives the same table as the local one, bit for bit (a local 2-CPU Ray)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from behgraph.runs.compile import compile_graph
from behgraph.sweeps.axes import Axis
from behgraph.sweeps.backends import LocalBackend, RayBackend
from behgraph.sweeps.engine import run_sweep
from behgraph.sweeps.plan import SweepSpec, plan, variants

ray = pytest.importorskip("ray", reason="ray is not installed (pip install 'behgraph[ray]')")

STRIDE = "lower.walk.step[*].stride"


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def _sweep(out: Path, backend: Any) -> pd.DataFrame:
    stride = Axis.parse("set", f"{STRIDE}=0.10,0.14")
    terrain = Axis.of_list("terrain", "terrain", "flat,rough")
    points = plan(SweepSpec("graphs/lauron.beh", (stride, terrain), seeds=2, seconds=0.2))
    schedules = {key: compile_graph(g, o) for key, (g, o) in variants(points).items()}
    outcome = run_sweep(points, schedules, out, backend)
    assert outcome.ran == len(points) == 8
    return pd.read_parquet(out / "runs.parquet")


def test_ray_rows_equal_the_local_rows_bit_for_bit(local_ray: None, tmp_path: Path) -> None:
    on_ray = _sweep(tmp_path / "ray", RayBackend())
    here = _sweep(tmp_path / "local", LocalBackend(jobs=1))
    assert set(on_ray["status"]) == {"ok"}
    pd.testing.assert_frame_equal(on_ray, here, check_exact=True)
    assert ray.cluster_resources()["CPU"] == 2
