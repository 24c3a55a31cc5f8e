"""Are this tree's runs bit-identical to a baseline's? The same recorded runs, byte for byte.

    PYTHONPATH=src .venv/bin/python benchmarks/identical_runs.py --baseline main
    PYTHONPATH=src .venv/bin/python benchmarks/identical_runs.py --baseline 0d6311e --seconds 20

For a change meant to make the closed loop cheaper and nothing else: each run of RUNS (flat,
rough, the realistic preset's sensor noise, the Arachne URDF robot; seed `--seed`) is a
`beh run graphs/lauron.beh --record` in a fresh interpreter on the baseline's tree (a revision
is checked out with `git archive`) and on this one. The recording holds every port, every
arbiter's winner and the world columns of every cycle, so equal recordings mean equal runs.
Printed: a line a run, `identical` or `DIFFERENT`; exit status 1 if any differs.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from side_by_side import run_both_trees

RUNS: dict[str, tuple[str, ...]] = {
    "flat": (),
    "rough": ("--terrain", "rough"),
    "realistic": ("--robot", "robots/realistic.toml"),
    "arachne": ("--robot", "robots/arachne/arachne.urdf"),
}


def recording_digest(tree: Path, options: tuple[str, ...], seconds: float, seed: int) -> str:
    """SHA-256 of the recording of one `beh run` of `tree`'s code and graph, in `tree`."""
    with tempfile.TemporaryDirectory(prefix="identical-runs-") as scratch:
        out = Path(scratch) / "run"
        command = [sys.executable, "-m", "behgraph.cli", "run", "graphs/lauron.beh"]
        command += ["--seconds", str(seconds), "--seed", str(seed), "--record", "--out", str(out)]
        done = subprocess.run(
            [*command, *options],
            cwd=tree,
            env=dict(os.environ, PYTHONPATH=str(tree / "src"), MPLBACKEND="Agg"),
            capture_output=True,
            text=True,
        )
        if done.returncode != 0:
            raise SystemExit(f"{tree}: beh run {' '.join(options)} failed:\n{done.stderr}")
        return hashlib.sha256((out / "recording.arrows").read_bytes()).hexdigest()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="main", help="git revision or tree to compare with")
    parser.add_argument("--runs", nargs="+", choices=list(RUNS), default=list(RUNS))
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated seconds a run")
    parser.add_argument("--seed", type=int, default=3, help="terrain seed of every run")
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time")
    args = parser.parse_args()
    digests = run_both_trees(
        args.baseline,
        args.runs,
        lambda tree, _name, run: recording_digest(tree, RUNS[run], args.seconds, args.seed),
        args.jobs,
    )
    differing = 0
    for run, old, new in zip(args.runs, digests["baseline"], digests["current"], strict=True):
        same = old == new
        differing += not same
        print(f"{run:10} {'identical' if same else 'DIFFERENT'}")
    sys.exit(1 if differing else 0)


if __name__ == "__main__":
    main()
