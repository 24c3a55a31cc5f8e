"""The language server reads a document's lines as the compiler does: `\\n`, `\\r\\n` and a lone
`\\r` each end a line (old Mac files; LSP 3.17 allows all three). Hover, completion and the
formatting edit on such documents, made in process like tests/test_lsp_features.py."""

from __future__ import annotations

from pathlib import Path

import pytest

from behgraph.lsp.completion import complete
from behgraph.lsp.documents import OpenFiles
from behgraph.lsp.formatting import format_document
from behgraph.lsp.hover import hover_text
from behgraph.lsp.outline import semantic_tokens

GRAPH = """\
rate 100 Hz;
levels low;
plant Robot { impl "sim.lauron"; control in target: float (rad); sensor out angle: float (rad); }
// follows the measured angle
behaviour Follow {
    impl "walking.balance_dof";
    param gain: float = 1.0;
    sensor in angle: float (rad);  // what the robot measures
    control out target: float (rad);
}
plant = Robot();
follow = Follow(gain = 2.0) at low;
plant.angle -> follow.angle;
follow.target -> plant.target;
"""
LINE_ENDS = {"lf": "\n", "crlf": "\r\n", "cr": "\r"}


def at(needle: str, offset: int = 0) -> tuple[int, int]:
    """1-based (line, column) of `needle` (+ offset) in GRAPH (the same for every line end)."""
    index = GRAPH.index(needle) + offset
    return GRAPH.count("\n", 0, index) + 1, index - (GRAPH.rfind("\n", 0, index) + 1) + 1


def opened(tmp_path: Path, text: str) -> OpenFiles:
    files = OpenFiles({"sim.lauron", "walking.balance_dof"})
    files.open(str(tmp_path / "graph.beh"), text)
    return files


@pytest.mark.parametrize("end", LINE_ENDS.values(), ids=LINE_ENDS.keys())
def test_hover_reads_the_comments_of_any_line_end(tmp_path: Path, end: str) -> None:
    text = GRAPH.replace("\n", end)
    analysis = opened(tmp_path, text).check(str(tmp_path / "graph.beh"))
    port = hover_text(analysis, *at("follow.angle", 7))
    assert port is not None and "what the robot measures" in port
    kind = hover_text(analysis, *at("Follow(gain", 1))
    assert kind is not None and "follows the measured angle" in kind


@pytest.mark.parametrize("end", LINE_ENDS.values(), ids=LINE_ENDS.keys())
def test_completion_sees_the_statement_on_the_cursors_line(tmp_path: Path, end: str) -> None:
    analysis = opened(tmp_path, GRAPH.replace("\n", end)).check(str(tmp_path / "graph.beh"))
    text = (GRAPH + "follow.target -> plant.").replace("\n", end)  # being typed
    line = GRAPH.count("\n") + 1
    labels = [item.label for item in complete(analysis, text, line, 24, [])]
    assert labels == ["target"]


@pytest.mark.parametrize("end", LINE_ENDS.values(), ids=LINE_ENDS.keys())
def test_the_formatting_edit_ends_at_the_documents_last_line(end: str) -> None:
    text = GRAPH.replace("\n", end).replace("follow = Follow", "follow  =  Follow")
    edits = format_document(text, "graph.beh")
    assert edits is not None and len(edits) == 1
    last = edits[0].range.end
    assert (last.line, last.character) == (GRAPH.count("\n"), 0)


@pytest.mark.parametrize("end", ["\r\n", "\r"], ids=["crlf", "cr"])
def test_semantic_tokens_are_on_the_same_lines_as_with_newlines(end: str) -> None:
    assert semantic_tokens(GRAPH.replace("\n", end)) == semantic_tokens(GRAPH)
