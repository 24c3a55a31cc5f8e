"""The checked graph: every array expanded and every group inlined, ports numbered.

This is the compiler's internal form between elaboration and planning (plain dataclasses:
cheap to build for 10,000 instances). The planner turns it into a Schedule.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from behgraph.compiler.schedule import AppliedOverride, ParamValue, PortClass, PortType, Timeout
from behgraph.compiler.span import Span

PLANT_LEVEL = -1
INPUT_CLASSES = frozenset({PortClass.SENSOR_IN, PortClass.CONTROL_IN})
SENSOR_CLASSES = frozenset({PortClass.SENSOR_IN, PortClass.SENSOR_OUT})


@dataclass(slots=True)
class FlatPort:
    id: int
    owner: str
    name: str
    port_class: PortClass
    type: PortType
    required: bool
    owner_kind: Literal["i", "a"]  # owned by an instance or an arbiter
    owner_index: int  # index into Graph.instances or Graph.arbiters
    span: Span  # the port's declaration
    is_input: bool = False  # port_class.is_input, kept as a field: read in every inner loop
    is_sensor: bool = False

    def __post_init__(self) -> None:
        self.is_input = self.port_class in INPUT_CLASSES
        self.is_sensor = self.port_class in SENSOR_CLASSES

    @property
    def path(self) -> str:
        return f"{self.owner}.{self.name}"


@dataclass(slots=True)
class FlatInstance:
    path: str
    type_name: str
    impl: str
    level: int  # index into Graph.levels; PLANT_LEVEL for the plant
    divisor: int
    index: int | None
    params: dict[str, ParamValue]
    ports: dict[str, int]
    is_plant: bool
    span: Span  # the instance statement
    type_span: Span


@dataclass(slots=True)
class FlatArbiter:
    path: str
    kind: Literal["priority", "suppress", "inhibit"]
    port_class: Literal["sensor", "control"]
    inputs: list[int]
    output: int
    timeout: Timeout | None
    span: Span


@dataclass(slots=True)
class Copy:
    src: int
    dst: int
    delayed: bool
    span: Span  # the edge statement


@dataclass
class Graph:
    source: str
    base_rate_hz: float
    levels: list[str]  # bottom to top, without the plant
    ports: list[FlatPort] = field(default_factory=list)
    instances: list[FlatInstance] = field(default_factory=list)
    arbiters: list[FlatArbiter] = field(default_factory=list)
    copies: list[Copy] = field(default_factory=list)
    excused: set[int] = field(default_factory=set)  # ports named by a rejected edge: not linted
    overrides: list[AppliedOverride] = field(default_factory=list)  # as Schedule.overrides

    def level_name(self, level: int) -> str:
        return "plant" if level == PLANT_LEVEL else self.levels[level]
