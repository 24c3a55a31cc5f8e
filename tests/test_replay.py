"""Replay: recorded plant outputs fed back through a graph; the first differing cycle and port."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.executor import Executor
from behgraph.runtime.faults import BehaviourFault
from behgraph.runtime.recorder import Recorder
from behgraph.runtime.recording import load_recording
from behgraph.runtime.registry import Registry
from behgraph.runtime.replay import ReplayError, replay
from behgraph.runtime.runner import run
from runtime_fixtures import CO, FLOAT, SI, ScheduleBuilder, ScriptedPlant, make_registry


def relay_graph(*, rate: float = 100.0, offset: float | None = None) -> Schedule:
    """plant.position -> wire (builtin.relay) -> [+ offset] -> plant.command.

    With an offset, a builtin.constant suppresses the relayed command on the plant's input.
    """
    b = ScheduleBuilder(base_rate_hz=rate)
    b.scripted_plant()
    b.instance("wire", "builtin.relay", {"inp": (SI, FLOAT), "out": (CO, FLOAT)})
    b.plant_read().copy("plant.position", "wire.inp").sense("wire").control("wire")
    if offset is None:
        b.copy("wire.out", "plant.command")
    else:
        b.instance(
            "hold", "builtin.constant", {"out": (CO, FLOAT)}, params={"value": offset}, level="high"
        )
        b.arbiter("cmd", "suppress", "control", 2)
        b.control("hold").copy("hold.out", "cmd.in[0]").copy("wire.out", "cmd.in[1]")
        b.arbitrate("cmd").copy("cmd.out", "plant.command")
    return b.plant_write().build()


def record(
    path: Path,
    schedule: Schedule,
    cycles: int = 20,
    script: object = lambda c: 0.25 * c,
    registry: Registry | None = None,
) -> None:
    plant = ScriptedPlant(script)  # type: ignore[arg-type]
    executor = Executor(schedule, plant, registry=registry)
    with Recorder(path, executor, chunk_cycles=7) as recorder:
        run(executor, plant, cycles, recorder=recorder)


def test_an_unchanged_graph_replays_identically(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    report = replay(load_recording(tmp_path / "r.arrows"), relay_graph())
    assert report.identical and report.cycles == 20
    assert report.compared == ["plant.command"]


def test_the_first_differing_cycle_and_port_are_reported(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(), script=lambda c: 2.0 if c >= 6 else 0.0)
    report = replay(load_recording(tmp_path / "r.arrows"), relay_graph(offset=2.0))
    # the constant commands 2.0 every cycle; the recording commanded 2.0 only from cycle 6
    assert report.first_cycle == 0 and report.t == 0.0
    assert [(d.port, d.recorded, d.replayed) for d in report.differences] == [
        ("plant.command", "float 0.0", "float 2.0")
    ]


def test_a_later_difference_is_found_after_identical_cycles(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(), script=lambda c: 2.0 if c < 9 else 3.0)
    report = replay(load_recording(tmp_path / "r.arrows"), relay_graph(offset=2.0))
    assert report.first_cycle == 9 and report.t == pytest.approx(0.09)
    assert report.cycles == 10  # stopped right after the differing cycle


def test_all_ports_scope_compares_the_internal_ports_too(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(offset=1.0))
    report = replay(load_recording(tmp_path / "r.arrows"), relay_graph(offset=1.0), scope="all")
    assert report.identical
    assert "hold.out" in report.compared and "plant.position" not in report.compared
    changed = replay(load_recording(tmp_path / "r.arrows"), relay_graph(offset=1.5), scope="all")
    assert [d.port for d in changed.differences] == [
        "plant.command",
        "hold.out",
        "cmd.in[0]",
        "cmd.out",
    ]


def test_a_graph_at_another_rate_is_refused(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    with pytest.raises(ReplayError, match=r"recorded at 100\.0 Hz, but the graph runs at 50\.0 Hz"):
        replay(load_recording(tmp_path / "r.arrows"), relay_graph(rate=50.0))


def test_a_recording_without_a_plant_output_the_graph_reads_is_refused(tmp_path: Path) -> None:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.plant_read().plant_write()
    record(tmp_path / "r.arrows", b.build())
    graph = relay_graph()
    graph.ports[0].name = "height"  # the graph's plant now reads plant.height
    graph.instances[0].ports = {"height": 0, "command": 1}
    with pytest.raises(ReplayError, match=r"no plant output plant\.height"):
        replay(load_recording(tmp_path / "r.arrows"), graph)


def faulty_graph() -> Schedule:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.instance("gc", "test.faulty", {"out": (CO, FLOAT)}, params={"how": "raise", "at": 5})
    b.plant_read().control("gc").copy("gc.out", "plant.command").plant_write()
    return b.build()


def test_a_recording_that_ended_on_a_fault_replays_its_complete_cycles(tmp_path: Path) -> None:
    with pytest.raises(BehaviourFault):
        record(tmp_path / "r.arrows", faulty_graph(), registry=make_registry())
    report = replay(load_recording(tmp_path / "r.arrows"), faulty_graph(), registry=make_registry())
    assert report.identical and report.cycles == 5
    assert report.recording_fault is not None and report.recording_fault["cycle"] == 5


def test_a_replay_that_faults_is_a_difference(tmp_path: Path) -> None:
    b = ScheduleBuilder()
    b.scripted_plant()
    b.instance("gc", "test.faulty", {"out": (CO, FLOAT)}, params={"how": "raise", "at": 50})
    b.plant_read().control("gc").copy("gc.out", "plant.command").plant_write()
    record(tmp_path / "r.arrows", b.build(), registry=make_registry())
    report = replay(load_recording(tmp_path / "r.arrows"), faulty_graph(), registry=make_registry())
    assert (
        report.first_cycle == 5 and report.fault is not None and "ZeroDivisionError" in report.fault
    )


# ---- the `beh replay` command ---------------------------------------------------------------


def write_graph(path: Path, schedule: Schedule) -> Path:
    path.write_text(schedule.to_json(), encoding="utf-8")
    return path


def test_cli_exit_0_for_an_unchanged_graph(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    graph = write_graph(tmp_path / "graph.json", relay_graph())
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(graph)])
    assert result.exit_code == 0, result.output
    assert "identical — 20 cycle(s) replayed" in result.output


def test_cli_exit_1_names_the_first_cycle_and_port(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(), script=lambda c: 2.0 if c < 3 else 0.0)
    graph = write_graph(tmp_path / "graph.json", relay_graph(offset=2.0))
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(graph)])
    assert result.exit_code == 1
    assert "first difference at cycle 3 (t = 0.03 s) in 1 of 1 port(s):" in result.output
    assert "plant.command: recorded float 0.0, replayed float 2.0" in result.output


def test_cli_json_output(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    graph = write_graph(tmp_path / "graph.json", relay_graph(offset=0.5))
    result = CliRunner().invoke(
        main, ["replay", "--format", "json", str(tmp_path / "r.arrows"), str(graph)]
    )
    assert result.exit_code == 1
    report = json.loads(result.output)
    assert report["first_cycle"] == 0 and report["differences"][0]["port"] == "plant.command"


@pytest.mark.parametrize(
    ("log_bytes", "message"),
    [(b"garbage", "not a readable recording"), (None, "no such file")],
)
def test_cli_exit_2_for_a_bad_log(tmp_path: Path, log_bytes: bytes | None, message: str) -> None:
    log = tmp_path / "r.arrows"
    if log_bytes is not None:
        log.write_bytes(log_bytes)
    graph = write_graph(tmp_path / "graph.json", relay_graph())
    result = CliRunner().invoke(main, ["replay", str(log), str(graph)])
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output


def test_cli_exit_2_for_a_bad_graph(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    graph = tmp_path / "graph.json"
    graph.write_text("{ not json", encoding="utf-8")
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(graph)])
    assert result.exit_code == 2 and "not a compiled schedule" in result.output


def test_cli_a_binary_schedule_is_named_not_utf8(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    graph = tmp_path / "graph.json"
    graph.write_bytes(b"{\xc5\x00\xff")
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(graph)])
    assert result.exit_code == 2, result.output
    assert "not a compiled schedule: not UTF-8 text (byte 1)" in result.output
    assert "codec" not in result.output  # before: Python's "'utf-8' codec can't decode ..."


BEH_GRAPH = """
rate 50 Hz;
levels act;

plant Cart {
    impl "sim.lauron";            // any registered plant name: the caller supplies the plant
    sensor out position: float;
    control in command: float;
}

behaviour Wire {
    impl "builtin.relay";
    sensor in inp: float;
    control out out: float;
}

behaviour Hold {
    impl "builtin.constant";
    param value: float;
    control out out: float;
}

plant = Cart();
wire = Wire() at act;
hold = Hold(value = HOLD) at act;
plant.position -> wire.inp;
wire.out -> plant.command suppressed by hold.out;
"""


def beh_file(path: Path, hold: float) -> Path:
    path.write_text(BEH_GRAPH.replace("HOLD", str(hold)), encoding="utf-8")
    return path


def compile_beh(path: Path) -> Schedule:
    from behgraph.compiler.pipeline import compile_file

    result = compile_file(str(path))
    assert result.ok and result.schedule is not None, [d.message for d in result.diagnostics]
    return result.schedule


def test_cli_replays_through_a_beh_graph(tmp_path: Path) -> None:
    graph = beh_file(tmp_path / "cart.beh", 0.5)
    record(tmp_path / "r.arrows", compile_beh(graph), cycles=12)
    same = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(graph)])
    assert same.exit_code == 0, same.output
    changed = beh_file(tmp_path / "changed.beh", 0.75)
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(changed)])
    assert result.exit_code == 1
    assert "first difference at cycle 0 (t = 0 s)" in result.output
    assert "plant.command: recorded float 0.5, replayed float 0.75" in result.output


def test_cli_reports_a_graph_that_does_not_compile(tmp_path: Path) -> None:
    graph = beh_file(tmp_path / "cart.beh", 0.5)
    record(tmp_path / "r.arrows", compile_beh(graph), cycles=3)
    broken = tmp_path / "broken.beh"
    broken.write_text(BEH_GRAPH.replace("HOLD", "0.5").replace("Wire() at", "Wyre() at"))
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(broken)])
    assert result.exit_code == 2
    assert "does not compile" in result.output and "Wyre" in result.output
    assert "Traceback" not in result.output


def test_tolerance_accepts_small_float_differences_only(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(offset=0.5))
    recording = load_recording(tmp_path / "r.arrows")
    close = relay_graph(offset=0.5 + 1e-7)
    assert not replay(recording, close).identical
    assert replay(recording, close, tolerance=1e-6).identical
    assert not replay(recording, relay_graph(offset=0.6), tolerance=1e-6).identical


def test_without_a_graph_the_recorded_schedule_is_replayed(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(offset=0.5))
    recording = load_recording(tmp_path / "r.arrows")
    assert recording.schedule() == relay_graph(offset=0.5)
    report = replay(recording)
    assert report.identical and report.cycles == 20 and report.graph_changes == []
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows")])
    assert result.exit_code == 0 and "replayed through the recorded schedule" in result.output


def test_the_report_says_how_the_graph_differs_from_the_recorded_one(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(offset=0.5))
    report = replay(load_recording(tmp_path / "r.arrows"), relay_graph(offset=0.75))
    assert report.graph_changes == ["hold: value = 0.5 -> 0.75"]
    report = replay(load_recording(tmp_path / "r.arrows"), relay_graph())
    assert report.graph_changes == ["instance hold removed", "arbiter cmd removed"]


def test_a_graph_at_another_rate_points_at_the_rate_option(tmp_path: Path) -> None:
    record(tmp_path / "r.arrows", relay_graph(rate=50.0))
    graph = write_graph(tmp_path / "graph.json", relay_graph())  # compiled at 100 Hz
    refused = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows"), str(graph)])
    assert refused.exit_code == 2 and "replay with --rate 50.0" in refused.output


def test_cli_rate_is_compiled_into_a_beh_graph_never_patched_into_a_schedule(
    tmp_path: Path,
) -> None:
    graph = beh_file(tmp_path / "cart.beh", 0.5)  # `rate 50 Hz`
    record(tmp_path / "r.arrows", compile_beh(graph), cycles=6)
    schedule = write_graph(tmp_path / "graph.json", compile_beh(graph))
    refused = CliRunner().invoke(
        main, ["replay", "--rate", "50", str(tmp_path / "r.arrows"), str(schedule)]
    )
    assert refused.exit_code == 2 and "compile a .beh GRAPH" in refused.output
    faster = tmp_path / "faster.beh"
    faster.write_text(graph.read_text().replace("rate 50 Hz", "rate 100 Hz"))
    result = CliRunner().invoke(
        main, ["replay", "--rate", "50", str(tmp_path / "r.arrows"), str(faster)]
    )
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(
    ("option", "value"),
    [("--tolerance", "nan"), ("--tolerance", "inf"), ("--tolerance", "-1"), ("--rate", "nan")],
)
def test_cli_non_finite_or_negative_numbers_are_usage_errors(
    tmp_path: Path, option: str, value: str
) -> None:
    record(tmp_path / "r.arrows", relay_graph())
    result = CliRunner().invoke(main, ["replay", option, value, str(tmp_path / "r.arrows")])
    assert result.exit_code == 2
    assert option in result.stderr and "RuntimeWarning" not in result.output


def test_cli_says_a_cut_short_recording_replays_only_its_complete_chunks(tmp_path: Path) -> None:
    plant = ScriptedPlant(lambda c: 0.25 * c)
    executor = Executor(relay_graph(), plant)
    recorder = Recorder(tmp_path / "r.arrows", executor, chunk_cycles=7)
    run(executor, plant, 17, recorder=recorder)  # never closed: as if killed
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows")])
    assert result.exit_code == 0, result.output
    assert "cut short" in result.output and "identical — 14 cycle(s)" in result.output


def test_cli_says_a_recording_was_interrupted_not_faulted(tmp_path: Path) -> None:
    plant = ScriptedPlant(lambda c: 0.25 * c)
    executor = Executor(relay_graph(), plant)
    recorder = Recorder(tmp_path / "r.arrows", executor, chunk_cycles=7)

    def ctrl_c(ex: Executor) -> None:
        if ex.clock.cycle == 9:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(executor, plant, 30, recorder=recorder, on_cycle=ctrl_c)
    result = CliRunner().invoke(main, ["replay", str(tmp_path / "r.arrows")])
    assert "note: the recorded run was interrupted (Ctrl-C) after 10" in result.output
    assert "fault" not in result.output and result.exit_code == 0, result.output
