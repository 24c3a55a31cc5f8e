"""Every `beh` verb answers the same problem with the same exit status (0 ok, 1 errors,
2 usage or unreadable), reads `-` as stdin, and has help with an example."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import COMMANDS, main

ROOT = Path(__file__).parent.parent
HELLO = str(ROOT / "examples" / "hello.beh")
LIBRARY = str(ROOT / "graphs" / "plant.beh")
BAD = ROOT / "tests" / "bad"
FILE_VERBS = ("lint", "compile", "plan", "graph", "fmt", "run")


def beh(*args: str, stdin: bytes | str | None = None) -> tuple[int, str, str]:
    result = CliRunner().invoke(main, list(args), input=stdin)
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    assert "Traceback" not in result.output
    return result.exit_code, result.stdout, result.stderr


@pytest.mark.parametrize("verb", FILE_VERBS)
def test_a_missing_file_is_a_usage_error_in_every_verb(verb: str, tmp_path: Path) -> None:
    code, _, err = beh(verb, str(tmp_path / "missing.beh"))
    assert code == 2 and "missing.beh" in err


@pytest.mark.parametrize("verb", ("lint", "compile", "plan", "graph", "fmt"))
def test_a_symlink_loop_is_a_usage_error_in_every_verb(verb: str) -> None:
    code, _, err = beh(verb, str(BAD / "symlink_loop.beh"))
    assert code == 2 and "E109" in err


@pytest.mark.parametrize("verb", ("compile", "plan", "graph", "run"))
def test_a_library_file_says_it_has_no_schedule(verb: str) -> None:
    code, _, err = beh(verb, LIBRARY)
    assert code == 1
    assert "a library file (no graph) has no schedule" in err


def test_run_says_what_compile_says_for_an_empty_file(tmp_path: Path) -> None:
    empty = tmp_path / "empty.beh"
    empty.write_text("")
    compiled, run = beh("compile", str(empty)), beh("run", str(empty), "--seconds", "0.05")
    assert compiled[0] == run[0] == 1
    assert "W001" in run[2] and "a library file (no graph) has no schedule" in run[2]


@pytest.mark.parametrize("verb", ("compile", "graph"))
def test_an_unwritable_output_is_a_usage_error(verb: str, tmp_path: Path) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("")
    code, _, err = beh(verb, HELLO, "-o", str(blocker / "out.dot"))
    assert code == 2 and "cannot write" in err


@pytest.mark.parametrize("verb", ("compile", "graph"))
def test_an_output_naming_a_directory_is_refused(verb: str, tmp_path: Path) -> None:
    code, _, err = beh(verb, HELLO, "-o", str(tmp_path / "dir.html") + "/")
    assert code == 2 and "is a directory" in err
    assert not (tmp_path / "dir.html").exists()


def test_compile_to_dash_is_stdout_and_no_file_is_named_dash(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    code, out, _ = beh("compile", HELLO, "-o", "-")
    assert code == 0 and out == beh("compile", HELLO)[1] and out.startswith("{")
    assert not (tmp_path / "-").exists()


def test_a_verb_writing_files_refuses_dash_as_an_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    code, _, err = beh("graph", HELLO, "--format", "dot", "-o", "-")
    assert code == 2 and "-o -: give a file name" in err
    assert not (tmp_path / "-").exists()


def test_graph_usage_errors_exit_2(tmp_path: Path) -> None:
    assert beh("graph", HELLO, "--level", "nosuch")[0] == 2
    assert beh("graph", HELLO, "-o", str(tmp_path / "x.txt"))[0] == 2


@pytest.mark.parametrize("verb", ("lint", "compile", "plan", "graph"))
def test_stdin_is_read_for_a_dash(verb: str) -> None:
    text = Path(HELLO).read_text().replace('"../graphs/', f'"{ROOT}/graphs/')
    code, _, _ = beh(verb, "-", stdin=text)
    assert code == 0
    code, _, err = beh(verb, "-", stdin="rate 100 Hz;\nlevels a;\nplant = Nothing();\n")
    assert code == 1 and "<stdin>:3:" in err and "E101" in err


@pytest.mark.parametrize("verb", ("lint", "compile", "fmt"))
def test_invalid_utf8_on_stdin_is_e004_as_for_a_file(verb: str) -> None:
    code, _, err = beh(verb, "-", stdin=b"rate 1 Hz;\n\xff\n")
    assert code == 1
    assert "<stdin>:2:1: error[E004]" in err and "\\udc" not in err


def test_lint_walks_directories_skipping_hidden_ones(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / ".hidden").mkdir()
    (tmp_path / "sub" / "a.beh").write_text("const A = 1;\n")
    (tmp_path / ".hidden" / "broken.beh").write_text("this is not beh\n")
    (tmp_path / "notes.txt").write_text("ignored\n")
    code, _, err = beh("lint", str(tmp_path))
    assert code == 0, err
    assert err.splitlines()[-1] == "checked 1 file: clean"
    assert beh("check", str(tmp_path / ".hidden"))[0] == 1  # asked for by name: checked
    (tmp_path / "empty").mkdir()
    code, _, err = beh("lint", str(tmp_path / "empty"))
    assert code == 2 and "no .beh files" in err


def test_lint_reports_a_broken_catalog_instead_of_silently_skipping_e110(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import behgraph.catalogs

    def broken() -> frozenset[str]:
        raise ImportError("no module named 'thirdparty'")

    monkeypatch.setattr(behgraph.catalogs, "implementation_names", broken)
    code, _, err = beh("lint", HELLO)
    assert code == 0
    assert "implementation catalogs could not be loaded" in err and "thirdparty" in err


def test_compile_prints_a_count_line_with_warnings(tmp_path: Path) -> None:
    path = tmp_path / "warn.beh"
    text = Path(HELLO).read_text().replace('"../graphs/', '"')
    path.write_text(text + "const UNUSED = 1;\n")
    code, out, err = beh("compile", "-I", str(ROOT / "graphs"), str(path))
    assert code == 0 and out.startswith("{")
    assert err.splitlines()[-1] == f"{path}: 1 warning"


@pytest.mark.parametrize("verb", sorted(COMMANDS))
def test_every_verb_has_help_with_an_example(verb: str) -> None:
    code, out, _ = beh(verb, "--help")
    assert code == 0 and "Example" in out


def test_experiment_help_shows_a_name_metavar() -> None:
    out = beh("experiment", "--help")[1]
    assert "NAME" in out.splitlines()[0] and "{" not in out.splitlines()[0]


def test_fmt_check_help_says_it_exits_1() -> None:
    assert "exit 1 if any" in " ".join(beh("fmt", "--help")[1].split())


@pytest.mark.parametrize("module", ("behgraph", "behgraph.cli"))
def test_python_dash_m_runs_beh(module: str) -> None:
    run = subprocess.run(
        [sys.executable, "-m", module, "lint", "--quiet", HELLO], capture_output=True, text=True
    )
    assert run.returncode == 0 and run.stderr == ""
    run = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.startswith("Usage: beh ")


@pytest.mark.parametrize(
    "args",
    [
        ["run", "graphs/lauron.beh", "--seed", "abc"],
        ["experiment", "terrain", "--seeds", "x"],
        ["sweep", "graphs/lauron.beh", "--jobs", "1.5"],
        ["graph", "examples/hello.beh", "--depth", "two"],
    ],
)
def test_a_count_that_is_not_a_whole_number_says_so(args: list[str]) -> None:
    code, _, err = beh(*args)
    assert code == 2 and "is not a valid integer." in err, err  # was "integer range"


@pytest.mark.parametrize(
    "args",
    [
        ["lint", ""],
        ["fmt", ""],
        ["compile", ""],
        ["plan", ""],
        ["graph", ""],
        ["run", ""],
        ["replay", ""],
        ["view", "", "-o", "x.rrd"],
        ["export", "", "--to", "csv", "-o", "x.csv"],
        ["sweep", ""],
    ],
    ids=lambda a: a[0],
)
def test_an_empty_path_is_a_usage_error_not_the_current_directory(
    args: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`beh fmt "$FILE"` with FILE unset read `''` as `.` and rewrote every .beh file below the
    current directory; `beh lint ''` checked them all."""
    sloppy = tmp_path / "sloppy.beh"
    sloppy.write_text("const  A =1 ;\n")
    monkeypatch.chdir(tmp_path)
    code, _, err = beh(*args)
    assert code == 2, err
    assert "an empty path names no file" in err
    assert sloppy.read_text() == "const  A =1 ;\n"


@pytest.mark.parametrize("verb", ("compile", "graph"))
def test_an_empty_output_name_is_refused_as_empty(verb: str) -> None:
    code, _, err = beh(verb, HELLO, "-o", "")
    assert code == 2 and "-o '': an empty path names no file" in err and "directory" not in err


def test_a_missing_import_of_stdin_says_imports_are_from_the_current_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`beh lint - < graphs/lauron.beh` outside graphs/ said "an import is relative to the
    file that contains it", and standard input is no file."""
    monkeypatch.chdir(tmp_path)
    code, _, err = beh("lint", "-", stdin='import "plant.beh";\n')
    assert code == 1 and "no such file `plant.beh`" in err
    assert f"`<stdin>` imports relative to the current directory (`{tmp_path}`)" in err
