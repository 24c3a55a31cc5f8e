"""Render a Drawing as Graphviz DOT, drawn the way Celaya & Albarral draw their controller.

Levels are horizontal bands stacked bottom (plant) to top (drive). A behaviour is a box with its
sensor ports on the left (sensor out above sensor in: data rises) and its control ports on the
right (control in above control out: commands descend), as MCA2 draws a module (the paper's
Fig. 3). A priority module is its own node with numbered slots, 1 the highest (Fig. 4).
Suppression and inhibition are Brooks' circled S and I on the wire they act on, with their
timeouts. Sensor wires are blue, control wires red; a wire delayed by one cycle is dashed.

Pure text generation: no Graphviz needed to produce DOT.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape

from behgraph.authoring.drawing import Drawing, EdgeView, NodeView, PortView
from behgraph.compiler.schedule import PortClass

SENSOR_COLOUR = "#1f5fa8"
CONTROL_COLOUR = "#b03a2e"
SENSOR_FILL = "#dbe8f7"
CONTROL_FILL = "#f7dedb"
CONTEXT_COLOUR = "#9a9a9a"
BAND_FILLS = ("#f4f4f4", "#ebebeb")
FONT = "Helvetica"
BUNDLE_WIDTH = "2.2"  # a folded array of wires
LEGEND = (
    "blue: sensor data (rises in the sense pass) · red: commands (descend in the control pass)"
    " · bold: an array of wires · dashed: delayed one cycle (z⁻¹)"
)

# Reading order of port classes down each side of a box (Fig. 3 of the paper).
_LEFT = (PortClass.SENSOR_OUT, PortClass.SENSOR_IN)
_RIGHT = (PortClass.CONTROL_IN, PortClass.CONTROL_OUT)
_ARROW = {
    PortClass.SENSOR_OUT: "▲ ",
    PortClass.SENSOR_IN: "△ ",
    PortClass.CONTROL_IN: " ▽",
    PortClass.CONTROL_OUT: " ▼",
}


def to_dot(drawing: Drawing, *, tooltips: bool = True) -> str:
    """The whole graph as DOT text; same Drawing, same text.

    Nodes get the SVG ids `n<index>` and edges `e<index>` (their order in the Drawing), which
    the HTML page uses; `tooltips` adds each node's ports and parameters as its SVG tooltip.
    """
    lines = [
        "digraph behgraph {",
        f"  graph [rankdir=BT, newrank=true, compound=true, nodesep=0.35, ranksep=0.45,"
        f" fontname={_q(FONT)}, fontsize=12, labelloc=t, label={_q(_title(drawing))}];",
        f"  node [fontname={_q(FONT)}, fontsize=10, shape=plaintext];",
        f"  edge [fontname={_q(FONT)}, fontsize=9, arrowsize=0.7];",
    ]
    for index, level in enumerate(drawing.levels):
        lines += _band(drawing, index, level, tooltips)
    lines += _band_order(drawing)
    lines += [_edge(drawing, index, edge) for index, edge in enumerate(drawing.edges)]
    lines.append("}")
    return "\n".join(lines) + "\n"


def _title(drawing: Drawing) -> str:
    rate = f" — {drawing.base_rate_hz:g} Hz" if drawing.base_rate_hz else ""
    return f"{drawing.title}{rate}\n{LEGEND}"


def _band(drawing: Drawing, index: int, level: str, tooltips: bool) -> list[str]:
    """One level: a cluster holding its nodes and an invisible anchor that orders the bands."""
    fill = BAND_FILLS[index % len(BAND_FILLS)]
    lines = [
        f"  subgraph {_q(f'cluster_{index}_{level}')} {{",
        f"    label={_q(level)}; labeljust=l; labelloc=b; style=filled; color={_q(fill)};"
        f" fillcolor={_q(fill)}; fontsize=14;",
        f'    {_q(_anchor(index))} [shape=point, style=invis, width=0, height=0, label=""];',
    ]
    lines += [
        f"    {_node(node, node_id(drawing, node.key), tooltips)}"
        for node in drawing.nodes_in(level)
    ]
    lines.append("  }")
    return lines


def _band_order(drawing: Drawing) -> list[str]:
    """Invisible edges that keep each level's nodes above the band below it."""
    lines = []
    for index, level in enumerate(drawing.levels):
        above = index + 1 < len(drawing.levels)
        for node in drawing.nodes_in(level):
            lines.append(f"  {_q(_anchor(index))} -> {_q(node.key)} [style=invis, weight=0];")
            if above:
                lines.append(
                    f"  {_q(node.key)} -> {_q(_anchor(index + 1))} [style=invis, weight=0];"
                )
        if above:
            lines.append(
                f"  {_q(_anchor(index))} -> {_q(_anchor(index + 1))} [style=invis, weight=10];"
            )
    return lines


def _anchor(index: int) -> str:
    return f"level{index}"


def node_id(drawing: Drawing, key: str) -> str:
    """The SVG id of a node: `n` and its position in the Drawing."""
    return f"n{drawing.position(key)}"


def _node(node: NodeView, svg_id: str, tooltips: bool) -> str:
    attrs = {"id": svg_id}
    if tooltips:
        attrs["tooltip"] = _tooltip(node)
    if node.kind in ("suppress", "inhibit"):
        attrs |= {
            "shape": "circle",
            "label": "S" if node.kind == "suppress" else "I",
            "width": "0.32",
            "fixedsize": "true",
            "fontsize": "12",
            "xlabel": node.timeout,
            "color": CONTEXT_COLOUR if node.context else "black",
        }
        return f"{_q(node.key)} [{_attrs(attrs)}];"
    label = _priority_table(node) if node.kind == "priority" else _box_table(node)
    return f"{_q(node.key)} [{_attrs(attrs)}, label=<{label}>];"


def _box_table(node: NodeView) -> str:
    """A behaviour, the plant or a collapsed group: sensor ports left, control ports right."""
    left = _side(node, _LEFT)
    right = _side(node, _RIGHT)
    rows = max(len(left), len(right), 1)
    border = CONTEXT_COLOUR if node.context else "black"
    title = _box_title(node)
    cells = []
    for row in range(rows):
        cell_left = _side_cell(node, left, row, "LEFT")
        cell_right = _side_cell(node, right, row, "RIGHT")
        middle = (
            f'<TD ROWSPAN="{rows}" BGCOLOR="{_box_fill(node)}">{title}</TD>' if row == 0 else ""
        )
        cells.append(f"<TR>{cell_left}{middle}{cell_right}</TR>")
    return (
        f'<TABLE BORDER="1" CELLBORDER="1" CELLSPACING="0" CELLPADDING="3" COLOR="{border}"'
        f' STYLE="{_box_style(node)}">{"".join(cells)}</TABLE>'
    )


def _box_title(node: NodeView) -> str:
    colour = CONTEXT_COLOUR if node.context else "black"
    lines = [f'<FONT COLOR="{colour}"><B>{escape(node.label)}</B></FONT>']
    subtitle = node.type_name if node.kind != "group" else "group"
    if node.kind == "plant":
        subtitle = f"plant: {node.type_name}"
    if subtitle:
        lines.append(f'<FONT POINT-SIZE="8" COLOR="{colour}">{escape(subtitle)}</FONT>')
    if node.divisor > 1:
        lines.append(f'<FONT POINT-SIZE="8" COLOR="{colour}">every {node.divisor} cycles</FONT>')
    return "<BR/>".join(lines)


def _box_fill(node: NodeView) -> str:
    return {"plant": "#d9d9d9", "group": "#fbfbf0"}.get(node.kind, "white")


def _box_style(node: NodeView) -> str:
    return "DASHED" if node.kind == "group" or node.context else "SOLID"


def _side(node: NodeView, classes: tuple[PortClass, ...]) -> list[PortView]:
    return [port for port_class in classes for port in node.ports if port.port_class == port_class]


def _port_cell(node: NodeView, port: PortView, align: str) -> str:
    arrow = _ARROW[port.port_class]
    text = f"{arrow}{port.label}" if align == "LEFT" else f"{port.label}{arrow}"
    fill = SENSOR_FILL if port.port_class.is_sensor else CONTROL_FILL
    return (
        f'<TD PORT="{port_id(node, port.key)}" ALIGN="{align}" BGCOLOR="{fill}">'
        f'<FONT POINT-SIZE="9">{escape(text)}</FONT></TD>'
    )


def _side_cell(node: NodeView, side: list[PortView], row: int, align: str) -> str:
    """The port of this row on one side; a side without ports has no column at all."""
    if not side:
        return ""
    if row < len(side):
        return _port_cell(node, side[row], align)
    return '<TD BORDER="0"></TD>'


def _priority_table(node: NodeView) -> str:
    """Fig. 4: numbered input slots (1 = highest priority) and one output. Slots face where
    their messages come from: above for commands, below for sensor data."""
    slots = "".join(
        f'<TD PORT="in{slot}" BGCOLOR="white">{_small(f"{slot} {name}")}</TD>'
        for slot, name in enumerate(node.slots, start=1)
    )
    span = max(len(node.slots), 1)
    caption = f"<B>{escape(node.label.rsplit('.', 1)[-1])}</B>"
    fill = CONTROL_FILL if node.arbitrates == "control" else SENSOR_FILL
    title = f'<TR><TD COLSPAN="{span}" BGCOLOR="{fill}">{caption}</TD></TR>'
    out = f'<TR><TD COLSPAN="{span}" PORT="out"><FONT POINT-SIZE="8">out</FONT></TD></TR>'
    border = CONTEXT_COLOUR if node.context else "black"
    rows = [f"<TR>{slots}</TR>", title, out]
    if node.arbitrates == "sensor":
        rows.reverse()
    return (
        f'<TABLE BORDER="1" CELLBORDER="1" CELLSPACING="0" CELLPADDING="2" COLOR="{border}">'
        f"{''.join(rows)}</TABLE>"
    )


def _small(text: str) -> str:
    return f'<FONT POINT-SIZE="9">{escape(text)}</FONT>'


def port_id(node: NodeView, port_key: str) -> str:
    """A DOT port name for a node's port: `p<index>` in the node's port order."""
    for index, port in enumerate(node.ports):
        if port.key == port_key:
            return f"p{index}"
    return port_key  # arbiter slots are named in1..inN and out already


def _endpoint(drawing: Drawing, end: tuple[str, str]) -> str:
    node = drawing.node(end[0])
    if node.kind in ("suppress", "inhibit"):
        return _q(node.key)
    port = node.port(end[1])
    compass = ""
    if port is not None:
        compass = ":w" if port.port_class.is_sensor else ":e"
    return f"{_q(node.key)}:{_q(port_id(node, end[1]))}{compass}"


def _edge(drawing: Drawing, index: int, edge: EdgeView) -> str:
    """A wire. With rankdir=BT a DOT edge points up, which is how sensor data flows; commands
    descend, so control wires are written head-first with dir=back and point down."""
    colour = SENSOR_COLOUR if edge.pass_name == "sensor" else CONTROL_COLOUR
    attrs = {"id": f"e{index}", "color": colour}
    if edge.count > 1:
        attrs["penwidth"] = BUNDLE_WIDTH
    if edge.delayed:
        attrs |= {"style": "dashed", "constraint": "false", "fontcolor": colour}
        attrs["label"] = f"z⁻¹ ×{edge.count}" if edge.count > 1 else "z⁻¹"
    subsumed = drawing.node(edge.dst[0]).kind in ("suppress", "inhibit") and edge.dst[1] == "in2"
    src, dst = _endpoint(drawing, edge.src), _endpoint(drawing, edge.dst)
    if edge.pass_name == "sensor":
        if subsumed:
            attrs["arrowhead"] = "none"  # the subsumed wire runs on through the S / I
        return f"  {src} -> {dst} [{_attrs(attrs)}];"
    attrs["dir"] = "back"
    if subsumed:
        attrs["arrowtail"] = "none"
    return f"  {dst} -> {src} [{_attrs(attrs)}];"


def _tooltip(node: NodeView) -> str:
    lines = [f"{node.label} ({node.kind}) — level {node.level}"]
    if node.type_name:
        lines.append(f"type {node.type_name}, impl {node.impl}")
    if node.timeout:
        lines.append(f"timeout {node.timeout}")
    lines += [f"{p.port_class.value} {p.label}: {p.type}" for p in node.ports]
    lines += [f"{name} = {_param_text(values)}" for name, values in node.params.items()]
    return "\n".join(lines)  # no source position: the DOT changes only when the graph does


def _param_text(values: Sequence[object]) -> str:
    if all(v == values[0] for v in values):
        return repr(values[0])
    return "[" + ", ".join(repr(v) for v in values) + "]"


def _attrs(attrs: dict[str, str]) -> str:
    return ", ".join(f"{name}={_q(value)}" for name, value in attrs.items())


def _q(text: str) -> str:
    """A DOT double-quoted string."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'
