"""One run: a compiled Schedule plus run options in, a measured run out. The one run pipeline.

    from behgraph.runs.compile import compile_graph
    from behgraph.runs.session import RunOptions, graph_overrides_of, run_session
    options = RunOptions(seconds=20, terrain="rough", seed=3)
    schedule = compile_graph("graphs/lauron.beh", graph_overrides_of(options))
    result = run_session(schedule, options)
    result.summary["distance_m"], result.trace.feet, result.probes

`beh run`, every experiment, the benchmarks and the Python API (`behgraph.run`) call
`run_session`; it builds the plant (terrain, seed, robot, actuator preset, initial pose or feet),
binds the executor, samples the ground truth every cycle, samples probes, stops on a stop port,
optionally records, and summarises. It never edits the Schedule: whatever changes the graph is
compiled in (`graph_overrides_of(options)`: the options' `overrides` plus the sugar of
behgraph.runs.sugar). The compiled graph is taken as given; the options' sugar fields are used
here only for the record (and `turning` for the summary's turn radius).

Metrics come from the simulator's ground truth, sampled once per cycle, never from the
controller's sensors (behgraph.runs.metrics defines every figure). The posture error is
measured against the reference stance of the robot the run simulates.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.compiler.file_access import graph_root, rooted_path
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.schedule import Schedule
from behgraph.robot.config import PRESETS
from behgraph.robot.description import RobotDescription, default_robot, load_robot
from behgraph.runs import MAX_SECONDS, metrics
from behgraph.runs.sugar import graph_overrides, turning
from behgraph.runtime.executor import Executor
from behgraph.runtime.runner import CycleRecorder, run
from behgraph.sim.time_step import PHYSICS_TIME_STEP
from behgraph.walking.rigid import body_correction, offset_targets

TERRAINS = ("flat", "rough", "ramp", "obstacle")
SNAPSHOT_EVERY = 10  # cycles between the ground-truth snapshots kept for the animation
WALL_CLOCK_KEYS = ("wall_seconds", "real_time_factor")

# Progress callback: (simulated seconds done, simulated seconds in total, the run's figures so
# far: `distance_m` along the initial heading, `falls` 0 or 1).
Progress = Callable[[float, float, dict[str, float]], None]


MAX_PHYSICS_TIME_STEP = 0.01  # s: one controller cycle


@dataclass(frozen=True)
class RunOptions:
    """Everything a run depends on besides its graph, in plain (picklable, hashable) values."""

    terrain: str = "flat"
    terrain_params: tuple[tuple[str, float], ...] = ()
    seed: int = 0  # the terrain's seed
    seconds: float = 20.0  # simulated; a limit when a stop port is given
    robot: Path | None = None  # robot description (TOML) the plant is built from
    actuators: str | None = None  # a robot preset (behgraph.robot.config.PRESETS) over it
    sensors: str | None = None  # a robot preset whose sensor settings alone go over that
    actuator_seed: int | None = None  # seed of the per-joint actuator spread
    initial_offset: tuple[float, ...] | None = None  # body pose (x, y, z, roll, pitch, yaw)
    initial_feet: tuple[tuple[float, float, float], ...] | None = None  # trunk frame; z: ground
    physics_time_step: float = PHYSICS_TIME_STEP  # s (behgraph.sim.time_step)
    # Sugar (behgraph.runs.sugar): compiled into the graph by the caller, recorded here.
    turn_centre: tuple[float, float] | None = None
    coordinated: bool | None = None
    heading_deg: float | None = None
    waypoint: tuple[float, float] | None = None
    # -D / --set / --rate, compiled into the graph by the caller, recorded here.
    overrides: Overrides = field(default_factory=Overrides, hash=False)
    probes: tuple[str, ...] = ()  # port paths sampled every cycle, e.g. "lower.walk.step[0].phase"
    stop_port: str | None = None  # stop `stop_delay` s after this bool port first holds true
    stop_delay: float = 0.0
    snapshots: bool = False  # keep ground-truth snapshots (for the animation)
    record: Path | None = None  # write the port log here

    def __post_init__(self) -> None:
        if not 0.0 < self.seconds <= MAX_SECONDS:  # False for NaN too
            raise ValueError(
                f"seconds = {self.seconds}: a run lasts more than 0 and at most "
                f"{MAX_SECONDS:g} simulated seconds"
            )
        if not 0.0 < self.physics_time_step <= MAX_PHYSICS_TIME_STEP:
            raise ValueError(
                f"physics_time_step = {self.physics_time_step}: a physics step is more than 0 "
                f"and at most {MAX_PHYSICS_TIME_STEP:g} s"
            )


@dataclass
class RunResult:
    summary: dict[str, Any]
    trace: metrics.Trace
    schedule: Schedule
    sim: Any  # behgraph.sim.world.Simulation (the world at the end of the run)
    snapshots: list[Any] = field(default_factory=list)  # GroundTruth every SNAPSHOT_EVERY cycles
    probes: dict[str, np.ndarray] = field(default_factory=dict)  # one value per cycle


def graph_overrides_of(options: RunOptions) -> Overrides:
    """What the graph of this run must be compiled with: the overrides and the sugar."""
    return graph_overrides(
        options.overrides,
        turn_centre=options.turn_centre,
        coordinated=options.coordinated,
        robot=options.robot,
        heading_deg=options.heading_deg,
        waypoint=options.waypoint,
    )


def plant_robot(schedule: Schedule) -> Path | None:
    """The robot file the graph's plant names (`plant = Lauron(robot = "...")`), or None.

    The compiler checked it as a `path` parameter and recorded it relative to the graph's root
    (or absolute), so it is found from any current directory."""
    for inst in schedule.instances:
        if inst.is_plant and "robot" in inst.paths:
            return Path(rooted_path(graph_root(schedule.source), str(inst.params["robot"])))
    return None


def robot_file(options: RunOptions, schedule: Schedule | None = None) -> Path | None:
    """The description the run simulates: `--robot` (options.robot) if given, else the one the
    graph's plant names, else None (the built-in LAURON III)."""
    if options.robot:
        return Path(options.robot)
    return plant_robot(schedule) if schedule is not None else None


def known_preset(name: str, role: str) -> str:
    """`name` if it is a robot preset, else ValueError naming the known ones."""
    if name not in PRESETS:
        raise ValueError(f"unknown {role} preset {name!r}; choose {', '.join(PRESETS)}")
    return name


def robot_description(options: RunOptions, schedule: Schedule | None = None) -> RobotDescription:
    """The simulated robot: the description file (or the default), presets, actuator seed."""
    path = robot_file(options, schedule)
    robot = load_robot(path) if path else default_robot()
    config = robot.config
    if options.actuators is not None:
        config = config.with_overrides(PRESETS[known_preset(options.actuators, "actuator")])
    if options.sensors is not None:
        sensors = PRESETS[known_preset(options.sensors, "sensor")].get("sensors", {})
        config = config.with_overrides({"sensors": sensors})
    if options.actuator_seed is not None:
        config = config.with_overrides({"actuators": {"seed": options.actuator_seed}})
    return dataclasses.replace(robot, config=config) if config is not robot.config else robot


def initial_feet(options: RunOptions, robot: RobotDescription) -> np.ndarray | None:
    """Trunk-frame feet to start from (None: the robot's reference stance)."""
    if options.initial_feet is not None:
        return np.array(options.initial_feet, dtype=float)
    if options.initial_offset is None:
        return None
    pose = np.zeros(6)
    pose[: len(options.initial_offset)] = options.initial_offset
    return offset_targets(robot.reference_feet, pose)


def make_plant(options: RunOptions, schedule: Schedule | None = None) -> Any:
    """The simulated robot for these options and the graph's plant (behgraph.sim.plant)."""
    from behgraph.sim.plant import LauronPlant
    from behgraph.sim.terrain import make_terrain
    from behgraph.sim.world import Simulation

    robot = robot_description(options, schedule)
    terrain = make_terrain(options.terrain, **dict(options.terrain_params))
    feet = initial_feet(options, robot)
    sim = Simulation.create(
        terrain=terrain,
        robot=robot,
        seed=options.seed,
        initial_feet=feet,
        time_step=options.physics_time_step,
    )
    return LauronPlant(sim)


class GroundTruthSampler:
    """The runner's per-cycle hook: one ground-truth sample, and progress.

    Each cycle stores only what the figures need, straight from the simulation (the skeleton's
    positions, the centre of mass, the time and the trunk contact flag of this cycle's contact
    update) into preallocated buffers; the trace is filled from them in one batch by `finish()`
    (call it before reading the trace): the trunk's world transform (from the positions,
    `Simulation.trunk_poses`, bit for bit the one DART reports), its roll, pitch and yaw, and
    the feet — through the same kinematics the model is built from — with their clearance above
    the terrain. Progress reports finish the samples taken so far first. Full snapshots are
    kept every SNAPSHOT_EVERY cycles for the animation when asked for.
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
        self._rest_cache: list[tuple[float, float, float]] = [(math.inf, math.inf, 0.0)] * 6
        model = sim.model
        self._skeleton, self._leg_dofs, self._trunk_dofs = (
            model.skeleton,
            model.leg_dofs,
            sim.trunk_dofs,
        )
        self._contacts = sim.sensors.contacts
        capacity = trace.capacity - trace.count
        self._positions = np.zeros((capacity, model.skeleton.getNumDofs()))
        self._com = np.zeros((capacity, 3))
        self._times: list[float] = []
        self._trunk_touch: list[bool] = []
        self._first = trace.count  # the trace's sample of this sampler's first cycle
        self._finished = 0  # samples already in the trace

    def __call__(self, executor: Executor) -> bool:
        sim = self.sim
        k = len(self._times)
        if self.keep_snapshots and (self._first + k) % SNAPSHOT_EVERY == 0:
            self.snapshots.append(sim.ground_truth())
        positions = self._skeleton.getPositions()
        self._positions[k] = positions  # raises IndexError when full, as the trace would
        self._com[k] = self._skeleton.getCOM()
        self._times.append(sim.time)
        self._trunk_touch.append(bool(self._contacts.trunk_touch))
        done = self._first + k + 1
        if self.progress is not None and (done % self.report_every == 0 or done == self.cycles):
            self.finish()
            self.progress(done * self.trace.dt, self.cycles * self.trace.dt, self.figures())
        # a broken state ends the run (a fall): the trunk's pose is no longer finite
        return not all(map(math.isfinite, positions[self._trunk_dofs].tolist()))

    def finish(self) -> None:
        """Put every sample taken so far into the trace: trunk (position, roll, pitch, yaw,
        centre of mass, contact) and feet (trunk and world frame, clearance above the
        terrain)."""
        start, end = self._finished, len(self._times)
        if end == start:
            return
        trace, first = self.trace, self.trace.count
        positions = self._positions[start:end]
        poses = self.sim.trunk_poses(positions)
        tilt = []
        for (r00, _, _), (r10, _, _), (r20, r21, r22) in poses[:, :3, :3].tolist():
            pitch = -math.asin(max(-1.0, min(1.0, r20)))
            tilt.append((math.atan2(r21, r22), pitch, math.atan2(r10, r00)))
        trace.add_trunks(
            np.array(self._times[start:end]),
            poses[:, :3, 3],
            np.array(tilt),
            self._com[start:end],
            np.array(self._trunk_touch[start:end], dtype=bool),
        )
        joints = positions[:, self._leg_dofs].reshape(end - start, metrics.LEGS, 3)
        local = self.sim.kinematics.foot_positions_many(joints)
        rotations = np.ascontiguousarray(poses[:, :3, :3])
        feet = local @ rotations.transpose(0, 2, 1) + trace.trunk[first : trace.count, None, :]
        trace.set_feet(first, feet, self._clearance(feet), local)
        self._finished = end

    def _clearance(self, feet: np.ndarray) -> np.ndarray:
        """(n, 6) height of each foot of (n, 6, 3) world feet above the terrain's rest height
        under it, recomputed only when the foot moved 0.5 mm (a costly query on rough ground);
        leg by leg, the cache in locals."""
        rest, radius, seed = self._rest, self.radius, self.sim.seed
        columns = []
        for leg in range(feet.shape[1]):
            cached_x, cached_y, height = self._rest_cache[leg]
            column = []
            for x, y, z in feet[:, leg].tolist():
                if not (abs(x - cached_x) < 5e-4 and abs(y - cached_y) < 5e-4):
                    cached_x, cached_y, height = x, y, rest(x, y, radius, seed)
                column.append(z - height)
            self._rest_cache[leg] = (cached_x, cached_y, height)
            columns.append(column)
        return np.array(columns).T

    def figures(self) -> dict[str, float]:
        """The run so far: distance along the initial heading (m), and whether it fell."""
        trace = self.trace.view()
        heading = float(trace.tilt[0, 2])
        moved = trace.trunk[-1, :2] - trace.trunk[0, :2]
        distance = float(moved @ (math.cos(heading), math.sin(heading)))
        return {"distance_m": distance, "falls": float(metrics.fell(trace))}


class Probes:
    """Ports sampled every cycle (no message -> NaN)."""

    def __init__(self, executor: Executor, names: tuple[str, ...]) -> None:
        self.names = names
        self.ports = [executor.port(name) for name in names]
        self.values: list[list[Any]] = [[] for _ in names]

    def sample(self) -> None:
        for column, port in zip(self.values, self.ports, strict=True):
            column.append(port.value)

    def arrays(self) -> dict[str, np.ndarray]:
        out = {}
        for name, column in zip(self.names, self.values, strict=True):
            filled = [np.nan if v is None else v for v in column]
            out[name] = np.asarray(filled, dtype=float)
        return out


class StopWhen:
    """True once the stop port has held true for `delay` seconds (never without a port)."""

    def __init__(self, executor: Executor, port: str | None, delay: float, dt: float) -> None:
        self.port = None if port is None else executor.port(port)
        self.delay_cycles = round(delay / dt)
        self.since: int | None = None

    def __call__(self) -> bool:
        if self.port is None:
            return False
        if self.since is None:
            if self.port.value:
                self.since = 0
            return False
        self.since += 1
        return self.since >= self.delay_cycles


def run_session(
    schedule: Schedule, options: RunOptions, progress: Progress | None = None
) -> RunResult:
    """Bind `schedule` to the simulated robot of `options`, run it, measure it."""
    plant = make_plant(options, schedule)
    executor = Executor(schedule, plant)
    dt = executor.clock.dt
    cycles = max(1, round(options.seconds / dt))
    trace = metrics.Trace(cycles, dt)
    sampler = GroundTruthSampler(plant.sim, trace, cycles, progress, options.snapshots)
    probes = Probes(executor, options.probes)
    stop = StopWhen(executor, options.stop_port, options.stop_delay, dt)

    def on_cycle(ex: Executor) -> bool:
        probes.sample()
        return sampler(ex) or stop()

    record = run_record(schedule, options)
    recorder = _recorder(options.record, executor, record, plant.sim)
    started = time.perf_counter()
    run(executor, plant, cycles, on_cycle=on_cycle, recorder=recorder)
    sampler.finish()
    wall = time.perf_counter() - started
    if recorder is not None:
        recorder.close()
    view = trace.view()
    references = plant.sim.kinematics.reference_feet()  # the run's own robot
    summary = summarise_run(view, wall, references, turning(graph_overrides_of(options)))
    summary.update(record)
    return RunResult(
        summary=summary,
        trace=view,
        schedule=schedule,
        sim=plant.sim,
        snapshots=sampler.snapshots,
        probes=probes.arrays(),
    )


def _recorder(
    path: Path | None, executor: Executor, meta: dict[str, Any], sim: Any
) -> CycleRecorder | None:
    """The recording of the run (behgraph.runtime.recorder): every port, every arbiter's
    winner and the world (behgraph.sim.world_sampler), if asked for."""
    if path is None:
        return None
    from behgraph.runtime.recorder import Recorder
    from behgraph.sim.world_sampler import WorldSampler

    return Recorder(path, executor, meta=meta, sources=[WorldSampler(sim)])


def posture_error(feet_local: np.ndarray, references: np.ndarray) -> dict[str, float]:
    """How far the body is from centred over its feet: translation (m) and rotation (rad)."""
    correction = body_correction(feet_local, references, np.ones(len(references)))
    return {
        "translation_m": float(np.linalg.norm(correction[:3])),
        "rotation_rad": float(np.linalg.norm(correction[3:])),
    }


def summarise_run(
    trace: metrics.Trace, wall: float, references: np.ndarray, turning: bool = False
) -> dict[str, Any]:
    summary = metrics.summarise(trace, turning=turning)
    summary.update(
        {
            "wall_seconds": wall,
            "real_time_factor": trace.count * trace.dt / wall if wall > 0 else None,
            "posture_error_start": posture_error(trace.feet_local[0], references),
            "posture_error_end": posture_error(trace.feet_local[-1], references),
        }
    )
    return summary


def run_record(schedule: Schedule, options: RunOptions) -> dict[str, Any]:
    """The options of a run beside its figures and in its recording, so it can be repeated."""
    overrides = options.overrides
    return {
        "graph": schedule.source,
        "terrain": options.terrain,
        "terrain_params": dict(options.terrain_params),
        "seed": options.seed,
        "seconds": options.seconds,
        "rate_hz": schedule.base_rate_hz,  # the rate the graph ran at (its own, or --rate)
        "turn_centre": list(options.turn_centre) if options.turn_centre else None,
        "robot": None if options.robot is None else str(options.robot),
        "uncoordinated": options.coordinated is False,
        "heading_deg": options.heading_deg,
        "waypoint": None if options.waypoint is None else list(options.waypoint),
        "initial_offset": None if options.initial_offset is None else list(options.initial_offset),
        "defines": dict(overrides.defines),
        "sets": dict(overrides.sets),
    }
