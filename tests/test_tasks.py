"""tasks.py, the README's two commands: `python3 tasks.py walk` can be run again (with other
arguments, as the README suggests) without being refused for the last walk's results."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent


def _tasks() -> ModuleType:
    spec = importlib.util.spec_from_file_location("tasks", ROOT / "tasks.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_walk_can_be_run_twice_into_the_same_directory(tmp_path: Path) -> None:
    # tasks.py runs .venv/bin/beh in the repository; here the same arguments through this
    # Python, shortened, into a temporary --out (the last --out wins, as for a user's own)
    short = ["--seconds", "0.2", "--no-animation", "--out", str(tmp_path / "walk")]
    command = [sys.executable, "-m", "behgraph", *_tasks().walk_arguments(short)]
    first = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    again = subprocess.run(
        [*command, "--terrain", "rough"], cwd=ROOT, capture_output=True, text=True
    )
    assert first.returncode == 0, first.stderr
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "walk" / "summary.json").is_file()
