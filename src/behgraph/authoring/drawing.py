"""What a drawing of a behaviour graph shows, built from the compiler's Schedule.

The Schedule is the compiler's checked, flattened graph: every instance array expanded, every
port given an id, every edge a `copy` step, every arbiter with its slots. A Drawing folds it back
into what an author wrote: instance arrays become one node `leg[6]` (unless expanded), port
arrays one port `foot_force[6]`, and the edges between them one edge labelled with their count.
Renderers (DOT, HTML) only read a Drawing; they never look at source text.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

from behgraph.compiler.schedule import (
    Arbiter,
    CopyStep,
    Instance,
    ParamValue,
    Port,
    PortClass,
    Schedule,
)

NodeKind = Literal["behaviour", "plant", "priority", "suppress", "inhibit", "group"]
PassName = Literal["sensor", "control"]

_INDEX = re.compile(r"\[(\d+)\]")
_FOLDED = "[*]"


@dataclass
class PortView:
    """One port (or folded port array) of a node as drawn."""

    key: str  # folded name, e.g. "foot_force[*]"
    port_class: PortClass
    type: str
    count: int = 1

    @property
    def label(self) -> str:
        return fold_label(self.key, self.count)


@dataclass
class NodeView:
    """A behaviour, the plant, an arbiter or a collapsed group, possibly folded from an array."""

    key: str  # folded path, e.g. "walk.step[*]"
    kind: NodeKind
    level: str
    count: int = 1
    type_name: str = ""
    impl: str = ""
    ports: list[PortView] = field(default_factory=list)
    params: dict[str, list[ParamValue]] = field(default_factory=dict)
    slots: int = 0  # arbiters: number of input slots
    arbitrates: PassName | None = None  # arbiters: sensor or control messages
    timeout: str = ""  # suppress / inhibit: "200 ms", "3 cycles"
    divisor: int = 1
    source: str = ""  # "file:line:col" of the declaration
    context: bool = False  # drawn only because it touches the selected level

    @property
    def label(self) -> str:
        return fold_label(self.key, self.count)

    def port(self, key: str) -> PortView | None:
        return next((p for p in self.ports if p.key == key), None)


@dataclass(frozen=True)
class EdgeView:
    """A wire between two node ports; `count` wires when folded from arrays."""

    src: tuple[str, str]  # (node key, port key)
    dst: tuple[str, str]
    pass_name: PassName
    delayed: bool = False
    count: int = 1


@dataclass
class Drawing:
    title: str
    levels: list[str]  # bottom (plant) to top
    nodes: list[NodeView]
    edges: list[EdgeView]
    base_rate_hz: float = 0.0

    def node(self, key: str) -> NodeView:
        return next(n for n in self.nodes if n.key == key)

    def nodes_in(self, level: str) -> list[NodeView]:
        return [n for n in self.nodes if n.level == level]


class UnknownLevel(ValueError):
    """`--level` named a level the graph does not have."""


def fold_key(path: str) -> str:
    """`walk.step[3]` -> `walk.step[*]`: the key shared by all elements of an array."""
    return _INDEX.sub(_FOLDED, path)


def fold_label(key: str, count: int) -> str:
    """`walk.step[*]` with 6 elements -> `walk.step[6]`."""
    return key.replace(_FOLDED, f"[{count}]")


@dataclass
class _Options:
    expand: bool
    depth: int | None


def build_drawing(
    schedule: Schedule,
    *,
    expand: bool = False,
    level: str | None = None,
    depth: int | None = None,
) -> Drawing:
    """Fold a Schedule into a Drawing.

    expand: draw every element of instance and port arrays on its own.
    level: draw only this level's nodes, plus the nodes wired to them (as context).
    depth: collapse instances nested deeper than this many path components into one group node.
    """
    if level is not None and level not in schedule.levels:
        known = ", ".join(schedule.levels)
        raise UnknownLevel(f"no level named {level!r}; the graph's levels are: {known}")
    options = _Options(expand=expand, depth=depth)
    builder = _Builder(schedule, options)
    for instance in schedule.instances:
        builder.add_instance(instance)
    for arbiter in schedule.arbiters:
        builder.add_arbiter(arbiter)
    edges = builder.edges(s for s in schedule.steps if isinstance(s, CopyStep))
    drawing = Drawing(
        title=schedule.source,
        levels=list(schedule.levels),
        nodes=list(builder.nodes.values()),
        edges=edges,
        base_rate_hz=schedule.base_rate_hz,
    )
    return select_level(drawing, level) if level is not None else drawing


def select_level(drawing: Drawing, level: str) -> Drawing:
    """Keep one level's nodes, their wires, and the nodes at the other end marked as context."""
    inside = {n.key for n in drawing.nodes if n.level == level}
    edges = [e for e in drawing.edges if e.src[0] in inside or e.dst[0] in inside]
    touched = {e.src[0] for e in edges} | {e.dst[0] for e in edges}
    nodes = []
    for node in drawing.nodes:
        if node.key in inside:
            nodes.append(node)
        elif node.key in touched:
            node.context = True
            nodes.append(node)
    levels = [name for name in drawing.levels if any(n.level == name for n in nodes)]
    return Drawing(drawing.title, levels, nodes, edges, drawing.base_rate_hz)


class _Builder:
    def __init__(self, schedule: Schedule, options: _Options) -> None:
        self.schedule = schedule
        self.options = options
        self.nodes: dict[str, NodeView] = {}
        self.endpoint: dict[int, tuple[str, str]] = {}  # Port.id -> (node key, port key)

    def _node_key(self, path: str) -> tuple[str, bool]:
        """The node an instance path is drawn as, and whether it is a collapsed group."""
        key = path if self.options.expand else fold_key(path)
        depth = self.options.depth
        parts = _split_path(key)
        if depth is not None and len(parts) > depth:
            return ".".join(parts[: max(depth, 1)]), True
        return key, False

    def _port_key(self, name: str) -> str:
        return name if self.options.expand else fold_key(name)

    def add_instance(self, instance: Instance) -> None:
        key, grouped = self._node_key(instance.path)
        kind: NodeKind = "group" if grouped else ("plant" if instance.is_plant else "behaviour")
        node = self.nodes.get(key)
        if node is None:
            node = NodeView(
                key=key,
                kind=kind,
                level=instance.level,
                count=0,
                type_name="" if grouped else instance.type_name,
                impl="" if grouped else instance.impl,
                divisor=instance.divisor,
                source=str(instance.span) if instance.span else "",
            )
            self.nodes[key] = node
        node.count += 1
        for name, value in instance.params.items():
            node.params.setdefault(name, []).append(value)
        for port_name, port_id in instance.ports.items():
            port = self.schedule.ports[port_id]
            port_key = self._port_key(port_name)
            if grouped:
                port_key = self._port_key(_relative(instance.path, key)) + "." + port_key
            self.endpoint[port_id] = (key, port_key)
            if node.count == 1 or grouped:
                _add_port(node, port_key, port)

    def add_arbiter(self, arbiter: Arbiter) -> None:
        key, _ = self._node_key(arbiter.path)
        node = self.nodes.get(key)
        if node is None:
            node = NodeView(
                key=key,
                kind=arbiter.kind,
                level=arbiter.level,
                count=0,
                slots=len(arbiter.inputs),
                arbitrates=arbiter.port_class,
                timeout=_timeout_text(arbiter),
                source=str(arbiter.span) if arbiter.span else "",
            )
            self.nodes[key] = node
        node.count += 1
        for slot, port_id in enumerate(arbiter.inputs, start=1):
            self.endpoint[port_id] = (key, f"in{slot}")
        self.endpoint[arbiter.output] = (key, "out")

    def edges(self, copies: Iterable[CopyStep]) -> list[EdgeView]:
        counts: dict[tuple[tuple[str, str], tuple[str, str], PassName, bool], int] = {}
        for copy in copies:
            src, dst = self.endpoint.get(copy.src), self.endpoint.get(copy.dst)
            if src is None or dst is None or self._inside_one_group(src[0], dst[0]):
                continue
            pass_name: PassName = (
                "sensor" if self.schedule.ports[copy.src].port_class.is_sensor else "control"
            )
            edge_key = (src, dst, pass_name, copy.delayed)
            counts[edge_key] = counts.get(edge_key, 0) + 1
        return [
            EdgeView(src=src, dst=dst, pass_name=pass_name, delayed=delayed, count=count)
            for (src, dst, pass_name, delayed), count in counts.items()
        ]

    def _inside_one_group(self, src_key: str, dst_key: str) -> bool:
        return src_key == dst_key and self.nodes[src_key].kind == "group"


def _add_port(node: NodeView, key: str, port: Port) -> None:
    existing = node.port(key)
    if existing is None:
        node.ports.append(PortView(key=key, port_class=port.port_class, type=str(port.type)))
    else:
        existing.count += 1


def _split_path(path: str) -> list[str]:
    return path.split(".")


def _relative(path: str, group_key: str) -> str:
    return path[len(group_key) + 1 :] if path.startswith(group_key + ".") else path


def _timeout_text(arbiter: Arbiter) -> str:
    timeout = arbiter.timeout
    if timeout is None:
        return ""
    value = f"{timeout.value:g}"
    return f"{value} s" if timeout.unit == "s" else f"{value} cycles"
