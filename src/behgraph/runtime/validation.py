"""Cheap per-cycle checks of the messages a step wrote: type, shape and (optionally) finiteness.

Each output port gets a checker specialised to its type once, at bind time; a checker returns
OK, WRONG_TYPE or NON_FINITE. The fast paths (`type(v) is float`, an ndarray of the exact
shape and dtype) avoid `values.conforms` except for the unusual-but-valid values it accepts
(ints on float ports, numpy scalars). Arrays are strict: exactly float64, int64 or bool.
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
_FLOAT64 = np.dtype(np.float64)
_SCALAR_TYPE = {"bool": bool, "int": int}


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
        # the same test as values.conforms for an array type, inline
        if not isinstance(value, ndarray) or value.shape != shape or value.dtype != dtype:
            return WRONG_TYPE
        if finite and not isfinite(value).all():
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
    """An output port to check, and who writes it (for the fault message)."""

    port: Port
    check: Checker
    path: str
    type: PortType
    writer: str  # instance path
    pass_: str  # the pass whose step writes it


class PassCheck:
    """Checks every message the steps of one pass wrote, at the end of the pass.

    Four groups, each cheap in its own way:
    - plain `float` ports, tested inline: `type(v) is float`, and, if finiteness is checked,
      their sum must be finite (NaN or ±inf in any makes it NaN or ±inf; a sum that merely
      overflows sends the check down the precise path, which then finds nothing);
    - float-array ports (vec3, pose, float[n] ...): exact type, shape and dtype inline, then
      one finiteness test over all their elements together (`all_finite`) — not one numpy
      call per port;
    - `bool` and `int` ports, tested inline: the exact type (they cannot be non-finite);
    - the rest (bool and int arrays) through their port's checker.
    When something looks wrong, the ports are scanned again with the precise checkers in step
    order, so that the fault names the first writer of a bad message.
    """

    __slots__ = (
        "_arrays",
        "_clock",
        "_finite",
        "_floats",
        "_others",
        "_policy",
        "_ports",
        "_scalars",
        "_warned",
    )

    def __init__(self, ports: Sequence[CheckedPort], clock: Clock, policy: NonFinitePolicy) -> None:
        self._ports = tuple(ports)
        self._clock = clock
        self._policy = policy
        self._finite = policy is not NonFinitePolicy.IGNORE
        self._floats = tuple(p.port for p in ports if _group(p.type) == "float")
        self._arrays = tuple(
            (p.port, value_shape(p.type)) for p in ports if _group(p.type) == "float_array"
        )
        self._scalars = tuple(
            (p.port, _SCALAR_TYPE[p.type.base]) for p in ports if _group(p.type) == "scalar"
        )
        self._others = tuple((p.port, p.check) for p in ports if _group(p.type) == "other")
        self._warned: set[str] = set()

    def __call__(self) -> None:
        self.op()

    @property
    def op(self) -> Callable[[], None]:
        """The check as the executor runs it: a closure over the float ports (the loop is
        inlined there: it runs twice a cycle for every graph), followed by the array and
        other checks only if the pass writes such ports."""
        check_floats = self._float_check()
        rest = tuple(
            part
            for part, ports in (
                (self._check_float_arrays, self._arrays),
                (self._check_scalars, self._scalars),
                (self._check_others, self._others),
            )
            if ports
        )
        if not rest:
            return check_floats

        def check_all() -> None:
            check_floats()
            for part in rest:
                part()

        return check_all

    def _float_check(self) -> Callable[[], None]:
        floats, slow = self._floats, self.raise_first_bad
        if not self._finite:

            def check_float_types() -> None:
                for port in floats:
                    value = port.value
                    if value is not None and type(value) is not float:
                        slow()

            return check_float_types

        def check_finite_floats() -> None:
            total = 0.0
            for port in floats:
                value = port.value
                if type(value) is float:
                    total += value
                elif value is not None:
                    slow()  # returns if the value is valid after all (an int, a numpy float)
            if total - total != 0.0:
                slow()

        return check_finite_floats

    def _check_scalars(self) -> None:
        for port, exact in self._scalars:
            value = port.value
            if value is not None and type(value) is not exact:
                self.raise_first_bad()  # returns if valid after all (a numpy bool or integer)

    def _check_others(self) -> None:
        for port, check in self._others:
            value = port.value
            if value is not None and check(value):
                self.raise_first_bad()

    def _check_float_arrays(self) -> None:
        ndarray, float64 = np.ndarray, _FLOAT64
        present = []
        for port, shape in self._arrays:
            value = port.value
            if value is None:
                continue
            if type(value) is not ndarray or value.shape != shape or value.dtype is not float64:
                self.raise_first_bad()  # returns if valid after all (an ndarray subclass)
            present.append(value)
        if self._finite and present and not all_finite(present):
            self.raise_first_bad()

    def raise_first_bad(self) -> None:
        """Raise a BehaviourFault for the first bad message, in step order (or warn)."""
        for checked in self._ports:
            value = checked.port.value
            if value is not None and checked.check(value):
                self._report(checked, value)

    def _report(self, checked: CheckedPort, value: object) -> None:
        clock = self._clock
        if checked.check(value) == WRONG_TYPE:
            reason = (
                f"wrote a value of the wrong type to {checked.path} (declared "
                f"{checked.type}): got {describe_value(value)}"
            )
        elif self._policy is NonFinitePolicy.STOP:
            reason = f"wrote a non-finite value (NaN or infinity) to {checked.path}"
        else:
            if checked.path not in self._warned:
                self._warned.add(checked.path)
                warn_nonfinite(checked.path, checked.pass_, clock.cycle, clock.t)
            return
        raise BehaviourFault(
            checked.writer, checked.pass_, clock.cycle, clock.t, reason, port=checked.path
        )


def all_finite(arrays: Sequence[np.ndarray]) -> bool:
    """False if an element of the float64 arrays is NaN or ±inf (or if their sum overflows:
    the caller's precise check then finds nothing wrong).

    Their bytes joined (one C loop; numpy's concatenate costs several times as much per array)
    and summed as doubles by the builtin `sum`: inside the closed loop, with cold caches, that
    is cheaper than any numpy call on ~100 elements. A non-contiguous array exports no plain
    buffer: then the arrays are concatenated."""
    try:
        # an ndarray exports the buffer protocol (numpy's stubs do not declare it)
        data = b"".join(arrays)  # type: ignore[arg-type]
    except TypeError:
        data = np.concatenate(arrays, axis=None).tobytes()
    return math.isfinite(sum(memoryview(data).cast("d")))


def _group(port_type: PortType) -> str:
    if port_type.base in ("float", "vec3", "pose"):
        return "float" if not value_shape(port_type) else "float_array"
    return "scalar" if not value_shape(port_type) else "other"
