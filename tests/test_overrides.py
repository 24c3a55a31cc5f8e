"""Overrides are compiler inputs: `-D NAME=VALUE`, `--set PATH.PARAM=VALUE` and `--rate HZ`
applied before checking, located in `<command line>`, recorded in the Schedule
(docs/language.md, "Overrides"). The graph is tests/overrides/walker.beh."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.compiler.diagnostics import CODES, Diagnostic
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.pipeline import CompileResult, compile_file, compile_text
from behgraph.compiler.render import render_plain
from behgraph.compiler.schedule import Schedule

ROOT = Path(__file__).parent.parent
WALKER = str(ROOT / "tests" / "overrides" / "walker.beh")
COMMAND_LINE = "<command line>"


def compiled(
    defines: dict[str, str] | None = None,
    sets: dict[str, str] | None = None,
    rate_hz: float | None = None,
) -> CompileResult:
    return compile_file(
        WALKER, overrides=Overrides(defines=defines or {}, sets=sets or {}, rate_hz=rate_hz)
    )


def schedule_of(**overrides: object) -> Schedule:
    result = compiled(**overrides)  # type: ignore[arg-type]
    assert result.ok, [render_plain(d, result.sources) for d in result.diagnostics]
    assert result.schedule is not None
    return result.schedule


def params(schedule: Schedule, path: str) -> dict[str, object]:
    return next(i.params for i in schedule.instances if i.path == path)


def only_error(result: CompileResult) -> Diagnostic:
    assert len(result.diagnostics) == 1, [render_plain(d, result.sources) for d in result.errors]
    (diag,) = result.diagnostics
    assert diag.is_error
    return diag


def where(diag: Diagnostic) -> tuple[str, int, int]:
    assert diag.span is not None
    return diag.span.file, diag.span.line, diag.span.col


# ---- no overrides ----------------------------------------------------------------------------


def test_no_overrides_compile_exactly_as_before() -> None:
    plain = compile_file(WALKER).schedule
    empty = compile_file(WALKER, overrides=Overrides()).schedule
    assert plain is not None and empty is not None
    assert plain.to_json() == empty.to_json()
    assert plain.overrides == []
    assert COMMAND_LINE not in compile_file(WALKER, overrides=Overrides()).sources


# ---- -D --------------------------------------------------------------------------------------


def test_a_define_replaces_a_constant_and_everything_derived_follows() -> None:
    schedule = schedule_of(defines={"STRIDE": "0.2"})
    # HALF = STRIDE / 2 is the stride argument of every leg's step
    for k in range(3):
        assert params(schedule, f"leg[{k}].step")["stride"] == pytest.approx(0.1)


def test_a_define_of_an_array_size_changes_the_arrays() -> None:
    default = schedule_of()
    bigger = schedule_of(defines={"LEGS": "4"})
    paths = {i.path for i in bigger.instances}
    assert "leg[3].step" in paths and "leg[3].step" not in {i.path for i in default.instances}
    assert "plant.y[3]" in {p.path for p in bigger.ports}


def test_a_define_may_override_an_imported_constant_and_use_other_constants() -> None:
    schedule = schedule_of(defines={"GAIN": "LEGS * 2", "MODE": '"amble"'})
    drive = params(schedule, "drive")
    assert drive["gain"] == 6.0 and isinstance(drive["gain"], float)  # int widened: GAIN is 2.0
    assert drive["mode"] == "amble"


def test_overrides_of_builds_the_value_text_from_python_values() -> None:
    overrides = Overrides.of(defines={"MODE": "amble", "ACTIVE": False}, sets={"drive.gain": 3})
    result = compile_file(WALKER, overrides=overrides)
    assert result.schedule is not None
    drive = params(result.schedule, "drive")
    assert (drive["mode"], drive["enabled"], drive["gain"]) == ("amble", False, 3.0)


def test_an_unknown_constant_is_e113_with_did_you_mean_located_in_the_command_line() -> None:
    result = compiled(defines={"STRIDE": "0.2", "STRDIE": "0.1"})
    diag = only_error(result)
    assert diag.code == "E113"
    assert where(diag) == (COMMAND_LINE, 2, 4)
    assert diag.hint == "did you mean `STRIDE`?"
    shown = render_plain(diag, result.sources)
    assert "2 | -D STRDIE=0.1\n" in shown
    assert "  |    ^^^^^^ not a declared constant\n" in shown


@pytest.mark.parametrize(
    ("name", "value", "found"),
    [
        ("STRIDE", '"fast"', "a string"),
        ("STRIDE", "true", "a bool"),
        ("ACTIVE", "1.0", "a float"),
        ("LEGS", "2.5", "a float"),
        ("MODE", "3", "an int"),
    ],
)
def test_a_define_of_another_kind_than_the_constant_is_e209(
    name: str, value: str, found: str
) -> None:
    result = compiled(defines={name: value})
    diag = only_error(result)  # the declared value stays: nothing derived from it cascades
    assert diag.code == "E209"
    assert where(diag) == (COMMAND_LINE, 1, 5 + len(name))
    assert found in diag.message
    declared_in = {WALKER, str(ROOT / "tests" / "overrides" / "constants.beh")}
    assert diag.labels[0].span.file in declared_in  # and it points at the declaration


@pytest.mark.parametrize(
    ("value", "code", "col"),
    [
        ("0.1 +", "E003", 16),  # `-D STRIDE=0.1 +`: the value ends after `+`
        ("0.1)", "E001", 14),
        ("0.1 @", "E002", 15),
        ("", "E003", 11),
    ],
)
def test_a_value_that_does_not_parse_is_a_syntax_error_in_the_override(
    value: str, code: str, col: int
) -> None:
    result = compiled(defines={"STRIDE": value})
    diag = only_error(result)
    assert (diag.code, *where(diag)) == (code, COMMAND_LINE, 1, col)
    assert diag.hint is not None and "double quotes" in diag.hint


def test_an_unquoted_string_hints_at_the_quotes() -> None:
    diag = only_error(compiled(defines={"MODE": "amble"}))
    assert diag.code == "E107" and where(diag) == (COMMAND_LINE, 1, 9)
    assert diag.hint is not None and "double quotes" in diag.hint


# ---- --set -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "order", [["spare[*].stride", "spare[1].stride"], ["spare[1].stride", "spare[*].stride"]]
)
def test_a_star_selects_every_element_and_an_index_one_the_index_wins(order: list[str]) -> None:
    values = {"spare[*].stride": "0.3", "spare[1].stride": "0.5"}
    schedule = schedule_of(sets={key: values[key] for key in order})
    assert params(schedule, "spare[0]")["stride"] == 0.3
    assert params(schedule, "spare[1]")["stride"] == 0.5


def test_inside_groups_the_path_is_the_dotted_instance_path() -> None:
    schedule = schedule_of(sets={"leg[*].step.stride": "0.3", "leg[2].lift": "0.05"})
    assert [params(schedule, f"leg[{k}].step")["stride"] for k in range(3)] == [0.3] * 3
    # a group parameter set this way flows into the group's instances
    assert params(schedule, "leg[2].step")["offset"] == [0.0, 0.0, 0.05]
    assert params(schedule, "leg[1].step")["offset"] == [0.0, 0.0, 0.02]


def test_a_set_beats_the_argument_and_the_default() -> None:
    schedule = schedule_of(sets={"drive.gain": "5", "spare[0].index": "7"})
    assert params(schedule, "drive")["gain"] == 5.0  # the argument was GAIN
    assert params(schedule, "spare[0]")["index"] == 7  # the argument was $i
    assert params(schedule, "spare[1]")["index"] == 1


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("drive.enabled", "1"),
        ("drive.gain", '"high"'),
        ("drive.mode", "3"),
        ("spare[0].offset", "[1, 2]"),
        ("spare[0].index", "1.5"),
    ],
)
def test_a_set_value_is_checked_against_the_parameter_type_e203(key: str, value: str) -> None:
    diag = only_error(compiled(sets={key: value}))
    assert diag.code == "E203"
    assert where(diag) == (COMMAND_LINE, 1, 7 + len(key) + 1)
    assert diag.labels[0].span.file == WALKER  # the parameter's declared type


def test_a_vector_parameter_takes_a_list() -> None:
    schedule = schedule_of(sets={"spare[0].offset": "[1, 2, 3]"})
    assert params(schedule, "spare[0]")["offset"] == [1.0, 2.0, 3.0]


@pytest.mark.parametrize(
    ("key", "code", "col", "hint"),
    [
        ("drvie.gain", "E114", 7, "did you mean `drive`?"),
        ("drive.gian", "E115", 13, "did you mean `gain`?"),
        ("leg[*].stpe.stride", "E114", 14, "did you mean `step`?"),
        ("leg[0].step.strid", "E115", 19, "did you mean `stride`?"),
        ("spare[2].stride", "E204", 13, "valid indices are 0 to 1"),
        ("spare.stride", "E205", 7, None),
        ("drive[0].gain", "E205", 13, None),
        ("drive.step.gain", "E114", 13, None),
    ],
)
def test_a_set_that_selects_nothing_says_which_part_is_wrong(
    key: str, code: str, col: int, hint: str | None
) -> None:
    diag = only_error(compiled(sets={key: "1"}))
    assert (diag.code, *where(diag)) == (code, COMMAND_LINE, 1, col)
    if hint is not None:
        assert diag.hint == hint


@pytest.mark.parametrize(("key", "col"), [("drive", 12), ("spare[x].stride", 12), (".gain", 7)])
def test_a_path_that_is_not_instance_dot_param_is_e116(key: str, col: int) -> None:
    diag = only_error(compiled(sets={key: "1"}))
    assert (diag.code, *where(diag)) == ("E116", COMMAND_LINE, 1, col)


# ---- --rate ----------------------------------------------------------------------------------


def test_the_rate_recomputes_divisors_and_timeouts() -> None:
    default, fast = schedule_of(), schedule_of(rate_hz=200)
    drive = {s.path: s.divisor for s in default.instances}["drive"]
    assert (drive, {s.path: s.divisor for s in fast.instances}["drive"]) == (10, 20)
    # `for 0.5 s`: 50 cycles at 100 Hz, 100 at 200 Hz
    assert {a.timeout.cycles for a in default.arbiters if a.timeout} == {50}
    assert {a.timeout.cycles for a in fast.arbiters if a.timeout} == {100}
    assert fast.base_rate_hz == 200.0


def test_rate_200_keeps_a_level_at_10_hz_running_at_10_hz() -> None:
    text = """
        rate 100 Hz;
        levels a, b at 10 Hz;
        behaviour T { impl "builtin.relay"; control in i: float; control out o: float; }
        plant P { impl "sim.lauron"; control in c: float; sensor out s: float; }
        plant = P();
        t = T() at b;
        u = T() at a;
        t.o -> u.i;
        u.o -> plant.c;
        t.o -> t.i delayed;
    """
    result = compile_text(text, "rates.beh", overrides=Overrides(rate_hz=200))
    assert result.ok and result.schedule is not None
    divisors = {i.path: i.divisor for i in result.schedule.instances}
    assert divisors["t"] == 20  # 200 Hz / 20 = 10 Hz, as at the graph's own 100 Hz / 10
    assert divisors["u"] == 1


def test_a_rate_a_level_does_not_divide_is_e306_noting_the_rate_option() -> None:
    result = compiled(rate_hz=25)
    diag = only_error(result)
    assert diag.code == "E306"
    assert diag.span is not None and diag.span.file == WALKER  # at `drive at 10 Hz`
    assert "the base rate 25 Hz comes from --rate" in diag.notes
    assert diag.labels[0].span.file == COMMAND_LINE
    assert "1 | --rate 25\n" in render_plain(diag, result.sources)


@pytest.mark.parametrize("rate", [0.0, -5.0, 2e6])
def test_a_rate_out_of_range_is_e307_in_the_command_line(rate: float) -> None:
    diag = only_error(compiled(rate_hz=rate))
    assert (diag.code, diag.span.file if diag.span else None) == ("E307", COMMAND_LINE)


# ---- the record and determinism ------------------------------------------------------------


def test_the_schedule_records_every_override_applied() -> None:
    schedule = schedule_of(defines={"STRIDE": "0.2"}, sets={"spare[*].stride": "0.3"}, rate_hz=200)
    records = [(o.option, o.target, o.text, o.value, o.applied_to) for o in schedule.overrides]
    assert records == [
        ("define", "STRIDE", "0.2", 0.2, []),
        ("set", "spare[*].stride", "0.3", 0.3, ["spare[0].stride", "spare[1].stride"]),
        ("rate", "rate", "200", 200.0, []),
    ]
    assert [o.as_option() for o in schedule.overrides] == [
        "-D STRIDE=0.2",
        "--set spare[*].stride=0.3",
        "--rate 200",
    ]
    assert Schedule.from_json(schedule.to_json()) == schedule


def test_same_source_and_overrides_give_byte_identical_json_in_any_order() -> None:
    one = schedule_of(defines={"STRIDE": "0.2", "LEGS": "4"}, sets={"drive.gain": "2"})
    two = schedule_of(defines={"LEGS": "4", "STRIDE": "0.2"}, sets={"drive.gain": "2"})
    assert one.to_json() == two.to_json()


def test_compile_json_is_byte_identical_across_processes_with_overrides() -> None:
    args = [WALKER, "-D", "STRIDE=0.2", "--set", "spare[*].stride=0.3", "--rate", "200"]
    code = "from behgraph.cli import main; main()"
    runs = [
        subprocess.run(
            [sys.executable, "-c", code, "compile", *args],
            capture_output=True,
            text=True,
            env={"PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT / "src")},
            check=True,
        ).stdout
        for seed in ("1", "2")
    ]
    assert runs[0] == runs[1]
    assert json.loads(runs[0])["overrides"][2] == {
        "option": "rate",
        "target": "rate",
        "text": "200",
        "value": 200.0,
        "applied_to": [],
    }


def test_override_errors_and_source_errors_are_reported_together() -> None:
    source = Path(WALKER).read_text(encoding="utf-8")
    text = source.replace("drive.go -> spare", "drive.og -> spare")
    result = compile_text(text, WALKER, overrides=Overrides(defines={"STRIDEE": "1"}))
    assert [d.code for d in result.errors] == ["E113", "E103"]  # the command line first


# ---- the CLI -----------------------------------------------------------------------------------


def beh(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(main, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_lint_takes_overrides_and_reports_them_located() -> None:
    code, out, err = beh("lint", WALKER, "--set", "spare[*].strid=0.14")
    assert code == 1 and out == ""
    assert err.startswith("<command line>:1:16: error[E115]: `Step` has no parameter `strid`\n")
    assert "1 | --set spare[*].strid=0.14\n" in err
    assert "did you mean `stride`?" in err
    assert beh("lint", WALKER, "-D", "STRIDE=0.2", "--rate", "200")[0] == 0


def test_compile_writes_the_overrides_into_the_schedule() -> None:
    code, out, _ = beh("compile", WALKER, "-D", "STRIDE=0.2", "--rate", "200")
    assert code == 0
    schedule = Schedule.from_json(out)
    assert [o.as_option() for o in schedule.overrides] == ["-D STRIDE=0.2", "--rate 200"]
    assert schedule.base_rate_hz == 200.0


def test_plan_shows_the_overrides_in_its_header() -> None:
    code, out, _ = beh("plan", WALKER, "--set", "drive.gain=2", "--rate", "200")
    assert code == 0
    header = out.splitlines()[:3]
    assert header[0].endswith("base rate 200 Hz")
    assert header[2] == "# overrides: --set drive.gain=2 --rate 200"
    assert "(every 20)" in out


def test_a_rate_that_does_not_divide_exits_1_before_anything_is_written(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    code, _, err = beh("compile", WALKER, "--rate", "25", "-o", str(target))
    assert code == 1 and not target.exists()
    assert "error[E306]" in err and "note: the base rate 25 Hz comes from --rate" in err


@pytest.mark.parametrize(
    "args",
    [
        ["-D", "STRIDE"],
        ["-D", "=1"],
        ["-D", "STRIDE="],
        ["--set", "drive.gain"],
        ["-D", "STRIDE=1", "-D", "STRIDE=2"],
        ["--rate", "fast"],
        ["--rate", "nan"],
    ],
)
def test_malformed_override_options_are_usage_errors(args: list[str]) -> None:
    code, out, err = beh("lint", WALKER, *args)
    assert code == 2 and out == ""
    assert "Usage:" in err and "Traceback" not in err


def test_every_override_diagnostic_has_a_listed_code() -> None:
    result = compiled(
        defines={"STRDIE": "1", "LEGS": "2.5", "MODE": "amble", "1X": "1", "GAIN": "("},
        sets={"drvie.gain": "1", "drive.gian": "1", "drive": "1", "drive.enabled": "1"},
        rate_hz=25,
    )
    found = {d.code for d in result.diagnostics}
    assert found == {"E113", "E209", "E107", "E116", "E003", "E114", "E115", "E203", "E306"}
    assert found <= set(CODES)


def test_a_define_given_by_an_option_is_named_by_that_option_in_its_diagnostics() -> None:
    """An option that stands for defines (`--heading` = -D HEADING_HOLD/HEADING_DEG) gives them
    that origin, and the compiler's E113/E209 name it rather than a -D the user never typed."""
    overrides = Overrides.of(defines={"HEADING_DEG": 30.0, "STRIDE": "x"}, origin="--heading")
    result = compile_file(WALKER, overrides=overrides)
    unknown, ill_typed = result.diagnostics
    assert render_plain(unknown, result.sources) == (
        "<command line>:1:4: error[E113]: --heading (-D HEADING_DEG): the graph declares no "
        "constant `HEADING_DEG`\n"
        "  |\n"
        "1 | -D HEADING_DEG=30.0\n"
        "  |    ^^^^^^^^^^^ not a declared constant\n"
        "  = hint: --heading sets the constant `HEADING_DEG`: it works on a graph that declares "
        "`const HEADING_DEG` (or imports a file that does), as the walking levels do; this "
        "graph does not\n"
    )
    assert (ill_typed.code, *where(ill_typed)) == ("E209", COMMAND_LINE, 2, 11)
    assert ill_typed.message == '--heading (-D STRIDE): expected a float, found a string ("x")'
    typed = compile_file(WALKER, overrides=Overrides.of(defines={"HEADING_DEG": 30.0}))
    assert only_error(typed).message == (
        "-D HEADING_DEG: the graph declares no constant `HEADING_DEG`"
    )


def test_an_origin_names_a_defined_constant() -> None:
    with pytest.raises(ValueError, match="origins of constants not defined: STRIDE"):
        Overrides(defines={"LEGS": "2"}, origins={"STRIDE": "--fast"})
