"""The examples a newcomer starts from: each is commented, lints clean against the real
catalogs and compiles."""

from __future__ import annotations

from pathlib import Path

import pytest

from behgraph.catalogs import implementation_names
from behgraph.compiler import compile_file

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.beh"))


def test_there_are_at_least_three_examples() -> None:
    names = {p.name for p in EXAMPLES}
    assert {"hello.beh", "suppression.beh", "multirate.beh"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_is_clean_and_compiles(path: Path) -> None:
    result = compile_file(str(path), known_impls=implementation_names())
    assert result.diagnostics == [], [f"{d.span} {d.code} {d.message}" for d in result.diagnostics]
    assert result.ok and result.schedule is not None


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_opens_with_an_explanation(path: Path) -> None:
    head = path.read_text().splitlines()[:3]
    assert all(line.startswith("//") for line in head)


def test_suppression_example_is_the_papers_fig5() -> None:
    schedule = compile_file(str(EXAMPLES[0].parent / "suppression.beh")).schedule
    assert schedule is not None
    ports = schedule.ports
    writer = {st.dst: ports[st.src].owner for st in schedule.steps if st.kind == "copy"}
    for leg in range(6):
        first, second = [a for a in schedule.arbiters if a.path.startswith(f"leg[{leg}].")]
        # ground contact suppresses balance; the step suppresses the result (both)
        assert [writer[first.inputs[0]], writer[first.inputs[1]]] == [f"contact[{leg}]",
                                                                      f"balance[{leg}]"]
        assert [writer[second.inputs[0]], writer[second.inputs[1]]] == [f"step[{leg}]",
                                                                        first.path]
        assert second.timeout is not None and second.timeout.cycles == 3


def test_multirate_example_runs_levels_at_divisors() -> None:
    schedule = compile_file(str(EXAMPLES[0].parent / "multirate.beh")).schedule
    assert schedule is not None
    divisors = {i.path: i.divisor for i in schedule.instances}
    assert divisors["joint[0]"] == 1 and divisors["pose"] == 2
    assert divisors["range"] == 5 and divisors["watch"] == 10
