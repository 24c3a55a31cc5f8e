"""The compiled form of a graph: what `beh compile` writes and the runtime executes.

This module is the contract between the compiler (which produces a Schedule) and the runtime
(which binds and runs it). Its form is documented in docs/schedule.md; change both together and
bump SCHEDULE_FORMAT when the JSON changes incompatibly.

A Schedule is flat: every instance array is expanded (`leg[3]`), every group inlined, every port
given a numeric id. Executing one cycle means running `steps` in order:

  1. `copy` steps with `delayed=True` (they carry the previous cycle's message);
  2. all ports become empty ("no message");
  3. `plant_read`: the plant writes its sensor outputs;
  4. the sense pass: `sense` steps bottom-up through the levels, with the `copy` and `arbitrate`
     steps that feed each one placed right before it;
  5. the control pass: `control` steps top-down, likewise;
  6. `plant_write`: the plant reads its control inputs.

A step whose `divisor` is k runs on cycles where `cycle % k == 0`; on the other cycles it does not
run and the outputs it would write stay empty.
"""

from __future__ import annotations

import math
from enum import StrEnum
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field
from typing_extensions import TypeAliasType

from behgraph.compiler.span import Span

SCHEDULE_FORMAT = 1

BaseType = Literal["bool", "int", "float", "vec3", "pose"]
# A named recursive alias: pydantic recurses forever on a plain `list["ParamValue"]` alias.
ParamValue = TypeAliasType("ParamValue", "bool | int | float | str | list[ParamValue]")


class PortClass(StrEnum):
    SENSOR_IN = "sensor_in"
    SENSOR_OUT = "sensor_out"
    CONTROL_IN = "control_in"
    CONTROL_OUT = "control_out"

    @property
    def is_input(self) -> bool:
        return self in (PortClass.SENSOR_IN, PortClass.CONTROL_IN)

    @property
    def is_sensor(self) -> bool:
        return self in (PortClass.SENSOR_IN, PortClass.SENSOR_OUT)


class PortType(BaseModel):
    """The type of the messages a port carries. `vec3[6]` is base vec3, shape (6,)."""

    model_config = ConfigDict(frozen=True)

    base: BaseType
    shape: tuple[int, ...] = ()
    unit: str | None = None

    def __str__(self) -> str:
        dims = "".join(f"[{n}]" for n in self.shape)
        unit = f" ({self.unit})" if self.unit else ""
        return f"{self.base}{dims}{unit}"


class Port(BaseModel):
    """One message slot. `id` is the index of its buffer in the executor's port table."""

    id: int
    owner: str  # instance or arbiter path, e.g. "compliance.ground_contact[3]"
    name: str
    port_class: PortClass
    type: PortType
    required: bool = True  # only meaningful for inputs

    @property
    def path(self) -> str:
        return f"{self.owner}.{self.name}"


class Instance(BaseModel):
    """One behaviour instance after arrays are expanded and groups inlined."""

    path: str
    type_name: str
    impl: str  # implementation name, resolved through the behaviour registry
    level: str
    divisor: int = 1
    index: int | None = None  # position within its instance array, if any
    params: dict[str, ParamValue] = Field(default_factory=dict)
    # the `path` parameters holding a file, sorted: their `params` value is relative to the
    # graph's root directory (`/`-separated) or absolute; the runtime joins it to the root
    # (compiler/paths.py). Additive: a schedule without the field has no path parameters.
    paths: list[str] = Field(default_factory=list)
    ports: dict[str, int] = Field(default_factory=dict)  # port name -> Port.id
    is_plant: bool = False
    span: Span | None = None


class Timeout(BaseModel):
    """How long suppression/inhibition holds after the last controlling message."""

    model_config = ConfigDict(frozen=True)

    value: float
    unit: Literal["cycles", "s"]
    # The same timeout in base cycles, computed by the compiler for the rate compiled for
    # (seconds: ceil(value * rate - 1e-9)); the runtime uses it as it is. None only in
    # schedules written before this field existed.
    cycles: int | None = None

    @classmethod
    def at_rate(cls, value: float, unit: Literal["cycles", "s"], rate_hz: float) -> Timeout:
        """The timeout with its hold in base cycles at `rate_hz`: the compiler's conversion."""
        cycles = int(value) if unit == "cycles" else math.ceil(value * rate_hz - 1e-9)
        return cls(value=value, unit=unit, cycles=max(cycles, 0))


PassName = Literal["sense", "control"]


class Arbiter(BaseModel):
    """A priority module, suppressor or inhibitor (docs/language.md defines each exactly).

    priority: `inputs` are the slots, highest priority first.
    suppress: `inputs` = [suppressor, subsumed]; the suppressor's message replaces the subsumed.
    inhibit:  `inputs` = [inhibitor, subsumed]; the inhibitor's message blocks the subsumed.
    Every port has the wire's type, except an inhibitor: it has its writer's type.
    """

    path: str
    kind: Literal["priority", "suppress", "inhibit"]
    port_class: Literal["sensor", "control"]
    level: str
    inputs: list[int]
    output: int
    timeout: Timeout | None = None
    span: Span | None = None


class _StepBase(BaseModel):
    model_config = ConfigDict(populate_by_name=True)

    pass_: PassName = Field(alias="pass")
    level: str
    divisor: int = 1


class PlantRead(_StepBase):
    kind: Literal["plant_read"] = "plant_read"
    instance: int


class PlantWrite(_StepBase):
    kind: Literal["plant_write"] = "plant_write"
    instance: int


class SenseStep(_StepBase):
    kind: Literal["sense"] = "sense"
    instance: int  # index into Schedule.instances


class ControlStep(_StepBase):
    kind: Literal["control"] = "control"
    instance: int


class CopyStep(_StepBase):
    kind: Literal["copy"] = "copy"
    src: int  # Port.id
    dst: int  # Port.id
    delayed: bool = False


class ArbitrateStep(_StepBase):
    kind: Literal["arbitrate"] = "arbitrate"
    arbiter: int  # index into Schedule.arbiters


Step = Annotated[
    PlantRead | PlantWrite | SenseStep | ControlStep | CopyStep | ArbitrateStep,
    Field(discriminator="kind"),
]


class AppliedOverride(BaseModel):
    """One compiler input from outside the source (`-D`, `--set`, `--rate`), as applied."""

    model_config = ConfigDict(frozen=True)

    option: Literal["define", "set", "rate"]
    target: str  # the constant's name, the `--set` path as given ("step[*].stride"), or "rate"
    text: str  # the value as given (.beh expression text; the rate as a number)
    value: ParamValue  # what it evaluated to, in the declared type (ints widened to float)
    # `set`: every parameter it replaced ("walk.step[0].stride", ...), in instance order
    applied_to: list[str] = Field(default_factory=list)

    def as_option(self) -> str:
        """The override as it is written on the command line: `-D STRIDE=0.14`."""
        if self.option == "define":
            return f"-D {self.target}={self.text}"
        if self.option == "set":
            return f"--set {self.target}={self.text}"
        return f"--rate {self.text}"


class Schedule(BaseModel):
    """A flat, deterministic execution plan. Same source and overrides -> byte-identical JSON."""

    format: int = SCHEDULE_FORMAT
    source: str  # the root .beh file, as given
    base_rate_hz: float  # the rate the schedule was compiled for (`--rate`, if given)
    # defines sorted by name, then sets in the order they were applied, then the rate
    overrides: list[AppliedOverride] = Field(default_factory=list)
    levels: list[str]  # bottom (plant) to top
    ports: list[Port]
    instances: list[Instance]
    arbiters: list[Arbiter]
    steps: list[Step]

    def to_json(self) -> str:
        return self.model_dump_json(indent=2, by_alias=True) + "\n"

    @classmethod
    def from_json(cls, text: str) -> Schedule:
        return cls.model_validate_json(text)
