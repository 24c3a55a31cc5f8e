"""The syntax tree of a .beh file: pydantic models, each with the Span of its source text.

The AST is what the parser produces and the checker reads. It round-trips through JSON
(`Module.model_validate_json(module.model_dump_json())`). Names are kept as written; nothing is
resolved here.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field

from behgraph.compiler.schedule import PortClass
from behgraph.compiler.span import Span

# ---- expressions -------------------------------------------------------------------------


class Number(BaseModel):
    kind: Literal["number"] = "number"
    value: int | float
    span: Span


class String(BaseModel):
    kind: Literal["string"] = "string"
    value: str
    span: Span


class Bool(BaseModel):
    kind: Literal["bool"] = "bool"
    value: bool
    span: Span


class Ref(BaseModel):
    """A constant or (inside a group) a group parameter."""

    kind: Literal["ref"] = "ref"
    name: str
    span: Span


class IndexVar(BaseModel):
    """`$i`: the index of the instance array being created."""

    kind: Literal["index_var"] = "index_var"
    span: Span


class ListExpr(BaseModel):
    kind: Literal["list"] = "list"
    items: list[Expr]
    span: Span


class BinOp(BaseModel):
    kind: Literal["binop"] = "binop"
    op: Literal["+", "-", "*", "/"]
    left: Expr
    right: Expr
    span: Span


class Neg(BaseModel):
    kind: Literal["neg"] = "neg"
    operand: Expr
    span: Span


class Subscript(BaseModel):
    kind: Literal["subscript"] = "subscript"
    base: Expr
    index: Expr
    span: Span


Expr = Annotated[
    Number | String | Bool | Ref | IndexVar | ListExpr | BinOp | Neg | Subscript,
    Field(discriminator="kind"),
]

# ---- types, ports, parameters ------------------------------------------------------------


class Bracket(BaseModel):
    """`[6]`, `[LEGS]` or `[*]`: an int, a constant's name, or the string "*"."""

    value: int | str
    span: Span

    @property
    def is_star(self) -> bool:
        return self.value == "*"


class TypeRef(BaseModel):
    name: str
    dims: list[Bracket] = Field(default_factory=list)
    unit: str | None = None
    span: Span


class ParamDecl(BaseModel):
    name: str
    type: TypeRef
    default: Expr | None = None
    span: Span


class PortDecl(BaseModel):
    name: str
    port_class: PortClass
    size: Bracket | None = None  # a port array: `foot_force[6]`
    type: TypeRef
    optional: bool = False
    span: Span


class ImplDecl(BaseModel):
    name: str
    span: Span


class BehaviourDecl(BaseModel):
    """A behaviour type, or (is_plant) the plant's type."""

    name: str
    is_plant: bool = False
    impls: list[ImplDecl] = Field(default_factory=list)
    params: list[ParamDecl] = Field(default_factory=list)
    ports: list[PortDecl] = Field(default_factory=list)
    span: Span
    name_span: Span


class ConstDecl(BaseModel):
    name: str
    value: Expr
    span: Span


# ---- file-level statements ---------------------------------------------------------------


class Import(BaseModel):
    path: str
    span: Span


class RateStmt(BaseModel):
    hz: int | float
    span: Span


class RateSpec(BaseModel):
    """`every k` (a divisor) or `at F Hz` (a rate)."""

    kind: Literal["every", "hz"]
    value: int | float
    span: Span


class LevelDecl(BaseModel):
    name: str
    rate: RateSpec | None = None
    span: Span


class LevelsStmt(BaseModel):
    levels: list[LevelDecl]
    span: Span


# ---- instances, edges, arbiters ----------------------------------------------------------


class Arg(BaseModel):
    name: str
    value: Expr
    span: Span


class InstanceStmt(BaseModel):
    name: str
    size: Bracket | None = None
    type_name: str
    type_span: Span
    args: list[Arg] = Field(default_factory=list)
    level: str | None = None
    level_span: Span | None = None
    rate: RateSpec | None = None
    span: Span


class Endpoint(BaseModel):
    """`instance[idx].port[idx]`."""

    instance: str
    instance_index: Bracket | None = None
    port: str
    port_index: Bracket | None = None
    span: Span

    def __str__(self) -> str:
        inst = f"[{self.instance_index.value}]" if self.instance_index else ""
        port = f"[{self.port_index.value}]" if self.port_index else ""
        return f"{self.instance}{inst}.{self.port}{port}"


class TimeoutSpec(BaseModel):
    value: int | float
    unit: Literal["cycles", "s"]
    span: Span


class Arbitration(BaseModel):
    """`suppressed by X [for T]` or `inhibited by X [for T]` on an edge."""

    kind: Literal["suppress", "inhibit"]
    by: Endpoint
    timeout: TimeoutSpec | None = None
    span: Span


class EdgeStmt(BaseModel):
    src: Endpoint
    dst: Endpoint
    delayed: bool = False
    delayed_span: Span | None = None
    arbitrations: list[Arbitration] = Field(default_factory=list)
    span: Span


class BoundName(BaseModel):
    name: str
    span: Span


class TableEdge(BaseModel):
    """`for (row, col, entry) in TABLE: EDGE;` -- the edge once per entry of a constant table,
    the names bound in its brackets (docs/language.md, Table edges)."""

    bound: list[BoundName]
    table: str
    table_span: Span
    edge: EdgeStmt
    span: Span

    @property
    def names(self) -> list[str]:
        return [b.name for b in self.bound]


class Slot(BaseModel):
    name: str
    span: Span


class PriorityDecl(BaseModel):
    name: str
    size: Bracket | None = None
    port_class: Literal["sensor", "control"]
    type: TypeRef
    slots: list[Slot]
    span: Span


class ExportStmt(BaseModel):
    name: str
    targets: list[Endpoint]
    span: Span


class Body(BaseModel):
    """What a graph file and a group both hold: instances, edges and priority modules."""

    instances: list[InstanceStmt] = Field(default_factory=list)
    edges: list[EdgeStmt] = Field(default_factory=list)
    table_edges: list[TableEdge] = Field(default_factory=list)
    priorities: list[PriorityDecl] = Field(default_factory=list)


class GroupDecl(Body):
    name: str
    params: list[ParamDecl] = Field(default_factory=list)
    exports: list[ExportStmt] = Field(default_factory=list)
    span: Span
    name_span: Span


class Module(Body):
    """One parsed .beh file."""

    file: str
    imports: list[Import] = Field(default_factory=list)
    rates: list[RateStmt] = Field(default_factory=list)
    levels: list[LevelsStmt] = Field(default_factory=list)
    consts: list[ConstDecl] = Field(default_factory=list)
    behaviours: list[BehaviourDecl] = Field(default_factory=list)
    groups: list[GroupDecl] = Field(default_factory=list)


for _model in (ListExpr, BinOp, Neg, Subscript, ParamDecl, ConstDecl, Arg):
    _model.model_rebuild()
