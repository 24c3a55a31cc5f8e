"""One simulated run of an experiment: a picklable `Job` in, a `Outcome` (summary, trace) out.

    job = Job(graph="graphs/lauron.beh", seconds=20, terrain="rough",
              terrain_params=(("height_range", 0.04),), seed=3)
    outcome = run_job(job)
    outcome.summary["distance_m"], outcome.trace.feet, outcome.probes["move.waiting"]

A job names everything a run depends on, in plain values, so that it can be sent to another
process (behgraph.experiments.parallel) and gives the same outcome wherever it runs. It reuses
the walk controller's session (`behgraph.runs.session`): the same compile, schedule overrides,
ground-truth sampler and summary as `beh run`; what it adds is what experiments vary and `beh run`
does not offer: an actuator setting (ACTUATORS), parameter overrides by implementation name,
trunk-frame initial feet, and probes (ports sampled every cycle).

The summary leaves out the wall-clock figures of `beh run`, so that outcomes are identical
between a serial and a parallel run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.robot.config import RobotConfig
from behgraph.runs import metrics

# Actuator settings an experiment can name (ActuatorConfig overrides; see docs/experiments.md).
# "uneven": the setting under which the prototype saw the paper's rotation effect
# (docs/controller.md, "What the prototype taught"):
# weak position servos (gain 10/s), a ±50 % seeded per-joint gain spread, no velocity
# feed-forward.
ACTUATORS: dict[str, dict[str, Any]] = {
    "default": {},
    "uneven": {"gain": 10.0, "gain_spread": 0.5, "velocity_feedforward": False},
    "uneven_dead_band": {
        "gain": 10.0,
        "gain_spread": 0.5,
        "velocity_feedforward": False,
        "dead_band_deg": 0.5,
    },
}

WALL_CLOCK_KEYS = ("wall_seconds", "real_time_factor")

# Progress callback of one job: simulated seconds done so far.
JobProgress = Callable[[float], None]


@dataclass(frozen=True)
class Job:
    """Everything one run depends on, in plain (picklable, hashable) values."""

    graph: str
    seconds: float
    terrain: str = "flat"
    terrain_params: tuple[tuple[str, float], ...] = ()
    seed: int = 0  # the terrain's seed
    actuators: str = "default"  # a name in ACTUATORS
    actuator_seed: int = 0  # seed of the per-joint spread
    coordinated: bool | None = None  # sets `coordinated` of the balance behaviours
    turn_centre: tuple[float, float] | None = None
    initial_feet: tuple[tuple[float, float, float], ...] | None = None  # trunk frame, z ignored
    # (implementation name, parameter, value): set on every instance of that implementation.
    params: tuple[tuple[str, str, Any], ...] = ()
    probes: tuple[str, ...] = ()  # port paths sampled every cycle, e.g. "move.waiting"
    # Stop `stop_delay` s after this (bool) port first holds true; `seconds` is then a limit.
    stop_port: str | None = None
    stop_delay: float = 0.0
    label: str = ""

    def robot(self) -> RobotConfig:
        if self.actuators not in ACTUATORS:
            known = ", ".join(ACTUATORS)
            raise ValueError(f"unknown actuator setting {self.actuators!r}; choose {known}")
        overrides = dict(ACTUATORS[self.actuators], seed=self.actuator_seed)
        return RobotConfig().with_overrides({"actuators": overrides})


@dataclass
class Outcome:
    job: Job
    summary: dict[str, Any]
    trace: metrics.Trace
    probes: dict[str, np.ndarray] = field(default_factory=dict)


class GraphCompileError(ValueError):
    """An experiment's graph did not compile; the message holds every error, rendered."""


_SCHEDULES: dict[str, Any] = {}  # graph path -> compiled Schedule, once per process


def compiled(graph: str) -> Any:
    """The graph's Schedule, compiled on first use (GraphCompileError if it does not compile)."""
    if graph not in _SCHEDULES:
        from behgraph.compiler import compile_file
        from behgraph.compiler.render import render_plain

        result = compile_file(graph)
        if not result.ok:
            report = "\n".join(render_plain(d, result.sources) for d in result.errors)
            raise GraphCompileError(f"{graph}: {len(result.errors)} error(s)\n{report}")
        _SCHEDULES[graph] = result.schedule
    return _SCHEDULES[graph]


def install_schedules(schedules: dict[str, Any]) -> None:
    """Use these compiled schedules (a parallel worker gets its parent's, compiled once)."""
    _SCHEDULES.update(schedules)


def schedule_for(job: Job) -> Any:
    """The job's schedule: the graph compiled once per process, with the job's overrides."""
    from behgraph.runs.session import RunOptions, apply_options

    options = RunOptions(
        graph=Path(job.graph), turn_centre=job.turn_centre, coordinated=job.coordinated
    )
    schedule = apply_options(compiled(job.graph), options)
    known = {instance.impl for instance in schedule.instances}
    for impl, name, value in job.params:
        if impl not in known:
            raise ValueError(f"{job.graph}: no instance of {impl!r} to set {name} on")
        for instance in schedule.instances:
            if instance.impl == impl:
                instance.params[name] = value
    return schedule


def make_simulation(job: Job) -> Any:
    from behgraph.sim.terrain import make_terrain
    from behgraph.sim.world import Simulation

    terrain = make_terrain(job.terrain, **dict(job.terrain_params))
    feet = None if job.initial_feet is None else np.array(job.initial_feet, dtype=float)
    return Simulation.create(terrain=terrain, robot=job.robot(), seed=job.seed, initial_feet=feet)


class _Probe:
    """Samples ports every cycle (None -> NaN for numbers, False for flags)."""

    def __init__(self, executor: Any, names: tuple[str, ...], cycles: int) -> None:
        self.ports = [executor.port(name) for name in names]
        self.names = names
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


class _StopWhen:
    """True once the job's stop port has held true for `stop_delay` seconds."""

    def __init__(self, executor: Any, job: Job, dt: float) -> None:
        self.port = None if job.stop_port is None else executor.port(job.stop_port)
        self.delay_cycles = round(job.stop_delay / dt)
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


def run_job(job: Job, progress: JobProgress | None = None) -> Outcome:
    """Run one job to the end and measure it (deterministic in the job)."""
    from behgraph.runs.session import GroundTruthSampler, RunOptions, summarise_run
    from behgraph.runtime.executor import Executor
    from behgraph.runtime.runner import run
    from behgraph.sim.plant import LauronPlant
    from behgraph.walking.robot_model import kinematics

    schedule = schedule_for(job)
    plant = LauronPlant(make_simulation(job))
    executor = Executor(schedule, plant)
    cycles = max(1, round(job.seconds / executor.clock.dt))
    trace = metrics.Trace(cycles, executor.clock.dt)
    report = None if progress is None else (lambda done, _total: progress(done))
    sampler = GroundTruthSampler(plant.sim, trace, cycles, report)
    probe = _Probe(executor, job.probes, cycles)
    stop = _StopWhen(executor, job, executor.clock.dt)

    def on_cycle(ex: Any) -> bool:
        probe.sample()
        return sampler(ex) or stop()

    run(executor, plant, cycles, on_cycle=on_cycle)
    options = RunOptions(
        graph=Path(job.graph),
        terrain=job.terrain,
        seed=job.seed,
        seconds=job.seconds,
        turn_centre=job.turn_centre,
    )
    view = trace.view()
    summary = summarise_run(view, options, 0.0, kinematics().reference_feet())
    for key in WALL_CLOCK_KEYS:
        summary.pop(key, None)
    summary["actuators"] = job.actuators
    return Outcome(job=job, summary=summary, trace=view, probes=probe.arrays())
