"""Timing two source trees side by side: the baseline tree and a worker run in a tree.

Used by the benchmarks that take `--baseline REV` (closed_loop.py, physics_step.py,
physics_fidelity.py, physics_rotation.py); a script imports it from its own directory, which
Python puts first on `sys.path`.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any, TypeVar

Task = TypeVar("Task")

ROOT = Path(__file__).resolve().parent.parent


def baseline_tree(baseline: str, scratch: Path) -> Path:
    """`baseline` itself if it is a directory holding `src/`, else git revision `baseline` of
    this repository unpacked into `scratch`."""
    if (Path(baseline) / "src").is_dir():
        return Path(baseline).resolve()
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", baseline], check=True, capture_output=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(scratch)], input=archive, check=True)
    return scratch


def run_in_tree(tree: Path, script: str, arguments: list[str]) -> Any:
    """Run `script` with `arguments` in a fresh interpreter on `tree`'s `src`; its stdout, JSON."""
    environment = dict(os.environ, PYTHONPATH=str(tree / "src"))
    output = subprocess.run(
        [sys.executable, script, *arguments],
        env=environment,
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(output.stdout)


def run_both_trees(
    baseline: str,
    tasks: Sequence[Task],
    worker: Callable[[Path, str, Task], Any],
    jobs: int,
) -> dict[str, list[Any]]:
    """`worker(tree, name, task)` for each task in the baseline tree and in this one ("baseline",
    "current"), the two trees' runs of a task next to each other and `jobs` at a time, so that
    the machine's load falls on both alike; each tree's results, in task order."""
    with tempfile.TemporaryDirectory(prefix="side-by-side-") as scratch:
        trees = {"baseline": baseline_tree(baseline, Path(scratch)), "current": ROOT}
        pairs = [(name, task) for task in tasks for name in trees]
        with ThreadPoolExecutor(jobs) as pool:
            results = list(pool.map(lambda pair: worker(trees[pair[0]], *pair), pairs))
    runs: dict[str, list[Any]] = {name: [] for name in trees}
    for (name, _), result in zip(pairs, results, strict=True):
        runs[name].append(result)
    return runs
