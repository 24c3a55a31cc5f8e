"""One walking run: compile a graph, bind it to the simulated LAURON, run it, measure it.

    from behgraph.runs.session import RunOptions, run_session
    result = run_session(RunOptions(graph=Path("graphs/lauron.beh"), seconds=20))
    result.summary["distance_m"]

This is what `beh run` executes (the CLI adds the progress bar and writes the files). The
options that change the graph are applied to the compiled Schedule, never to the source:

- `rate_hz` replaces the schedule's base rate (the physics keeps its 1 ms step);
- `turn_centre` sets `turning`, `turn_x`, `turn_y` of every `walking.drive` instance;
- `coordinated` (if given) sets `coordinated` of every balance instance;
- `robot` (a TOML file) sets `robot` of every behaviour that has that parameter, so that the
  controller's kinematics come from the same configuration as the simulated robot.

Metrics come from the simulator's ground truth, sampled once per cycle, never from the
controller's sensors (behgraph.runs.metrics defines every figure).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.compiler.schedule import Schedule
from behgraph.robot.description import default_robot, load_robot
from behgraph.runs import metrics
from behgraph.runtime.executor import Executor
from behgraph.runtime.runner import run
from behgraph.walking.rigid import body_correction, offset_targets
from behgraph.walking.robot_model import kinematics

DRIVE_IMPL = "walking.drive"
BALANCE_IMPLS = ("walking.balance_fit", "walking.balance_legs")
TERRAINS = ("flat", "rough", "ramp", "obstacle")
SNAPSHOT_EVERY = 10  # cycles between the ground-truth snapshots kept for the animation

# Progress callback: (simulated seconds done, simulated seconds in total).
Progress = Callable[[float, float], None]


@dataclass(frozen=True)
class RunOptions:
    graph: Path
    terrain: str = "flat"
    seed: int = 0
    seconds: float = 20.0
    turn_centre: tuple[float, float] | None = None
    rate_hz: float | None = None
    record: Path | None = None  # write the port log here
    coordinated: bool | None = None
    initial_offset: tuple[float, ...] | None = None  # body pose (x, y, z, roll, pitch, yaw)
    initial_feet: tuple[tuple[float, float, float], ...] | None = None  # trunk frame; z: ground
    snapshots: bool = True  # keep ground-truth snapshots for the animation
    robot: Path | None = None  # robot TOML overrides
    terrain_params: dict[str, float] = field(default_factory=dict)


@dataclass
class RunResult:
    summary: dict[str, Any]
    trace: metrics.Trace
    schedule: Schedule
    sim: Any  # behgraph.sim.world.Simulation (the world at the end of the run)
    snapshots: list[Any] = field(default_factory=list)  # GroundTruth every SNAPSHOT_EVERY cycles


class GraphError(Exception):
    """The graph did not compile; `report` holds the rendered diagnostics."""

    def __init__(self, report: str, count: int) -> None:
        super().__init__(report)
        self.report = report
        self.count = count


def compile_schedule(graph: Path) -> Schedule:
    """Compile a .beh graph, or raise GraphError with every diagnostic rendered."""
    from behgraph.catalogs import implementation_names
    from behgraph.compiler import compile_file
    from behgraph.compiler.render import render_plain

    result = compile_file(str(graph), known_impls=implementation_names())
    if not result.ok or result.schedule is None:
        report = "".join(render_plain(d, result.sources) for d in result.diagnostics)
        raise GraphError(report, max(1, len(result.errors)))
    return result.schedule


def apply_options(schedule: Schedule, options: RunOptions) -> Schedule:
    """A copy of the schedule with the run's overrides applied (see the module docstring)."""
    schedule = schedule.model_copy(deep=True)
    if options.rate_hz is not None:
        schedule.base_rate_hz = float(options.rate_hz)
    for instance in schedule.instances:
        if instance.impl == DRIVE_IMPL and options.turn_centre is not None:
            instance.params["turning"] = True
            instance.params["turn_x"] = float(options.turn_centre[0])
            instance.params["turn_y"] = float(options.turn_centre[1])
        if instance.impl in BALANCE_IMPLS and options.coordinated is not None:
            instance.params["coordinated"] = options.coordinated
        if options.robot is not None and "robot" in instance.params:
            instance.params["robot"] = str(options.robot)
    return schedule


def initial_feet(offset: tuple[float, ...] | None, robot: str = "") -> np.ndarray | None:
    """Trunk-frame feet that put the body at `offset` from its centred pose (None: reference)."""
    if offset is None:
        return None
    pose = np.zeros(6)
    pose[: len(offset)] = offset
    return offset_targets(kinematics(robot).reference_feet(), pose)


def make_plant(options: RunOptions) -> Any:
    from behgraph.sim.plant import LauronPlant
    from behgraph.sim.terrain import make_terrain
    from behgraph.sim.world import Simulation

    robot = load_robot(options.robot) if options.robot else default_robot()
    terrain = make_terrain(options.terrain, **options.terrain_params)
    feet = initial_feet(options.initial_offset, str(options.robot or ""))
    if options.initial_feet is not None:
        feet = np.array(options.initial_feet, dtype=float)
    sim = Simulation.create(terrain=terrain, robot=robot, seed=options.seed, initial_feet=feet)
    return LauronPlant(sim)


class GroundTruthSampler:
    """The runner's per-cycle hook: one ground-truth sample into the trace, and progress.

    The sample is read straight from the simulation (trunk transform, joint positions through
    the same kinematics the model is built from, centre of mass, and the trunk contact flag of
    this cycle's contact update), which costs a fraction of a full `Simulation.ground_truth()`;
    full snapshots are kept every SNAPSHOT_EVERY cycles for the animation when asked for.
    """

    def __init__(
        self,
        sim: Any,
        trace: metrics.Trace,
        cycles: int,
        progress: Progress | None,
        snapshots: bool = True,
    ) -> None:
        self.sim = sim
        self.trace = trace
        self.cycles = cycles
        self.progress = progress
        self.keep_snapshots = snapshots
        self.radius = sim.robot.leg.foot_radius
        self.report_every = max(1, cycles // 200)
        self.snapshots: list[Any] = []
        self._rest = sim.terrain.foot_rest_height
        self._clearance = np.zeros(metrics.LEGS)
        self._rest_cache: list[tuple[float, float, float]] = [(math.inf, math.inf, 0.0)] * 6

    def _rest_height(self, leg: int, x: float, y: float) -> float:
        """The terrain's rest height under a foot, recomputed only when it moved 0.5 mm."""
        cached_x, cached_y, height = self._rest_cache[leg]
        if abs(x - cached_x) < 5e-4 and abs(y - cached_y) < 5e-4:
            return height
        height = self._rest(x, y, self.radius, self.sim.seed)
        self._rest_cache[leg] = (x, y, height)
        return height

    def __call__(self, executor: Executor) -> bool:
        sim = self.sim
        if self.keep_snapshots and self.trace.count % SNAPSHOT_EVERY == 0:
            self.snapshots.append(sim.ground_truth())
        model = sim.model
        transform = model.trunk.getWorldTransform()
        rotation, position = transform.rotation(), transform.translation()
        joints = model.skeleton.getPositions()[model.leg_dofs].reshape(metrics.LEGS, 3)
        local = sim.kinematics.foot_positions(joints)
        feet = local @ rotation.T + position
        for leg in range(metrics.LEGS):
            x, y, z = feet[leg]
            self._clearance[leg] = z - self._rest_height(leg, x, y)
        roll = math.atan2(rotation[2, 1], rotation[2, 2])
        pitch = -math.asin(max(-1.0, min(1.0, rotation[2, 0])))
        yaw = math.atan2(rotation[1, 0], rotation[0, 0])
        self.trace.add(
            sim.time,
            position,
            np.array((roll, pitch, yaw)),
            feet,
            self._clearance,
            model.skeleton.getCOM(),
            bool(sim.sensors.contacts.trunk_touch),
            local,
        )
        done = self.trace.count
        if self.progress is not None and (done % self.report_every == 0 or done == self.cycles):
            self.progress(done * self.trace.dt, self.cycles * self.trace.dt)
        return not math.isfinite(position[2])  # a broken state ends the run (a fall)


def run_session(options: RunOptions, progress: Progress | None = None) -> RunResult:
    """Compile, bind, run and measure (raises GraphError for a graph that does not compile)."""
    schedule = apply_options(compile_schedule(options.graph), options)
    plant = make_plant(options)
    executor = Executor(schedule, plant)
    dt = executor.clock.dt
    cycles = max(1, round(options.seconds / dt))
    trace = metrics.Trace(cycles, dt)
    sampler = GroundTruthSampler(plant.sim, trace, cycles, progress, options.snapshots)
    recorder = None
    if options.record is not None:
        from behgraph.runtime.recorder import Recorder

        recorder = Recorder(
            options.record, executor, meta=run_record(options, schedule.base_rate_hz)
        )
    started = time.perf_counter()
    run(executor, plant, cycles, on_cycle=sampler, recorder=recorder)
    wall = time.perf_counter() - started
    if recorder is not None:
        recorder.close()
    references = kinematics(str(options.robot or "")).reference_feet()
    summary = summarise_run(trace.view(), options, wall, references)
    summary.update(run_record(options, schedule.base_rate_hz))
    return RunResult(
        summary=summary,
        trace=trace.view(),
        schedule=schedule,
        sim=plant.sim,
        snapshots=sampler.snapshots,
    )


def posture_error(feet_local: np.ndarray, references: np.ndarray) -> dict[str, float]:
    """How far the body is from centred over its feet: translation (m) and rotation (rad)."""
    correction = body_correction(feet_local, references, np.ones(len(references)))
    return {
        "translation_m": float(np.linalg.norm(correction[:3])),
        "rotation_rad": float(np.linalg.norm(correction[3:])),
    }


def summarise_run(
    trace: metrics.Trace, options: RunOptions, wall: float, references: np.ndarray
) -> dict[str, Any]:
    summary = metrics.summarise(trace, turning=options.turn_centre is not None)
    summary.update(
        {
            "wall_seconds": wall,
            "real_time_factor": summary["sim_seconds"] / wall if wall > 0 else None,
            "posture_error_start": posture_error(trace.feet_local[0], references),
            "posture_error_end": posture_error(trace.feet_local[-1], references),
        }
    )
    return summary


def run_record(options: RunOptions, rate_hz: float) -> dict[str, Any]:
    """The options of a run beside its figures and in its recording, so it can be repeated."""
    return {
        "graph": str(options.graph),
        "terrain": options.terrain,
        "terrain_params": dict(options.terrain_params),
        "seed": options.seed,
        "seconds": options.seconds,
        "rate_hz": rate_hz,  # the rate the graph ran at (its own, or --rate)
        "turn_centre": list(options.turn_centre) if options.turn_centre else None,
        "robot": None if options.robot is None else str(options.robot),
        "uncoordinated": options.coordinated is False,
        "initial_offset": None if options.initial_offset is None else list(options.initial_offset),
    }
