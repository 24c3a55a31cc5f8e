"""Port and parameter types: resolving a written TypeRef and checking values against it."""

from __future__ import annotations

import math
from collections.abc import Callable

from behgraph.compiler import ast
from behgraph.compiler.budget import MAX_TYPE_ELEMENTS
from behgraph.compiler.expressions import EvalError, Value, describe, did_you_mean
from behgraph.compiler.schedule import PortType

PORT_BASES = ("bool", "int", "float", "vec3", "pose")
PARAM_BASES = (*PORT_BASES, "string", "path")  # `path`: a file, resolved by compiler/paths.py
TEXT_BASES = ("string", "path")  # parameter types whose value is a string
_ELEMENT_LENGTH = {"vec3": 3, "pose": 6}

SizeResolver = Callable[[ast.Bracket], int]


def resolve_type(ref: ast.TypeRef, bases: tuple[str, ...], size: SizeResolver) -> PortType | str:
    """A PortType, or for `string` and `path` parameters the name "string" / "path".
    Raises EvalError."""
    if ref.name not in bases:
        hint = did_you_mean(ref.name, bases) or "types are " + ", ".join(bases)
        raise EvalError("E101", f"unknown type `{ref.name}`", ref.span, hint=hint)
    shape = tuple(size(dim) for dim in ref.dims)
    elements = math.prod(shape) * _ELEMENT_LENGTH.get(ref.name, 1)
    if elements > MAX_TYPE_ELEMENTS:
        raise EvalError(
            "E220",
            f"type too large: one value would hold {elements} numbers",
            ref.span,
            hint=f"a port or parameter value holds at most {MAX_TYPE_ELEMENTS} numbers "
            "(each dimension multiplies the others)",
        )
    if ref.name in TEXT_BASES:
        if shape:
            raise EvalError("E201", f"a {ref.name} parameter cannot be an array", ref.span)
        return ref.name
    # `ref.name` is one of `bases` (checked above); pydantic checks it is a port base
    return PortType.model_validate({"base": ref.name, "shape": shape, "unit": ref.unit})


def conform(value: Value, base: str, shape: tuple[int, ...]) -> Value:
    """`value` converted to the type (ints widen to float), or ValueError with the reason."""
    if shape:
        if not isinstance(value, list) or len(value) != shape[0]:
            raise ValueError(f"expected a list of {shape[0]}, found {describe(value)}")
        return [conform(item, base, shape[1:]) for item in value]
    if base in _ELEMENT_LENGTH:
        return conform(value, "float", (_ELEMENT_LENGTH[base],))
    if base == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"expected a bool, found {describe(value)}")
        return value
    if base in TEXT_BASES:
        if not isinstance(value, str):
            raise ValueError(f"expected a string, found {describe(value)}")
        return value
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(
            f"expected {'an int' if base == 'int' else 'a float'}, found {describe(value)}"
        )
    if base == "int":
        if not isinstance(value, int):
            raise ValueError(f"expected an int, found {describe(value)}")
        return value
    return float(value)


def same_type(a: PortType, b: PortType) -> bool:
    return a.base == b.base and a.shape == b.shape
