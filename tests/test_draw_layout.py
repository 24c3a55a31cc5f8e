"""The pure-Python layered layout the HTML page draws (no Graphviz): bands, rows, wires."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from behgraph.authoring.draw_html import to_html
from behgraph.authoring.drawing import Drawing, build_drawing
from behgraph.authoring.layout import Box, Layout, layout
from behgraph.authoring.layout_svg import to_svg
from behgraph.compiler.pipeline import compile_file, compile_text

ROOT = Path(__file__).resolve().parents[1]
GRAPHS = ["graphs/lauron.beh", "tests/golden/groups.beh", "examples/suppression.beh"]


def _drawing(relative: str, *, expand: bool = False) -> Drawing:
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        result = compile_file(relative)
    finally:
        os.chdir(cwd)
    assert result.schedule is not None, result.diagnostics
    return build_drawing(result.schedule, expand=expand)


def _overlap(a: Box, b: Box) -> bool:
    return (
        a.x < b.x + b.width
        and b.x < a.x + a.width
        and a.y < b.y + b.height
        and b.y < a.y + a.height
    )


@pytest.fixture(params=[(g, e) for g in GRAPHS for e in (False, True)], ids=str)
def placed(request: pytest.FixtureRequest) -> tuple[Drawing, Layout]:
    relative, expand = request.param
    drawing = _drawing(relative, expand=expand)
    return drawing, layout(drawing)


def test_every_node_sits_inside_its_levels_band_and_bands_rise_to_the_top(
    placed: tuple[Drawing, Layout],
) -> None:
    drawing, result = placed
    bands = {band.level: band for band in result.bands}
    assert [band.level for band in result.bands] == drawing.levels
    tops = [band.y for band in result.bands]
    assert tops == sorted(tops, reverse=True)  # the first level (the plant) lowest on the page
    for box in result.boxes:
        band = bands[box.node.level]
        assert band.y <= box.y and box.y + box.height <= band.y + band.height, box.node.key
        assert box.x >= 0 and box.x + box.width <= result.width


def test_no_two_nodes_overlap(placed: tuple[Drawing, Layout]) -> None:
    _, result = placed
    boxes = result.boxes
    clashes = [
        (a.node.key, b.node.key)
        for i, a in enumerate(boxes)
        for b in boxes[i + 1 :]
        if _overlap(a, b)
    ]
    assert clashes == []


def test_inside_a_band_sensor_data_rises_and_commands_descend(
    placed: tuple[Drawing, Layout],
) -> None:
    drawing, result = placed
    box = {b.node.key: b for b in result.boxes}
    for edge in drawing.edges:
        src, dst = box[edge.src[0]], box[edge.dst[0]]
        if edge.delayed or src is dst or src.node.level != dst.node.level:
            continue
        if edge.pass_name == "sensor":
            assert dst.y + dst.height <= src.y, (edge.src, edge.dst)  # receiver above
        else:
            assert src.y + src.height <= dst.y, (edge.src, edge.dst)  # receiver below


def test_wires_leave_and_enter_at_their_ports(placed: tuple[Drawing, Layout]) -> None:
    _, result = placed
    box = {b.node.key: b for b in result.boxes}
    for wire in result.wires:
        points = [float(v) for v in re.findall(r"-?[\d.]+", wire.path)]
        for (node, port), point in ((wire.edge.src, points[:2]), (wire.edge.dst, points[-2:])):
            cell = box[node].cell(port)
            if box[node].node.kind in ("suppress", "inhibit"):  # on the circle's rim
                centre = (box[node].x + box[node].width / 2, box[node].y + box[node].height / 2)
                distance = abs(point[0] - centre[0]) + abs(point[1] - centre[1])
                assert distance == pytest.approx(box[node].width / 2, abs=0.06)
            else:
                assert cell is not None, (node, port)
                assert point == pytest.approx(cell.anchor, abs=0.06)


def test_lauron_folded_has_every_level_and_its_fig5_arbitration() -> None:
    """Fig. 5 per leg: a priority module (ground contact > balance) that the step's target and
    then step-higher's raised target suppress; the waiting is an inhibition."""
    drawing = _drawing("graphs/lauron.beh")
    svg = to_svg(drawing)
    # 23: the plant, the behaviours folded per array, the arbiters — with the contact and
    # inclination filters, the drive level's fixed centre, odometry, hold and `centre`, and the
    # walk level's support polygon.
    assert len(re.findall(r'<g id="n\d+" class="node', svg)) == len(drawing.nodes) == 23
    assert len(re.findall(r'<g id="e\d+" class="edge', svg)) == len(drawing.edges)
    priority = drawing.position("lower.body.target[*]")
    module = re.search(rf'<g id="n{priority}" class="node priority".*?</g></g>', svg, re.S)
    assert module is not None
    assert re.findall(r'data-slot="(\d)"', module[0]) == ["1", "2"]
    centre = re.search(rf'<g id="n{drawing.position("drive.centre")}" class="node priority"', svg)
    assert centre is not None  # the drive level's fixed > hold is visible too
    target = "lower.body.standing.legs.kin[*].foot_target"
    for arbiter in (f"{target}:suppress1", f"{target}:suppress2"):
        assert f'<g id="n{drawing.position(arbiter)}" class="node' in svg
    for level in drawing.levels:
        assert f">{level}</text>" in svg


def test_the_page_is_the_same_bytes_for_the_same_graph() -> None:
    first = to_html(_drawing("graphs/lauron.beh", expand=True))
    assert first == to_html(_drawing("graphs/lauron.beh", expand=True))


def test_a_chain_longer_than_pythons_recursion_limit_gets_one_row_per_link() -> None:
    links = 1100  # above sys.getrecursionlimit()'s default of 1000
    lines = [
        "rate 100 Hz;",
        "levels a;",
        'plant P { impl "sim.p"; sensor out x: float; }',
        'behaviour S { impl "b.s"; sensor in x: float; sensor out y: float; }',
        "plant = P();",
        *(f"s{i} = S() at a;" for i in reversed(range(links))),  # the top of the chain first
        "plant.x -> s0.x;",
        *(f"s{i - 1}.y -> s{i}.x;" for i in range(1, links)),
    ]
    schedule = compile_text("\n".join(lines) + "\n", "chain.beh").schedule
    assert schedule is not None
    placed = layout(build_drawing(schedule))
    heights = sorted({box.y for box in placed.boxes if box.node.level == "a"})
    assert len(heights) == links  # sensor data rises: each link one row above the one before
