"""The language server's features on analyses made in process (tests/test_lsp.py drives the
same through the real server over stdio): hover of priority modules and arbitration clauses,
completion contexts, the outline, semantic tokens, diagnostics of imported files, the symbol
table behind navigation, and the parse cache behind the fast re-check."""

from __future__ import annotations

from pathlib import Path

import pytest
from lsprotocol import types

from behgraph.compiler.loader import ParseCache
from behgraph.compiler.pipeline import compile_text
from behgraph.lsp.completion import complete
from behgraph.lsp.diagnostics import diagnostics_for
from behgraph.lsp.documents import Analysis, OpenFiles
from behgraph.lsp.hover import hover_text
from behgraph.lsp.navigation import RenameRefused, check_rename, references
from behgraph.lsp.outline import TOKEN_TYPES, document_symbols, semantic_tokens

LIB = """\
// shared types
plant Robot {
    impl "sim.lauron";
    control in target: float (rad);
    sensor out angle: float (rad);
}
behaviour Follow {
    impl "walking.balance_dof";
    param gain: float = 1.0;
    sensor in angle: float (rad);  // what the robot measures
    control out target: float (rad);
}
"""
GRAPH = """\
import "lib.beh";
rate 100 Hz;
levels low, high at 50 Hz;
group Pair {
    param g: float;
    a = Follow(gain = g) at low;
    export angle = a.angle;
    export target = a.target;
}
plant = Robot();
slow = Follow() at high;
fast = Follow(gain = 3.0) at low;
pair = Pair(g = 2.0);
priority winner: control float (rad) = slow > fast;
plant.angle -> slow.angle;
plant.angle -> fast.angle;
plant.angle -> pair.angle;
slow.target -> winner.slow;
fast.target -> winner.fast;
winner.out -> plant.target suppressed by pair.target for 0.05 s;
"""


@pytest.fixture
def files(tmp_path: Path) -> OpenFiles:
    (tmp_path / "lib.beh").write_text(LIB)
    (tmp_path / "graph.beh").write_text(GRAPH)
    opened = OpenFiles({"sim.lauron", "walking.balance_dof", "walking.step"})
    opened.open(str(tmp_path / "graph.beh"), GRAPH)
    return opened


def graph(files: OpenFiles, tmp_path: Path) -> Analysis:
    return files.check(str(tmp_path / "graph.beh"))


def at(text: str, needle: str, offset: int = 0) -> tuple[int, int]:
    """1-based (line, column) of `needle` (+ offset) in `text`."""
    index = text.index(needle) + offset
    return text.count("\n", 0, index) + 1, index - (text.rfind("\n", 0, index) + 1) + 1


def test_the_example_is_clean(files: OpenFiles, tmp_path: Path) -> None:
    assert diagnostics_for(graph(files, tmp_path)) == []


def test_hover_on_a_priority_module_lists_its_slots_in_order(
    files: OpenFiles, tmp_path: Path
) -> None:
    text = hover_text(graph(files, tmp_path), *at(GRAPH, "winner:"))
    assert text is not None and "`slow` > `fast`" in text


def test_hover_on_a_suppression_gives_its_timeout_in_cycles(
    files: OpenFiles, tmp_path: Path
) -> None:
    text = hover_text(graph(files, tmp_path), *at(GRAPH, "suppressed by"))
    assert text is not None and "**suppression**" in text
    assert "for 5 base cycles" in text  # 0.05 s at 100 Hz


def test_hover_on_an_instance_gives_its_level_rate_and_values(
    files: OpenFiles, tmp_path: Path
) -> None:
    slow = hover_text(graph(files, tmp_path), *at(GRAPH, "slow ="))
    assert slow is not None and "level `high`, 50 Hz (every 2 base cycles)" in slow
    assert "| `gain` | `1` |" in slow  # the default
    port = hover_text(graph(files, tmp_path), *at(GRAPH, "slow.angle", 5))
    assert port is not None and "what the robot measures" in port  # the trailing comment


def test_completion_knows_the_context(files: OpenFiles, tmp_path: Path) -> None:
    analysis = graph(files, tmp_path)
    impls = ["walking.step", "sim.lauron"]

    def labels(typed: str) -> list[str]:
        text = GRAPH + typed
        line = text.count("\n") + 1
        col = len(text) - text.rfind("\n")
        return [item.label for item in complete(analysis, text, line, col, impls)]

    assert sorted(labels("x = ")) == ["Follow", "Pair", "Robot"]
    assert labels("x = Follow() at ") == ["low", "high"]
    assert labels("x = Follow(") == ["gain"]
    assert labels("x = Pair(g = 1, ") == []  # `g` is given; Pair has no other parameter
    assert labels('behaviour B { impl "') == ["sim.lauron", "walking.step"]
    assert labels("pair.") == ["target"]  # an export of an output
    assert labels("slow.target -> winner.") == ["slow", "fast"]  # the slots, inputs
    assert labels("winner.") == ["out"]
    assert labels("plant.angle -> ") == []  # not after a dot, not a statement start


def test_completion_inside_a_group_sees_the_groups_instances(
    files: OpenFiles, tmp_path: Path
) -> None:
    analysis = graph(files, tmp_path)
    text = GRAPH.replace("    export target = a.target;\n", "    export target = a.")
    line, col = at(text, "export target = a.", len("export target = a."))
    labels = [i.label for i in complete(analysis, text, line, col, [])]
    assert labels == ["target"]


def test_the_outline_groups_instances_by_level(files: OpenFiles, tmp_path: Path) -> None:
    outline = document_symbols(graph(files, tmp_path))
    by_name = {symbol.name: symbol for symbol in outline}
    assert [c.name for c in by_name["low"].children or []] == ["fast"]
    assert [c.name for c in by_name["high"].children or []] == ["slow"]
    assert {"plant", "pair", "winner", "Pair"} <= set(by_name)


def test_semantic_tokens_cover_keywords_and_comments() -> None:
    data = semantic_tokens(LIB)
    kinds = [TOKEN_TYPES[data[k + 3]] for k in range(0, len(data), 5)]
    assert kinds[0] == "comment" and "keyword" in kinds and "type" in kinds
    lines, starts = data[0::5], data[1::5]
    assert all(delta >= 0 for delta in lines) and all(s >= 0 for s in starts)


def test_semantic_tokens_count_the_clients_code_units() -> None:
    """An emoji (2 UTF-16 code units, 1 code point) inside a comment (lexed as `/*`, its text,
    `*/`): the text is one unit longer in UTF-16, and so is the step to the `*/` after it."""
    text = "/* \N{GRINNING FACE} */ levels low;\n"
    utf16 = semantic_tokens(text, lambda part: len(part.encode("utf-16-le")) // 2)
    points = semantic_tokens(text)
    inner, closing = slice(5, 10), slice(10, 15)  # (line delta, start delta, length, ...)
    assert points[inner][2] == 3 and utf16[inner][2] == 4
    assert points[closing][1] == 3 and utf16[closing][1] == 4
    assert utf16[15:] == points[15:]  # `levels` is 3 from `*/` either way


def test_an_error_in_an_import_is_shown_on_the_import(files: OpenFiles, tmp_path: Path) -> None:
    (tmp_path / "lib.beh").write_text(LIB.replace("param gain: float", "param gain: flaot"))
    (shown,) = [d for d in diagnostics_for(graph(files, tmp_path)) if d.code == "E101"]
    assert shown.range.start.line == 0  # the `import "lib.beh";` line
    assert shown.message.startswith("in `lib.beh`:9:")
    assert shown.related_information is not None
    assert shown.related_information[0].location.uri.endswith("lib.beh")


def test_an_unsaved_import_is_read_from_its_buffer(files: OpenFiles, tmp_path: Path) -> None:
    files.open(str(tmp_path / "lib.beh"), LIB.replace("control out target", "control out tagret"))
    codes = {d.code for d in diagnostics_for(graph(files, tmp_path))}
    assert "E103" in codes  # `slow.target` no longer exists in the open buffer
    assert files.affected_by(str(tmp_path / "lib.beh")) == [
        str(tmp_path / "lib.beh"),
        str(tmp_path / "graph.beh"),
    ]


def test_references_of_a_port_span_both_files(files: OpenFiles, tmp_path: Path) -> None:
    analysis = graph(files, tmp_path)
    occurrence = analysis.index.at(str(tmp_path / "graph.beh"), *at(GRAPH, "slow.target", 5))
    assert occurrence is not None and occurrence.symbol.key == ("port", "Follow", "target")
    places = {
        (Path(o.span.file).name, o.span.line)
        for o in references(occurrence.symbol, [analysis.index])
    }
    assert ("lib.beh", 11) in places  # the declaration
    assert {line for name, line in places if name == "graph.beh"} == {8, 18, 19}
    with pytest.raises(RenameRefused, match="implementation reads its ports"):
        check_rename(analysis, occurrence, "goal")


def test_renaming_an_export_or_a_level_is_allowed_but_not_onto_a_taken_name(
    files: OpenFiles, tmp_path: Path
) -> None:
    analysis = graph(files, tmp_path)
    export = analysis.index.at(str(tmp_path / "graph.beh"), *at(GRAPH, "pair.target", 5))
    assert export is not None and export.symbol.kind == "export"
    check_rename(analysis, export, "command")
    with pytest.raises(RenameRefused, match="already declared"):
        check_rename(analysis, export, "angle")
    level = analysis.index.at(str(tmp_path / "graph.beh"), *at(GRAPH, "at low", 3))
    assert level is not None and level.symbol.kind == "level"
    assert len(references(level.symbol, [analysis.index])) == 3  # declared, two uses
    with pytest.raises(RenameRefused, match="keyword"):
        check_rename(analysis, level, "priority")


def test_every_occurrence_spans_its_name_exactly(files: OpenFiles, tmp_path: Path) -> None:
    analysis = graph(files, tmp_path)
    sources = analysis.result.sources
    for occurrence in analysis.index.occurrences:
        span = occurrence.span
        written = sources[span.file].split("\n")[span.line - 1][span.col - 1 : span.end_col - 1]
        expected = f'"{occurrence.owner.rsplit("/", 1)[-1]}"'
        assert written == (
            expected if occurrence.symbol.kind == "import" else occurrence.symbol.name
        )


def test_the_parse_cache_reuses_unchanged_files_and_keeps_diagnostics_fresh(
    tmp_path: Path,
) -> None:
    (tmp_path / "lib.beh").write_text(LIB.replace("param gain: float", "param gain float"))
    cache = ParseCache()
    path = str(tmp_path / "graph.beh")
    first = compile_text(GRAPH, path, cache=cache)
    second = compile_text(GRAPH + "\n", path, cache=cache)
    assert second.imported == first.imported  # lib.beh did not change: the same (shared) AST
    assert [d.model_dump() for d in second.diagnostics] == [
        d.model_dump() for d in first.diagnostics
    ]
    assert first.diagnostics[0].notes == [f"imported from {path}:1"]  # not noted twice


def test_quick_fix_positions_are_lsp_ranges() -> None:
    # a guard for the conversion: 1-based spans become 0-based positions
    from behgraph.compiler.span import Span
    from behgraph.lsp.positions import span_range

    assert span_range(Span(file="f", line=3, col=5, end_line=3, end_col=9)) == types.Range(
        start=types.Position(line=2, character=4), end=types.Position(line=2, character=8)
    )


def test_a_file_with_a_syntax_error_still_gets_the_semantic_errors_of_the_rest(
    files: OpenFiles, tmp_path: Path
) -> None:
    text = GRAPH.replace("plant.angle -> fast.angle;", "plant.angle -> fast.angle") + (
        "fast.target -> plant.target;\n"  # a second writer: E304 whatever the broken line was
    )
    files.open(str(tmp_path / "graph.beh"), text)
    analysis = graph(files, tmp_path)
    codes = [d.code for d in diagnostics_for(analysis)]
    assert codes[0] == "E001"  # the missing `;`
    assert "E304" in codes
    assert "E305" not in codes  # `fast.angle` is unconnected only because its edge is broken
    assert analysis.result.module is not None  # hover and completion keep working
    assert hover_text(analysis, *at(text, "winner:")) is not None


def test_a_rename_of_an_imported_name_reaches_the_files_that_are_not_open(
    files: OpenFiles, tmp_path: Path
) -> None:
    other = 'import "lib.beh";\nbehaviour Mine { impl "walking.step"; }\nx = Follow();\n'
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "other.beh").write_text(other.replace('"lib.beh"', '"../lib.beh"'))
    (tmp_path / "unrelated.beh").write_text('behaviour Follow { impl "walking.step"; }\n')
    analysis = graph(files, tmp_path)
    follow = analysis.index.at(str(tmp_path / "graph.beh"), *at(GRAPH, "Follow()"))
    assert follow is not None and follow.symbol.kind == "type"
    readers = files.readers_of(str(tmp_path / "lib.beh"), [str(tmp_path)])
    places = {Path(o.span.file).name for o in references(follow.symbol, [analysis.index, *readers])}
    assert places == {"graph.beh", "lib.beh", "other.beh"}  # not unrelated.beh's own Follow
