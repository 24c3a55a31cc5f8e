"""`beh graph`: the drawing folded from the Schedule, its DOT (golden files), SVG/PNG/HTML."""

from __future__ import annotations

import json
import os
import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from behgraph.authoring.draw_dot import to_dot
from behgraph.authoring.draw_html import node_details, to_html
from behgraph.authoring.drawing import UnknownLevel, build_drawing
from behgraph.cli import main
from behgraph.compiler.pipeline import compile_file
from behgraph.compiler.schedule import Schedule

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests/golden"
UPDATE = os.environ.get("BEH_UPDATE_GOLDEN") == "1"
HAS_DOT = shutil.which("dot") is not None


def _schedule(relative: str) -> Schedule:
    """Compile with the path relative to the repository, as a user in its root would."""
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        result = compile_file(relative)
    finally:
        os.chdir(cwd)
    assert result.ok and result.schedule is not None, result.diagnostics
    return result.schedule


def _drawn_sources() -> list[str]:
    examples = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "examples").glob("*.beh"))
    valid = [path for path in examples if compile_file(str(ROOT / path)).ok]
    return valid + sorted(str(p.relative_to(ROOT)) for p in GOLDEN.glob("*.beh"))


@pytest.mark.parametrize("source", _drawn_sources())
def test_dot_matches_its_golden_file(source: str) -> None:
    dot = to_dot(build_drawing(_schedule(source)))
    golden = GOLDEN / (Path(source).stem + ".dot")
    if UPDATE:
        golden.write_text(dot, encoding="utf-8")
    assert golden.exists(), f"no golden file; run BEH_UPDATE_GOLDEN=1 pytest {__file__}"
    assert dot == golden.read_text(encoding="utf-8"), (
        f"{source} draws differently; if intended: BEH_UPDATE_GOLDEN=1 pytest tests/test_draw.py"
    )


def test_drawing_is_deterministic() -> None:
    first = to_dot(build_drawing(_schedule("graphs/lauron.beh")))
    second = to_dot(build_drawing(_schedule("graphs/lauron.beh")))
    assert first == second


def test_lauron_bands_stack_the_levels_bottom_to_top_with_folded_legs() -> None:
    schedule = _schedule("graphs/lauron.beh")
    drawing = build_drawing(schedule)
    assert drawing.levels == ["plant", *[level for level in schedule.levels if level != "plant"]]
    assert len(drawing.levels) >= 6  # the plant, the legs and the paper's five levels
    dot = to_dot(drawing)
    clusters = re.findall(r'subgraph "cluster_(\d+)_(\w+)"', dot)
    assert [name for _, name in clusters] == drawing.levels
    kin = drawing.node("lower.body.standing.legs.kin[*]")
    assert (kin.label, kin.count, kin.level) == ("lower.body.standing.legs.kin[6]", 6, "legs")
    assert 'PORT="in1"' in dot  # a priority module with numbered slots
    priority = next(node for node in drawing.nodes if node.kind == "priority")
    assert priority.slots == ["contact", "balance"]


def test_lauron_shows_the_coordination_as_arbiters() -> None:
    """Fig. 5's step and step-higher suppressions and the balance level's wait (an inhibition
    of the body step) are nodes of the drawing, not decisions hidden in behaviours."""
    drawing = build_drawing(_schedule("graphs/lauron.beh"))
    kinds = sorted((node.kind, node.key) for node in drawing.nodes if node.kind != "behaviour")
    assert ("inhibit", "lower.body.standing.balance.move.dof[*]:inhibit1") in kinds
    suppressions = [key for kind, key in kinds if kind == "suppress"]
    assert suppressions == [
        "lower.body.standing.legs.kin[*].foot_target:suppress1",
        "lower.body.standing.legs.kin[*].foot_target:suppress2",
    ]


def test_expand_draws_every_leg() -> None:
    drawing = build_drawing(_schedule("graphs/lauron.beh"), expand=True)
    kin = "lower.body.standing.legs.kin"
    legs = sorted(
        node.key
        for node in drawing.nodes
        if node.kind == "behaviour" and node.key.startswith(kin + "[")
    )
    assert legs == [f"{kin}[{k}]" for k in range(6)]
    plant = drawing.node("plant")
    assert {f"foot_force[{k}]" for k in range(6)} <= {port.key for port in plant.ports}


def test_suppression_and_inhibition_are_circled_s_and_i_with_their_timeouts() -> None:
    drawing = build_drawing(_schedule("tests/golden/fig5_suppression.beh"))
    kinds = sorted((n.kind, n.timeout) for n in drawing.nodes if n.kind in ("suppress", "inhibit"))
    assert kinds == [("inhibit", "0.05 s (5 cycles)"), ("suppress", ""), ("suppress", "3 cycles")]
    dot = to_dot(drawing)
    assert dot.count('label="S"') == 2 and dot.count('label="I"') == 1
    # the subsumed wire runs through the S: no arrowhead where it enters the circle
    assert 'arrowtail="none"' in dot


def test_priority_slots_face_where_their_messages_come_from() -> None:
    dot = to_dot(build_drawing(_schedule("tests/golden/sensor_priority.beh")))
    label = next(line for line in dot.splitlines() if line.strip().startswith('"position"'))
    assert label.index('PORT="out"') < label.index('PORT="in1"') < label.index('PORT="in2"')
    assert "1 gps" in label and "2 odometry" in label
    lauron = to_dot(build_drawing(_schedule("graphs/lauron.beh")))
    control = next(line for line in lauron.splitlines() if "1 contact" in line)
    assert control.index('PORT="in1"') < control.index('PORT="out"')


def test_level_selects_one_level_and_the_nodes_wired_to_it() -> None:
    drawing = build_drawing(_schedule("graphs/lauron.beh"), level="compliance")
    inside = {node.key for node in drawing.nodes if not node.context}
    assert inside == {node.key for node in drawing.nodes if node.level == "compliance"}
    assert inside and len(drawing.nodes) > len(inside)
    assert all(node.level != "drive" for node in drawing.nodes)
    with pytest.raises(UnknownLevel, match="walk"):
        build_drawing(_schedule("graphs/lauron.beh"), level="nowhere")


def test_depth_collapses_groups_to_their_exported_wires() -> None:
    schedule = _schedule("tests/golden/groups.beh")
    flat = build_drawing(schedule)
    assert {"joint[*].filter", "joint[*].servo"} <= {node.key for node in flat.nodes}
    collapsed = build_drawing(schedule, depth=1)
    joint = collapsed.node("joint[*]")
    assert (joint.kind, joint.label) == ("group", "joint[2]")
    assert sorted(port.key for port in joint.ports) == ["filter.raw", "servo.torque"]
    assert collapsed.levels == ["plant", "low"]


def test_html_page_is_self_contained_and_describes_every_node() -> None:
    drawing = build_drawing(_schedule("tests/golden/groups.beh"))
    page = to_html(drawing)
    assert page.startswith("<!DOCTYPE html>") and "<svg" in page and "<?xml" not in page
    assert "<script src" not in page and "http://" not in page.replace("http://www.w3.org", "")
    data = json.loads(re.search(r'id="behgraph-data">(.*?)</script>', page, re.S)[1])
    assert data == json.loads(json.dumps(node_details(drawing)))
    servo = next(n for n in data["nodes"].values() if n["label"] == "joint[2].servo")
    assert servo["params"]["gain"] == "0.5" and servo["type"] == "Servo"
    assert {p["name"] for p in servo["ports"]} == {"angle", "torque"}
    for node_id in data["nodes"]:  # every node drawn under the id the script looks up
        assert f'<g id="{node_id}" class="node' in page
    for edge_id in data["edges"]:
        assert f'<g id="{edge_id}" class="edge' in page


def _graph(*args: str) -> object:
    cwd = Path.cwd()
    os.chdir(ROOT)
    try:
        return CliRunner().invoke(main, ["graph", *args])
    finally:
        os.chdir(cwd)


def test_cli_writes_dot_to_stdout_by_default() -> None:
    result = _graph("tests/golden/groups.beh")
    assert result.exit_code == 0, result.output
    assert result.stdout.startswith("digraph behgraph {")


def test_cli_svg_needs_graphviz_and_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "hello.svg"
    if HAS_DOT:
        result = _graph("tests/golden/groups.beh", "-o", str(out))
        assert result.exit_code == 0, result.output
        assert "<svg" in out.read_text(encoding="utf-8")
    monkeypatch.setenv("PATH", str(tmp_path))  # no `dot` here
    result = _graph("tests/golden/groups.beh", "-o", str(tmp_path / "missing.png"))
    assert result.exit_code == 1
    assert "Graphviz" in result.stderr and "`dot`" in result.stderr
    assert "-o graph.html" in result.stderr  # the page that needs no Graphviz
    assert "Traceback" not in result.output
    assert not (tmp_path / "missing.png").exists()


def test_cli_html_page_needs_no_graphviz(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))  # no `dot` here: the page is laid out in Python
    out = tmp_path / "lauron.html"
    result = _graph("graphs/lauron.beh", "-o", str(out))
    assert result.exit_code == 0, result.output
    page = out.read_text(encoding="utf-8")
    assert '<g id="n0" class="node' in page and "behgraph-data" in page


def test_cli_refuses_a_graph_with_errors(tmp_path: Path) -> None:
    bad = tmp_path / "bad.beh"
    bad.write_text("rate 100 Hz;\nlevels a;\nplant = Nothing();\n", encoding="utf-8")
    result = _graph(str(bad))
    assert result.exit_code == 1
    assert "E101" in result.stderr and "Traceback" not in result.output


def test_cli_says_a_library_file_has_nothing_to_draw() -> None:
    result = _graph("graphs/plant.beh")
    assert result.exit_code == 1 and "nothing to draw" in result.stderr


def test_cli_rejects_an_unknown_suffix_and_level(tmp_path: Path) -> None:
    result = _graph("tests/golden/groups.beh", "-o", str(tmp_path / "x.jpg"))
    assert result.exit_code == 2 and ".svg" in result.stderr  # usage errors exit 2
    result = _graph("tests/golden/groups.beh", "--level", "nowhere")
    assert result.exit_code == 2 and "plant, low, high" in result.stderr


def test_a_string_parameter_cannot_end_or_swallow_the_pages_data_block(tmp_path: Path) -> None:
    """Only `</` was escaped: a string `<!--<script>` in a parameter put the HTML tokenizer in
    its "double escaped" state, so the data block's own `</script>` no longer closed it and
    the rest of the page was swallowed."""
    source = (ROOT / "examples" / "hello.beh").read_text(encoding="utf-8")
    note = "<!--<script></script><b>"
    source = source.replace(
        '    param value: float[3] (rad);',
        f'    param value: float[3] (rad);\n    param note: string = "{note}";',
        1,
    ).replace('import "../graphs/plant.beh"', 'import "plant.beh"')
    shutil.copy(ROOT / "graphs" / "plant.beh", tmp_path / "plant.beh")
    graph = tmp_path / "note.beh"
    graph.write_text(source, encoding="utf-8")
    result = compile_file(str(graph))
    assert result.ok and result.schedule is not None, result.diagnostics
    page = to_html(build_drawing(result.schedule))
    block = re.search(r'id="behgraph-data">(.*?)</script>', page, re.S)[1]  # type: ignore[index]
    assert "<" not in block
    hold = next(n for n in json.loads(block)["nodes"].values() if n["label"] == "stand")
    assert hold["params"]["note"] == json.dumps(note, ensure_ascii=False)
