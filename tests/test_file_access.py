"""The file-access policy (compiler/file_access.py): what a .beh file may make `beh` read.

Imports and the robot file: only regular files, never blocking, bounded, inside the graph's
root directory or the search path (`-I DIR`) unless `--allow-outside`; a refused file is named,
never quoted (docs/language.md, "Imports")."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.compiler.file_access import FileAccess, project_root
from behgraph.compiler.parse import MAX_FILE_BYTES
from behgraph.compiler.pipeline import compile_file
from behgraph.robot.config import RobotConfig, RobotConfigError
from hostile_fixtures import compiled

SECRET = "root:x:0:0:the-secret-first-line"
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """tmp/project/graph/ (the graph's directory) beside tmp/outside/secret.beh."""
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "secret.beh").write_text(SECRET + "\n")
    (tmp_path / "outside" / "lib.beh").write_text("const FROM_LIB = 1;\n")
    graph = tmp_path / "project" / "graph"
    graph.mkdir(parents=True)
    return graph


def lint(graph: Path, text: str, *access: str) -> tuple[int, str]:
    main_file = graph / "main.beh"
    main_file.write_text(text)
    result = CliRunner().invoke(main, ["lint", *access, str(main_file)])
    assert "Traceback" not in result.output
    return result.exit_code, result.output


def codes(path: Path, access: FileAccess | None = None) -> list[tuple[str, int]]:
    found = compiled(lambda: compile_file(str(path), access=access))
    return [(code, line) for code, _, line, _, _ in found if code.startswith("E")]


def test_an_escaping_import_is_refused_and_not_quoted(project: Path) -> None:
    """`import "../../../../etc/shadow";` was read and its line 1 quoted in the diagnostic."""
    code, output = lint(project, 'import "../../outside/secret.beh";\n')
    assert code == 1 and "E120" in output and "secret.beh" in output
    assert SECRET not in output


def test_an_absolute_import_is_refused(project: Path) -> None:
    target = project.parent.parent / "outside" / "lib.beh"
    code, output = lint(project, f'import "{target}";\nconst A = FROM_LIB;\n')
    assert code == 1 and "E120" in output and "absolute" in output


def test_allow_outside_reads_anywhere(project: Path) -> None:
    target = project.parent.parent / "outside" / "lib.beh"
    text = f'import "{target}";\nimport "../../outside/lib.beh";\nconst A = FROM_LIB;\n'
    code, output = lint(project, text, "--allow-outside")
    assert code == 0, output


def test_the_search_path_is_looked_in_after_the_importing_files_directory(project: Path) -> None:
    library = project.parent.parent / "outside"
    code, output = lint(project, 'import "lib.beh";\nconst A = FROM_LIB;\n', "-I", str(library))
    assert code == 0, output
    code, output = lint(project, 'import "lib.beh";\nconst A = FROM_LIB;\n')
    assert code == 1 and "E108" in output  # without -I: not found
    # inside a search-path directory, `..` may not leave it either
    code, output = lint(project, 'import "../secret.beh";\n', "-I", str(library / "."))
    assert code == 1 and "E120" in output and SECRET not in output


def test_compile_file_takes_the_policy_as_a_parameter(project: Path) -> None:
    main_file = project / "main.beh"
    main_file.write_text('import "lib.beh";\nconst A = FROM_LIB;\n')
    library = str(project.parent.parent / "outside")
    assert codes(main_file) == [("E108", 1)]
    assert codes(main_file, FileAccess(search_path=(library,))) == []


def test_a_symlink_out_of_the_root_is_refused(project: Path) -> None:
    os.symlink(project.parent.parent / "outside" / "secret.beh", project / "link.beh")
    code, output = lint(project, 'import "link.beh";\n')
    assert code == 1 and "E120" in output and SECRET not in output


def test_a_fifo_import_is_refused_without_blocking(project: Path) -> None:
    """Importing a FIFO (or `/dev/stdin`) hung forever."""
    os.mkfifo(project / "pipe.beh")
    (project / "main.beh").write_text('import "pipe.beh";\n')
    assert codes(project / "main.beh") == [("E120", 1)]


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/stdin", "/dev/null"])
def test_devices_are_refused_even_when_outside_is_allowed(project: Path, device: str) -> None:
    (project / "main.beh").write_text(f'import "{device}";\n')
    assert codes(project / "main.beh", FileAccess(allow_outside=True)) == [("E120", 1)]


def test_a_directory_import_is_refused(project: Path) -> None:
    (project / "sub.beh").mkdir()
    (project / "main.beh").write_text('import "sub.beh";\n')
    assert codes(project / "main.beh") == [("E120", 1)]


@pytest.mark.parametrize("empty", ["", "  "])
def test_an_empty_import_path_names_no_file(project: Path, empty: str) -> None:
    """It resolved to the importing file's directory: "refused: not a regular file (a
    directory)", which named nothing the user wrote."""
    (project / "main.beh").write_text(f'const A = 1;\nimport "{empty}";\n')
    found = compiled(lambda: compile_file(str(project / "main.beh")))
    assert [(code, line, col) for code, _, line, col, _ in found] == [("E108", 2, 1)]
    assert "names no file (an empty path)" in found[0][4] and 'import "lib.beh";' in found[0][4]


def test_an_oversized_import_is_refused_after_a_bounded_read(project: Path) -> None:
    (project / "big.beh").write_bytes(b"// " + b"x" * MAX_FILE_BYTES)
    (project / "main.beh").write_text('import "big.beh";\n')
    assert codes(project / "main.beh") == [("E006", 1)]


def test_the_root_is_the_project_holding_the_graph(tmp_path: Path) -> None:
    """A checkout (`.git` or `pyproject.toml`) is one root: the shipped examples import
    `../graphs/plant.beh`; without a marker the graph's own directory is the root."""
    assert project_root(str(ROOT / "examples")) == str(ROOT)
    assert codes(ROOT / "examples" / "hello.beh") == []
    (tmp_path / "pyproject.toml").write_text("")
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "l.beh").write_text("const L = 1;\n")
    (tmp_path / "g").mkdir()
    (tmp_path / "g" / "main.beh").write_text('import "../lib/l.beh";\nconst A = L;\n')
    assert codes(tmp_path / "g" / "main.beh") == []


def test_the_robot_file_is_read_by_the_same_policy(tmp_path: Path) -> None:
    """`/dev/zero` as a robot file read 2 GB, then MemoryError; a FIFO hung."""
    os.mkfifo(tmp_path / "robot.toml")
    for path in ("/dev/zero", str(tmp_path / "robot.toml"), str(tmp_path)):
        with pytest.raises(RobotConfigError, match="not a regular file"):
            RobotConfig.from_toml(path)
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * (2 << 20) + "\n")
    with pytest.raises(RobotConfigError, match="larger than"):
        RobotConfig.from_toml(big)


def test_a_fifo_named_on_the_command_line_is_refused_without_blocking(tmp_path: Path) -> None:
    """`beh lint FIFO` opened the root file normally and waited forever for a writer."""
    fifo = tmp_path / "graph.beh"
    os.mkfifo(fifo)
    run = subprocess.run(
        [sys.executable, "-m", "behgraph.cli", "lint", str(fifo)],
        capture_output=True,
        text=True,
        timeout=60,
        env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
    )
    assert run.returncode == 2
    assert (
        "E108" in run.stderr + run.stdout
        and "not a regular file (a FIFO)" in run.stdout + run.stderr
    )
    assert "Traceback" not in run.stderr


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/null"])
def test_a_device_named_on_the_command_line_is_refused(device: str) -> None:
    result = compile_file(device)
    assert result.unreadable and [d.code for d in result.diagnostics] == ["E108"]
    assert "not a regular file (a device)" in result.diagnostics[0].message


def test_beh_run_takes_the_search_path_too(tmp_path: Path) -> None:
    """A graph whose imports are found only through `-I DIR` runs with `beh run -I DIR`, as it
    lints with `beh lint -I DIR`; without it the run stops at the located import error."""
    hello = (ROOT / "examples" / "hello.beh").read_text(encoding="utf-8")
    graph = tmp_path / "hello.beh"
    graph.write_text(hello.replace('"../graphs/plant.beh"', '"plant.beh"'), encoding="utf-8")
    run = ["run", str(graph), "--seconds", "0.05"]
    refused = CliRunner().invoke(main, run)
    assert refused.exit_code == 1 and "plant.beh" in refused.output
    found = CliRunner().invoke(main, [*run, "-I", str(ROOT / "graphs")])
    assert found.exit_code == 0, found.output
    assert "Traceback" not in refused.output + found.output
