"""Cheap per-cycle checks of the messages a step wrote: type, shape and (optionally) finiteness.

Each output port gets a checker specialised to its type once, at bind time; a checker returns
OK, WRONG_TYPE or NON_FINITE. The fast paths (`type(v) is float`, an ndarray of the exact
shape and dtype) avoid `values.conforms` except for the unusual-but-valid values it accepts
(ints on float ports, numpy scalars, float32 arrays).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from behgraph.compiler.schedule import PortType
from behgraph.runtime.behaviour import Clock, Port
from behgraph.runtime.faults import BehaviourFault, NonFinitePolicy, warn_nonfinite
from behgraph.runtime.values import conforms, value_dtype, value_shape

OK = 0
WRONG_TYPE = 1
NON_FINITE = 2

Checker = Callable[[object], int]


def make_checker(port_type: PortType, check_finite: bool) -> Checker:
    """A function telling whether a (non-None) value is a valid message of `port_type`."""
    shape = value_shape(port_type)
    finite = check_finite and port_type.base not in ("bool", "int")
    if shape == ():
        return _scalar_checker(port_type, finite)
    return _array_checker(port_type, shape, finite)


def _scalar_checker(port_type: PortType, finite: bool) -> Checker:
    exact = {"bool": bool, "int": int, "float": float}[port_type.base]

    def check(value: object) -> int:
        if type(value) is not exact and not conforms(value, port_type):
            return WRONG_TYPE
        if finite and not math.isfinite(value):  # type: ignore[arg-type]
            return NON_FINITE
        return OK

    return check


def _array_checker(port_type: PortType, shape: tuple[int, ...], finite: bool) -> Checker:
    dtype = np.dtype(value_dtype(port_type))
    ndarray = np.ndarray
    isfinite = np.isfinite

    def check(value: object) -> int:
        exact = type(value) is ndarray and value.shape == shape and value.dtype == dtype  # type: ignore[attr-defined]
        if not exact and not conforms(value, port_type):
            return WRONG_TYPE
        if finite and not isfinite(value).all():  # type: ignore[call-overload]
            return NON_FINITE
        return OK

    return check


def describe_value(value: object) -> str:
    """A short description of a value for fault messages: its type, shape and dtype."""
    if isinstance(value, np.ndarray):
        return f"ndarray of shape {value.shape}, dtype {value.dtype}"
    text = repr(value)
    if len(text) > 40:
        text = text[:37] + "..."
    return f"{type(value).__name__} {text}"


@dataclass(frozen=True)
class CheckedPort:
    port: Port
    check: Checker
    path: str
    type: PortType


class OutputCheck:
    """Validates the outputs one step wrote; raises BehaviourFault (or warns) on a bad message."""

    __slots__ = ("_clock", "_pass", "_path", "_policy", "_ports", "_warned")

    def __init__(
        self,
        path: str,
        pass_: str,
        ports: Sequence[CheckedPort],
        clock: Clock,
        policy: NonFinitePolicy,
    ) -> None:
        self._path = path
        self._pass = pass_
        self._ports = tuple((p.port, p.check, p) for p in ports)
        self._clock = clock
        self._policy = policy
        self._warned: set[str] = set()

    def __call__(self) -> None:
        for port, check, checked in self._ports:
            value = port.value
            if value is not None and check(value):
                self._report(checked, value)

    def _report(self, checked: CheckedPort, value: object) -> None:
        verdict = checked.check(value)
        clock = self._clock
        if verdict == WRONG_TYPE:
            raise BehaviourFault(
                self._path,
                self._pass,
                clock.cycle,
                clock.t,
                f"wrote a value of the wrong type to {checked.path} (declared "
                f"{checked.type}): got {describe_value(value)}",
                port=checked.path,
            )
        if self._policy is NonFinitePolicy.STOP:
            raise BehaviourFault(
                self._path,
                self._pass,
                clock.cycle,
                clock.t,
                f"wrote a non-finite value (NaN or infinity) to {checked.path}",
                port=checked.path,
            )
        if checked.path not in self._warned:
            self._warned.add(checked.path)
            warn_nonfinite(checked.path, self._pass, clock.cycle, clock.t)
