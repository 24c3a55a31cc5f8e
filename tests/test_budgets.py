"""Budgets: every way a file can make the compiler work is bounded and ends in a located
diagnostic (docs/language.md, "Limits"). Each input runs under tests/hostile_fixtures.py's
budget (10 s, 1 GB), so a hang or a blow-up fails the test instead of stalling the suite."""

from __future__ import annotations

import difflib
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from behgraph.compiler import expressions, parse
from behgraph.compiler.expressions import INT_MAX, MAX_LIST_ELEMENTS, Suggestions, close_match
from behgraph.compiler.parse import MAX_FILE_TOKENS
from behgraph.compiler.pipeline import compile_file, compile_text
from behgraph.compiler.render import render_plain
from hostile_fixtures import compiled

HEADER = 'rate 100 Hz;\nlevels low;\nplant P { impl "t.rig"; }\nplant = P();\n'


def located(text: str, path: str = "t.beh") -> list[tuple[str, int, int]]:
    return [
        (code, line, col) for code, _, line, col, _ in compiled(lambda: compile_text(text, path))
    ]


def test_squaring_constants_stops_at_64_bits() -> None:
    """27 lines of `const A1 = A0 * A0;` kept `beh lint` busy for more than 20 s."""
    text = "const A0 = 3;\n" + "".join(f"const A{k} = A{k - 1} * A{k - 1};\n" for k in range(1, 27))
    assert located(text) == [("E220", 7, 12)]  # A6 = 3^64: the first beyond int64


def test_a_literal_of_ten_thousand_digits_is_located() -> None:
    """10**10000 written as digits was an internal error (E999: int() refuses 4300+ digits)."""
    assert located("const X = 1" + "0" * 10000 + ";\n") == [("E220", 1, 11)]
    assert ("E208", 5, 2) in located(HEADER + "x[1" + "0" * 10000 + "] = P();\n")


@pytest.mark.parametrize(
    ("expr", "col"),
    [
        (str(INT_MAX + 1), 11),
        (f"{INT_MAX} + 1", 11),
        (f"-{INT_MAX} - 2", 11),
        ("4611686018427387904 * 2", 11),
    ],
)
def test_integers_beyond_int64_are_refused(expr: str, col: int) -> None:
    """They were accepted and failed later, in the recorder."""
    assert located(f"const X = {expr};\n") == [("E220", 1, col)]


def test_integers_within_int64_and_big_floats_are_fine() -> None:
    text = f"const A = {INT_MAX};\nconst B = -{INT_MAX} - 1;\nconst C = 1e300 * 1e3;\n"
    assert [f for f in located(text) if f[0].startswith("E")] == []
    assert located("const C = 1e300 * 1e300;\n") == [("E207", 1, 11)]  # float overflow, as before


def test_doubling_lists_stops_at_the_element_limit() -> None:
    lines = ["const L0 = [1, 1];"] + [f"const L{k} = [L{k - 1}, L{k - 1}];" for k in range(1, 40)]
    found = located("\n".join(lines) + "\n")
    errors = [f for f in found if f[0].startswith("E")]
    beyond = next(k for k in range(40) if 2 ** (k + 2) - 2 > MAX_LIST_ELEMENTS)  # elements of L_k
    assert errors == [("E220", beyond + 1, 11 + len(str(beyond)))]


def test_doubling_empty_lists_is_bounded_too() -> None:
    lines = ["const L0 = [];"] + [f"const L{k} = [L{k - 1}, L{k - 1}];" for k in range(1, 60)]
    assert [f[0] for f in located("\n".join(lines) + "\n") if f[0].startswith("E")] == ["E220"]


def test_the_evaluation_budget_stops_a_costly_graph() -> None:
    """3,000 instances, each evaluating a 1,000-element list: 6 million steps, beyond 2 million."""
    items = ", ".join(["$i"] * 1000)
    text = (
        HEADER
        + 'behaviour T { impl "t.x"; param a: int[1000]; }\n'
        + f"t[3000] = T(a = [{items}]) at low;\n"
    )
    errors = [f for f in located(text) if f[0] == "E220"]
    assert len(errors) == 1 and errors[0][1] == 6  # reported once, on the instance line


def test_a_port_type_is_capped_as_a_whole() -> None:
    """Each dimension is capped at 100000; their product was not (`--record` then tried to
    allocate exabytes)."""
    big = 'behaviour B { impl "t.x"; sensor in a: float[100000][100000][100000][100000]; }\n'
    assert ("E220", 1, 40) in located(big)
    vectors = 'behaviour B { impl "t.x"; sensor in a: vec3[40000]; }\n'  # 120000 numbers
    assert ("E220", 1, 40) in located(vectors)
    fine = 'behaviour B { impl "t.x"; sensor in a: float[300][300]; }\n'
    assert [f for f in located(fine) if f[0].startswith("E")] == []


def _chain(tmp_path: Path, depth: int) -> Path:
    for k in range(depth):
        text = (
            f'import "f{k + 1}.beh";\nconst C{k} = {k};\n' if k + 1 < depth else "const LAST = 1;\n"
        )
        (tmp_path / f"f{k}.beh").write_text(text)
    return tmp_path / "f0.beh"


def test_a_deep_import_chain_is_located_not_a_traceback(tmp_path: Path) -> None:
    """A 3,000-deep chain printed a RecursionError traceback of 982 lines."""
    root = _chain(tmp_path, 3000)
    found = compiled(lambda: compile_file(str(root)))
    errors = [
        (code, Path(file).name, line) for code, file, line, _, _ in found if code.startswith("E")
    ]
    assert errors == [("E005", "f100.beh", 1)]  # the import going beyond 100 files


def test_a_chain_within_the_limit_loads(tmp_path: Path) -> None:
    root = _chain(tmp_path, 50)
    assert [f for f in compiled(lambda: compile_file(str(root))) if f[0].startswith("E")] == []


def test_deep_groups_are_located_at_the_offending_line() -> None:
    """3,000 groups inside one another gave E005 at 1:1 (a RecursionError)."""
    depth = 3000
    groups = "".join(f"group G{k} {{ g = G{k + 1}(); }}\n" for k in range(depth))
    text = HEADER + groups + f"group G{depth} {{ }}\ntop = G0();\n"
    errors = [(c, line) for c, line, _ in located(text) if c.startswith("E")]
    assert errors == [("E005", 4 + 100)]  # the instance statement in G99 going deeper than 100


def test_a_deep_constant_chain_is_located() -> None:
    text = "".join(f"const C{k} = C{k + 1};\n" for k in range(3000)) + "const C3000 = 1;\n"
    errors = [f for f in located(text) if f[0].startswith("E")]
    assert errors and {code for code, _, _ in errors} == {"E005"}
    assert all(line > 1 for _, line, _ in errors)


def _count_ratios(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    calls = [0]
    ratio = difflib.SequenceMatcher.ratio

    def counted(self: difflib.SequenceMatcher[str]) -> float:
        calls[0] += 1
        return ratio(self)

    monkeypatch.setattr(difflib.SequenceMatcher, "ratio", counted)
    return calls


def test_suggestions_are_near_linear(monkeypatch: pytest.MonkeyPatch) -> None:
    """3,000 unknown names took 13 s, 21x the time of 750: each was compared with every
    candidate (benchmarks/hostile_inputs.py times the 3,000). Counted in exact comparisons
    (difflib ratios), not seconds."""
    calls = _count_ratios(monkeypatch)
    work = {}
    for n in (500, 2000):
        names = [f"Type{k}" for k in range(n)]
        calls[0] = 0
        meant = [close_match(f"Tpye{k}", names) for k in range(n)]
        work[n] = calls[0]
        assert meant[:3] == ["Type0", "Type1", "Type2"]
    assert work[2000] <= 8 * work[500]  # linear is 4x, the old quadratic 16x
    assert work[2000] <= expressions.SHORTLIST * 2000


def test_many_unknown_names_in_a_file_are_each_suggested() -> None:
    types = "".join(f'behaviour Type{k} {{ impl "t.x"; }}\n' for k in range(1000))
    uses = "".join(f"x{k} = Tpye{k}() at low;\n" for k in range(1000))
    found = compiled(lambda: compile_text(HEADER + types + uses, "t.beh"))
    hints = [text for code, _, _, _, text in found if code == "E101"]
    assert len(hints) == 1000 and "did you mean `Type999`?" in hints[-1]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.text("abcdefgh_", min_size=1, max_size=10), min_size=1, max_size=24, unique=True),
    st.text("abcdefgh_", min_size=1, max_size=10),
)
def test_suggestions_agree_with_difflib_on_small_sets(candidates: list[str], name: str) -> None:
    """Up to the shortlist size (24) every candidate is compared: difflib's answer exactly."""
    expected = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    assert close_match(name, candidates) == (expected[0] if expected else None)


def test_a_typo_among_thousands_is_still_found() -> None:
    names = [f"{word}_{k}" for k in range(300) for word in ("speed", "gain", "phase", "load")]
    assert close_match("phsae_17", names) == "phase_17"
    assert close_match("gian_299", names) == "gain_299"
    assert len(names) > expressions.SHORTLIST


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_cr_only_and_crlf_files_are_located(newline: str) -> None:
    """A `\\r`-only file was one line to the parser: every diagnostic at line 1, a line comment
    running to the end of the file."""
    lines = ["// a comment", "const A = 1;", "const B = A +;", "const C = nope;"]
    text = newline.join(lines) + newline
    first = compile_text(text, "t.beh")
    assert [(d.code, d.span.line, d.span.col) for d in first.diagnostics if d.span] == [
        ("E001", 3, 14)
    ]
    rendered = render_plain(first.diagnostics[0], first.sources)
    assert "3 | const B = A +;\n" in rendered and "  |              ^" in rendered
    text = newline.join(lines[:2] + lines[3:]) + newline
    second = compile_text(text, "t.beh")
    assert [(d.code, d.span.line, d.span.col) for d in second.errors if d.span] == [("E107", 3, 11)]
    assert "3 | const C = nope;\n" in render_plain(second.errors[0], second.sources)


def test_a_file_of_too_many_tokens_is_refused_before_parsing() -> None:
    """1 MB of legal 100-level parentheses (a million tokens) took 27 s and a list of 300,000
    numbers 12 s, all of it in lark's parser: now one E006 at the first token past the limit,
    found in one regex pass."""
    nest = "(" * 99 + "1" + ")" * 99
    lines = [f"const A{k} = {nest};\n" for k in range(5000)]
    found = compiled(lambda: compile_text("".join(lines), "t.beh"))
    per_line = 4 + 199  # const, name, =, ; and the 199 tokens of the parenthesised 1
    line, col = divmod(MAX_FILE_TOKENS, per_line)
    assert [(code, at_line) for code, _, at_line, _, _ in found] == [("E006", line + 1)]
    assert "too many tokens" in found[0][4] and col > 0
    numbers = "const L = [" + ", ".join(["1"] * 300_000) + "];\n"
    # `const L = [` is 4 tokens; then `1` and `,` alternate, 3 characters apart
    assert located(numbers) == [("E006", 1, 12 + 3 * ((MAX_FILE_TOKENS - 4) // 2))]


def test_the_token_limit_is_exact(monkeypatch: pytest.MonkeyPatch) -> None:
    """A file of exactly the limit's tokens (comments and strings one each) is parsed; one token
    more is refused at that token."""
    monkeypatch.setattr(parse, "MAX_FILE_TOKENS", 1000)
    head = '// a comment\nconst S = "a string";\nconst L = ['  # 1 + 5 + 4 tokens
    at_limit = head + ", ".join(["1"] * 490) + "];\n"  # 979 + 2 tokens
    at_limit += "const M = [1, 2];\n"  # 9 tokens
    assert located(at_limit) == []
    assert located(at_limit + "X") == [("E006", 5, 1)]


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.text("abcdefgh_", min_size=1, max_size=10), min_size=1, max_size=80, unique=True),
    st.lists(st.text("abcdefgh_", min_size=1, max_size=10), min_size=1, max_size=8),
)
def test_an_index_built_once_suggests_as_close_match_does(
    candidates: list[str], names: list[str]
) -> None:
    """The elaborator indexes the types and the constants once per compilation (11,000 unknown
    types copied and hashed the candidate set 11,000 times)."""
    index = Suggestions(candidates)
    assert [index.close_match(n) for n in names] == [close_match(n, candidates) for n in names]
