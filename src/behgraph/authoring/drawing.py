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
    count: int = 1  # elements of the instance array (1: not an array)
    type_name: str = ""
    impl: str = ""
    ports: list[PortView] = field(default_factory=list)
    params: dict[str, list[ParamValue]] = field(default_factory=dict)
    slots: list[str] = field(default_factory=list)  # arbiters: input slot names, first wins
    arbitrates: PassName | None = None  # arbiters: sensor or control messages
    timeout: str = ""  # suppress / inhibit: "200 ms", "3 cycles"
    divisor: int = 1
    source: str = ""  # "file:line:col" of the declaration
    context: bool = False  # drawn only because it touches the selected level
    elements: list[str] = field(default_factory=list)  # the schedule paths it stands for, in order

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
    sources: tuple[int, ...] = ()  # the schedule port ids whose messages the wires carry


@dataclass
class Drawing:
    title: str
    levels: list[str]  # bottom (plant) to top
    nodes: list[NodeView]
    edges: list[EdgeView]
    base_rate_hz: float = 0.0
    _positions: dict[str, int] = field(init=False, repr=False, compare=False)

    def node(self, key: str) -> NodeView:
        return self.nodes[self.position(key)]

    def position(self, key: str) -> int:
        """The index of a node in `nodes` (its SVG id is `n<index>`)."""
        return self._positions[key]

    def __post_init__(self) -> None:
        self._positions = {node.key: index for index, node in enumerate(self.nodes)}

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
    nodes = list(builder.nodes.values())
    _keep_wired_group_ports(nodes, edges)
    drawing = Drawing(
        title=schedule.source,
        levels=[name for name in schedule.levels if any(n.level == name for n in nodes)],
        nodes=nodes,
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
        self.elements: dict[str, set[str]] = {}  # node key -> the unfolded paths it stands for
        self.first_element: dict[str, str] = {}  # group key -> the element its ports come from
        self.endpoint: dict[int, tuple[str, str]] = {}  # Port.id -> (node key, port key)

    def _fold(self, path: str) -> str:
        return path if self.options.expand else fold_key(path)

    def _group(self, owner: str) -> tuple[str, str] | None:
        """(group path, unfolded group path) if `owner` lies deeper than --depth, else None."""
        depth = self.options.depth
        parts = owner.split(".")
        if depth is None or len(parts) <= depth:
            return None
        prefix = ".".join(parts[:depth])
        return self._fold(prefix), prefix

    def _group_node(self, key: str, level: str) -> NodeView:
        node = self.nodes.get(key)
        if node is None:
            node = NodeView(key=key, kind="group", level=level, count=0)
            self.nodes[key] = node
        return node

    def _count(self, key: str, element: str) -> None:
        self.elements.setdefault(key, set()).add(element)
        node = self.nodes[key]
        node.count = len(self.elements[key])
        if element not in node.elements:
            node.elements.append(element)

    def add_instance(self, instance: Instance) -> None:
        group = self._group(instance.path)
        if group is not None:
            self._add_to_group(group, instance.path, instance.level, instance.ports)
            return
        key = self._fold(instance.path)
        node = self.nodes.get(key)
        if node is None:
            node = NodeView(
                key=key,
                kind="plant" if instance.is_plant else "behaviour",
                level=instance.level,
                type_name=instance.type_name,
                impl=instance.impl,
                divisor=instance.divisor,
                source=str(instance.span) if instance.span else "",
            )
            self.nodes[key] = node
        first = key not in self.elements
        self._count(key, instance.path)
        for name, value in instance.params.items():
            node.params.setdefault(name, []).append(value)
        for port_name, port_id in instance.ports.items():
            port_key = self._fold(port_name)
            self.endpoint[port_id] = (key, port_key)
            if first:
                _add_port(node, port_key, self.schedule.ports[port_id])

    def _add_to_group(
        self, group: tuple[str, str], path: str, level: str, ports: dict[str, int]
    ) -> None:
        """An instance or arbiter hidden in a collapsed group: its ports become group ports."""
        key, prefix = group
        node = self._group_node(key, level)
        self._count(key, prefix)
        inner = self._fold(path[len(prefix) + 1 :])
        first_element = self.first_element.setdefault(key, prefix) == prefix
        for port_name, port_id in ports.items():
            port_key = f"{inner}.{self._fold(port_name)}"
            self.endpoint[port_id] = (key, port_key)
            if first_element:
                _add_port(node, port_key, self.schedule.ports[port_id])

    def add_arbiter(self, arbiter: Arbiter) -> None:
        consumer = arbiter.path.split(":")[0].rsplit(".", 1)[0] if ":" in arbiter.path else ""
        group = self._group(consumer or arbiter.path)
        if group is not None:
            slots = {f"in{slot}": port for slot, port in enumerate(arbiter.inputs, start=1)}
            self._add_to_group(group, arbiter.path, arbiter.level, slots | {"out": arbiter.output})
            return
        key = self._fold(arbiter.path)
        if key not in self.nodes:
            self.nodes[key] = NodeView(
                key=key,
                kind=arbiter.kind,
                level=arbiter.level,
                slots=[self.schedule.ports[i].name for i in arbiter.inputs],
                arbitrates=arbiter.port_class,
                timeout=_timeout_text(arbiter),
                source=str(arbiter.span) if arbiter.span else "",
            )
        self._count(key, arbiter.path)
        for slot, port_id in enumerate(arbiter.inputs, start=1):
            self.endpoint[port_id] = (key, f"in{slot}")
        self.endpoint[arbiter.output] = (key, "out")

    def edges(self, copies: Iterable[CopyStep]) -> list[EdgeView]:
        sources: dict[tuple[tuple[str, str], tuple[str, str], PassName, bool], list[int]] = {}
        for copy in copies:
            src, dst = self.endpoint.get(copy.src), self.endpoint.get(copy.dst)
            if src is None or dst is None or self._inside_one_group(src[0], dst[0]):
                continue
            pass_name: PassName = (
                "sensor" if self.schedule.ports[copy.src].port_class.is_sensor else "control"
            )
            edge_key = (src, dst, pass_name, copy.delayed)
            sources.setdefault(edge_key, []).append(copy.src)
        return [
            EdgeView(
                src=src,
                dst=dst,
                pass_name=pass_name,
                delayed=delayed,
                count=len(ports),
                sources=tuple(ports),
            )
            for (src, dst, pass_name, delayed), ports in sources.items()
        ]

    def _inside_one_group(self, src_key: str, dst_key: str) -> bool:
        return src_key == dst_key and self.nodes[src_key].kind == "group"


def _keep_wired_group_ports(nodes: list[NodeView], edges: list[EdgeView]) -> None:
    """A collapsed group shows only the ports wired to something outside it."""
    wired = {end for edge in edges for end in (edge.src, edge.dst)}
    for node in nodes:
        if node.kind == "group":
            node.ports = [port for port in node.ports if (node.key, port.key) in wired]


def _add_port(node: NodeView, key: str, port: Port) -> None:
    existing = node.port(key)
    if existing is None:
        node.ports.append(PortView(key=key, port_class=port.port_class, type=str(port.type)))
    else:
        existing.count += 1


def _timeout_text(arbiter: Arbiter) -> str:
    timeout = arbiter.timeout
    if timeout is None:
        return ""
    value = f"{timeout.value:g}"
    if timeout.unit == "cycles":
        return f"{value} cycles"
    return f"{value} s ({timeout.cycles} cycles)" if timeout.cycles is not None else f"{value} s"
