"""`beh experiment rotation --robot-preset realistic`: the sweep keeps its own (uneven)
actuators and runs with the preset's sensor noise, as every other experiment does."""

from __future__ import annotations

import dataclasses

import numpy as np

from behgraph.experiments.base import Options
from behgraph.experiments.runs import Job, run_job
from behgraph.experiments.session import experiment_jobs
from behgraph.robot.config import PRESETS
from behgraph.runs.session import robot_description

JOINTS = "plant.joint_angles[0]"
ENCODER_STEP = PRESETS["realistic"]["sensors"]["joint_angle_resolution"]


def _rotation_jobs(preset: str | None) -> list[Job]:
    return experiment_jobs("rotation", Options(seeds=1, robot_preset=preset))


def test_the_rotation_jobs_keep_their_actuators_and_take_the_presets_sensors() -> None:
    for job in _rotation_jobs("realistic"):
        config = robot_description(job.options).config
        assert job.options.actuators == "uneven"
        assert config.actuators.gain_spread == PRESETS["uneven"]["actuators"]["gain_spread"]
        realistic = PRESETS["realistic"]["sensors"]
        assert config.sensors.inclination_noise == realistic["inclination_noise"]
        assert config.sensors.foot_force_noise > 0.0
    for job in _rotation_jobs(None):
        assert robot_description(job.options).config.sensors.foot_force_noise == 0.0


def _joint_readings(preset: str | None) -> np.ndarray:
    job = _rotation_jobs(preset)[0]  # coordinated, seed 0
    short = dataclasses.replace(job.options, seconds=0.2, probes=(JOINTS,), stop_port=None)
    outcome = run_job(dataclasses.replace(job, options=short))
    return np.asarray(outcome.probes[JOINTS], dtype=float)


def test_the_rotation_sweep_on_the_realistic_preset_reads_noisy_quantised_encoders() -> None:
    noisy, clean = _joint_readings("realistic"), _joint_readings(None)
    steps = noisy / ENCODER_STEP
    assert np.allclose(steps, np.round(steps), atol=1e-6)  # the 12-bit encoder's steps
    assert not np.allclose(clean / ENCODER_STEP, np.round(clean / ENCODER_STEP), atol=1e-6)
    assert np.abs(noisy - clean).max() > 0.5 * ENCODER_STEP  # noise, not only rounding
