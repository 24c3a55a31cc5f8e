"""The pure-Python Layout of a Drawing as SVG markup, for the HTML page (no Graphviz).

Drawn as draw_dot draws it: levels as grey bands, behaviours as boxes with sensor ports left and
control ports right, priority modules with numbered slots, S and I as circles, sensor wires
blue, control wires red, arrays of wires bold, delayed wires dashed with z⁻¹. Ids and data
attributes are what the page's script uses: nodes `n<i>` (class `node`, `data-kind`), their
cells `data-port` (arbiter slots `class="slot" data-slot="<k>"`), wires `e<i>` (class `edge`).
"""

from __future__ import annotations

from html import escape

from behgraph.authoring.draw_dot import (
    BAND_FILLS,
    CONTEXT_COLOUR,
    CONTROL_COLOUR,
    CONTROL_FILL,
    FONT,
    LEGEND,
    SENSOR_COLOUR,
    SENSOR_FILL,
)
from behgraph.authoring.drawing import Drawing
from behgraph.authoring.layout import (
    FONT_SIZE,
    MARGIN,
    ROW_HEIGHT,
    SMALL_SIZE,
    Box,
    Layout,
    Wire,
    layout,
    title_lines,
)


def to_svg(drawing: Drawing) -> str:
    """The drawing laid out and written as one `<svg>` element; same Drawing, same text."""
    placed = layout(drawing, heading=LEGEND)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {placed.width:.0f} '
        f'{placed.height:.0f}" font-family="{FONT}" font-size="{FONT_SIZE}">',
        _defs(),
        _header(drawing, placed),
        *_bands(placed),
        '<g class="edges">',
        *(_wire(index, wire, drawing) for index, wire in enumerate(placed.wires)),
        "</g>",
        '<g class="nodes">',
        *(_box(index, box) for index, box in enumerate(placed.boxes)),
        "</g>",
        "</svg>",
    ]
    return "\n".join(parts) + "\n"


def _defs() -> str:
    markers = "".join(
        f'<marker id="arrow-{name}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="9"'
        f' markerHeight="9" markerUnits="userSpaceOnUse" orient="auto-start-reverse">'
        f'<path d="M0,0 L10,5 L0,10 z" fill="{colour}"/></marker>'
        for name, colour in (("sensor", SENSOR_COLOUR), ("control", CONTROL_COLOUR))
    )
    return f"<defs>{markers}</defs>"


def _header(drawing: Drawing, placed: Layout) -> str:
    rate = f" — {drawing.base_rate_hz:g} Hz" if drawing.base_rate_hz else ""
    x = placed.width / 2
    return (
        f'<text class="title" x="{x:.0f}" y="28" text-anchor="middle" font-size="15"'
        f' font-weight="bold">{escape(drawing.title + rate)}</text>'
        f'<text class="legend" x="{x:.0f}" y="48" text-anchor="middle" fill="#555">'
        f"{escape(LEGEND)}</text>"
    )


def _bands(placed: Layout) -> list[str]:
    parts = ['<g class="bands">']
    for index, band in enumerate(placed.bands):
        fill = BAND_FILLS[index % len(BAND_FILLS)]
        parts.append(
            f'<rect x="{MARGIN / 4:.0f}" y="{band.y:.0f}" width="{placed.width - MARGIN / 2:.0f}"'
            f' height="{band.height:.0f}" fill="{fill}"/>'
            f'<text x="{MARGIN / 4 + 8:.0f}" y="{band.y + band.height - 8:.0f}" font-size="14"'
            f' fill="#444">{escape(band.level)}</text>'
        )
    parts.append("</g>")
    return parts


def _wire(index: int, wire: Wire, drawing: Drawing) -> str:
    edge = wire.edge
    colour = SENSOR_COLOUR if edge.pass_name == "sensor" else CONTROL_COLOUR
    classes = ["edge", edge.pass_name]
    if edge.count > 1:
        classes.append("bundle")
    if edge.delayed:
        classes.append("delayed")
    subsumed = drawing.node(edge.dst[0]).kind in ("suppress", "inhibit") and edge.dst[1] == "in2"
    marker = "" if subsumed else f' marker-end="url(#arrow-{edge.pass_name})"'
    dash = ' stroke-dasharray="6 4"' if edge.delayed else ""
    width = 2.6 if edge.count > 1 else 1.3
    label = ""
    if edge.delayed:
        text = f"z⁻¹ ×{edge.count}" if edge.count > 1 else "z⁻¹"
        x, y = wire.label_at
        label = (
            f'<text x="{x:.0f}" y="{y - 4:.0f}" fill="{colour}" font-size="{SMALL_SIZE}"'
            f' text-anchor="middle">{escape(text)}</text>'
        )
    src = f"n{drawing.position(edge.src[0])}"
    dst = f"n{drawing.position(edge.dst[0])}"
    return (
        f'<g id="e{index}" class="{" ".join(classes)}" data-src="{src}" data-dst="{dst}">'
        f'<path d="{wire.path}" fill="none" stroke="{colour}" stroke-width="{width}"{dash}'
        f"{marker}/>{label}</g>"
    )


def _box(index: int, box: Box) -> str:
    node = box.node
    border = CONTEXT_COLOUR if node.context else "black"
    head = f'<g id="n{index}" class="node {node.kind}" data-kind="{node.kind}">'
    if node.kind in ("suppress", "inhibit"):
        r = box.width / 2
        cx, cy = box.x + r, box.y + r
        letter = "S" if node.kind == "suppress" else "I"
        timeout = (
            f'<text x="{cx + r + 3:.0f}" y="{cy - r:.0f}" font-size="{SMALL_SIZE}">'
            f"{escape(node.timeout)}</text>"
            if node.timeout
            else ""
        )
        slots = "".join(
            f'<g class="slot" data-slot="{k}"></g>' for k in range(1, len(node.slots) + 1)
        )
        return (
            f'{head}<circle class="frame" cx="{cx:.1f}" cy="{cy:.1f}" r="{r:.1f}" fill="white"'
            f' stroke="{border}"/><text x="{cx:.1f}" y="{cy + 4:.1f}" text-anchor="middle"'
            f' font-size="13">{letter}</text>{timeout}{slots}</g>'
        )
    dashed = ' stroke-dasharray="4 3"' if node.kind == "group" or node.context else ""
    frame = (
        f'<rect class="frame" x="{box.x:.1f}" y="{box.y:.1f}" width="{box.width:.1f}"'
        f' height="{box.height:.1f}" fill="white" stroke="{border}"{dashed}/>'
    )
    cells = "".join(_cell(box, cell_index) for cell_index in range(len(box.cells)))
    return f"{head}{frame}{_title(box)}{cells}</g>"


def _title(box: Box) -> str:
    node = box.node
    colour = CONTEXT_COLOUR if node.context else "black"
    if node.kind == "priority":
        fill = CONTROL_FILL if node.arbitrates == "control" else SENSOR_FILL
        y = box.y + ROW_HEIGHT
        caption = node.label.rsplit(".", 1)[-1]
        return (
            f'<rect x="{box.x:.1f}" y="{y:.1f}" width="{box.width:.1f}" height="{ROW_HEIGHT}"'
            f' fill="{fill}" stroke="{colour}"/><text x="{box.x + box.width / 2:.1f}"'
            f' y="{y + 13:.1f}" text-anchor="middle" font-weight="bold">{escape(caption)}</text>'
        )
    left = next((c.x + c.width for c in box.cells if c.side == "left"), box.x)
    fill = {"plant": "#d9d9d9", "group": "#fbfbf0"}.get(node.kind, "white")
    lines = title_lines(node)
    top = box.y + (box.height - len(lines) * 14) / 2 + 11
    styles = [' font-weight="bold"'] + [f' font-size="{SMALL_SIZE}"'] * (len(lines) - 1)
    texts = "".join(
        f'<text x="{left + box.title_width / 2:.1f}" y="{top + 14 * i:.1f}" text-anchor="middle"'
        f' fill="{colour}"{style}>{escape(line)}</text>'
        for i, (line, style) in enumerate(zip(lines, styles, strict=True))
    )
    return (
        f'<rect x="{left:.1f}" y="{box.y:.1f}" width="{box.title_width:.1f}"'
        f' height="{box.height:.1f}" fill="{fill}" stroke="{colour}"/>{texts}'
    )


def _cell(box: Box, index: int) -> str:
    cell = box.cells[index]
    node = box.node
    if node.kind == "priority":
        fill = "white"
        attrs = f'class="slot" data-slot="{cell.key[2:]}"' if cell.key != "out" else 'class="out"'
    else:
        port = node.port(cell.key)
        sensor = port is not None and port.port_class.is_sensor
        fill = SENSOR_FILL if sensor else CONTROL_FILL
        attrs = f'class="port" data-port="{escape(cell.key)}"'
    anchor = {"left": "start", "right": "end"}.get(cell.side, "middle")
    x = {"left": cell.x + 5, "right": cell.x + cell.width - 5}.get(
        cell.side, cell.x + cell.width / 2
    )
    return (
        f'<g {attrs}><rect x="{cell.x:.1f}" y="{cell.y:.1f}" width="{cell.width:.1f}"'
        f' height="{cell.height:.1f}" fill="{fill}" stroke="#777" stroke-width="0.6"/>'
        f'<text x="{x:.1f}" y="{cell.y + 13:.1f}" text-anchor="{anchor}"'
        f' font-size="{SMALL_SIZE}">{escape(cell.text)}</text></g>'
    )
