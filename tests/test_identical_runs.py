"""benchmarks/identical_runs.py, the check that a speed change leaves runs bit-identical: the
same tree's recordings are identical, a tree whose physics differs is reported, exit 1."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "identical_runs.py"


def _compare(baseline: Path) -> subprocess.CompletedProcess[str]:
    options = ["--baseline", str(baseline), "--runs", "flat", "--seconds", "0.3"]
    return subprocess.run(
        [sys.executable, str(SCRIPT), *options],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_the_same_tree_is_identical_and_a_changed_physics_step_is_not(tmp_path: Path) -> None:
    same = _compare(ROOT)
    assert same.returncode == 0, same.stderr
    assert same.stdout.split() == ["flat", "identical"]

    changed = tmp_path / "tree"
    for part in ("src", "graphs", "robots"):
        shutil.copytree(ROOT / part, changed / part, ignore=shutil.ignore_patterns("__pycache__"))
    time_step = changed / "src" / "behgraph" / "sim" / "time_step.py"
    text = time_step.read_text(encoding="utf-8")
    assert "PHYSICS_TIME_STEP = 0.002" in text
    time_step.write_text(text.replace("PHYSICS_TIME_STEP = 0.002", "PHYSICS_TIME_STEP = 0.001"))
    different = _compare(changed)
    assert different.returncode == 1, different.stderr
    assert different.stdout.split() == ["flat", "DIFFERENT"]
