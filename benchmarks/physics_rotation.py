"""Does a physics change keep the rotation experiment's slip? This tree against a baseline.

    PYTHONPATH=src .venv/bin/python benchmarks/physics_rotation.py --baseline main --first-seed 30
    PYTHONPATH=src .venv/bin/python benchmarks/physics_rotation.py --baseline main \\
        --time-step 0.001 --current-time-step 0.0005 --variants coordinated

The `rotation` experiment's jobs (body yaw −15° → +15° on the uneven servos) for actuator seeds
`--first-seed` … `--first-seed + --seeds − 1`, each in a fresh interpreter on the baseline's
and on this tree's `src` (a revision is checked out with `git archive`). `--time-step` /
`--current-time-step` set `behgraph.sim.time_step.PHYSICS_TIME_STEP` in that tree's worker
before the simulation is imported (the tree's own step if not given), so one tree can also be
compared at two steps. Printed: per seed both trees' worst foot slip over the sweep (`*` = did
not reach +A), then per variant the worst, the median and how many reached +A. The slip of one
seed moves either way under any change of the trajectories: compare the totals over many seeds.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path
from typing import Any

from side_by_side import ROOT, run_both_trees, run_in_tree

VARIANTS = ("coordinated", "uncoordinated", "no_wait")


def run_one(variant: str, seed: int, time_step: float | None) -> dict[str, Any]:
    """The slip figures of one rotation run (in this interpreter's tree)."""
    if time_step is not None:
        from behgraph.sim import time_step as physics

        physics.PHYSICS_TIME_STEP = time_step
        physics.PHYSICS_HZ = 1.0 / time_step
    from behgraph.experiments import rotation
    from behgraph.experiments.base import Options
    from behgraph.experiments.runs import run_job

    job = next(
        job
        for job in rotation.jobs(Options(seeds=seed + 1))
        if job.label == variant and job.options.actuator_seed == seed
    )
    slip = rotation.foot_slip(run_job(job))
    return {
        "variant": variant,
        "seed": seed,
        "max_foot_slip_m": slip["max_foot_slip_m"],
        "completed": bool(slip["completed"]),
        "sweep_seconds": slip["sweep_seconds"],
        "waiting_share": slip["waiting_share"],
    }


def _worker(tree: Path, task: tuple[str, int], time_step: float | None) -> dict[str, Any]:
    variant, seed = task
    arguments = ["--worker", variant, "--first-seed", str(seed)]
    arguments += [] if time_step is None else ["--time-step", repr(time_step)]
    result: dict[str, Any] = run_in_tree(tree, __file__, arguments)
    return result


def _cell(run: dict[str, Any]) -> str:
    return f"{run['max_foot_slip_m'] * 1e3:5.1f}{' ' if run['completed'] else '*'}"


def _totals(runs: list[dict[str, Any]]) -> str:
    slips = [r["max_foot_slip_m"] * 1e3 for r in runs]
    reached = sum(r["completed"] for r in runs)
    return (
        f"worst {max(slips):5.1f} mm, median {statistics.median(slips):5.1f} mm, "
        f"reached +A {reached}/{len(runs)}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="main", help="git revision or tree to compare with")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=30, help="first actuator seed")
    parser.add_argument("--variants", nargs="+", choices=VARIANTS, default=list(VARIANTS))
    parser.add_argument("--time-step", type=float, help="the baseline's physics step (s)")
    parser.add_argument("--current-time-step", type=float, help="this tree's physics step (s)")
    parser.add_argument("--jobs", type=int, default=1, help="runs at a time")
    parser.add_argument("--json", type=Path, help="write every run's figures here")
    parser.add_argument("--worker", choices=VARIANTS, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:
        print(json.dumps(run_one(args.worker, args.first_seed, args.time_step)))
        return
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    runs_of = [(variant, seed) for variant in args.variants for seed in seeds]
    steps = {"baseline": args.time_step, "current": args.current_time_step}
    runs = run_both_trees(
        args.baseline, runs_of, lambda tree, name, run: _worker(tree, run, steps[name]), args.jobs
    )
    print(
        f"baseline {args.baseline} (step {steps['baseline'] or 'its own'}) vs this tree "
        f"({ROOT}, step {steps['current'] or 'its own'}); worst foot slip mm, * = not at +A"
    )
    for variant in args.variants:
        old = [r for r in runs["baseline"] if r["variant"] == variant]
        new = [r for r in runs["current"] if r["variant"] == variant]
        print(f"{variant:14} seed     " + " ".join(f"{r['seed']:6d}" for r in old))
        print(f"{'':14} baseline " + " ".join(_cell(r) for r in old))
        print(f"{'':14} current  " + " ".join(_cell(r) for r in new))
        print(f"{'':14} baseline {_totals(old)}\n{'':14} current  {_totals(new)}")
    if args.json is not None:
        args.json.write_text(json.dumps({"baseline": args.baseline, "runs": runs}, indent=2))


if __name__ == "__main__":
    main()
