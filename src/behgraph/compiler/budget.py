"""The size of a graph once arrays and groups are expanded, counted before anything is built.

Arrays of groups multiply the arrays inside them (`g[1000] = G();` with `s[1000]` inside G is
10^6 instances), so the count is taken from the declarations alone and a graph beyond the
limits is refused (E321) instead of exhausting memory.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from behgraph.compiler import ast

MAX_INSTANCES = 100_000  # behaviour and group instances after expansion
MAX_PORTS = 500_000  # instance and priority-module ports after expansion
MAX_ARRAY_SIZE = 100_000  # elements of one array dimension (instances, ports, types)
MAX_TYPE_ELEMENTS = 100_000  # numbers in one value of a port or parameter type, all dims
MAX_GROUP_DEPTH = 100  # groups inside groups (E005 at the instance statement going deeper)
MAX_CONST_DEPTH = 100  # constants defined through constants (E005 at the reference)


@dataclass(frozen=True)
class Size:
    instances: int = 0
    ports: int = 0

    def __add__(self, other: Size) -> Size:
        return Size(self.instances + other.instances, self.ports + other.ports)

    def times(self, count: int) -> Size:
        return Size(self.instances * count, self.ports * count)

    @property
    def too_large(self) -> bool:
        return self.instances > MAX_INSTANCES or self.ports > MAX_PORTS


class SizeCounter:
    """Counts a body's expanded size; a group's size is counted once and remembered."""

    def __init__(
        self,
        groups: dict[str, ast.GroupDecl],
        ports_per_type: Callable[[str], int | None],
        count_of: Callable[[ast.Bracket | None], int],
    ) -> None:
        self.groups = groups
        self.ports_per_type = ports_per_type  # None: not a behaviour type
        self.count_of = count_of  # an array's size; 1 for a scalar or a size in error
        self._group_sizes: dict[str, Size] = {}
        self._open: set[str] = set()  # groups being counted (a group containing itself: E317)

    def overflow(self, body: ast.Body) -> tuple[Size, ast.InstanceStmt | None]:
        """The body's size, and the instance statement that takes it past the limits."""
        instances = ports = 0  # plain ints: a body may hold tens of thousands of statements
        for stmt in body.instances:
            size, count = self._instance(stmt), self.count_of(stmt.size)
            instances += size.instances * count
            ports += size.ports * count
            if instances > MAX_INSTANCES or ports > MAX_PORTS:
                return Size(instances, ports), stmt
        for decl in body.priorities:
            ports += (len(decl.slots) + 1) * self.count_of(decl.size)
        return Size(instances, ports), None

    def body(self, body: ast.Body) -> Size:
        return self.overflow(body)[0]

    def _instance(self, stmt: ast.InstanceStmt) -> Size:
        ports = self.ports_per_type(stmt.type_name)
        if ports is not None:
            return Size(1, ports)
        group = self.groups.get(stmt.type_name)
        if group is None or group.name in self._open or len(self._open) >= MAX_GROUP_DEPTH:
            return Size(1, 0)  # the elaboration reports the loop (E317) or the depth (E005)
        if group.name not in self._group_sizes:
            self._open.add(group.name)
            self._group_sizes[group.name] = Size(1, 0) + self.body(group)
            self._open.discard(group.name)
        return self._group_sizes[group.name]
