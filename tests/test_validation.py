"""PassCheck's grouped fast paths are exactly as strict as the precise per-port checkers."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from behgraph.compiler.schedule import PortType
from behgraph.runtime.behaviour import Clock, Port
from behgraph.runtime.faults import BehaviourFault, NonFinitePolicy, NonFiniteWarning
from behgraph.runtime.validation import CheckedPort, PassCheck, all_finite, make_checker

VEC3 = PortType(base="vec3")
POSE = PortType(base="pose")
FLOAT2 = PortType(base="float", shape=(2,))
VEC3_2 = PortType(base="vec3", shape=(2,))
BOOL = PortType(base="bool")
INT = PortType(base="int")
INT2 = PortType(base="int", shape=(2,))
FLOAT = PortType(base="float")


def pass_check(
    types: list[PortType], policy: NonFinitePolicy = NonFinitePolicy.STOP
) -> tuple[list[Port], PassCheck]:
    """One port per type, written by instances w0, w1 ... in that (step) order."""
    finite = policy is not NonFinitePolicy.IGNORE
    ports = [Port(f"w{k}.out") for k in range(len(types))]
    checked = [
        CheckedPort(port, make_checker(t, finite), port.name, t, f"w{k}", "control")
        for k, (port, t) in enumerate(zip(ports, types, strict=True))
    ]
    return ports, PassCheck(checked, Clock(0.01), policy)


def fault_of(check: PassCheck) -> BehaviourFault:
    with pytest.raises(BehaviourFault) as caught:
        check.op()
    return caught.value


MIXED = [VEC3, FLOAT, POSE, BOOL, FLOAT2, INT, VEC3_2, INT2]


def valid_messages() -> list[object]:
    return [
        np.array([0.1, 0.2, 0.3]),
        0.5,
        np.zeros(6),
        True,
        np.array([1.0, -2.0]),
        3,
        np.ones((2, 3)),
        np.array([1, 2], dtype=np.int64),
    ]


def test_valid_messages_of_every_group_pass() -> None:
    ports, check = pass_check(MIXED)
    for port, value in zip(ports, valid_messages(), strict=True):
        port.value = value
    check.op()  # no fault


def test_ports_without_a_message_are_not_checked() -> None:
    ports, check = pass_check(MIXED)
    ports[2].value = np.zeros(6)
    check.op()


@pytest.mark.parametrize(
    ("index", "bad"),
    [
        (0, np.zeros(3, dtype=np.float32)),  # wrong dtype
        (0, np.zeros(4)),  # wrong shape
        (0, [0.0, 0.0, 0.0]),  # not an ndarray
        (2, np.zeros((6, 1))),  # wrong number of dimensions
        (3, 1),  # an int on a bool port
        (5, True),  # a bool on an int port
        (5, 2.0),  # a float on an int port
        (7, np.array([1, 2], dtype=np.int32)),
    ],
)
def test_a_message_of_the_wrong_type_in_any_group_is_found(index: int, bad: object) -> None:
    ports, check = pass_check(MIXED)
    for port, value in zip(ports, valid_messages(), strict=True):
        port.value = value
    ports[index].value = bad
    fault = fault_of(check)
    assert fault.path == f"w{index}" and "wrong type" in fault.reason


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("index", [0, 2, 4, 6])
def test_a_non_finite_element_of_any_float_array_is_found(index: int, bad: float) -> None:
    ports, check = pass_check(MIXED)
    values = valid_messages()
    array = values[index]
    assert isinstance(array, np.ndarray)
    array.flat[-1] = bad
    for port, value in zip(ports, values, strict=True):
        port.value = value
    fault = fault_of(check)
    assert fault.path == f"w{index}" and "non-finite" in fault.reason


def test_the_first_bad_writer_in_step_order_is_named_across_groups() -> None:
    # w1 (a float) and w6 (a float array) are both bad; w0's array is bad only in its type:
    # the fault names w0, the first in step order, whichever group finds a problem first.
    ports, check = pass_check(MIXED)
    for port, value in zip(ports, valid_messages(), strict=True):
        port.value = value
    ports[6].value = np.full((2, 3), np.nan)
    ports[1].value = np.inf
    assert fault_of(check).path == "w1"
    ports[0].value = np.zeros(3, dtype=np.float32)
    assert fault_of(check).path == "w0"


def test_non_contiguous_arrays_are_checked_too() -> None:
    ports, check = pass_check([VEC3, VEC3])
    block = np.zeros((3, 3))
    ports[0].value = np.array([1.0, 2.0, 3.0])
    ports[1].value = block[:, 1]  # a column: a valid vec3 whose elements are not contiguous
    check.op()
    block[2, 1] = np.nan
    assert fault_of(check).path == "w1"


def test_large_finite_values_are_valid() -> None:
    # their sums overflow: the fast tests fail, and the precise check finds nothing
    ports, check = pass_check([VEC3, FLOAT, FLOAT])
    ports[0].value = np.array([1e308, 1e308, 1.0])
    ports[1].value = ports[2].value = 1e308
    check.op()
    assert not all_finite([ports[0].value])


def test_valid_unusual_forms_pass_numpy_scalars_and_array_subclasses() -> None:
    class Tagged(np.ndarray):
        pass

    ports, check = pass_check([BOOL, INT, VEC3, FLOAT])
    ports[0].value = np.bool_(True)
    ports[1].value = np.int64(4)
    ports[2].value = np.zeros(3).view(Tagged)
    ports[3].value = 2
    check.op()
    ports[2].value = np.full(3, np.nan).view(Tagged)
    assert fault_of(check).path == "w2"


def test_all_finite_sees_every_element() -> None:
    arrays = [np.zeros(3), np.zeros(6), np.zeros((2, 3))]
    assert all_finite(arrays)
    for k, array in enumerate(arrays):
        for position in range(array.size):
            array.flat[position] = np.nan
            assert not all_finite(arrays), (k, position)
            array.flat[position] = 0.0


def test_under_warn_a_non_finite_array_warns_once_and_a_wrong_type_still_stops() -> None:
    ports, check = pass_check([VEC3, VEC3], NonFinitePolicy.WARN)
    ports[0].value = np.array([np.nan, 0.0, 0.0])
    ports[1].value = np.zeros(3)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check.op()
        check.op()
    assert [w.category for w in caught] == [NonFiniteWarning]
    ports[1].value = np.zeros(3, dtype=np.float32)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert fault_of(check).path == "w1"


def test_under_ignore_non_finite_values_pass_but_types_are_checked() -> None:
    ports, check = pass_check([VEC3, FLOAT, BOOL], NonFinitePolicy.IGNORE)
    ports[0].value = np.full(3, np.inf)
    ports[1].value = np.nan
    ports[2].value = False
    check.op()
    ports[2].value = 0
    assert fault_of(check).path == "w2"
