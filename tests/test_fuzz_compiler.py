"""Fuzzing the parser, the constant evaluator and the loader with structured inputs.

Every generated input must end in clean diagnostics (known codes, rendered, no E999, no
exception) within the budget of tests/hostile_fixtures.py (10 s, 1 GB per input). The default
run is short; BEH_FUZZ_EXAMPLES=500 (say) raises the number of examples of each target.
A coverage-guided target for the same entry points: benchmarks/fuzz_compiler.py (atheris)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from behgraph.compiler.file_access import FileAccess
from behgraph.compiler.pipeline import compile_bytes, compile_file, compile_text
from hostile_fixtures import compiled

EXAMPLES = int(os.environ.get("BEH_FUZZ_EXAMPLES", "10"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])

NAMES = st.sampled_from(["A", "B", "gain", "LEGS", "x", "leg", "Filter", "G", "plant", "$i"])
BIG = st.sampled_from([0, 1, 2, 7, 2**31, 2**62, 2**63 - 1, 2**63, 2**64, 10**19, 10**30, 10**400])


def _number() -> st.SearchStrategy[str]:
    return st.one_of(
        BIG.map(str),
        st.integers(-(10**6), 10**6).map(str),
        st.floats(allow_nan=False).map(repr).filter(lambda s: "inf" not in s),
        st.sampled_from(["1e308", "1e309", "1e-400", "0.0", "1" + "0" * 5000]),
    )


def expressions(depth: int = 4) -> st.SearchStrategy[str]:
    leaves = st.one_of(_number(), NAMES, st.just('"text"'), st.just("true"))
    return st.recursive(
        leaves,
        lambda inner: st.one_of(
            st.tuples(inner, st.sampled_from("+-*/"), inner).map(
                lambda t: f"({t[0]} {t[1]} {t[2]})"
            ),
            inner.map(lambda e: f"-{e}"),
            st.lists(inner, max_size=6).map(lambda items: "[" + ", ".join(items) + "]"),
            st.tuples(inner, inner).map(lambda t: f"{t[0]}[{t[1]}]"),
        ),
        max_leaves=depth * 6,
    )


def _sizes() -> st.SearchStrategy[str]:
    return st.lists(
        st.one_of(BIG.map(str), st.sampled_from(["LEGS", "*", "0", "6", "100000"])), max_size=4
    ).map(lambda dims: "".join(f"[{d}]" for d in dims))


def statements() -> st.SearchStrategy[str]:
    type_name = st.sampled_from(["float", "int", "bool", "vec3", "pose", "string", "flaot"])
    port = st.tuples(
        st.sampled_from(
            ["sensor in", "sensor out", "control in", "control out", "optional sensor in"]
        ),
        NAMES,
        type_name,
        _sizes(),
    ).map(lambda t: f"    {t[0]} {t[1]}: {t[2]}{t[3]};")
    param = st.tuples(NAMES, type_name, _sizes(), expressions(2)).map(
        lambda t: f"    param {t[0]}: {t[1]}{t[2]} = {t[3]};"
    )
    behaviour = st.tuples(NAMES, st.lists(st.one_of(port, param), max_size=4)).map(
        lambda t: f'behaviour {t[0]} {{\n    impl "t.x";\n' + "\n".join(t[1]) + "\n}"
    )
    instance = st.tuples(NAMES, _sizes(), NAMES, NAMES, expressions(2)).map(
        lambda t: f"{t[0]}{t[1]} = {t[2]}(a = {t[4]}) at {t[3]};"
    )
    group = st.tuples(NAMES, st.lists(instance, max_size=3)).map(
        lambda t: f"group {t[0]} {{\n" + "\n".join(t[1]) + "\n}"
    )
    edge = st.tuples(NAMES, NAMES, NAMES, NAMES).map(
        lambda t: f"{t[0]}[*].{t[1]} -> {t[2]}.{t[3]};"
    )
    const = st.tuples(NAMES, expressions()).map(lambda t: f"const {t[0]} = {t[1]};")
    fixed = st.sampled_from(["rate 100 Hz;", "levels low, mid, high;", "levels a;", "rate 0 Hz;"])
    return st.one_of(const, behaviour, instance, group, edge, fixed)


def _damage(text: str, data: st.DataObject) -> str:
    """Sometimes cut the text, or swap its line endings; mostly leave it whole."""
    choice = data.draw(st.sampled_from(["whole", "whole", "cut", "cr", "crlf"]))
    if choice == "cut" and text:
        return text[: data.draw(st.integers(0, len(text)))]
    if choice == "cr":
        return text.replace("\n", "\r")
    if choice == "crlf":
        return text.replace("\n", "\r\n")
    return text


@FUZZ
@given(st.lists(statements(), max_size=12), st.data())
def test_structured_files_end_in_clean_diagnostics(parts: list[str], data: st.DataObject) -> None:
    text = _damage("\n".join(parts) + "\n", data)
    compiled(lambda: compile_text(text, "fuzz.beh"))


@FUZZ
@given(st.lists(expressions(6), min_size=1, max_size=8))
def test_constant_expressions_end_in_clean_diagnostics(values: list[str]) -> None:
    names = ["A", "B", "gain", "LEGS", "x"]
    text = "".join(
        f"const {names[k % len(names)]}{k // 5 or ''} = {v};\n" for k, v in enumerate(values)
    )
    compiled(lambda: compile_text(text, "consts.beh"))


@FUZZ
@given(st.lists(expressions(3), min_size=1, max_size=4), st.integers(1, 40))
def test_constants_chained_and_squared_stay_bounded(seeds: list[str], length: int) -> None:
    lines = [f"const C0 = {seeds[0]};"]
    for k in range(1, length):
        seed = seeds[k % len(seeds)]
        lines.append(f"const C{k} = C{k - 1} * C{k - 1} + [{seed}, C{k - 1}][0];")
    compiled(lambda: compile_text("\n".join(lines) + "\n", "chain.beh"))


ODD_PATHS = [
    "../x.beh",
    "./f1.beh",
    "sub/../f2.beh",
    "/etc/passwd",
    "/dev/zero",
    "sub",
    "missing.beh",
    "f0.beh",
    "../../../../../../etc/hostname",
    "sub/f3.beh",
    "link.beh",
    "pipe.beh",
    "",
    " ",
    "f1.beh/",
    "\\\\",
    "sub//f3.beh",
]


@FUZZ
@given(
    st.integers(1, 8).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.lists(
                st.lists(st.one_of(st.integers(0, n - 1), st.sampled_from(ODD_PATHS)), max_size=4),
                min_size=n,
                max_size=n,
            ),
        )
    ),
    st.booleans(),
)
def test_random_import_graphs_end_in_clean_diagnostics(
    shape: tuple[int, list[list[int | str]]], allow_outside: bool
) -> None:
    """Files importing each other (cycles, self-imports, diamonds) and odd paths: parents,
    absolute paths, devices, directories, FIFOs, symlinks, missing files."""
    count, imports = shape
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder) / "project"
        (root / "sub").mkdir(parents=True)
        (root / "sub" / "f3.beh").write_text("const F3 = 3;\n")
        (Path(folder) / "x.beh").write_text("outside content\n")
        os.symlink(Path(folder) / "x.beh", root / "link.beh")
        os.mkfifo(root / "pipe.beh")
        for k, targets in enumerate(imports):
            lines = [f'import "{t if isinstance(t, str) else f"f{t}.beh"}";' for t in targets]
            (root / f"f{k}.beh").write_text("\n".join([*lines, f"const K{k} = {k};"]) + "\n")
        access = FileAccess(allow_outside=allow_outside)
        found = compiled(lambda: compile_file(str(root / "f0.beh"), access=access))
        if not allow_outside:
            assert not any("outside content" in text for *_, text in found)
    assert count >= 1


@FUZZ
@given(st.integers(90, 400), st.sampled_from(["import", "group", "const"]))
def test_deep_chains_near_the_limits_end_in_clean_diagnostics(depth: int, kind: str) -> None:
    with tempfile.TemporaryDirectory() as folder:
        root = Path(folder)
        if kind == "import":
            for k in range(depth):
                (root / f"f{k}.beh").write_text(
                    f'import "f{k + 1}.beh";\n' if k + 1 < depth else ""
                )
            compiled(lambda: compile_file(str(root / "f0.beh")))
            return
        if kind == "group":
            text = "".join(f"group G{k} {{ g = G{k + 1}(); }}\n" for k in range(depth))
            text = "rate 1 Hz;\nlevels a;\n" + text + f"group G{depth} {{ }}\ntop = G0();\n"
        else:
            text = (
                "".join(f"const C{k} = C{k + 1} + 1;\n" for k in range(depth))
                + f"const C{depth} = 0;\n"
            )
        compiled(lambda: compile_text(text, str(root / "deep.beh")))


# ---- language cases a new user meets (each: its code, where, and a hint that fits) ---------

HELLO = (Path(__file__).resolve().parents[1] / "examples" / "hello.beh").read_text()
STAND = "[0.0, 0.35, -1.1]"


@pytest.mark.parametrize(
    ("value", "code", "at"),
    [
        ("[1e999, 0.0, 0.0]", "E207", 16),
        ("[nan, 0.0, 0.0]", "E107", 16),
        ("[1e308 * 10, 0.0, 0.0]", "E207", 16),
        ("[-inf, 0.0, 0.0]", "E107", 17),
        ("[Infinity, 0.0, 0.0]", "E107", 16),
    ],
)
def test_a_non_finite_number_says_numbers_are_finite(value: str, code: str, at: int) -> None:
    text = HELLO.replace(STAND, value)
    ((found_code, _, line, col, shown),) = compiled(lambda: compile_file_text(text))
    assert (found_code, line, col) == (code, 15, at)
    assert "hint: .beh numbers are finite" in shown  # before: "declare it with `const nan`"


def test_a_non_finite_name_inside_a_group_says_numbers_are_finite() -> None:
    group = "group G { param p: float = nan; }\n"
    text = HELLO.replace("plant = Lauron();", group + "plant = Lauron();\ng = G();")
    ((code, _, line, col, shown),) = compiled(lambda: compile_file_text(text))
    assert (code, line, col) == ("E107", 29, 28)
    assert "numbers are finite" in shown


@pytest.mark.parametrize(
    ("name", "transform"),
    [
        ("crlf", lambda t: t.replace("\n", "\r\n")),
        ("cr", lambda t: t.replace("\n", "\r")),
        ("bom", lambda t: "\ufeff" + t),
        ("tabs", lambda t: t.replace("    ", "\t")),
    ],
)
def test_line_ends_a_bom_and_tabs_keep_the_error_where_it_is(name: str, transform: Any) -> None:
    text = transform(HELLO.replace("relay[*].inp;", "relay[*].inpp;"))
    ((code, _, line, col, shown),) = compiled(lambda: compile_file_text(text))
    assert (code, line, col) == ("E103", 33, 14), name
    assert "did you mean `inp`?" in shown and "\r" not in shown and "\ufeff" not in shown


def compile_file_text(text: str) -> Any:
    """hello.beh's text compiled as a file where it lives (so its import resolves)."""
    examples = Path(__file__).resolve().parents[1] / "examples"
    return compile_bytes(text.encode("utf-8"), str(examples / "x.beh"))


def test_the_coverage_guided_fuzzer_answers_help_instead_of_fuzzing() -> None:
    """`benchmarks/fuzz_compiler.py --help` started a fuzzing run that never ended."""
    import subprocess
    import sys

    script = Path(__file__).resolve().parent.parent / "benchmarks" / "fuzz_compiler.py"
    for flag in ("--help", "-h"):
        done = subprocess.run(
            [sys.executable, str(script), flag], capture_output=True, text=True, timeout=60
        )
        assert done.returncode == 0, done.stderr
        assert "-max_total_time=S" in done.stdout and "Instrumenting" not in done.stderr
