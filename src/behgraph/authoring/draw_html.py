"""A single self-contained HTML page showing a drawn graph: pan, zoom, and details on hover.

The page inlines the SVG that Graphviz drew from `to_dot(drawing)` and a small script (no CDN,
no network): the wheel zooms about the pointer, dragging pans, `0` resets; hovering a node
shows its type, implementation, ports and parameters and dims everything not wired to it.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from html import escape

from behgraph.authoring.draw_dot import node_id
from behgraph.authoring.drawing import Drawing, NodeView

_XML_PROLOGUE = re.compile(r"^.*?(?=<svg\b)", re.DOTALL)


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
            {"name": p.label, "class": p.port_class.value.replace("_", " "), "type": p.type}
            for p in node.ports
        ],
        "params": {name: _param_text(values) for name, values in node.params.items()},
    }


def _param_text(values: Sequence[object]) -> str:
    if all(value == values[0] for value in values):
        return json.dumps(values[0])
    return json.dumps(values)


def to_html(drawing: Drawing, svg: str) -> str:
    """The page: `svg` is Graphviz's rendering of `to_dot(drawing, tooltips=False)`."""
    data = json.dumps(node_details(drawing), sort_keys=True, ensure_ascii=False)
    return (
        _PAGE.replace("@TITLE@", escape(drawing.title))
        .replace("@SVG@", _XML_PROLOGUE.sub("", svg, count=1))
        .replace("@DATA@", data.replace("</", "<\\/"))
    )


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@TITLE@ — behgraph</title>
<style>
  html, body { margin: 0; height: 100%; font: 14px/1.4 Helvetica, Arial, sans-serif; }
  body { display: flex; flex-direction: column; }
  header { padding: 6px 12px; background: #333; color: #eee; display: flex; gap: 16px; }
  header .help { color: #aaa; }
  #canvas { flex: 1; overflow: hidden; cursor: grab; background: #fff; }
  #canvas.dragging { cursor: grabbing; }
  #canvas svg { width: 100%; height: 100%; display: block; }
  #panel { position: fixed; right: 12px; top: 44px; max-width: 420px; max-height: 80vh;
           overflow: auto; background: #fffff4; border: 1px solid #999; border-radius: 4px;
           padding: 8px 12px; box-shadow: 0 2px 8px rgba(0,0,0,.2); display: none; }
  #panel h2 { margin: 0 0 4px; font-size: 16px; }
  #panel table { border-collapse: collapse; margin-top: 6px; }
  #panel td { padding: 1px 8px 1px 0; vertical-align: top; }
  #panel .muted { color: #666; }
  g.dim { opacity: 0.2; }
</style>
</head>
<body>
<header><b>@TITLE@</b>
  <span class="help">wheel: zoom · drag: pan · 0: reset · hover a node for its ports</span>
</header>
<div id="canvas">
@SVG@
</div>
<div id="panel"></div>
<script type="application/json" id="behgraph-data">@DATA@</script>
<script>
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("behgraph-data").textContent);
  const canvas = document.getElementById("canvas");
  const panel = document.getElementById("panel");
  const svg = canvas.querySelector("svg");
  svg.removeAttribute("width");
  svg.removeAttribute("height");
  const box = svg.viewBox.baseVal;
  const home = { x: box.x, y: box.y, width: box.width, height: box.height };

  function toSvg(event) {
    const rect = svg.getBoundingClientRect();
    const scale = Math.max(box.width / rect.width, box.height / rect.height);
    const offsetX = (rect.width * scale - box.width) / 2;
    const offsetY = (rect.height * scale - box.height) / 2;
    return { x: box.x - offsetX + (event.clientX - rect.left) * scale,
             y: box.y - offsetY + (event.clientY - rect.top) * scale, scale: scale };
  }
  function zoomAt(point, factor) {
    box.x = point.x - (point.x - box.x) * factor;
    box.y = point.y - (point.y - box.y) * factor;
    box.width *= factor;
    box.height *= factor;
  }
  canvas.addEventListener("wheel", function (event) {
    event.preventDefault();
    zoomAt(toSvg(event), event.deltaY < 0 ? 1 / 1.15 : 1.15);
  }, { passive: false });

  let drag = null;
  canvas.addEventListener("pointerdown", function (event) {
    drag = { x: event.clientX, y: event.clientY, scale: toSvg(event).scale };
    canvas.classList.add("dragging");
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", function (event) {
    if (!drag) return;
    box.x -= (event.clientX - drag.x) * drag.scale;
    box.y -= (event.clientY - drag.y) * drag.scale;
    drag.x = event.clientX;
    drag.y = event.clientY;
  });
  function endDrag() { drag = null; canvas.classList.remove("dragging"); }
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
  document.addEventListener("keydown", function (event) {
    if (event.key === "0") Object.assign(box, home);
    if (event.key === "+" || event.key === "=") zoomAt(centre(), 1 / 1.25);
    if (event.key === "-") zoomAt(centre(), 1.25);
  });
  function centre() { return { x: box.x + box.width / 2, y: box.y + box.height / 2 }; }

  function element(tag, text, className) {
    const node = document.createElement(tag);
    if (text !== undefined) node.textContent = text;
    if (className) node.className = className;
    return node;
  }
  function row(table, cells) {
    const tr = table.insertRow();
    cells.forEach(function (cell) { tr.insertCell().textContent = cell; });
  }
  function show(id) {
    const info = data.nodes[id];
    panel.replaceChildren();
    panel.appendChild(element("h2", info.label));
    let what = info.kind + " · level " + info.level;
    if (info.type) what += " · " + info.type + " (" + info.impl + ")";
    if (info.divisor > 1) what += " · every " + info.divisor + " cycles";
    if (info.timeout) what += " · holds " + info.timeout;
    panel.appendChild(element("div", what, "muted"));
    if (info.ports.length) {
      const ports = element("table");
      info.ports.forEach(function (p) { row(ports, [p.class, p.name, p.type]); });
      panel.appendChild(ports);
    }
    const names = Object.keys(info.params);
    if (names.length) {
      const params = element("table");
      names.forEach(function (name) { row(params, [name, "=", info.params[name]]); });
      panel.appendChild(params);
    }
    if (info.source) panel.appendChild(element("div", info.source, "muted"));
    panel.style.display = "block";
    highlight(id);
  }
  function highlight(id) {
    const near = new Set([id]);
    Object.entries(data.edges).forEach(function ([edge, ends]) {
      const touches = ends[0] === id || ends[1] === id;
      if (touches) { near.add(ends[0]); near.add(ends[1]); }
      const g = document.getElementById(edge);
      if (g) g.classList.toggle("dim", !touches);
    });
    Object.keys(data.nodes).forEach(function (node) {
      const g = document.getElementById(node);
      if (g) g.classList.toggle("dim", !near.has(node));
    });
  }
  function hide() {
    panel.style.display = "none";
    svg.querySelectorAll("g.dim").forEach(function (g) { g.classList.remove("dim"); });
  }
  Object.keys(data.nodes).forEach(function (id) {
    const g = document.getElementById(id);
    if (!g) return;
    g.addEventListener("mouseenter", function () { show(id); });
    g.addEventListener("mouseleave", hide);
  });
})();
</script>
</body>
</html>
"""
