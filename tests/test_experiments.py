"""`beh experiment`: the direction of every result in its --quick form, and the machinery.

Each test runs the quick variant of one experiment (a few simulated runs) and asserts what the
paper's result says should happen — not the exact figures, which the full runs report
(docs/experiments.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.experiments.base import DECENTRALISED, Options
from behgraph.experiments.parallel import run_jobs
from behgraph.experiments.rotation import coordination_pays
from behgraph.experiments.runs import Job
from behgraph.experiments.session import ExperimentResult, run_experiment
from behgraph.runs.session import RunOptions

QUICK = Options(seeds=1, quick=True)


@pytest.fixture(scope="module")
def rotation(tmp_path_factory: pytest.TempPathFactory) -> tuple[ExperimentResult, Path]:
    out = tmp_path_factory.mktemp("rotation")
    return run_experiment("rotation", QUICK, out_dir=out, workers=1), out


def test_rotation_coordination_keeps_slip_small_where_uncoordinated_slips_or_sticks(
    rotation,
) -> None:
    figures = rotation[0].figures
    coordinated = figures["coordinated"]["max_foot_slip_m"]
    uncoordinated = figures["uncoordinated"]
    assert coordinated < 0.01
    # the uncoordinated body slips far more, or gets stuck short of +A (seed 0 at 2 ms)
    stuck = uncoordinated["completed"] < len(uncoordinated["per_seed"])
    assert uncoordinated["max_foot_slip_m"] > 3 * coordinated or stuck
    assert coordination_pays(figures)
    per_seed = figures["coordinated"]["per_seed"]
    assert figures["coordinated"]["completed"] == len(per_seed)  # it really turned to +15°
    low, high = figures["coordinated"]["per_seed"][0]["yaw_range_deg"]
    assert low < -14.0 and high > 14.0


def test_rotation_json_names_the_actuator_setting_and_every_foot(rotation) -> None:
    _, out = rotation
    data = json.loads((out / "rotation.json").read_text())
    assert data["actuators"]["setting"] == "uneven"
    assert data["actuators"]["overrides"]["velocity_feedforward"] is False
    assert set(data["coordinated"]["foot_slip_m"]) == {"L1", "L2", "L3", "R1", "R2", "R3"}
    assert (out / "rotation.png").is_file()


def test_tripod_emerges_within_a_few_cycles_from_random_legs() -> None:
    figures = run_experiment("tripod", Options(seeds=2, quick=True), workers=1).figures
    assert figures["converged"] == 2
    assert figures["cycles_to_tripod"]["median"] <= 5
    assert figures["tripod_fraction"] >= 0.9


def test_rough_terrain_is_crossed_at_four_centimetre_blocks_and_measured_against_flat() -> None:
    heights = run_experiment("terrain", QUICK, workers=1).figures["heights"]
    four, eight, flat = heights["0.04"], heights["0.08"], heights["0"]
    assert four["success_rate"] == 1.0 and four["no_fall_rate"] == 1.0
    assert flat["speed_vs_flat"] == pytest.approx(1.0)
    assert 0.0 < eight["speed_vs_flat"] < four["speed_vs_flat"]  # higher blocks: slower
    # 4 cm blocks at about the flat speed: the climbing shift, held over a block, carries the
    # trunk ahead of its feet (a few cm of the 1.2 m of a quick run); not faster beyond that
    assert four["speed_vs_flat"] < 1.05


def test_turning_centre_on_the_left_turns_left_at_about_its_radius() -> None:
    (turn,) = run_experiment("turn", QUICK, workers=1).figures["turns"]
    assert turn["heading_change_deg"] > 30.0
    assert turn["fitted_radius_m"] == pytest.approx(turn["commanded_radius_m"], rel=0.3)


def test_obstacle_is_crossed_with_the_feet_lifted_over_it() -> None:
    (entry,) = run_experiment("obstacle", QUICK, workers=1).figures["heights"].values()
    assert entry["success"]
    assert entry["max_foot_lift_over_box_m"] > 0.01


def test_climbing_shifts_the_body_forward_and_a_steep_descent_is_walked_down() -> None:
    angles = run_experiment("ramp", QUICK, workers=1).figures["variants"]["shift"]
    up, down = angles["10"], angles["-20"]
    assert up["success"] and not up["fell"]
    assert up["body_shift_vs_flat_m"] > 0.0
    assert down["success"] and not down["fell"]
    assert down["angle_deg"] == -20.0


def test_parallel_outcomes_are_identical_to_serial() -> None:
    jobs = [
        Job(graph=DECENTRALISED, options=RunOptions(seconds=1.0), label="a"),
        Job(
            graph=DECENTRALISED,
            options=RunOptions(seconds=1.0, terrain="rough", seed=4),
            label="b",
        ),
    ]
    seen: list[float] = []
    serial = run_jobs(jobs, workers=1)
    parallel = run_jobs(jobs, workers=2, progress=lambda done, total: seen.append(done / total))
    for one, other in zip(serial, parallel, strict=True):
        assert one.job == other.job
        assert one.summary == other.summary
        assert np.array_equal(one.trace.feet, other.trace.feet)
        assert np.array_equal(one.trace.trunk, other.trace.trunk)
    assert seen and seen[-1] == pytest.approx(1.0)


def test_cli_writes_json_plot_and_table(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        main, ["experiment", "turn", "--quick", "--jobs", "1", "--out", str(tmp_path)]
    )
    assert result.exit_code == 0, result.output
    assert "commanded vs walked radius" in result.output
    data = json.loads((tmp_path / "turn.json").read_text())
    assert data["options"]["quick"] is True
    assert (tmp_path / "turn.png").is_file()


def test_cli_refuses_an_out_dir_it_cannot_create_before_running_anything(tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("", encoding="utf-8")
    out = tmp_path / "a_file" / "results"
    result = CliRunner().invoke(
        main, ["experiment", "turn", "--quick", "--jobs", "1", "--out", str(out)]
    )
    assert result.exit_code == 2, result.output
    assert f"--out {out}: cannot create the directory" in result.output
    assert "simulated" not in result.output  # refused before the first run, not after the last


@pytest.mark.parametrize(
    ("text", "reason"),
    [("{bad", "Expecting property name"), ("{}", "missing 'amplitude_deg'"), ("[1]", "list")],
)
def test_report_names_a_result_file_that_is_not_one(tmp_path: Path, text: str, reason: str) -> None:
    (tmp_path / "rotation.json").write_text(text, encoding="utf-8")
    result = CliRunner().invoke(main, ["experiment", "report", "--out", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert (
        f"{tmp_path / 'rotation.json'}: not a result of `beh experiment rotation`" in result.output
    )
    assert reason in result.output and isinstance(result.exception, SystemExit)


def test_cli_rejects_an_unknown_experiment_without_a_traceback() -> None:
    result = CliRunner().invoke(main, ["experiment", "walkabout"])
    assert result.exit_code != 0
    assert "walkabout" in result.output
    assert "Traceback" not in result.output


def test_report_holds_the_tables_plots_and_the_papers_figures(rotation) -> None:
    from behgraph.experiments.presets import PresetSection
    from behgraph.experiments.report import write_report

    result, out = rotation
    text = write_report([PresetSection("default", [result], "")], QUICK, out).read_text()
    assert "3 to 4 cm in FZI's implementation" in text
    assert "| coordinated |" in text
    assert "![rotation](rotation.png)" in text
    assert "✅ rotation" in text


def test_cli_rebuilds_the_report_from_the_json_files(rotation, tmp_path: Path) -> None:
    _, out = rotation
    result = CliRunner().invoke(main, ["experiment", "report", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "| uncoordinated |" in (out / "report.md").read_text()
    empty = CliRunner().invoke(main, ["experiment", "report", "--out", str(tmp_path)])
    assert empty.exit_code == 2
    assert "no experiment results" in " ".join(empty.output.split())


@pytest.mark.parametrize("amplitude", ["nan", "inf", "45"])
def test_cli_refuses_an_amplitude_that_is_not_a_finite_angle_in_range(amplitude: str) -> None:
    result = CliRunner().invoke(main, ["experiment", "rotation", "--amplitude", amplitude])
    assert result.exit_code == 2
    assert "--amplitude" in result.output and "Traceback" not in result.output


def test_cli_reports_a_failing_run_in_one_line_without_the_exception_name(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import behgraph.experiments.session

    def broken(*args: object, **kwargs: object) -> None:
        raise ValueError("the terrain would not build")

    monkeypatch.setattr(behgraph.experiments.session, "run_experiment", broken)
    result = CliRunner().invoke(main, ["experiment", "turn", "--quick"])
    assert result.exit_code == 1
    assert "experiment turn failed: the terrain would not build" in result.output
    assert "ValueError" not in result.output
    with pytest.raises(ValueError):
        CliRunner().invoke(
            main, ["experiment", "turn", "--quick", "--debug"], catch_exceptions=False
        )


def test_a_graph_that_does_not_compile_fails_before_any_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import behgraph.experiments.session
    from behgraph.compiler.errors import CompileError

    bad = tmp_path / "bad.beh"
    bad.write_text("rate 100 Hz;\nlevels a;\nx = Nothing() at a;\n")
    ran: list[object] = []
    monkeypatch.setattr(behgraph.experiments.session, "run_jobs", lambda *a: ran.append(a))
    options = Options(seeds=1, quick=True, graphs={"decentralised": str(bad)})
    with pytest.raises(CompileError, match="Nothing"):
        run_experiment("tripod", options, workers=1)
    assert ran == []


def test_cli_a_misspelt_define_is_a_located_error_and_exit_1() -> None:  # needs the merge
    result = CliRunner().invoke(main, ["experiment", "tripod", "--quick", "-D", "STRDE=0.1"])
    assert result.exit_code == 1, result.output
    assert "STRDE" in result.stderr and "Traceback" not in result.output


def test_coordination_pays_when_the_uncoordinated_body_slips_three_times_as_far_or_sticks() -> None:
    def figures(coordinated: float, uncoordinated: float, reached: int) -> dict:
        runs = [{}, {}]
        return {
            "coordinated": {"max_foot_slip_m": coordinated, "completed": 2, "per_seed": runs},
            "uncoordinated": {
                "max_foot_slip_m": uncoordinated,
                "completed": reached,
                "per_seed": runs,
            },
        }

    assert coordination_pays(figures(0.008, 0.03, 2))  # slips 3.75 times as far
    assert coordination_pays(figures(0.008, 0.0, 1))  # stuck short of +A on one seed
    assert not coordination_pays(figures(0.008, 0.02, 2))  # turned, slipping 2.5 times as far
    assert not coordination_pays(figures(0.011, 0.05, 0))  # the coordinated feet slip 1.1 cm


@pytest.mark.parametrize("name", ["rotation", "tripod", "obstacle", "ramp"])
def test_every_seeded_experiment_starts_at_first_seed(name: str) -> None:
    # rotation and tripod ran seeds 0.. whatever --first-seed said, so a report "on new
    # seeds 401-410" measured their old seeds again (terrain's blocks start at first_seed
    # too; its one flat reference run is seed 0)
    from behgraph.experiments.session import experiment_jobs

    def seeds_of(first: int) -> set[int]:
        jobs = experiment_jobs(name, Options(seeds=3, first_seed=first))
        return {j.options.actuator_seed or j.options.seed for j in jobs}

    assert seeds_of(0) and min(seeds_of(0)) == 0
    assert seeds_of(401) == {seed + 401 for seed in seeds_of(0)}


def test_the_rotation_sweep_runs_at_its_own_physics_step() -> None:
    # At 2 ms the worst of ten seeds passed 1 cm 4 times in 40 seeds, at 1 ms once
    # (docs/robot.md, "Physics time step"); every other experiment runs at the default.
    from behgraph.experiments import rotation
    from behgraph.experiments.session import experiment_jobs
    from behgraph.sim.time_step import PHYSICS_TIME_STEP

    jobs = experiment_jobs("rotation", Options(seeds=2))
    assert (
        {j.options.physics_time_step for j in jobs} == {rotation.TIME_STEP} != {PHYSICS_TIME_STEP}
    )
    terrain = experiment_jobs("terrain", Options(seeds=1, quick=True))
    assert {j.options.physics_time_step for j in terrain} == {PHYSICS_TIME_STEP}


def test_a_run_steps_its_world_at_the_options_physics_step() -> None:
    from behgraph.runs.compile import compile_graph
    from behgraph.runs.session import run_session

    schedule = compile_graph(Path(__file__).parent.parent / "graphs" / "lauron.beh")
    fine = run_session(schedule, RunOptions(seconds=0.1, physics_time_step=0.001))
    assert fine.sim.world.getTimeStep() == 0.001
    with pytest.raises(ValueError, match="physics_time_step"):
        RunOptions(physics_time_step=0.0)
