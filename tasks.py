#!/usr/bin/env python3
"""Set up the project's virtual environment and run its two jobs. Standard library only.

    python3 tasks.py walk   # the LAURON walk in simulation on flat ground -> results/walk/
    python3 tasks.py test   # the test suite

Extra arguments after the job name go to `beh run` or to pytest.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
STAMP = VENV / ".behgraph-installed"


def _project_hash() -> str:
    return hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()


def ensure_venv() -> None:
    """Create .venv and install the project with its dev extras, once per pyproject change."""
    if not (BIN / "python").exists():
        print(f"creating {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    if STAMP.exists() and STAMP.read_text() == _project_hash():
        return
    print("installing behgraph and its dependencies into .venv", flush=True)
    pip = [str(BIN / "python"), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    subprocess.run([*pip, "--upgrade", "pip"], check=True)
    subprocess.run([*pip, "-e", f"{ROOT}[dev]"], check=True)
    STAMP.write_text(_project_hash())


def walk_arguments(extra: list[str]) -> list[str]:
    """`beh run`'s arguments for the walk; each walk replaces the last one's results/walk/."""
    return ["run", "graphs/lauron.beh", "--terrain", "flat", "--seconds", "20",
            "--out", "results/walk", "--force", *extra]


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in {"walk", "test", "setup"}:
        print(__doc__, file=sys.stderr)
        return 2
    job, extra = argv[0], argv[1:]
    ensure_venv()
    if job == "setup":
        return 0
    if job == "walk":
        command = [str(BIN / "beh"), *walk_arguments(extra)]
    else:
        command = [str(BIN / "python"), "-m", "pytest", *extra]
    return subprocess.run(command, cwd=ROOT).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
