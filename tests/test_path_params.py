"""`path` parameters (compiler/paths.py): a file a .beh file names, resolved like an import,
held to the file-access policy when the graph compiles (E121 refused, E122 missing), recorded
relative to the graph's root, joined to the root again by the executor (docs/language.md,
"Path parameters")."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any, ClassVar

import pytest
from click.testing import CliRunner

from behgraph.cli import main
from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.overrides import Overrides
from behgraph.compiler.pipeline import CompileResult
from behgraph.compiler.pipeline import compile_file as compile_any
from behgraph.compiler.schedule import Schedule
from behgraph.runtime.behaviour import Behaviour
from behgraph.runtime.bind_checks import BindError
from behgraph.runtime.executor import Executor
from behgraph.runtime.plant import Plant
from behgraph.runtime.registry import Registry

SECRET = "root:x:0:0:the-secret-first-line"

HEADER = 'rate 100 Hz;\nlevels top;\nplant P { impl "t.rig"; }\nplant = P();\n'
IMPLS = frozenset({"test.reader", "t.rig"})
READER = """
behaviour Reader {
    impl "test.reader";
    param robot: PARAM_TYPE = "";
    control out out: float;
}
"""


def reader_decl(param_type: str = "path") -> str:
    return READER.replace("PARAM_TYPE", param_type)


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """tmp/project (a checkout: pyproject.toml) with graphs/, robots/robot.toml and
    lib/reader.beh; tmp/outside/secret.toml beside it."""
    root = tmp_path / "project"
    for folder in ("graphs", "robots", "lib"):
        (root / folder).mkdir(parents=True)
    (root / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    (root / "robots" / "robot.toml").write_text("# a robot\n")
    (root / "lib" / "reader.beh").write_text(reader_decl())
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "secret.toml").write_text(SECRET + "\n")
    return root


def graph(project: Path, robot: str, name: str = "main.beh") -> Path:
    path = project / "graphs" / name
    path.write_text(
        'import "../lib/reader.beh";\n'
        + HEADER
        + f"const ROBOT = {robot};\n"
        + "r = Reader(robot = ROBOT) at top;\n"
    )
    return path


def compile_file(path: str, **options: Any) -> CompileResult:
    return compile_any(path, known_impls=IMPLS, **options)


def recorded(result: CompileResult) -> tuple[str, list[str]]:
    assert result.ok, [(d.code, d.message) for d in result.errors]
    assert result.schedule is not None
    instance = next(i for i in result.schedule.instances if not i.is_plant)
    value = instance.params["robot"]
    assert isinstance(value, str)
    return value, instance.paths


def errors(result: CompileResult) -> list[tuple[str, str, int, int]]:
    return [
        (
            d.code,
            d.span.file if d.span else "",
            d.span.line if d.span else 0,
            d.span.col if d.span else 0,
        )
        for d in result.errors
    ]


# ---- resolving and recording ------------------------------------------------------------------


def test_a_path_is_relative_to_the_file_that_writes_it_and_recorded_relative_to_the_root(
    project: Path,
) -> None:
    result = compile_file(str(graph(project, '"../robots/robot.toml"')))
    assert recorded(result) == ("robots/robot.toml", ["robot"])


def test_a_path_through_a_group_parameter_is_resolved_once_where_it_was_written(
    project: Path,
) -> None:
    (project / "lib" / "wrapper.beh").write_text(
        'import "reader.beh";\n'
        "group Wrapper {\n"
        '    param robot: path = "";\n'
        "    inner = Reader(robot = robot) at top;\n"
        "}\n"
    )
    main_file = project / "graphs" / "main.beh"
    main_file.write_text(
        'import "../lib/wrapper.beh";\n' + HEADER + 'w = Wrapper(robot = "../robots/robot.toml");\n'
    )
    assert recorded(compile_file(str(main_file))) == ("robots/robot.toml", ["robot"])


def test_a_path_in_an_imported_constant_is_relative_to_the_file_declaring_it(
    project: Path,
) -> None:
    deep = project / "lib" / "deep"
    deep.mkdir()
    (deep / "robots.beh").write_text('const ROBOT_FILE = "../../robots/robot.toml";\n')
    main_file = project / "graphs" / "main.beh"
    main_file.write_text(
        'import "../lib/reader.beh";\nimport "../lib/deep/robots.beh";\n'
        + HEADER
        + "r = Reader(robot = ROBOT_FILE) at top;\n"
    )
    assert recorded(compile_file(str(main_file))) == ("robots/robot.toml", ["robot"])


def test_the_empty_path_is_no_file_and_is_not_listed(project: Path) -> None:
    assert recorded(compile_file(str(graph(project, '""')))) == ("", [])


def test_a_schedule_with_paths_is_byte_identical_from_two_checkouts(
    project: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    graph(project, '"../robots/robot.toml"')
    copy = shutil.copytree(project, tmp_path / "elsewhere" / "checkout")
    texts = []
    for checkout in (project, copy):
        monkeypatch.chdir(checkout)
        result = compile_file("graphs/main.beh")
        assert result.schedule is not None
        texts.append(result.schedule.to_json())
    assert texts[0] == texts[1] and '"robots/robot.toml"' in texts[0]


def test_a_path_found_in_a_search_path_directory_is_recorded_absolute(
    project: Path, tmp_path: Path
) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    (shared / "other.toml").write_text("# another robot\n")
    result = compile_file(
        str(graph(project, '"other.toml"')), access=FileAccess(search_path=(str(shared),))
    )
    assert recorded(result) == (str((shared / "other.toml").resolve()), ["robot"])


# ---- the policy -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "robot", ['"../../outside/secret.toml"', "ABSOLUTE"], ids=["escape", "absolute"]
)
def test_a_path_leaving_the_root_is_e121_at_the_literal_and_never_quoted(
    project: Path, robot: str
) -> None:
    secret = project.parent / "outside" / "secret.toml"
    robot = robot.replace("ABSOLUTE", f'"{secret}"')
    main_file = graph(project, robot)
    result = compile_file(str(main_file))
    assert errors(result) == [("E121", str(main_file), 6, 15)]
    assert "outside the graph's directory" in result.errors[0].message
    assert "secret.toml" in result.errors[0].message
    assert result.errors[0].labels[0].message == "given to `robot` here"
    output = CliRunner().invoke(main, ["lint", str(main_file)]).output
    assert "E121" in output and "^" in output and "--allow-outside" in output
    assert SECRET not in output and "Traceback" not in output


def test_allow_outside_admits_the_file_and_records_it_absolute(project: Path) -> None:
    secret = (project.parent / "outside" / "secret.toml").resolve()
    result = compile_file(
        str(graph(project, '"../../outside/secret.toml"')), access=FileAccess(allow_outside=True)
    )
    assert recorded(result) == (str(secret), ["robot"])


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="FIFOs are POSIX")
def test_a_fifo_or_a_directory_is_e121_and_nothing_blocks(project: Path) -> None:
    os.mkfifo(project / "robots" / "pipe.toml")
    for robot in ('"../robots/pipe.toml"', '"../robots"'):
        result = compile_file(str(graph(project, robot)))
        assert [code for code, *_ in errors(result)] == ["E121"]
        assert "not a regular file" in result.errors[0].message


def test_a_missing_file_is_e122_with_the_rule_in_the_hint(project: Path) -> None:
    result = compile_file(str(graph(project, '"robots/robot.toml"')))  # not relative to graphs/
    assert [code for code, *_ in errors(result)] == ["E122"]
    assert "does not exist" in result.errors[0].message
    assert "relative to the file that writes it" in (result.errors[0].hint or "")


def test_a_string_parameter_is_not_a_path_and_is_not_checked(project: Path) -> None:
    (project / "lib" / "reader.beh").write_text(reader_decl("string"))
    result = compile_file(str(graph(project, '"/no/such/file"')))
    assert recorded(result) == ("/no/such/file", [])


def test_a_path_parameter_cannot_be_an_array(project: Path) -> None:
    (project / "lib" / "reader.beh").write_text(reader_decl("path[2]"))
    result = compile_file(str(graph(project, '""')))
    assert [(d.code, d.message) for d in result.errors] == [
        ("E201", "a path parameter cannot be an array")
    ]


# ---- the command line -------------------------------------------------------------------------


def test_a_command_line_path_is_relative_to_the_current_directory_and_allowed(
    project: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(project.parent / "outside")
    main_file = graph(project, '""')
    result = compile_file(str(main_file), overrides=Overrides(defines={"ROBOT": '"secret.toml"'}))
    assert recorded(result) == (str(Path("secret.toml").resolve()), ["robot"])
    missing = compile_file(str(main_file), overrides=Overrides(defines={"ROBOT": '"nope.toml"'}))
    assert errors(missing) == [("E122", "<command line>", 1, 10)]
    assert "command line is relative to the current directory" in (missing.errors[0].hint or "")


def test_a_set_path_is_a_command_line_path(project: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(project)
    result = compile_file(
        str(graph(project, '""')), overrides=Overrides(sets={"r.robot": '"robots/robot.toml"'})
    )
    assert recorded(result) == ("robots/robot.toml", ["robot"])


def test_beh_lint_robot_sugar_resolves_against_the_current_directory() -> None:
    result = CliRunner().invoke(
        main, ["lint", "graphs/lauron.beh", "-D", 'ROBOT="robots/arachne/arachne.urdf"']
    )
    assert result.exit_code == 0, result.output


# ---- the runtime ------------------------------------------------------------------------------


class ReadsAFile(Behaviour):
    path_params = frozenset({"robot"})
    seen: ClassVar[list[str]] = []

    def setup(self) -> None:
        ReadsAFile.seen.append(self.params.robot)


def bind(schedule: Schedule, root: str | None = None) -> None:
    registry = Registry({"test.reader": ReadsAFile, "t.rig": Plant}, use_catalogs=False)
    Executor(schedule, Plant(), registry=registry, root=root)


def test_the_executor_gives_the_behaviour_the_path_joined_to_the_graphs_root(
    project: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(project)
    graph(project, '"../robots/robot.toml"')
    result = compile_file("graphs/main.beh")
    assert result.schedule is not None
    ReadsAFile.seen.clear()
    bind(result.schedule)
    bind(result.schedule, root=str(tmp_path))
    assert ReadsAFile.seen == [
        str(project.resolve() / "robots" / "robot.toml"),
        str(tmp_path / "robots" / "robot.toml"),
    ]


def test_a_file_parameter_the_graph_declares_string_does_not_bind(project: Path) -> None:
    (project / "lib" / "reader.beh").write_text(reader_decl("string"))
    result = compile_file(str(graph(project, '"../robots/robot.toml"')))
    assert result.schedule is not None
    with pytest.raises(BindError, match="does not declare it `path`"):
        bind(result.schedule)
    empty = compile_file(str(graph(project, '""')))
    assert empty.schedule is not None
    bind(empty.schedule)  # "" names no file: nothing to check
