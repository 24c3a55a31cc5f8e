"""`beh fmt`: canonical, idempotent, comments kept, program unchanged; --check, --diff, errors."""

from __future__ import annotations

import itertools
import random
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.authoring.formatter import FormatError, comments_of, format_text
from behgraph.cli import main
from behgraph.compiler.parse import parse_text

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(
    p for pattern in ("graphs/**/*.beh", "examples/**/*.beh") for p in ROOT.glob(pattern)
)
FIXTURES = sorted(ROOT.glob("tests/golden/*.beh"))
CORPUS_VALID = sorted(ROOT.glob("tests/**/valid/**/*.beh"))
ALL_FILES = SHIPPED + FIXTURES + CORPUS_VALID
BAD_FILES = sorted(ROOT.glob("tests/bad/**/*.beh"))


def _ids(paths: list[Path]) -> list[str]:
    return [str(p.relative_to(ROOT)) for p in paths]


def _without_spans(value: object) -> object:
    if isinstance(value, dict):
        return {k: _without_spans(v) for k, v in value.items() if not k.endswith("span")}
    if isinstance(value, list):
        return [_without_spans(v) for v in value]
    return value


def _ast(text: str) -> object:
    module, diagnostics = parse_text(text, "x.beh")
    assert module is not None, diagnostics
    return _without_spans(module.model_dump())


def test_there_are_shipped_files_to_check() -> None:
    assert len(SHIPPED) >= 2


@pytest.mark.parametrize("path", ALL_FILES, ids=_ids(ALL_FILES))
def test_formatting_is_idempotent_and_keeps_program_and_comments(path: Path) -> None:
    original = path.read_text(encoding="utf-8")
    formatted = format_text(original)
    assert format_text(formatted) == formatted
    assert _ast(formatted) == _ast(original)
    assert comments_of(formatted) == comments_of(original)


@pytest.mark.parametrize("path", BAD_FILES, ids=_ids(BAD_FILES))
def test_files_with_errors_are_refused_only_for_syntax_errors(path: Path) -> None:
    """A file the compiler's parser accepts is formatted whatever its other errors; one it
    rejects (syntax, nesting, encoding, unreadable) is left untouched with its diagnostics."""
    from behgraph.compiler.loader import read_source

    text, problem = read_source(str(path))
    module, _ = parse_text(text, str(path)) if text is not None else (None, [problem])
    if module is not None:
        assert text is not None
        formatted = format_text(text)
        assert format_text(formatted) == formatted
        assert _ast(formatted) == _ast(text)
        return
    before = path.read_bytes() if text is not None else None
    result = CliRunner().invoke(main, ["fmt", str(path)])
    unreadable = problem is not None and problem.code in ("E108", "E109")
    assert result.exit_code == (2 if unreadable else 1)  # 2: the file cannot be read at all
    assert re.search(r"error\[E\d{3}\]", result.stderr), result.stderr
    assert "Traceback" not in result.output
    if before is not None:
        assert path.read_bytes() == before


@pytest.mark.parametrize("path", SHIPPED + FIXTURES, ids=_ids(SHIPPED + FIXTURES))
def test_shipped_file_is_formatted(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert format_text(text) == text, f"run `beh fmt {path.relative_to(ROOT)}`"


def _mangle_line(line: str, rng: random.Random) -> str:
    """Change only whitespace: indentation, spacing, line breaks inside a statement."""
    code, comment = line, ""
    if '"' in line or "/*" in line or "*/" in line:
        return " " * rng.randint(0, 6) + line.strip()
    if "//" in line:
        code, comment = line.split("//", 1)
        comment = " " * rng.randint(1, 9) + "//" + comment
    code = code.strip()
    if not code:
        return " " * rng.randint(0, 6) + comment.strip()
    code = re.sub(r"\s*(->|=|,|:|>)\s*", lambda m: rng.choice(["", " ", "  "]) + m[1] + " ", code)
    code = re.sub(r" +", lambda m: " " * rng.randint(1, 3), code)
    if not comment and "->" in code and rng.random() < 0.5:
        code = code.replace("->", "->\n" + "\t" * rng.randint(0, 2), 1)
    return "\t" * rng.randint(0, 2) + code + comment


def _mangle(text: str, seed: int) -> str:
    rng = random.Random(seed)
    lines = [_mangle_line(line, rng) for line in text.splitlines()]
    return "\n".join(lines) + "\n" * rng.randint(1, 3)


@pytest.mark.parametrize("path", SHIPPED, ids=_ids(SHIPPED))
def test_mangled_copy_comes_back_as_the_formatted_original(path: Path) -> None:
    formatted = format_text(path.read_text(encoding="utf-8"))
    mangled = _mangle(formatted, seed=len(formatted))
    assert mangled != formatted
    assert format_text(mangled) == formatted


def test_layout_rules() -> None:
    source = (
        "rate 100   Hz ; levels a,b every 2;const X=[1,2]*-3;\n"
        'behaviour B{impl "x";param p:float(N)=2;sensor in s[6]:vec3(m);}\n'
        "b[6]=B( p = X [ $i ] )at a;b[*].s->c[2].t delayed;\n"
    )
    assert format_text(source) == (
        "rate 100 Hz;\n"
        "levels a, b every 2;\n"
        "const X = [1, 2] * -3;\n"
        "behaviour B {\n"
        '    impl "x";\n'
        "    param p: float (N) = 2;\n"
        "    sensor in s[6]: vec3 (m);\n"
        "}\n"
        "b[6] = B(p = X[$i]) at a;\n"
        "b[*].s -> c[2].t delayed;\n"
    )


def test_blank_lines_are_kept_but_collapsed_and_trimmed() -> None:
    source = "\n\nrate 1 Hz;\n\n\n\nlevels a;\nconst X = 1;\n\n\n"
    assert format_text(source) == "rate 1 Hz;\n\nlevels a;\nconst X = 1;\n"


def test_comments_stay_where_they_were() -> None:
    source = (
        "// leading\n"
        "rate 1 Hz; // trailing\n"
        "levels a;      // aligned with the line above\n"
        "\n"
        "behaviour B {\n"
        "// inside\n"
        'impl "x"; /* block */\n'
        "}\n"
        "a.b -> /* inline */ c.d;\n"
        "// last\n"
    )
    assert format_text(source) == (
        "// leading\n"
        "rate 1 Hz;  // trailing\n"
        "levels a;   // aligned with the line above\n"
        "\n"
        "behaviour B {\n"
        "    // inside\n"
        '    impl "x";  /* block */\n'
        "}\n"
        "a.b -> /* inline */ c.d;\n"
        "// last\n"
    )


def test_two_arbitration_clauses_go_on_their_own_lines() -> None:
    source = (
        "bal[*].foot_target -> plant.foot_targets[*] suppressed by gc[*].foot_target "
        "suppressed by step[*].foot_target for 3 cycles;\n"
        "walk.go -> drive.go inhibited by stop.halt for 0.05 s;\n"
    )
    assert format_text(source) == (
        "bal[*].foot_target -> plant.foot_targets[*]\n"
        "    suppressed by gc[*].foot_target\n"
        "    suppressed by step[*].foot_target for 3 cycles;\n"
        "walk.go -> drive.go inhibited by stop.halt for 0.05 s;\n"
    )


def test_long_argument_lists_put_one_argument_a_line() -> None:
    arguments = ", ".join(f"parameter_{k} = {k}" for k in range(8))
    formatted = format_text(f"x[6] = Type({arguments}) at walk;\n")
    lines = formatted.splitlines()
    assert lines[0] == "x[6] = Type("
    assert lines[1:-1] == [f"    parameter_{k} = {k}," for k in range(7)] + ["    parameter_7 = 7"]
    assert lines[-1] == ") at walk;"
    assert format_text(formatted) == formatted


def test_a_comment_inside_a_statement_keeps_the_statement_intact() -> None:
    source = "a.b -> // why\n  c.d;\n"
    formatted = format_text(source)
    assert formatted == "a.b ->  // why\n    c.d;\n"
    assert format_text(formatted) == formatted


def test_syntax_error_raises_with_position() -> None:
    with pytest.raises(FormatError) as caught:
        format_text("rate 100 Hz;\nlevels a b;\n")
    assert (caught.value.line, caught.value.column) == (2, 10)


def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_cli_rewrites_files_in_place(tmp_path: Path) -> None:
    path = _write(tmp_path, "a.beh", "rate 1  Hz;levels a;\n")
    result = CliRunner().invoke(main, ["fmt", str(path)])
    assert result.exit_code == 0, result.output
    assert path.read_text() == "rate 1 Hz;\nlevels a;\n"


def test_cli_check_lists_files_that_would_change_and_exits_1(tmp_path: Path) -> None:
    ugly = _write(tmp_path, "ugly.beh", "rate 1  Hz;\n")
    tidy = _write(tmp_path, "tidy.beh", "rate 1 Hz;\n")
    result = CliRunner().invoke(main, ["fmt", "--check", str(tmp_path)])
    assert result.exit_code == 1
    assert f"would reformat {ugly}" in result.stdout
    assert str(tidy) not in result.stdout
    assert ugly.read_text() == "rate 1  Hz;\n"
    assert CliRunner().invoke(main, ["fmt", "--check", str(tidy)]).exit_code == 0


CRLF_SOURCE = (
    "// a graph\r\nrate 1  Hz;levels a;\r\n/* two\r\n   lines */\r\nconst A = 1;  // one\r\n"
)


def test_a_crlf_file_keeps_its_line_ends_and_formats_once() -> None:
    formatted = format_text(CRLF_SOURCE)
    assert formatted == format_text(CRLF_SOURCE.replace("\r\n", "\n")).replace("\n", "\r\n")
    assert format_text(formatted) == formatted
    assert comments_of(formatted) == comments_of(CRLF_SOURCE)


def test_cli_check_passes_a_formatted_crlf_file(tmp_path: Path) -> None:
    # a Windows checkout (git's autocrlf) of a formatted file is formatted, not "would reformat"
    path = tmp_path / "win.beh"
    path.write_bytes(format_text(CRLF_SOURCE.replace("\r\n", "\n")).replace("\n", "\r\n").encode())
    result = CliRunner().invoke(main, ["fmt", "--check", str(path)])
    assert result.exit_code == 0, result.output
    messy = tmp_path / "messy.beh"
    messy.write_bytes(CRLF_SOURCE.encode())
    assert CliRunner().invoke(main, ["fmt", str(messy)]).exit_code == 0
    assert messy.read_bytes() == path.read_bytes()


def test_cli_skips_hidden_directories(tmp_path: Path) -> None:
    (tmp_path / ".venv").mkdir()
    hidden = _write(tmp_path / ".venv", "x.beh", "rate 1  Hz;\n")
    _write(tmp_path, "formatted.beh", "rate 1 Hz;\n")
    result = CliRunner().invoke(main, ["fmt", "--check", str(tmp_path)])
    assert result.exit_code == 0 and str(hidden) not in result.stdout


def test_cli_diff_prints_changes_and_writes_nothing(tmp_path: Path) -> None:
    path = _write(tmp_path, "a.beh", "rate 1  Hz;\n")
    result = CliRunner().invoke(main, ["fmt", "--diff", str(path)])
    assert result.exit_code == 0
    assert "-rate 1  Hz;" in result.stdout and "+rate 1 Hz;" in result.stdout
    assert path.read_text() == "rate 1  Hz;\n"


def test_cli_reports_a_file_it_cannot_write_and_formats_the_others(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # the OS refusing the write (a read-only directory; root ignores chmod, so it is staged)
    from behgraph import atomic

    locked = _write(tmp_path, "locked.beh", "rate 1  Hz;\n")
    other = _write(tmp_path, "other.beh", "rate 1  Hz;\n")
    write_text = atomic.write_text

    def refusing(path: Path, text: str, mode: int | None = None) -> None:
        if Path(path) == locked:
            raise PermissionError(13, "Permission denied", str(path))
        write_text(path, text, mode)

    monkeypatch.setattr(atomic, "write_text", refusing)
    result = CliRunner().invoke(main, ["fmt", str(tmp_path)])
    assert result.exit_code == 2, result.output
    assert f"{locked}: error: cannot write: Permission denied" in result.stderr
    assert isinstance(result.exception, SystemExit)  # an exit, not an uncaught error
    assert other.read_text() == "rate 1 Hz;\n" and locked.read_text() == "rate 1  Hz;\n"
    assert "1 file reformatted, 0 unchanged, 1 with errors left untouched" in result.stderr


def test_cli_leaves_a_file_with_syntax_errors_untouched_and_reports_it(tmp_path: Path) -> None:
    text = "rate 100 Hz;\nlevels a b;\n"
    path = _write(tmp_path, "bad.beh", text)
    result = CliRunner().invoke(main, ["fmt", str(path)])
    assert result.exit_code == 1
    assert f"{path}:2:10" in result.stderr
    assert "E001" in result.stderr
    assert "Traceback" not in result.output
    assert path.read_text() == text


def test_cli_reports_a_missing_file_without_traceback(tmp_path: Path) -> None:
    result = CliRunner().invoke(main, ["fmt", str(tmp_path / "missing.beh")])
    assert result.exit_code == 2  # unreadable: a usage error, as for every verb
    assert "E108" in result.stderr and "no such file" in result.stderr


def test_cli_refuses_a_directory_without_beh_files_as_check_does(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("not a graph\n")
    for check in ([], ["--check"]):
        result = CliRunner().invoke(main, ["fmt", *check, str(tmp_path)])
        assert result.exit_code == 2, result.output  # before: exit 0, "0 unchanged"
        assert f"no .beh files in {tmp_path}" in result.stderr
    checked = CliRunner().invoke(main, ["check", str(tmp_path)])
    assert checked.exit_code == 2 and "no .beh files" in checked.stderr


def test_cli_formats_stdin_to_stdout() -> None:
    result = CliRunner().invoke(main, ["fmt", "-"], input="rate 1  Hz;\n")
    assert result.exit_code == 0
    assert result.stdout == "rate 1 Hz;\n"


def _hooks() -> dict[str, str]:
    """id -> entry of .pre-commit-hooks.yaml (a flat list of mappings; no YAML library needed)."""
    hooks: dict[str, str] = {}
    current = ""
    for line in (ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8").splitlines():
        if line.startswith("- id:"):
            current = line.split(":", 1)[1].strip()
        elif line.strip().startswith("entry:"):
            hooks[current] = line.split(":", 1)[1].strip()
    return hooks


def test_pre_commit_hooks_run_lint_and_fmt_check(tmp_path: Path) -> None:
    hooks = _hooks()
    assert hooks["beh-lint"] == "beh lint"
    assert hooks["beh-fmt-check"] == "beh fmt --check"
    ugly = _write(tmp_path, "ugly.beh", "rate 1  Hz;\n")
    check = hooks["beh-fmt-check"].split()[1:]
    assert CliRunner().invoke(main, [*check, str(ugly)]).exit_code == 1
    assert CliRunner().invoke(main, [*hooks["beh-fmt"].split()[1:], str(ugly)]).exit_code == 0
    assert CliRunner().invoke(main, [*check, str(ugly)]).exit_code == 0


def _tokens(text: str) -> list[str]:
    from lark import Lark, Token

    from behgraph.compiler.parse import grammar_text

    parser = Lark(grammar_text(), parser="lalr", lexer="contextual", keep_all_tokens=True)
    return [str(t) for t in parser.parse(text).scan_values(lambda v: isinstance(v, Token))]


_SEPARATORS = [" ", "  ", "\n", "\t", "\n\n\n", " /* note */ ", " // note\n", "\n// own line\n"]


def _scramble(tokens: list[str], rng: random.Random) -> str:
    """The same tokens with random whitespace and comments between them (none next to a unit,
    whose characters the grammar reads as one token)."""
    out = [tokens[0]]
    for previous, token in itertools.pairwise(tokens):
        near_unit = previous == "(" and token not in ("(", ")") and not token[0].isalnum()
        choices = _SEPARATORS[:5] if near_unit or token == ")" else _SEPARATORS
        out.append(rng.choice(choices))
        out.append(token)
    return "".join(out) + "\n"


@pytest.mark.parametrize("path", SHIPPED, ids=_ids(SHIPPED))
def test_scrambled_whitespace_and_comments_format_safely(path: Path) -> None:
    """Random layouts, comments anywhere: program and comments survive, the output is stable."""
    tokens = _tokens(path.read_text(encoding="utf-8"))
    rng = random.Random(path.name)
    for _ in range(3):
        scrambled = _scramble(tokens, rng)
        formatted = format_text(scrambled)
        assert format_text(formatted) == formatted
        assert _ast(formatted) == _ast(scrambled)
        assert comments_of(formatted) == comments_of(scrambled)
