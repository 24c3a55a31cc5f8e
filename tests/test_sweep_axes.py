"""Sweep axes and plans: lists, ranges, product vs zip, and the errors (behgraph.sweeps)."""

from __future__ import annotations

import pytest

from behgraph.sweeps.axes import Axis, AxisError, parse_values
from behgraph.sweeps.plan import SweepSpec, plan, variants

STRIDE = "lower.walk.step[*].stride"


def test_a_list_keeps_its_values_as_beh_text() -> None:
    axis = Axis.parse("set", f"{STRIDE}=0.10, 0.12,0.14")
    assert axis == Axis("set", STRIDE, ("0.10", "0.12", "0.14"))


def test_a_range_gives_count_values_with_both_ends() -> None:
    axis = Axis.parse("define", "WAIT_THRESHOLD=0.002:0.010:5")
    assert axis.values == ("0.002", "0.004", "0.006", "0.008", "0.01")


def test_a_whole_range_gives_integers() -> None:
    assert parse_values("1:5:5", "-D N") == ("1", "2", "3", "4", "5")


def test_commas_inside_brackets_and_strings_do_not_split() -> None:
    assert parse_values("[1, 2],[3, 4]", "-D X") == ("[1, 2]", "[3, 4]")
    assert parse_values('"a,b","c"', "-D S") == ('"a,b"', '"c"')


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("WAIT_THRESHOLD", "expected NAME=VALUES"),
        ("=1,2", "expected NAME=VALUES"),
        ("X=", "no values"),
        ("X=1,,2", "an empty value"),
        ("X=1,1", "given twice"),
        ("X=0:1:zero", "not start:stop:count"),
        ("X=0:1:0", "the count must be"),
        ("X=0:inf:3", "must be finite"),
    ],
)
def test_malformed_axes_say_what_is_wrong(text: str, message: str) -> None:
    with pytest.raises(AxisError, match=message):
        Axis.parse("define", text)


def _spec(zip_axes: bool = False, seeds: int = 2) -> SweepSpec:
    stride = Axis.parse("set", f"{STRIDE}=0.10,0.14")
    terrain = Axis.of_list("terrain", "terrain", "flat,rough")
    return SweepSpec("graphs/lauron.beh", (stride, terrain), seeds=seeds, seconds=1, zip=zip_axes)


def test_the_product_crosses_every_axis_and_every_seed() -> None:
    points = plan(_spec())
    assert len(points) == 2 * 2 * 2
    settings = [dict(point.values) for point in points]
    assert settings[0] == {STRIDE: "0.10", "terrain": "flat", "seed": "0"}
    assert settings[1] == {STRIDE: "0.10", "terrain": "flat", "seed": "1"}
    assert settings[2] == {STRIDE: "0.10", "terrain": "rough", "seed": "0"}
    assert points[-1].options.terrain == "rough"
    assert points[-1].options.overrides.sets == {STRIDE: "0.14"}
    assert [p.options.seed for p in points] == [0, 1] * 4


def test_zip_pairs_the_axes_and_still_crosses_the_seeds() -> None:
    points = plan(_spec(zip_axes=True))
    pairs = [(p.options.overrides.sets[STRIDE], p.options.terrain) for p in points]
    assert pairs == [("0.10", "flat")] * 2 + [("0.14", "rough")] * 2


def test_zip_refuses_axes_of_different_lengths() -> None:
    stride = Axis.parse("set", f"{STRIDE}=0.10,0.12,0.14")
    terrain = Axis.of_list("terrain", "terrain", "flat,rough")
    with pytest.raises(AxisError, match="--zip needs axes of one length"):
        SweepSpec("g.beh", (stride, terrain), zip=True)


def test_an_axis_given_twice_is_an_error() -> None:
    axis = Axis.parse("define", "X=1,2")
    with pytest.raises(AxisError, match="given twice"):
        SweepSpec("g.beh", (axis, axis))


def test_each_distinct_graph_variant_is_listed_once() -> None:
    # terrain and seed do not change the graph: two strides, two compiled variants
    assert len(variants(plan(_spec()))) == 2
