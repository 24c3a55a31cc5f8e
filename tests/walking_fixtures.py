"""Helpers for driving one walking behaviour by hand in unit tests (no executor, no physics)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from behgraph.runtime.behaviour import Behaviour, Clock, Port


def ports(**spec: int | None) -> SimpleNamespace:
    """Port namespace: name=None gives one Port, name=n a port array of n Ports."""
    return SimpleNamespace(
        **{
            name: Port(name) if n is None else [Port(f"{name}[{k}]") for k in range(n)]
            for name, n in spec.items()
        }
    )


def bind(
    behaviour: Behaviour,
    params: dict[str, Any],
    inputs: SimpleNamespace,
    outputs: SimpleNamespace,
    dt: float = 0.01,
) -> Behaviour:
    behaviour.params = SimpleNamespace(**params)
    behaviour.clock = Clock(dt)
    behaviour.i = inputs
    behaviour.o = outputs
    behaviour.path = type(behaviour).__name__
    behaviour.setup()
    return behaviour


def clear(namespace: SimpleNamespace) -> None:
    for value in vars(namespace).values():
        for port in value if isinstance(value, list) else [value]:
            port.value = None
