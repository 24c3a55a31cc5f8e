"""Diagnostics: the bad-input corpus (tests/bad/), rustc-style rendering, the JSON form."""

from __future__ import annotations

from pathlib import Path

import pytest

from behgraph.compiler import compile_file, compile_text
from behgraph.compiler.diagnostics import CODES
from behgraph.compiler.parse import MAX_FILE_BYTES
from behgraph.compiler.render import render_plain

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
