"""The pass rules: edge direction per pass, cycles within a pass, and the step order.

Arbiters are transparent here: an edge into an arbiter and the arbiter's output edge become one
dependency from each source instance to each consumer instance ("contracted" edges).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass
from typing import Final

from behgraph.compiler.diagnostics import Diagnostics, Label
from behgraph.compiler.graph import PLANT_LEVEL, Copy, Graph
from behgraph.compiler.span import Span

SENSE: Final = "sense"
CONTROL: Final = "control"
MAX_CYCLE_NOTES = 50  # a cycle through thousands of instances is still printed readably
MAX_CYCLE_LABELS = 8


@dataclass(frozen=True, slots=True)
class Dependency:
    """Instance `src` must run before instance `dst` in `pass_`; `copies` is the wire."""

    src: int
    dst: int
    pass_: str
    copies: tuple[Copy, ...]


def dependencies(graph: Graph) -> list[Dependency]:
    """Every non-delayed wire between two instances, through any chain of arbiters."""
    ports = graph.ports
    into_arbiter: dict[int, list[Copy]] = {}
    for copy in graph.copies:
        dst = ports[copy.dst]
        if dst.owner_kind == "a" and not copy.delayed:
            into_arbiter.setdefault(dst.owner_index, []).append(copy)
    memo: dict[int, list[tuple[int, tuple[Copy, ...]]]] = {}

    def sources(arbiter: int, active: frozenset[int]) -> list[tuple[int, tuple[Copy, ...]]]:
        if arbiter in memo:
            return memo[arbiter]
        found: list[tuple[int, tuple[Copy, ...]]] = []
        for copy in into_arbiter.get(arbiter, []):
            src = ports[copy.src]
            if src.owner_kind == "i":
                found.append((src.owner_index, (copy,)))
            elif src.owner_index not in active:
                for inst, path in sources(src.owner_index, active | {src.owner_index}):
                    found.append((inst, (*path, copy)))
        memo[arbiter] = found
        return found

    deps: list[Dependency] = []
    for copy in graph.copies:
        if copy.delayed:
            continue
        dst = ports[copy.dst]
        if dst.owner_kind != "i":
            continue
        pass_ = SENSE if dst.is_sensor else CONTROL
        src = ports[copy.src]
        if src.owner_kind == "i":
            deps.append(Dependency(src.owner_index, dst.owner_index, pass_, (copy,)))
        else:
            for inst, path in sources(src.owner_index, frozenset({src.owner_index})):
                deps.append(Dependency(inst, dst.owner_index, pass_, (*path, copy)))
    return deps


def check_directions(graph: Graph, deps: list[Dependency], diags: Diagnostics) -> None:
    reported: set[Span] = set()
    for dep in deps:
        src = graph.instances[dep.src]
        dst = graph.instances[dep.dst]
        if src.level == PLANT_LEVEL or dst.level == PLANT_LEVEL:
            continue
        wrong = src.level > dst.level if dep.pass_ == SENSE else src.level < dst.level
        span = dep.copies[0].span
        if not wrong or span in reported:
            continue
        reported.add(span)
        a, b = graph.level_name(src.level), graph.level_name(dst.level)
        if dep.pass_ == SENSE:
            message = (
                f"sensor edge from `{src.path}` (level `{a}`) down to `{dst.path}` "
                f"(level `{b}`): in the sense pass data rises"
            )
        else:
            message = (
                f"control edge from `{src.path}` (level `{a}`) up to `{dst.path}` "
                f"(level `{b}`): in the control pass commands descend"
            )
        diags.error(
            "E302",
            message,
            span,
            hint="mark the edge `delayed` to read the previous cycle's message, or "
            "move one of the instances to another level",
        )


def check_cycles(graph: Graph, deps: list[Dependency], diags: Diagnostics) -> dict[str, list[int]]:
    """Reports every cycle; returns each pass's step order (complete only if it has none)."""
    orders: dict[str, list[int]] = {}
    steps = sum(not instance.is_plant for instance in graph.instances)
    for pass_ in (SENSE, CONTROL):
        orders[pass_] = pass_order(graph, deps, pass_)
        if len(orders[pass_]) == steps:
            continue  # the topological order is complete: no cycle to look for
        adjacency: dict[int, list[Dependency]] = {}
        for dep in deps:
            if dep.pass_ == pass_:
                adjacency.setdefault(dep.src, []).append(dep)
        for component in _cycles(adjacency):
            _report_cycle(graph, pass_, component, diags)
    return orders


def _cycles(adjacency: dict[int, list[Dependency]]) -> list[list[Dependency]]:
    """One cycle (as its list of edges) per strongly connected component that has one."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    components: list[list[int]] = []
    counter = 0
    for root in sorted(adjacency):
        if root in index:
            continue
        work = [(root, 0)]
        while work:
            node, i = work.pop()
            if i == 0:
                index[node] = low[node] = counter
                counter += 1
                stack.append(node)
                on_stack.add(node)
            edges = adjacency.get(node, [])
            if i < len(edges):
                work.append((node, i + 1))
                nxt = edges[i].dst
                if nxt not in index:
                    work.append((nxt, 0))
                elif nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
                continue
            if work and work[-1][1] > 0:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component: list[int] = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                components.append(component)
    cycles: list[list[Dependency]] = []
    for component in components:
        members = set(component)
        start = min(members)
        if len(members) == 1 and not any(d.dst == start for d in adjacency.get(start, [])):
            continue
        cycles.append(_cycle_through(start, members, adjacency))
    return cycles


def _cycle_through(
    start: int, members: set[int], adjacency: dict[int, list[Dependency]]
) -> list[Dependency]:
    """Shortest cycle from `start` back to itself inside one component (breadth first)."""
    previous: dict[int, Dependency] = {}
    frontier = [start]
    while frontier:
        nxt: list[int] = []
        for node in frontier:
            for dep in adjacency.get(node, []):
                if dep.dst not in members:
                    continue
                if dep.dst == start:
                    path = [dep]
                    while path[0].src != start:
                        path.insert(0, previous[path[0].src])
                    return path
                if dep.dst not in previous:
                    previous[dep.dst] = dep
                    nxt.append(dep.dst)
        frontier = nxt
    raise AssertionError("component without a cycle")


def _report_cycle(graph: Graph, pass_: str, cycle: list[Dependency], diags: Diagnostics) -> None:
    names = [graph.instances[dep.src].path for dep in cycle] + [graph.instances[cycle[0].src].path]
    notes = [f"{_wire_text(graph, dep)}   ({dep.copies[-1].span})" for dep in cycle]
    if len(notes) > MAX_CYCLE_NOTES:
        notes = [*notes[:MAX_CYCLE_NOTES], f"… and {len(notes) - MAX_CYCLE_NOTES} more edges"]
    labels = [
        Label(span=dep.copies[-1].span, message=f"edge {k + 1} of the cycle")
        for k, dep in enumerate(cycle[1:MAX_CYCLE_LABELS], start=1)
    ]
    diags.error(
        "E303",
        f"cycle in the {pass_} pass: " + " -> ".join(f"`{n}`" for n in names),
        cycle[0].copies[-1].span,
        label="edge 1 of the cycle",
        labels=labels,
        notes=notes,
        hint="mark one edge of the cycle `delayed`: it then carries the "
        "previous cycle's message and the loop is broken",
    )


def _wire_text(graph: Graph, dep: Dependency) -> str:
    ports = graph.ports
    first = ports[dep.copies[0].src].path
    hops = [ports[c.dst].owner for c in dep.copies[:-1]]
    last = ports[dep.copies[-1].dst].path
    return " -> ".join([first, *(f"[{h}]" for h in hops), last])


def pass_order(graph: Graph, deps: list[Dependency], pass_: str) -> list[int]:
    """Instances of one pass in execution order: by level (bottom-up for the sense pass,
    top-down for the control pass), dependencies first, ties by declaration order."""
    sign = 1 if pass_ == SENSE else -1
    nodes = [k for k, inst in enumerate(graph.instances) if not inst.is_plant]
    indegree = dict.fromkeys(nodes, 0)
    successors: dict[int, list[int]] = {}
    for dep in deps:
        if dep.pass_ != pass_ or dep.src not in indegree or dep.dst not in indegree:
            continue
        successors.setdefault(dep.src, []).append(dep.dst)
        indegree[dep.dst] += 1
    heap = [(sign * graph.instances[k].level, k) for k in nodes if indegree[k] == 0]
    heapq.heapify(heap)
    order: list[int] = []
    while heap:
        _, node = heapq.heappop(heap)
        order.append(node)
        for nxt in successors.get(node, []):
            indegree[nxt] -= 1
            if indegree[nxt] == 0:
                heapq.heappush(heap, (sign * graph.instances[nxt].level, nxt))
    return order
