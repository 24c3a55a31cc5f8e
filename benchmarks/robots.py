"""The same controller graph on different robot descriptions: speed and walking figures.

    .venv/bin/python benchmarks/robots.py                  # closed-loop real-time factor, flat
    .venv/bin/python benchmarks/robots.py --acceptance     # the walking figures of issue 11
    .venv/bin/python benchmarks/robots.py --sizes --first-seed 351 --seeds 5   # other sizes

Robots: the built-in LAURON (RobotConfig), LAURON loaded from robots/lauron/lauron.urdf (through
robots/lauron/lauron.toml, which adds LAURON's hand-set stance), and Arachne
(robots/arachne/arachne.toml). Timing: wall-clock real-time factor of `run_session` (compile
included once per run, no snapshots), median of `--repeats` runs of `--seconds` each.

Acceptance (`--acceptance`): LAURON built-in vs URDF side by side (flat 20 s, rough 4 cm over
`--seeds` seeds, a turn about (0, 1) for 30 s); Arachne flat 20 s (body lengths = distance /
trunk length), rough with blocks up to 20 % of its stance height over the seeds, a turn about a
centre 3 body lengths to the left for 30 s (fitted radius against the centre's distance).

Sizes (`--sizes`): the built-in LAURON (the reference), LAURON scaled x0.8
(`behgraph.robot.scaled_urdf`, written to a temporary
directory) and Arachne, flat 20 s and rough (default 4 cm blocks) 30 s over `--seeds` seeds from
`--first-seed`: distance, tripod fraction, max stance slip, min stability margin, falls, with
each robot's gait_scale and stance height (docs/controller.md, "Other robots").
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

from behgraph.robot.description import default_robot, load_robot
from behgraph.robot.scaled_urdf import write_scaled_urdf
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, graph_overrides_of, run_session

ROOT = Path(__file__).resolve().parent.parent
GRAPH = ROOT / "graphs" / "lauron.beh"
ROBOTS: dict[str, Path | None] = {
    "LAURON built-in": None,
    "LAURON URDF": ROOT / "robots" / "lauron" / "lauron.toml",
    "Arachne URDF": ROOT / "robots" / "arachne" / "arachne.toml",
}


def run(robot: Path | None, **options: Any) -> dict[str, Any]:
    """One run of the graph (compiled with the run's sugar, once per run) on `robot`."""
    run_options = RunOptions(robot=robot, snapshots=False, **options)
    schedule = compile_graph(GRAPH, graph_overrides_of(run_options))
    return run_session(schedule, run_options).summary


def timing(seconds: float, repeats: int) -> None:
    print(f"| robot | real-time factor (median of {repeats} × {seconds:g} s, flat) |")
    print("|---|---|")
    for name, robot in ROBOTS.items():
        factors = []
        for _ in range(repeats):
            start = time.perf_counter()
            run(robot, seconds=seconds)
            factors.append(seconds / (time.perf_counter() - start))
        print(f"| {name} | {statistics.median(factors):.2f} |")


def _figures(summary: dict[str, Any]) -> str:
    def number(key: str, digits: int = 3) -> str:
        value = summary.get(key)
        return "–" if value is None else f"{value:.{digits}f}"

    return (
        f"{number('distance_m')} | {summary['fell']} | {number('tripod_fraction', 2)} | "
        f"{number('max_stance_slip_m', 4)} | {number('turn_radius_m')}"
    )


def lauron_side_by_side(seeds: int) -> None:
    print("| run | robot | distance m | fell | tripod | max slip m | turn radius m |")
    print("|---|---|---|---|---|---|---|")
    cases: list[tuple[str, dict[str, Any]]] = [("flat 20 s", {"seconds": 20.0})]
    cases += [
        (
            f"rough 4 cm seed {seed}",
            {
                "seconds": 20.0,
                "terrain": "rough",
                "seed": seed,
                "terrain_params": (("height_range", 0.04),),
            },
        )
        for seed in range(1, seeds + 1)
    ]
    cases.append(("turn (0, 1) 30 s", {"seconds": 30.0, "turn_centre": (0.0, 1.0)}))
    for label, options in cases:
        for name in ("LAURON built-in", "LAURON URDF"):
            print(f"| {label} | {name} | {_figures(run(ROBOTS[name], **options))} |")


def arachne(seeds: int) -> None:
    path = ROBOTS["Arachne URDF"]
    robot = load_robot(path)  # type: ignore[arg-type]
    length, height = robot.body_length, robot.stance_height
    print(f"Arachne: body length {length:.3f} m, stance height {height:.3f} m")
    print("| run | distance m | fell | tripod | max slip m | turn radius m |")
    print("|---|---|---|---|---|---|")
    flat = run(path, seconds=20.0)
    print(f"| flat 20 s ({flat['distance_m'] / length:.1f} body lengths) | {_figures(flat)} |")
    blocks = round(0.2 * height, 4)
    for seed in range(1, seeds + 1):
        summary = run(
            path,
            seconds=20.0,
            terrain="rough",
            seed=seed,
            terrain_params=(("height_range", blocks),),
        )
        print(f"| rough {blocks * 100:.1f} cm seed {seed} | {_figures(summary)} |")
    centre = 3 * length
    turn = run(path, seconds=30.0, turn_centre=(0.0, centre))
    print(f"| turn (0, {centre:.2f}) 30 s | {_figures(turn)} |")


def _walking(summary: dict[str, Any]) -> str:
    margin = summary.get("min_stability_margin_m")
    return (
        f"{summary['distance_m']:.3f} | {summary['tripod_fraction']:.2f} | "
        f"{summary['max_stance_slip_m'] * 1000:.1f} | "
        f"{'–' if margin is None else f'{margin * 1000:.1f}'} | {summary['fell']}"
    )


def sizes(first_seed: int, seeds: int) -> None:
    """Robots of other sizes than LAURON's, flat and rough (the --sizes table)."""
    with tempfile.TemporaryDirectory() as directory:
        robots: dict[str, Path | None] = {
            "LAURON": None,
            "LAURON x0.8": write_scaled_urdf(
                ROOT / "robots" / "lauron" / "lauron.urdf", 0.8, Path(directory)
            ),
            "Arachne": ROOT / "robots" / "arachne" / "arachne.toml",
        }
        print("| robot | run | distance m | tripod | max slip mm | min margin mm | fell |")
        print("|---|---|---|---|---|---|---|")
        for name, path in robots.items():
            robot = default_robot() if path is None else load_robot(path)
            label = f"{name} (gait scale {robot.gait_scale:g}, stance {robot.stance_height:.2f} m)"
            print(f"| {label} | flat 20 s | {_walking(run(path, seconds=20.0))} |")
            for seed in range(first_seed, first_seed + seeds):
                summary = run(path, seconds=30.0, terrain="rough", seed=seed)
                print(f"| {label} | rough 30 s seed {seed} | {_walking(summary)} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--acceptance", action="store_true")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--only", choices=("lauron", "arachne"), default=None)
    parser.add_argument("--sizes", action="store_true")
    parser.add_argument("--first-seed", type=int, default=1)
    args = parser.parse_args()
    if args.sizes:
        sizes(args.first_seed, args.seeds)
        return
    if not args.acceptance:
        timing(args.seconds, args.repeats)
        return
    if args.only != "arachne":
        lauron_side_by_side(args.seeds)
    if args.only != "lauron":
        arachne(args.seeds)


if __name__ == "__main__":
    main()
