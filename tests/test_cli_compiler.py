"""The compiler verbs of `beh`: lint/check, compile, plan, schema (exit codes and formats)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.compiler import compile_file
from behgraph.compiler.schedule import Schedule

ROOT = Path(__file__).parent.parent
HELLO = str(ROOT / "examples" / "hello.beh")
BAD = ROOT / "tests" / "bad"
HEADER = re.compile(r"^\S+:\d+:\d+: (error|warning)\[[EW]\d{3}\]: .+$")


def beh(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(main, list(args))
    return result.exit_code, result.stdout, result.stderr


def test_lint_clean_file_exits_0_with_a_summary_line_unless_quiet() -> None:
    assert beh("lint", HELLO) == (0, "", "checked 1 file: clean\n")
    assert beh("lint", "--quiet", HELLO) == (0, "", "")


def test_check_is_the_same_verb() -> None:
    assert beh("check", HELLO) == beh("lint", HELLO)


def test_lint_errors_exit_1_with_headed_diagnostics_on_stderr() -> None:
    code, out, err = beh("lint", str(BAD / "unknown_port.beh"))
    assert code == 1 and out == ""
    headers = [line for line in err.splitlines() if HEADER.match(line)]
    assert any(h.endswith("error[E103]: `Filter` has no port `rwa`") for h in headers)
    assert "^^^" in err and "= hint:" in err


def test_warnings_pass_unless_strict(tmp_path: Path) -> None:
    path = tmp_path / "warn.beh"
    path.write_text(Path(HELLO).read_text().replace("../graphs/", "") + "const UNUSED = 1;\n")
    graphs = str(ROOT / "graphs")  # the imports are found on the search path
    assert beh("lint", "-I", graphs, str(path))[0] == 0
    assert beh("lint", "-I", graphs, "--strict", str(path))[0] == 1


def test_unreadable_file_and_usage_errors_exit_2(tmp_path: Path) -> None:
    assert beh("lint", str(tmp_path / "missing.beh"))[0] == 2
    assert beh("lint", str(BAD / "symlink_loop.beh"))[0] == 2
    assert beh("lint")[0] == 2
    assert beh("lint", "--format", "xml", HELLO)[0] == 2


def test_lint_json_format() -> None:
    code, out, _ = beh("lint", "--format", "json", str(BAD / "unknown_port.beh"), HELLO)
    records = json.loads(out)
    assert code == 1
    assert {r["code"] for r in records} >= {"E103"}
    first = next(r for r in records if r["code"] == "E103")
    assert set(first) >= {"file", "line", "col", "end_line", "end_col", "severity", "code",
                          "message", "hint"}
    assert first["file"].endswith("unknown_port.beh") and first["severity"] == "error"


def test_lint_many_files_summarises() -> None:
    code, _, err = beh("lint", HELLO, str(BAD / "two_writers.beh"))
    assert code == 1 and err.splitlines()[-1].startswith("checked 2 files: ")


@pytest.mark.parametrize("name", sorted(p.name for p in BAD.glob("*.beh")))
def test_every_bad_file_gives_a_clean_answer(name: str) -> None:
    result = CliRunner().invoke(main, ["lint", str(BAD / name)])
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert result.exit_code in (0, 1, 2)
    assert "Traceback" not in result.stderr


def test_compile_writes_the_schedule(tmp_path: Path) -> None:
    out = tmp_path / "hello.json"
    assert beh("compile", HELLO, "-o", str(out))[0] == 0
    schedule = Schedule.from_json(out.read_text())
    assert out.read_text() == compile_file(HELLO).schedule.to_json()
    assert schedule.instances[0].is_plant


def test_compile_to_stdout_and_errors() -> None:
    code, out, _ = beh("compile", HELLO)
    assert code == 0 and json.loads(out)["format"] == 1
    code, out, err = beh("compile", str(BAD / "sense_cycle.beh"))
    assert code == 1 and out == "" and "E303" in err


def test_plan_prints_one_step_a_line() -> None:
    code, out, _ = beh("plan", HELLO)
    lines = out.splitlines()
    assert code == 0
    steps = [line for line in lines if not line.startswith("#") and "pass" not in line]
    assert len(steps) == len(compile_file(HELLO).schedule.steps)
    assert steps[0].split()[1:4] == ["sense", "plant", "plant_read"]
    assert steps[-1].split()[1:4] == ["control", "plant", "plant_write"]
    assert any(line.split()[3:5] == ["control", "relay[3]"] for line in steps)


def test_schema_is_the_json_schema_of_the_schedule() -> None:
    code, out, _ = beh("schema")
    document = json.loads(out)
    assert code == 0 and document["title"] == "Schedule"
    assert "steps" in document["properties"]
    code, out, _ = beh("schema", "--ast")
    assert code == 0 and json.loads(out)["title"] == "Module"


def test_lint_does_not_import_the_simulator() -> None:
    code = ("import sys\nfrom click.testing import CliRunner\nfrom behgraph.cli import main\n"
            f"CliRunner().invoke(main, ['lint', {HELLO!r}])\n"
            "heavy = [m for m in ('dartpy', 'numpy', 'matplotlib', 'behgraph.sim.world') "
            "if m in sys.modules]\nprint(heavy)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.strip() == "[]"
