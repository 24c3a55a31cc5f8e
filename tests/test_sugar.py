"""Run-option sugar: --turn-centre, --uncoordinated and --robot are overrides of constants the
walking graphs declare (behgraph.runs.sugar), the same from the CLI and from Python.

The tests that compile a sugar option need the override application of issue 10 part 1 and the
constants TURNING, TURN_X, TURN_Y, COORDINATED, ROBOT in the shipped walking graphs.
"""

from __future__ import annotations

import json
from pathlib import Path

from click.testing import CliRunner

import behgraph
from behgraph.cli import main
from behgraph.compiler.overrides import Overrides
from behgraph.runs.sugar import combined, graph_overrides, turning, waypoint_reach

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
LAURON = GRAPHS / "lauron.beh"


def test_each_sugar_option_is_the_defines_it_stands_for() -> None:
    assert graph_overrides(turn_centre=(0.0, 1.0)).defines == {
        "TURNING": "true",
        "TURN_X": "0.0",
        "TURN_Y": "1.0",
    }
    assert graph_overrides(coordinated=False).defines == {"COORDINATED": "false"}
    assert graph_overrides(robot=Path("robots/low.toml")).defines == {"ROBOT": '"robots/low.toml"'}
    assert graph_overrides().empty


def test_sugar_joins_the_other_overrides_and_wins_over_the_same_define() -> None:
    given = Overrides(defines={"COORDINATED": "true", "STRIDE": "0.12"}, rate_hz=50.0)
    both = graph_overrides(given, coordinated=False)
    assert both.defines == {"COORDINATED": "false", "STRIDE": "0.12"}
    assert both.rate_hz == 50.0
    assert combined(Overrides(rate_hz=50.0), Overrides(sets={"a.b": "1"})).rate_hz == 50.0
    assert turning(graph_overrides(turn_centre=(0.0, 1.0)))
    assert not turning(graph_overrides(coordinated=False))


def test_turn_centre_compiles_to_the_same_schedule_as_its_defines() -> None:  # needs the merge
    sugar = behgraph.compile(LAURON, turn_centre=(0.0, 1.0))
    spelt = behgraph.compile(
        LAURON, Overrides.of(defines={"TURNING": True, "TURN_X": 0.0, "TURN_Y": 1.0})
    )
    assert sugar == spelt
    assert sugar != behgraph.compile(LAURON)
    (drive,) = [inst for inst in sugar.instances if "turn_x" in inst.params]
    assert (drive.params["turning"], drive.params["turn_x"], drive.params["turn_y"]) == (
        True,
        0.0,
        1.0,
    )


def test_uncoordinated_and_robot_reach_the_controller(tmp_path: Path) -> None:  # needs the merge
    robot = tmp_path / "robot.toml"
    robot.write_text("[stance]\nheight = 0.18\n")
    schedule = behgraph.compile(LAURON, coordinated=False, robot=robot)
    params = [inst.params for inst in schedule.instances]
    assert {p["coordinated"] for p in params if "coordinated" in p} == {False}
    assert {p["robot"] for p in params if "robot" in p} == {str(robot)}


def test_beh_run_sugar_and_defines_give_the_same_run(tmp_path: Path) -> None:  # needs the merge
    def summary(*args: str) -> dict[str, object]:
        out = tmp_path / str(len(args))
        result = CliRunner().invoke(
            main, ["run", str(LAURON), "--seconds", "0.3", "--out", str(out), *args]
        )
        assert result.exit_code == 0, result.output
        return json.loads((out / "summary.json").read_text())

    sugar = summary("--turn-centre", "0,1", "--no-animation")
    spelt = summary("-D", "TURNING=true", "-D", "TURN_X=0", "-D", "TURN_Y=1", "--no-animation")
    assert sugar["distance_m"] == spelt["distance_m"]
    assert sugar["turn_centre"] == [0.0, 1.0]


def test_a_misspelt_define_is_a_located_error_before_anything_runs() -> None:  # needs the merge
    result = CliRunner().invoke(main, ["run", str(LAURON), "-D", "TURNNG=true"])
    assert result.exit_code == 1, result.output
    assert "TURNNG" in result.stderr and "Traceback" not in result.output
    assert "s simulated" not in result.output


def test_a_define_without_a_value_is_a_usage_error() -> None:
    for args in (["-D", "TURNING"], ["--set", "=1"], ["-D", "X="]):
        result = CliRunner().invoke(main, ["run", str(LAURON), *args])
        assert result.exit_code == 2, args
        assert "=VALUE" in result.stderr and "Traceback" not in result.output


def test_heading_and_waypoint_are_the_defines_they_stand_for() -> None:
    assert graph_overrides(heading_deg=30.0).defines == {
        "HEADING_HOLD": "true",
        "HEADING_DEG": "30.0",
    }
    assert graph_overrides(waypoint=(1.5, -1.0)).defines == {
        "HEADING_HOLD": "true",
        "TO_WAYPOINT": "true",
        "WAYPOINT": "[1.5, -1.0]",
    }


def test_heading_and_waypoint_compile_into_the_heading_hold() -> None:
    schedule = behgraph.compile(LAURON, overrides=graph_overrides(waypoint=(2.0, 1.0)))
    (hold,) = [inst for inst in schedule.instances if inst.path.endswith("hold")]
    assert hold.params["hold"] is True and hold.params["to_waypoint"] is True
    assert hold.params["waypoint"] == [2.0, 1.0]
    spelt = behgraph.compile(LAURON, overrides=Overrides.of(defines={"HEADING_DEG": 12.5}))
    (hold,) = [inst for inst in spelt.instances if inst.path.endswith("hold")]
    assert hold.params["heading_deg"] == 12.5


def test_beh_run_rejects_a_malformed_waypoint() -> None:
    for waypoint in ("1", "1,nan", "inf,0", "1,2,3", ",", "1e308,1e308", "0,-2e6"):
        result = CliRunner().invoke(
            main, ["run", str(LAURON), "--waypoint", waypoint, "--seconds", "0.1"]
        )
        assert result.exit_code == 2, (waypoint, result.output)
        assert "--waypoint" in result.stderr and "Traceback" not in result.output
        assert "Warning" not in result.output  # 1e308: the hold's squares overflowed


def test_beh_run_refuses_a_waypoint_within_reach_of_the_start() -> None:
    """Within the hold's reach (0.1 m) a waypoint counts as reached at once and the robot walks
    straight on: a usage error, as --turn-centre 0,0 is."""
    for waypoint in ("0,0", "0.05,-0.05"):
        result = CliRunner().invoke(
            main, ["run", str(LAURON), "--waypoint", waypoint, "--seconds", "0.1"]
        )
        assert result.exit_code == 2, result.output
        assert "--waypoint" in result.stderr and "reached at once" in result.stderr
        assert "Traceback" not in result.output


def test_an_undeclared_sugar_constant_names_the_option_typed() -> None:
    """--robot on a graph without `const ROBOT` is E113 about --robot, not about a -D the user
    never typed (the compiler's own diagnostic: the define carries its origin); a -D typed is
    still named as -D."""
    hello = LAURON.parent.parent / "examples" / "hello.beh"
    robot = LAURON.parent.parent / "robots" / "lauron" / "lauron.urdf"
    result = CliRunner().invoke(main, ["run", str(hello), "--robot", str(robot)])
    assert result.exit_code == 1, result.output
    assert result.stderr == (
        "<command line>:1:4: error[E113]: --robot (-D ROBOT): the graph declares no constant "
        "`ROBOT`\n"
        "  |\n"
        f'1 | -D ROBOT="{robot}"\n'
        "  |    ^^^^^ not a declared constant\n"
        "  = hint: --robot sets the constant `ROBOT`: it works on a graph that declares "
        "`const ROBOT` (or imports a file that does), as the walking levels do; this graph "
        "does not\n"
        f"{hello}: 1 error\n"
    )
    typed = CliRunner().invoke(main, ["run", str(hello), "-D", "ROBOT=1"])
    assert typed.exit_code == 1, typed.output
    assert "error[E113]: -D ROBOT: the graph declares no constant `ROBOT`" in typed.stderr
    assert "--robot" not in typed.stderr


def test_each_sugar_define_carries_the_option_it_came_from() -> None:
    both = graph_overrides(
        Overrides(defines={"HEADING_DEG": "5.0", "STRIDE": "0.1"}), waypoint=(1.0, 0.0)
    )
    assert both.origins == {
        "HEADING_HOLD": "--waypoint",
        "TO_WAYPOINT": "--waypoint",
        "WAYPOINT": "--waypoint",
    }
    heading = graph_overrides(heading_deg=3.0)
    assert heading.origins == {"HEADING_HOLD": "--heading", "HEADING_DEG": "--heading"}
    # a later -D of the same constant is typed: its origin goes
    retyped = combined(heading, Overrides(defines={"HEADING_DEG": "1.0"}))
    assert retyped.origins == {"HEADING_HOLD": "--heading"}
    # how a define was given is not what is compiled: not in dumps, so not in cache keys
    assert "origins" not in heading.model_dump()


def test_the_waypoint_refusal_uses_the_compiled_graphs_reach() -> None:
    """The reach is the drive's `reach` parameter: a user who sets it gets a refusal that
    agrees with it (there is no second constant in the CLI)."""
    args = ["run", str(LAURON), "--waypoint", "0.3,0", "--seconds", "0.1"]
    result = CliRunner().invoke(main, [*args, "--set", "drive.hold.reach=0.5"])
    assert result.exit_code == 2, result.output
    assert "within 0.5 m of the start" in result.stderr and "reached at once" in result.stderr
    schedule = behgraph.compile(LAURON, overrides=Overrides.of(sets={"drive.hold.reach": 0.02}))
    assert waypoint_reach(schedule) is None  # no waypoint: nothing steers to one
    steered = behgraph.compile(
        LAURON, overrides=Overrides.of(sets={"drive.hold.reach": 0.02}), waypoint=(0.05, 0.0)
    )
    assert waypoint_reach(steered) == 0.02
    closer = ["run", str(LAURON), "--waypoint", "0.05,0", "--seconds", "0.1"]
    close = CliRunner().invoke(main, [*closer, "--set", "drive.hold.reach=0.02"])
    assert close.exit_code == 0, close.output
