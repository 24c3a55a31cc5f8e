"""Does a physics change keep the walking figures? This tree against a baseline, same runs.

    PYTHONPATH=src .venv/bin/python benchmarks/physics_fidelity.py --baseline main --jobs 2
    PYTHONPATH=src .venv/bin/python benchmarks/physics_fidelity.py --baseline main --quick

For a change to the simulation that alters trajectories (time step, solver, contacts), the
acceptance figures must hold. Both trees run the same jobs, each job in a fresh interpreter with
that tree's `src` and graphs (a baseline revision is checked out with `git archive`):
- flat 20 s: distance, tripod fraction, largest stance slip, heading change;
- blocks: the `terrain` experiment's jobs (block heights 2-8 cm, 30 s, goal 0.75 m) on
  `--seeds` seeds from `--first-seed` (default 3 from 91: seeds no tuning has seen);
- obstacle: the `obstacle` experiment's 10 cm box on `--seeds` seeds from `--box-first-seed`
  (default 6: seeds main crossed; the box distance is drawn from the seed), success = crossed
  without a fall.
Printed: one row per run with both trees' figures, then the totals; `--json` writes them all.
Trajectories of a chaotic walk diverge under any change, so compare the totals (success counts,
mean distance, slip), not single runs.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
from pathlib import Path
from typing import Any

from side_by_side import ROOT, run_both_trees, run_in_tree

OBSTACLE_HEIGHT_M = 0.1
KINDS = ("flat", "blocks", "obstacle")
BLOCKS_GOAL_M = 0.75  # the terrain experiment's goal for its 30 s runs


def job_list(seeds: int, first_seed: int, box_seed: int, quick: bool) -> list[tuple[str, Any]]:
    """(kind, job) of every run, built by the experiments' own job makers."""
    from behgraph.experiments import obstacle, terrain
    from behgraph.experiments.base import Options
    from behgraph.experiments.runs import Job
    from behgraph.runs.session import RunOptions

    options = Options(seeds=seeds, first_seed=first_seed, quick=quick)
    graph = options.graphs["decentralised"]
    jobs: list[tuple[str, Any]] = [("flat", Job(graph=graph, options=RunOptions(seconds=20.0)))]
    blocks = [job for job in terrain.make_jobs(options, graph) if job.options.terrain == "rough"]
    jobs += [("blocks", job) for job in blocks]
    boxes = obstacle.make_jobs(
        dataclasses.replace(options, first_seed=box_seed, quick=False), graph
    )
    jobs += [
        ("obstacle", job)
        for job in boxes
        if dict(job.options.terrain_params)["height"] == OBSTACLE_HEIGHT_M
    ]
    if quick:
        jobs = [
            (kind, dataclasses.replace(job, options=_shorter(job.options))) for kind, job in jobs
        ]
    return jobs


def _shorter(options: Any) -> Any:
    return dataclasses.replace(options, seconds=min(options.seconds, 12.0))


def run_one(index: int, seeds: int, first_seed: int, box_seed: int, quick: bool) -> dict[str, Any]:
    """The figures of job `index` (in this interpreter's tree)."""
    from behgraph.experiments import obstacle
    from behgraph.experiments.runs import run_job

    kind, job = job_list(seeds, first_seed, box_seed, quick)[index]
    outcome = run_job(job)
    summary = outcome.summary
    figures: dict[str, Any] = {
        "kind": kind,
        "seed": job.options.seed,
        "terrain_params": dict(job.options.terrain_params),
        "fell": bool(summary["fell"]),
        "distance_m": summary["distance_m"],
        "tripod_fraction": summary["tripod_fraction"],
        "max_stance_slip_m": summary["max_stance_slip_m"],
        "heading_change_deg": summary["heading_change_deg"],
    }
    if kind == "blocks":
        figures["success"] = not figures["fell"] and summary["distance_m"] >= BLOCKS_GOAL_M
    elif kind == "obstacle":
        crossing = obstacle.crossing(outcome)
        figures["success"] = bool(crossing["success"])
        figures["seconds_to_cross"] = crossing["seconds_to_cross"]
    else:
        figures["success"] = not figures["fell"]
    return figures


def _worker(tree: Path, index: int, args: argparse.Namespace) -> dict[str, Any]:
    arguments = ["--worker", str(index), "--seeds", str(args.seeds)]
    arguments += [
        "--first-seed",
        str(args.first_seed),
        "--box-first-seed",
        str(args.box_first_seed),
    ]
    arguments += ["--quick"] if args.quick else []
    result: dict[str, Any] = run_in_tree(tree, __file__, arguments)
    return result


def _label(run: dict[str, Any]) -> str:
    params = run["terrain_params"]
    if run["kind"] == "blocks":
        return f"blocks {params['height_range'] * 100:g} cm seed {run['seed']}"
    if run["kind"] == "obstacle":
        return f"box {params['height'] * 100:g} cm at {params['distance']:.3f} m seed {run['seed']}"
    return "flat 20 s"


def _cell(run: dict[str, Any]) -> str:
    text = f"{'ok ' if run['success'] else 'FAIL'} {run['distance_m']:6.3f} m"
    text += f" tripod {run['tripod_fraction']:.2f} slip {run['max_stance_slip_m'] * 1e3:5.1f} mm"
    text += f" heading {run['heading_change_deg']:+6.2f}°"
    if run.get("seconds_to_cross") is not None:
        text += f" crossed after {run['seconds_to_cross']:.1f} s"
    return text


def _totals(runs: list[dict[str, Any]], kind: str) -> str:
    chosen = [r for r in runs if r["kind"] == kind]
    if not chosen:
        return "no runs"
    ok = sum(r["success"] for r in chosen)
    falls = sum(r["fell"] for r in chosen)
    distance = statistics.mean(r["distance_m"] for r in chosen)
    slip = statistics.mean(r["max_stance_slip_m"] for r in chosen) * 1e3
    tripod = statistics.mean(r["tripod_fraction"] for r in chosen)
    heading = statistics.mean(abs(r["heading_change_deg"]) for r in chosen)
    return (
        f"{ok}/{len(chosen)} ok, {falls} falls, means: distance {distance:.3f} m, "
        f"max slip {slip:.1f} mm, tripod {tripod:.2f}, |heading change| {heading:.2f}°"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="main", help="git revision or tree to compare with")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--first-seed", type=int, default=91, help="first blocks seed")
    parser.add_argument("--box-first-seed", type=int, default=6, help="first obstacle seed")
    parser.add_argument(
        "--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="which runs (all)"
    )
    parser.add_argument("--jobs", type=int, default=2, help="runs at a time")
    parser.add_argument("--quick", action="store_true", help="runs of at most 12 s (a smoke test)")
    parser.add_argument("--json", type=Path, help="write every run's figures here")
    parser.add_argument("--worker", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker is not None:
        print(
            json.dumps(
                run_one(args.worker, args.seeds, args.first_seed, args.box_first_seed, args.quick)
            )
        )
        return
    jobs = job_list(args.seeds, args.first_seed, args.box_first_seed, args.quick)
    chosen = [index for index, (kind, _) in enumerate(jobs) if kind in args.kinds]
    runs = run_both_trees(
        args.baseline, chosen, lambda tree, _, index: _worker(tree, index, args), args.jobs
    )
    print(f"baseline {args.baseline} vs this tree ({ROOT})")
    for old, new in zip(runs["baseline"], runs["current"], strict=True):
        print(f"{_label(old):34} baseline {_cell(old)}\n{'':34} current  {_cell(new)}")
    for kind in args.kinds:
        print(f"{kind:9} baseline {_totals(runs['baseline'], kind)}")
        print(f"{'':9} current  {_totals(runs['current'], kind)}")
    if args.json is not None:
        args.json.write_text(json.dumps({"baseline": args.baseline, "runs": runs}, indent=2))


if __name__ == "__main__":
    main()
