"""The one run pipeline: a compiled Schedule plus run options in, a measured run out."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.runs.compile import compile_graph
from behgraph.runs.session import RunOptions, run_session

ROOT = Path(__file__).resolve().parent.parent
GRAPHS = ROOT / "graphs"
LOADED_0 = "lower.body.standing.legs.contact[0].loaded"  # leg 0 carries load


def test_posture_error_is_measured_against_the_runs_own_robot(tmp_path: Path) -> None:
    """A robot standing in its own reference stance has no posture error, whatever the robot."""
    robot = tmp_path / "low.toml"
    robot.write_text("[stance]\nheight = 0.17\nwidth = 0.22\n")
    schedule = compile_graph(GRAPHS / "balance_only.beh")
    result = run_session(schedule, RunOptions(seconds=0.05, robot=robot))
    start = result.summary["posture_error_start"]
    assert start["translation_m"] < 0.002 and start["rotation_rad"] < 0.002
    assert result.sim.robot.stance.height == 0.17  # the plant is the file's robot


def test_a_run_never_edits_its_schedule() -> None:
    schedule = compile_graph(GRAPHS / "balance_only.beh")
    before = schedule.to_json()
    run_session(schedule, RunOptions(seconds=0.05, actuators="uneven", actuator_seed=2))
    assert schedule.to_json() == before


def test_actuator_presets_come_from_the_robot_presets() -> None:
    from behgraph.robot.config import preset

    schedule = compile_graph(GRAPHS / "balance_only.beh")
    result = run_session(schedule, RunOptions(seconds=0.02, actuators="uneven", actuator_seed=3))
    actuators = result.sim.robot.actuators
    assert actuators == preset("uneven").actuators.model_copy(update={"seed": 3})
    with pytest.raises(ValueError, match="unknown actuator preset 'wobbly'"):
        run_session(schedule, RunOptions(seconds=0.02, actuators="wobbly"))


def test_probes_are_sampled_every_cycle_and_a_stop_port_ends_the_run() -> None:
    schedule = compile_graph(GRAPHS / "lauron.beh")
    options = RunOptions(seconds=2.0, probes=(LOADED_0,), stop_port=LOADED_0, stop_delay=0.1)
    result = run_session(schedule, options)
    loaded = result.probes[LOADED_0]
    assert len(loaded) == result.trace.count
    first = int(np.argmax(loaded > 0))
    assert loaded[first] == 1.0
    assert result.trace.count == first + 1 + round(0.1 * schedule.base_rate_hz)


def test_beh_run_compiles_its_graph_once(monkeypatch: pytest.MonkeyPatch) -> None:
    import behgraph.compiler.pipeline as pipeline

    calls: list[str] = []
    original = pipeline.compile_file

    def counted(path: str, **kwargs: object) -> object:
        calls.append(path)
        return original(path, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(pipeline, "compile_file", counted)
    result = CliRunner().invoke(
        main, ["run", str(GRAPHS / "balance_only.beh"), "--seconds", "0.02"]
    )
    assert result.exit_code == 0, result.output
    assert calls == [str(GRAPHS / "balance_only.beh")]


def test_nothing_after_the_compiler_names_an_implementation() -> None:
    """Run options and experiments say what they change as overrides of the graph's own names."""
    pattern = re.compile(
        r"""["'](walking|sim|centralised|experiments|builtin)\.(?!beh\b)[a-z_]+["']"""
    )
    offending = []
    for package in ("runs", "experiments", "cli"):
        for path in sorted((ROOT / "src" / "behgraph" / package).rglob("*.py")):
            for number, line in enumerate(path.read_text().splitlines(), 1):
                if pattern.search(line) and "impl " not in line:
                    offending.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not offending, "\n".join(offending)


def test_the_sampled_feet_are_the_simulations_feet_of_each_cycle() -> None:
    """The sampler stores joint angles and trunk poses per cycle and computes the feet in one
    batch at the end: they must be the feet the simulation had at each of those cycles."""
    from behgraph.runs import metrics
    from behgraph.runs.session import GroundTruthSampler, make_plant

    plant = make_plant(RunOptions(terrain="rough", seed=4))
    sim = plant.sim
    trace = metrics.Trace(30, 0.01)
    sampler = GroundTruthSampler(sim, trace, 30, None, snapshots=False)
    expected = []
    for cycle in range(30):
        sim.set_joint_targets(sim.servos.targets.reshape(6, 3) + 0.004 * (cycle % 7))
        sim.advance(0.01)
        sampler(None)  # type: ignore[arg-type]  # the executor is not used
        expected.append(sim.ground_truth().foot_positions)
    assert not trace.feet.any()  # nothing until the batch
    sampler.finish()
    assert trace.feet == pytest.approx(np.array(expected), abs=1e-12)
    radius = sim.robot.leg.foot_radius
    rest = [sim.terrain.foot_rest_height(x, y, radius, sim.seed) for x, y, _ in trace.feet[0]]
    assert trace.clearance[0] == pytest.approx(trace.feet[0, :, 2] - np.array(rest), abs=1e-12)


def test_the_graph_s_plant_names_the_robot_it_simulates(tmp_path: Path) -> None:
    """`plant = Lauron(robot = "...")` in a .beh file builds that robot, without --robot; a
    `--robot` given to the run wins over it."""
    import shutil

    from behgraph.runs.session import make_plant, plant_robot

    shutil.copy(GRAPHS / "plant.beh", tmp_path / "plant.beh")
    low = tmp_path / "robots" / "low.toml"
    low.parent.mkdir()
    low.write_text("[stance]\nheight = 0.17\nwidth = 0.22\n")
    hello = (ROOT / "examples" / "hello.beh").read_text()
    graph = tmp_path / "graph.beh"
    graph.write_text(
        hello.replace('"../graphs/plant.beh"', '"plant.beh"').replace(
            "plant = Lauron();", 'plant = Lauron(robot = "robots/low.toml");'
        )
    )
    schedule = compile_graph(graph)
    assert plant_robot(schedule) == low.resolve()
    assert make_plant(RunOptions(), schedule).sim.robot.stance.height == 0.17
    high = tmp_path / "high.toml"
    high.write_text("[stance]\nheight = 0.19\nwidth = 0.22\n")
    assert make_plant(RunOptions(robot=high), schedule).sim.robot.stance.height == 0.19


def test_robot_sugar_reaches_the_plant_through_the_graph() -> None:
    """`-D ROBOT=FILE` alone (no RunOptions.robot) is the robot the shipped graphs simulate."""
    from behgraph.compiler.overrides import Overrides
    from behgraph.runs.session import plant_robot

    arachne = ROOT / "robots" / "arachne" / "arachne.toml"
    schedule = compile_graph(GRAPHS / "lauron.beh", Overrides.of(defines={"ROBOT": str(arachne)}))
    assert plant_robot(schedule) == arachne
    assert plant_robot(compile_graph(GRAPHS / "lauron.beh")) is None


@pytest.mark.parametrize("seconds", [0.0, -1.0, math.nan, math.inf, 3600.5])
def test_a_run_length_beh_run_would_refuse_is_refused_from_python_too(seconds: float) -> None:
    # `beh run --seconds` takes (0, 3600]; RunOptions (behgraph.run, sweeps) holds the same rule
    with pytest.raises(ValueError, match="seconds"):
        RunOptions(seconds=seconds)


def test_the_sampled_trunk_is_the_simulations_trunk_of_each_cycle() -> None:
    """The sampler keeps the trunk's matrix, the COM, time and trunk contact per cycle and fills
    the trace in the batch: the same positions and COM as the ground truth of each cycle, the
    tilt to rounding; a progress report finishes the samples taken so far first."""
    from behgraph.runs import metrics
    from behgraph.runs.session import GroundTruthSampler, make_plant

    plant = make_plant(RunOptions(terrain="rough", seed=4))
    sim = plant.sim
    trace = metrics.Trace(20, 0.01)
    reports: list[tuple[float, dict[str, float]]] = []
    sampler = GroundTruthSampler(
        sim, trace, 20, lambda done, _total, figures: reports.append((done, figures)), False
    )
    truths = []
    for cycle in range(20):
        sim.set_joint_targets(sim.servos.targets.reshape(6, 3) + 0.004 * (cycle % 5))
        sim.advance(0.01)
        sim.sensors.read()  # the cycle's contact update, as the plant's sense pass does
        sampler(None)  # type: ignore[arg-type]  # the executor is not used
        truths.append(sim.ground_truth())
    assert trace.count == 20  # report_every is 1 here: each report finished its cycle
    assert [done for done, _ in reports] == pytest.approx([0.01 * (k + 1) for k in range(20)])
    sampler.finish()
    assert np.array_equal(trace.trunk, np.array([t.trunk_position for t in truths]))
    assert np.array_equal(trace.com, np.array([t.com for t in truths]))
    assert np.array_equal(trace.time, np.array([t.time for t in truths]))
    assert trace.tilt == pytest.approx(np.array([t.trunk_rpy for t in truths]), abs=1e-12)
    assert trace.trunk_contact.tolist() == [t.trunk_contact for t in truths]


def test_without_progress_the_trace_fills_only_in_the_batch() -> None:
    from behgraph.runs import metrics
    from behgraph.runs.session import GroundTruthSampler, make_plant

    sim = make_plant(RunOptions()).sim
    trace = metrics.Trace(5, 0.01)
    sampler = GroundTruthSampler(sim, trace, 5, None, snapshots=False)
    for _ in range(5):
        sim.advance(0.01)
        sampler(None)  # type: ignore[arg-type]
    assert trace.count == 0
    sampler.finish()
    assert trace.count == 5 and trace.time[-1] == pytest.approx(sim.time)
    sampler.finish()  # nothing new: a second batch adds nothing
    assert trace.count == 5
