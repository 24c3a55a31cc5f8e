"""A layered layout of a Drawing in pure Python: what the HTML page draws without Graphviz.

The graph already comes in layers: its levels, stacked bottom (plant) to top, as bands. Inside a
band, nodes wired to each other get rows of their own (sensor data rises, commands descend, so
the receiver of a sensor wire sits above its sender and the receiver of a command below it);
the rows are then ordered Sugiyama-style by barycentre sweeps to cut crossings, packed left to
right and centred. Wires are cubic Béziers leaving each port the way it faces: sensor ports on a
box's left side, control ports on its right, priority slots towards where their messages come
from. Everything is integer arithmetic on estimated text widths: same Drawing, same layout.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from behgraph.authoring.drawing import Drawing, EdgeView, NodeView, PortView
from behgraph.compiler.schedule import PortClass

CHAR_WIDTH = 6.6  # px per character at FONT_SIZE, a generous Helvetica average
FONT_SIZE = 11
SMALL_SIZE = 9
ROW_HEIGHT = 18  # one port cell
NODE_GAP = 36  # between nodes in a row
ROW_GAP = 64  # between rows inside a band
BAND_PAD = 26  # above and below a band's rows (the band's label sits in the bottom pad)
MARGIN = 70  # around everything
CIRCLE = 26  # diameter of an S / I node
SWEEPS = 6  # barycentre passes (alternating down and up)

# Reading order of port classes down each side of a box, as draw_dot draws them.
LEFT = (PortClass.SENSOR_OUT, PortClass.SENSOR_IN)
RIGHT = (PortClass.CONTROL_IN, PortClass.CONTROL_OUT)

Point = tuple[float, float]


@dataclass
class Cell:
    """A port cell of a box, or a slot / the output of an arbiter."""

    key: str  # port key, or "in<k>" / "out" for arbiters
    text: str
    x: float
    y: float
    width: float
    height: float
    side: str  # where wires leave: "left", "right", "top", "bottom", "centre"

    @property
    def anchor(self) -> Point:
        x, y, w, h = self.x, self.y, self.width, self.height
        return {
            "left": (x, y + h / 2),
            "right": (x + w, y + h / 2),
            "top": (x + w / 2, y),
            "bottom": (x + w / 2, y + h),
        }.get(self.side, (x + w / 2, y + h / 2))


@dataclass
class Box:
    """Where one node is drawn: its rectangle and its cells (absolute coordinates)."""

    node: NodeView
    width: float
    height: float
    x: float = 0.0
    y: float = 0.0
    cells: list[Cell] = field(default_factory=list)
    title_width: float = 0.0

    def cell(self, key: str) -> Cell | None:
        return next((c for c in self.cells if c.key == key), None)


@dataclass
class Band:
    level: str
    y: float
    height: float


@dataclass
class Wire:
    edge: EdgeView
    path: str  # SVG path data
    label_at: Point


@dataclass
class Layout:
    width: float
    height: float
    bands: list[Band]
    boxes: list[Box]  # in the Drawing's node order
    wires: list[Wire]  # in the Drawing's edge order


def text_width(text: str, size: int = FONT_SIZE) -> float:
    return round(len(text) * CHAR_WIDTH * size / FONT_SIZE + 0.5)


def side_ports(node: NodeView, classes: tuple[PortClass, ...]) -> list[PortView]:
    return [port for port_class in classes for port in node.ports if port.port_class == port_class]


def port_text(port: PortView) -> str:
    arrows = {
        PortClass.SENSOR_OUT: "▲ ",
        PortClass.SENSOR_IN: "△ ",
        PortClass.CONTROL_IN: " ▽",
        PortClass.CONTROL_OUT: " ▼",
    }
    arrow = arrows[port.port_class]
    return f"{arrow}{port.label}" if port.port_class.is_sensor else f"{port.label}{arrow}"


def title_lines(node: NodeView) -> list[str]:
    lines = [node.label]
    if node.kind == "plant":
        lines.append(f"plant: {node.type_name}")
    elif node.kind == "group":
        lines.append("group")
    elif node.type_name:
        lines.append(node.type_name)
    if node.divisor > 1:
        lines.append(f"every {node.divisor} cycles")
    return lines


def _measure(node: NodeView) -> Box:
    """The box of a node at the origin, with its cells placed relative to it."""
    if node.kind in ("suppress", "inhibit"):
        box = Box(node, CIRCLE, CIRCLE)
        box.cells = [Cell(k, "", 0, 0, CIRCLE, CIRCLE, "centre") for k in ("in1", "in2", "out")]
        return box
    if node.kind == "priority":
        return _measure_priority(node)
    left, right = side_ports(node, LEFT), side_ports(node, RIGHT)
    left_w = max((text_width(port_text(p), SMALL_SIZE) + 10 for p in left), default=0)
    right_w = max((text_width(port_text(p), SMALL_SIZE) + 10 for p in right), default=0)
    lines = title_lines(node)
    title_w = max(text_width(line) for line in lines) + 16
    rows = max(len(left), len(right), len(lines), 1)
    height = rows * ROW_HEIGHT
    box = Box(node, left_w + title_w + right_w, height, title_width=title_w)
    for row, port in enumerate(left):
        box.cells.append(
            Cell(port.key, port_text(port), 0, row * ROW_HEIGHT, left_w, ROW_HEIGHT, "left")
        )
    for row, port in enumerate(right):
        x = left_w + title_w
        box.cells.append(
            Cell(port.key, port_text(port), x, row * ROW_HEIGHT, right_w, ROW_HEIGHT, "right")
        )
    return box


def _measure_priority(node: NodeView) -> Box:
    """Fig. 4: numbered slots (1 = highest), a caption, the output; slots face where their
    messages come from (above for commands, below for sensor data)."""
    texts = [f"{slot} {name}" for slot, name in enumerate(node.slots, start=1)]
    widths = [text_width(t, SMALL_SIZE) + 10 for t in texts]
    caption = node.label.rsplit(".", 1)[-1]
    width = max(sum(widths), text_width(caption) + 16)
    scale = width / sum(widths) if widths else 1.0
    sensor = node.arbitrates == "sensor"
    slot_y, out_y = (2 * ROW_HEIGHT, 0) if sensor else (0, 2 * ROW_HEIGHT)
    box = Box(node, width, 3 * ROW_HEIGHT, title_width=width)
    x = 0.0
    for slot, (text, w) in enumerate(zip(texts, widths, strict=True), start=1):
        w = round(w * scale)
        side = "bottom" if sensor else "top"
        box.cells.append(Cell(f"in{slot}", text, x, slot_y, w, ROW_HEIGHT, side))
        x += w
    if box.cells:
        box.cells[-1].width = width - box.cells[-1].x
    box.cells.append(Cell("out", "out", 0, out_y, width, ROW_HEIGHT, "top" if sensor else "bottom"))
    return box


def _rows_in_band(drawing: Drawing, level: str) -> list[list[str]]:
    """The band's nodes in rows, bottom row first: a wire inside the band puts its receiver
    above (sensor data) or below (commands) its sender. Delayed wires do not count."""
    keys = [n.key for n in drawing.nodes_in(level)]
    inside = set(keys)
    below: dict[str, list[str]] = {k: [] for k in keys}  # node -> nodes that must sit lower
    for edge in drawing.edges:
        a, b = edge.src[0], edge.dst[0]
        if edge.delayed or a == b or a not in inside or b not in inside:
            continue
        lower, upper = (a, b) if edge.pass_name == "sensor" else (b, a)
        if lower not in below[upper]:
            below[upper].append(lower)
    row = _longest_paths(keys, below)
    rows: list[list[str]] = [[] for _ in range(max(row.values(), default=-1) + 1)]
    for key in keys:
        rows[row[key]].append(key)
    return rows


def _longest_paths(keys: list[str], below: dict[str, list[str]]) -> dict[str, int]:
    """Each node's row: one above the highest node it must sit above (0 if none). Iterative, so
    a chain of any length fits; an edge closing a cycle is ignored."""
    row: dict[str, int] = {}
    on_path: set[str] = set()
    for root in keys:
        stack: list[tuple[str, int]] = [(root, 0)]
        while stack:
            key, next_child = stack.pop()
            if next_child == 0:
                if key in row:
                    continue
                on_path.add(key)
            children = below[key]
            while next_child < len(children) and (
                children[next_child] in row or children[next_child] in on_path
            ):
                next_child += 1
            if next_child < len(children):
                stack.append((key, next_child + 1))
                stack.append((children[next_child], 0))
                continue
            on_path.discard(key)
            row[key] = 1 + max((row[k] for k in children if k in row), default=-1)
    return row


def layout(drawing: Drawing, heading: str = "") -> Layout:
    """Place every node and route every wire; deterministic for a given Drawing. The page is
    at least as wide as `heading`."""
    boxes = {node.key: _measure(node) for node in drawing.nodes}
    band_rows = [_rows_in_band(drawing, level) for level in drawing.levels]
    rows = [row for band in band_rows for row in band]  # bottom to top
    _order_rows(drawing, rows)
    width = max([_row_width(row, boxes) for row in rows] + [text_width(heading) - MARGIN])
    bands = _place_vertically(drawing.levels, band_rows, boxes)
    for row in rows:
        x = MARGIN + (width - _row_width(row, boxes)) / 2
        for key in row:
            boxes[key].x = x
            x += boxes[key].width + NODE_GAP
    height = max((band.y + band.height for band in bands), default=MARGIN) + MARGIN
    for box in boxes.values():
        for cell in box.cells:
            cell.x += box.x
            cell.y += box.y
    ordered = [boxes[node.key] for node in drawing.nodes]
    wires = [_wire(edge, boxes) for edge in drawing.edges]
    return Layout(width + 2 * MARGIN, height, bands, ordered, wires)


def _row_width(row: list[str], boxes: dict[str, Box]) -> float:
    return sum(boxes[k].width for k in row) + NODE_GAP * max(len(row) - 1, 0)


def _place_vertically(
    levels: list[str], band_rows: list[list[list[str]]], boxes: dict[str, Box]
) -> list[Band]:
    """Bands from the top of the page (the last level) down to the plant at the bottom."""
    heights = [
        [max(boxes[k].height for k in row) if row else 0.0 for row in band] for band in band_rows
    ]
    bands: list[Band] = []
    y = float(MARGIN)
    for index in reversed(range(len(levels))):
        band_height = 2 * BAND_PAD + sum(heights[index]) + ROW_GAP * (len(heights[index]) - 1)
        bands.append(Band(levels[index], y, band_height))
        row_y = y + BAND_PAD
        for row, row_height in reversed(list(zip(band_rows[index], heights[index], strict=True))):
            for key in row:
                boxes[key].y = row_y + (row_height - boxes[key].height) / 2
            row_y += row_height + ROW_GAP
        y += band_height
    bands.reverse()  # bottom (plant) first, as Drawing.levels
    return bands


def _order_rows(drawing: Drawing, rows: list[list[str]]) -> None:
    """Barycentre sweeps: each row sorted by the mean position of its neighbours elsewhere."""
    neighbours: dict[str, list[str]] = {key: [] for row in rows for key in row}
    for edge in drawing.edges:
        a, b = edge.src[0], edge.dst[0]
        if a != b and a in neighbours and b in neighbours:
            neighbours[a].append(b)
            neighbours[b].append(a)
    position = {key: float(i) for row in rows for i, key in enumerate(row)}
    row_centre = {key: (len(row) - 1) / 2 for row in rows for key in row}
    for sweep in range(SWEEPS):
        order = rows if sweep % 2 == 0 else list(reversed(rows))
        for row in order:
            centre = (len(row) - 1) / 2

            def barycentre(key: str, centre: float = centre) -> float:
                near = neighbours[key]
                if not near:
                    return position[key]
                return sum(position[k] - row_centre[k] for k in near) / len(near) + centre

            row.sort(key=lambda k: (barycentre(k), position[k]))
            for i, key in enumerate(row):
                position[key] = float(i)


_DIRECTION = {"left": (-1, 0), "right": (1, 0), "top": (0, -1), "bottom": (0, 1), "centre": (0, 0)}


def _end(box: Box, port_key: str, towards: Point) -> tuple[Point, tuple[int, int]]:
    """Where a wire meets a node, and the direction it leaves in."""
    cell = box.cell(port_key)
    if box.node.kind in ("suppress", "inhibit") or cell is None:
        cx, cy = box.x + box.width / 2, box.y + box.height / 2
        dx, dy = towards[0] - cx, towards[1] - cy
        if abs(dy) >= abs(dx):
            sign = 1 if dy > 0 else -1
            return (cx, cy + sign * box.height / 2), (0, sign)
        sign = 1 if dx > 0 else -1
        return (cx + sign * box.width / 2, cy), (sign, 0)
    return cell.anchor, _DIRECTION[cell.side]


def _wire(edge: EdgeView, boxes: dict[str, Box]) -> Wire:
    src_box, dst_box = boxes[edge.src[0]], boxes[edge.dst[0]]
    src_centre = (src_box.x + src_box.width / 2, src_box.y + src_box.height / 2)
    dst_centre = (dst_box.x + dst_box.width / 2, dst_box.y + dst_box.height / 2)
    (x0, y0), (dx0, dy0) = _end(src_box, edge.src[1], dst_centre)
    (x3, y3), (dx3, dy3) = _end(dst_box, edge.dst[1], src_centre)
    reach = max(40.0, 0.35 * (abs(x3 - x0) + abs(y3 - y0)))
    c1 = (x0 + dx0 * reach, y0 + dy0 * reach)
    c2 = (x3 + dx3 * reach, y3 + dy3 * reach)
    path = f"M{x0:.1f},{y0:.1f} C{c1[0]:.1f},{c1[1]:.1f} {c2[0]:.1f},{c2[1]:.1f} {x3:.1f},{y3:.1f}"
    middle = (
        (x0 + 3 * c1[0] + 3 * c2[0] + x3) / 8,
        (y0 + 3 * c1[1] + 3 * c2[1] + y3) / 8,
    )
    return Wire(edge, path, middle)
