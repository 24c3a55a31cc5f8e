"""A single self-contained HTML page showing a drawn graph: pan, zoom, details on hover, and
optionally a player over a recorded run.

The page inlines the SVG of the pure-Python layout (layout.py, layout_svg.py: no Graphviz), its
stylesheet and script (page/graph_page.css, page/graph_page.js: no CDN, no network). The wheel
zooms about the pointer, dragging pans, `0` resets; hovering a node shows its type,
implementation, ports and parameters and dims everything not wired to it. With `frames`
(replay_frames.py) the page gets a timeline slider: wires that carried a message in the cycle
shown are drawn solid (class `carried`), the slot that won each arbiter is lit (class `won`,
`data-won` = the array elements it won), a suppressor's or inhibitor's circle is lit where the
controlling input won, grey where its timeout holds the subsumed input off (node attribute
`data-winners`: each element's winner), and hovering a node lists its ports' values then.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from html import escape
from importlib.resources import files
from typing import Any

from behgraph.authoring.draw_dot import node_id
from behgraph.authoring.drawing import Drawing, NodeView, fold_key
from behgraph.authoring.layout_svg import to_svg
from behgraph.compiler.schedule import Schedule


def node_details(drawing: Drawing) -> dict[str, object]:
    """What the page shows on hover, keyed by SVG id: nodes `n<i>`, edges `e<i>`."""
    nodes = {node_id(drawing, node.key): _details(node) for node in drawing.nodes}
    edges = {
        f"e{index}": [node_id(drawing, edge.src[0]), node_id(drawing, edge.dst[0])]
        for index, edge in enumerate(drawing.edges)
    }
    return {"title": drawing.title, "nodes": nodes, "edges": edges}


def _details(node: NodeView) -> dict[str, object]:
    return {
        "label": node.label,
        "kind": node.kind,
        "level": node.level,
        "type": node.type_name,
        "impl": node.impl,
        "count": node.count,
        "divisor": node.divisor,
        "timeout": node.timeout,
        "source": node.source,
        "ports": [
            {
                "key": p.key,
                "name": p.label,
                "class": p.port_class.value.replace("_", " "),
                "type": p.type,
            }
            for p in node.ports
        ],
        "slots": node.slots,
        "params": {name: _param_text(values) for name, values in node.params.items()},
    }


def _param_text(values: Sequence[object]) -> str:
    if all(value == values[0] for value in values):
        return json.dumps(values[0])
    return json.dumps(values)


def to_html(
    drawing: Drawing, *, schedule: Schedule | None = None, frames: dict[str, Any] | None = None
) -> str:
    """The page; with `frames` (from `replay_frames(schedule, ...)`) and the `schedule` the
    drawing was built from, the page is a player over the recorded cycles."""
    data: dict[str, Any] = node_details(drawing)
    if frames is not None:
        if schedule is None:
            raise ValueError("to_html: a replay needs the schedule the drawing was built from")
        data["replay"] = player_data(drawing, schedule, frames)
    text = json.dumps(data, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    page = files("behgraph.authoring") / "page"
    return (
        _PAGE.replace("@TITLE@", escape(drawing.title))
        .replace("@CSS@", page.joinpath("graph_page.css").read_text(encoding="utf-8"))
        .replace("@JS@", page.joinpath("graph_page.js").read_text(encoding="utf-8"))
        .replace("@SVG@", to_svg(drawing))
        .replace("@DATA@", text.replace("<", "\\u003c"))  # no `</script>`, no `<!--<script>`
    )


def player_data(drawing: Drawing, schedule: Schedule, frames: dict[str, Any]) -> dict[str, Any]:
    """The frames keyed for the page: ports by index, each node's ports and arbiters by
    element, each wire's source ports."""
    recorded: dict[str, list[list[Any]]] = frames["ports"]
    paths = [spec.path for spec in schedule.ports if spec.path in recorded]
    index = {path: i for i, path in enumerate(paths)}
    port_path = {spec.id: spec.path for spec in schedule.ports}
    instances = {instance.path: instance for instance in schedule.instances}
    nodes: dict[str, Any] = {}
    for node in drawing.nodes:
        ports: dict[str, list[int]] = {}
        for element in node.elements:
            instance = instances.get(element)
            if instance is None:
                continue
            keys = {p.key for p in node.ports}
            for name, port_id in instance.ports.items():
                key = name if name in keys else fold_key(name)
                if port_path[port_id] in index:
                    ports.setdefault(key, []).append(index[port_path[port_id]])
        arbiters = [e for e in node.elements if e in frames["winners"]]
        nodes[node_id(drawing, node.key)] = {"ports": ports, "arbiters": arbiters}
    edges = {
        f"e{i}": [index[port_path[p]] for p in edge.sources if port_path[p] in index]
        for i, edge in enumerate(drawing.edges)
    }
    return {
        "cycles": frames["cycles"],
        "rate_hz": frames["rate_hz"],
        "ports": paths,
        "values": _shared_values([recorded[path] for path in paths]),
        "winners": frames["winners"],
        "nodes": nodes,
        "edges": edges,
    }


def _shared_values(values: list[list[list[Any]]]) -> list[Any]:
    """A port whose changes equal an earlier port's (a wire's two ends, mostly) is stored as
    that port's index: LAURON's 326 ports hold 115 distinct histories."""
    first: dict[str, int] = {}
    shared: list[Any] = []
    for index, changes in enumerate(values):
        text = json.dumps(changes, separators=(",", ":"))
        earlier = first.setdefault(text, index)
        shared.append(changes if earlier == index else earlier)
    return shared


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@TITLE@ — behgraph</title>
<style>
@CSS@</style>
</head>
<body>
<header><b>@TITLE@</b>
  <span class="help">wheel: zoom · drag: pan · 0: reset · hover a node for its ports</span>
</header>
<div id="player" hidden>
  <button id="play" type="button">▶ play</button>
  <input id="cycle" type="range" min="0" max="0" value="0" step="1" aria-label="cycle">
  <span class="clock"></span>
  <span class="key"><span class="won">won its arbiter</span>
    <span class="won">S / I: the suppressor / inhibitor won</span>
    <span class="held">S / I grey: its timeout holds</span>
    <span class="carried">solid wire: carried a message</span> · ← → step</span>
</div>
<div id="canvas">
@SVG@</div>
<div id="panel"></div>
<script type="application/json" id="behgraph-data">@DATA@</script>
<script>
@JS@</script>
</body>
</html>
"""
