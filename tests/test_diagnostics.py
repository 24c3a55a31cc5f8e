"""Diagnostics: the bad-input corpus (tests/bad/), rustc-style rendering, the JSON form."""

from __future__ import annotations

import io
from pathlib import Path

import pytest
from rich.console import Console
from rich.text import Text

from behgraph.cli.common import print_diagnostics
from behgraph.compiler import compile_file, compile_text
from behgraph.compiler.diagnostics import CODES
from behgraph.compiler.parse import MAX_FILE_BYTES
from behgraph.compiler.pipeline import CompileResult
from behgraph.compiler.render import render, render_plain

BAD = Path(__file__).parent / "bad"
KNOWN_IMPLS = frozenset({"t.rig", "t.filter", "t.drive", "t.probe", "t.x"})


def corpus() -> list[tuple[str, str, str]]:
    rows = []
    for line in (BAD / "expected.txt").read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, code, position = line.split()
            rows.append((name, code, position))
    return rows


def test_corpus_is_large_and_complete() -> None:
    rows = corpus()
    assert len(rows) >= 40
    listed = {name for name, _, _ in rows}
    on_disk = {p.name for p in BAD.glob("*.beh")}
    assert listed == on_disk


SYNTAX_CODES = {"E001", "E002", "E003", "E005"}


def syntax_corpus() -> dict[str, list[tuple[str, str]]]:
    """The files whose listed diagnostics are syntax errors -> those, in reading order."""
    listed: dict[str, list[tuple[str, str]]] = {}
    for name, code, position in corpus():
        listed.setdefault(name, []).append((code, position))
    return {
        name: rows
        for name, rows in listed.items()
        if all(code in SYNTAX_CODES and position != "-" for code, position in rows)
    }


@pytest.mark.parametrize("name", sorted(syntax_corpus()))
def test_syntax_errors_are_exactly_the_listed_ones(name: str) -> None:
    """One broken statement gives one diagnostic; independent ones each give theirs."""
    result = compile_file(str(BAD / name), known_impls=KNOWN_IMPLS)
    found = [(d.code, f"{d.span.line}:{d.span.col}" if d.span else "-")
             for d in result.diagnostics]
    assert found == syntax_corpus()[name]


def test_the_corpus_has_files_with_several_syntax_errors() -> None:
    counts = sorted(len(rows) for rows in syntax_corpus().values())
    assert counts[0] == 1 and counts[-1] >= 3 and counts.count(1) >= 15


@pytest.mark.parametrize(("name", "code", "position"), corpus(), ids=lambda v: str(v))
def test_bad_input_gives_its_code_at_its_location(name: str, code: str, position: str) -> None:
    result = compile_file(str(BAD / name), known_impls=KNOWN_IMPLS)
    found = [(d.code, f"{d.span.line}:{d.span.col}" if d.span else "-")
             for d in result.diagnostics]
    assert any(c == code and position in ("-", p) for c, p in found), found
    assert "E999" not in {c for c, _ in found}
    if code.startswith("E"):
        assert not result.ok and result.schedule is None
    for diag in result.diagnostics:
        assert diag.code in CODES and diag.hint != ""
        render_plain(diag, result.sources)  # renders without raising


def test_every_error_has_a_hint() -> None:
    missing = []
    for name, code, _ in corpus():
        result = compile_file(str(BAD / name), known_impls=KNOWN_IMPLS)
        missing += [f"{name}: {d.code}" for d in result.diagnostics
                    if d.code == code and not d.hint]
    assert missing == []


def test_huge_file_is_refused_without_parsing(tmp_path: Path) -> None:
    path = tmp_path / "huge.beh"
    path.write_bytes(b"// " + b"x" * (MAX_FILE_BYTES + 10))
    (diag,) = compile_file(str(path)).diagnostics
    assert diag.code == "E006"


def test_many_errors_are_collected_in_one_pass() -> None:
    text = (BAD / "unknown_port.beh").read_text().replace(
        "at high;", "at hihg;").replace("Filter(alpha", "Filter(alpah")
    codes = [d.code for d in compile_text(text, "t.beh").diagnostics]
    assert {"E103", "E104", "E105"} <= set(codes)


def test_rendering_is_rustc_style() -> None:
    text = "rate 100 Hz;\nlevels low;\ngc[6] = GrondContact(index = $i) at low;\n"
    result = compile_text(text, "ex.beh")
    (diag,) = [d for d in result.diagnostics if d.code == "E101"]
    assert render_plain(diag, result.sources) == (
        "ex.beh:3:9: error[E101]: unknown behaviour type or group `GrondContact`\n"
        "  |\n"
        "3 | gc[6] = GrondContact(index = $i) at low;\n"
        "  |         ^^^^^^^^^^^^ not declared\n"
        "  = hint: declare it with `behaviour`, `plant` or `group`, or import the file that "
        "does\n")


def test_secondary_labels_show_their_own_lines() -> None:
    text = (BAD / "two_writers.beh").read_text()
    result = compile_text(text, "t.beh")
    (diag,) = [d for d in result.diagnostics if d.code == "E304"]
    shown = render_plain(diag, result.sources)
    assert "second writer" in shown and "first writer" in shown
    source_lines = [line for line in shown.splitlines() if line.split(" | ")[0].strip().isdigit()]
    assert len(source_lines) == 2


def test_json_record_fields() -> None:
    result = compile_text("levels a b;", "t.beh")
    (record,) = [d.to_record() for d in result.diagnostics]
    assert set(record) == {"file", "line", "col", "end_line", "end_col", "severity", "code",
                           "message", "hint", "notes"}
    assert (record["file"], record["line"], record["col"], record["severity"]) == (
        "t.beh", 1, 10, "error")


def test_codes_are_documented() -> None:
    doc = (Path(__file__).parent.parent / "docs" / "language.md").read_text()
    undocumented = [code for code in CODES if f"`{code}`" not in doc and f"| {code} |" not in doc]
    assert undocumented == []


def test_diagnostics_come_in_reading_order_root_file_first(tmp_path: Path) -> None:
    (tmp_path / "a_lib.beh").write_text('behaviour X { impl "t"; optional sensor in s: flaot; }\n')
    (tmp_path / "main.beh").write_text('import "a_lib.beh";\nconst C = nope;\n')
    files = [d.span.file for d in compile_file(str(tmp_path / "main.beh")).diagnostics]
    assert files[0].endswith("main.beh") and files[-1].endswith("a_lib.beh")


def rich_printed(result: CompileResult) -> str:
    """What `print_diagnostics` printed through rich before it wrote plain text itself."""
    out = io.StringIO()
    console = Console(file=out, highlight=False, soft_wrap=True)
    for diag in result.diagnostics:
        console.print(render(diag, result.sources), end="")
    return out.getvalue()


@pytest.mark.parametrize("name", [
    "three_syntax_errors.beh", "unknown_type.beh", "non_ascii_name.beh", "unterminated_string.beh",
    "binary.beh", "exploding_groups.beh", "two_writers.beh", "empty.beh",
])
def test_plain_diagnostics_off_a_terminal_are_what_rich_printed(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    result = compile_file(str(BAD / name), known_impls=KNOWN_IMPLS)
    assert result.diagnostics
    print_diagnostics(result)
    printed = capsys.readouterr().err
    assert printed == rich_printed(result)
    assert "\x1b[" not in printed


def test_forced_colour_still_goes_through_rich(capsys: pytest.CaptureFixture[str]) -> None:
    result = compile_file(str(BAD / "unknown_type.beh"), known_impls=KNOWN_IMPLS)
    print_diagnostics(result, color=True)
    assert "\x1b[" in capsys.readouterr().err


def test_a_highlighter_colours_the_quoted_source_line_without_changing_its_text() -> None:
    from behgraph.authoring.lexer import highlight_beh

    result = compile_file(str(BAD / "unknown_type.beh"), known_impls=KNOWN_IMPLS)
    diag = result.diagnostics[0]
    plain = render(diag, result.sources)
    coloured = render(diag, result.sources, highlight_beh)
    assert coloured.plain == plain.plain  # carets still line up
    source_line = plain.plain.splitlines()[2].split(" | ", 1)[1]
    start = coloured.plain.index(source_line)
    end = start + len(source_line)

    def styled_in_line(text: Text) -> int:
        return sum(1 for span in text.spans if start <= span.start < end and span.style)

    assert styled_in_line(plain) == 0 and styled_in_line(coloured) >= 2


def test_colour_on_a_terminal_highlights_the_source_lines(
    capsys: pytest.CaptureFixture[str],
) -> None:
    result = compile_file(str(BAD / "unknown_type.beh"), known_impls=KNOWN_IMPLS)
    print_diagnostics(result, color=True)
    coloured = capsys.readouterr().err
    out = io.StringIO()
    console = Console(file=out, force_terminal=True, highlight=False, soft_wrap=True)
    for diag in result.diagnostics:
        console.print(render(diag, result.sources), end="")
    assert coloured != out.getvalue()  # more colour than the unhighlighted rendering


def test_a_long_source_line_is_quoted_as_a_window_round_its_caret() -> None:
    """A diagnostic in the middle of a 180,000-character line quotes at most SHOWN_COLUMNS of
    it (marked `…` where cut), with the caret still under the offending text."""
    filler = ", ".join(["1"] * 30_000)
    text = f"const A = [{filler}, nope, {filler}];\n"
    (diag,) = [d for d in compile_text(text, "long.beh").diagnostics if d.code == "E107"]
    rendered = render_plain(diag, {"long.beh": text})
    source, caret = rendered.splitlines()[2:4]
    assert len(source) < 220 and source.count("…") == 2
    assert source[caret.index("^") :].startswith("nope")  # gutters have one width
