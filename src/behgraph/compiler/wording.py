"""Wording shared by the checker's messages: how ports, types and numbers are written."""

from __future__ import annotations

from collections.abc import Iterable

from behgraph.compiler import ast
from behgraph.compiler.schedule import PortClass, PortType
from behgraph.compiler.span import Span


def has_star(ep: ast.Endpoint) -> bool:
    return any(b is not None and b.is_star for b in (ep.instance_index, ep.port_index))


def file_start(file: str) -> Span:
    return Span(file=file, line=1, col=1, end_line=1, end_col=2)


def number_text(value: float) -> str:
    return f"{value:g}"


def class_text(port_class: PortClass) -> str:
    return port_class.value.replace("_", " ")


def class_word(port_class: PortClass) -> str:
    return "sensor" if port_class.is_sensor else "control"


def type_word(port_type: PortType) -> str:
    dims = "".join(f"[{n}]" for n in port_type.shape)
    return f"`{port_type.base}{dims}`"


def type_ref_text(ref: ast.TypeRef) -> str:
    dims = "".join(f"[{d.value}]" for d in ref.dims)
    return f"{ref.name}{dims}"


def listing(prefix: str, names: Iterable[str]) -> str | None:
    names = sorted(names)
    if not names:
        return None
    return (
        f"{prefix} " + ", ".join(f"`{n}`" for n in names[:12]) + (", …" if len(names) > 12 else "")
    )
