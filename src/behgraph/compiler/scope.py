"""What elaboration keeps while it walks a graph: resolved ports, scopes and their members."""

from __future__ import annotations

from dataclasses import dataclass, field

from behgraph.compiler import ast
from behgraph.compiler.expressions import EvalError, Value
from behgraph.compiler.schedule import PortClass, PortType
from behgraph.compiler.span import Span

DEFAULT_RATE_HZ = 100.0
MIN_RATE_HZ = 1e-3
MAX_RATE_HZ = 1e6
MAX_COUNT = 10**9  # the largest divisor or timeout, in cycles
EVAL_HINTS = {
    "E207": "expressions combine numbers with + - * / and index lists with an integer",
    "E208": "a size is a positive integer or the name of an integer constant",
}


class Poisoned(EvalError):
    """A use of a constant whose own definition failed (and was reported there)."""

    def __init__(self, span: Span) -> None:
        super().__init__("E107", "constant could not be evaluated", span)


@dataclass
class PortInfo:
    """A port of a behaviour type, its type resolved."""

    decl: ast.PortDecl
    type: PortType
    size: int | None
    # derived from decl and size in __post_init__
    names: list[str] = field(init=False)  # the port's name(s) once expanded
    port_class: PortClass = field(init=False)
    required: bool = field(init=False)
    span: Span = field(init=False)

    def __post_init__(self) -> None:
        name = self.decl.name
        self.names = [name] if self.size is None else [f"{name}[{k}]" for k in range(self.size)]
        self.port_class = self.decl.port_class
        self.required = self.port_class.is_input and not self.decl.optional
        self.span = self.decl.span


@dataclass
class PortSel:
    """What an endpoint's port part names, before port-array indexing."""

    port_class: PortClass
    type: PortType
    elements: list[list[int]]  # per port-array element (one for a scalar port): concrete ids
    is_array: bool


@dataclass
class Member:
    """A name in a scope: an instance (array), a group instance (array) or a priority module."""

    kind: str  # "behaviour" | "group" | "priority" | "error" (a rejected statement)
    span: Span
    is_array: bool
    elements: list[object]  # FlatInstance index, exports dict, or arbiter index
    type_name: str = ""  # the behaviour type or group of an instance (array)


@dataclass
class Resolved:
    entries: list[list[int]]  # one per `*` index (or a single entry)
    star: bool
    port_class: PortClass
    type: PortType


def rejected_member(span: Span) -> Member:
    """The member left by a rejected statement: endpoints naming it stay silent."""
    return Member("error", span, True, [])


# An instance's place: the group instances it lies in, then itself, each (name, index or None):
# `walk.step[3]` is (("walk", None), ("step", 3)). A scope's segments are its group instance's.
Segments = tuple[tuple[str, int | None], ...]


@dataclass
class Scope:
    prefix: str
    params: dict[str, Value]
    group: ast.GroupDecl | None
    members: dict[str, Member] = field(default_factory=dict)
    used_params: set[str] = field(default_factory=set)
    segments: Segments = ()
