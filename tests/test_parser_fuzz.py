"""Fuzzing: random bytes and random mutations of the valid examples never crash the compiler.

Whatever the input, the answer is a list of well-formed diagnostics (never an exception, never
the internal-error code E999), and rendering them works.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from behgraph.compiler.diagnostics import CODES
from behgraph.compiler.parse import decode_source
from behgraph.compiler.pipeline import CompileResult, compile_text
from behgraph.compiler.render import render_plain

ROOT = Path(__file__).parent.parent
SOURCES = {str(p): p.read_text() for p in sorted((ROOT / "examples").glob("*.beh"))}
for extra in ("graphs/lauron.beh", "tests/bad/export_two_outputs.beh"):
    if (ROOT / extra).exists():
        SOURCES[str(ROOT / extra)] = (ROOT / extra).read_text()
TOKEN = re.compile(r"\s+|[A-Za-z_][A-Za-z0-9_]*|\d+(?:\.\d*)?|->|\"[^\"\n]*\"|//[^\n]*|.", re.S)
# BEH_FUZZ_EXAMPLES=2000 for a longer hunt; the default keeps the suite fast.
FUZZ = settings(max_examples=int(os.environ.get("BEH_FUZZ_EXAMPLES", "120")), deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


def assert_clean(result: CompileResult, text: str) -> None:
    lines = text.split("\n")
    for diag in result.diagnostics:
        assert diag.code in CODES and diag.code != "E999", diag
        assert diag.message and diag.hint
        if diag.span is not None and diag.span.file in SOURCES | {"<fuzz>": ""}:
            assert diag.span.line >= 1 and diag.span.col >= 1
            if diag.span.file == "<fuzz>":
                assert diag.span.line <= len(lines) + 1
        render_plain(diag, result.sources)
    if result.ok and result.schedule is not None:
        assert result.schedule.to_json()


def compile_bytes(data: bytes, path: str = "<fuzz>") -> None:
    text, problem = decode_source(data, path)
    if problem is not None:
        assert problem.code in ("E004", "E006")
        return
    assert text is not None
    assert_clean(compile_text(text, path), text)


@FUZZ
@given(st.binary(max_size=600))
def test_random_bytes(data: bytes) -> None:
    compile_bytes(data)


@FUZZ
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=300))
def test_random_text(text: str) -> None:
    compile_bytes(text.encode())


def _tokens(path: str) -> list[str]:
    return TOKEN.findall(SOURCES[path])


MUTATION = st.sampled_from(["delete", "duplicate", "swap"])


def _mutate(pieces: list[str], data: st.DataObject, rounds: int) -> None:
    """Delete, duplicate or swap pieces (tokens or lines) in place, 1 to `rounds` times."""
    for _ in range(data.draw(st.integers(1, rounds))):
        k = data.draw(st.integers(0, len(pieces) - 1))
        j = data.draw(st.integers(0, len(pieces) - 1))
        kind = data.draw(MUTATION)
        if kind == "delete":
            del pieces[k]
        elif kind == "duplicate":
            pieces.insert(k, pieces[k])
        else:
            pieces[k], pieces[j] = pieces[j], pieces[k]


@FUZZ
@given(path=st.sampled_from(sorted(SOURCES)), data=st.data())
def test_token_mutations_of_valid_graphs(path: str, data: st.DataObject) -> None:
    tokens = _tokens(path)
    _mutate(tokens, data, rounds=4)
    text = "".join(tokens)
    assert_clean(compile_text(text, path), text)


@FUZZ
@given(path=st.sampled_from(sorted(SOURCES)), data=st.data())
def test_line_mutations_of_valid_graphs(path: str, data: st.DataObject) -> None:
    lines = SOURCES[path].split("\n")
    _mutate(lines, data, rounds=3)
    text = "\n".join(lines)
    assert_clean(compile_text(text, path), text)


@FUZZ
@given(path=st.sampled_from(sorted(SOURCES)), cut=st.floats(0, 1))
def test_truncations_of_valid_graphs(path: str, cut: float) -> None:
    text = SOURCES[path][: int(len(SOURCES[path]) * cut)]
    assert_clean(compile_text(text, path), text)
