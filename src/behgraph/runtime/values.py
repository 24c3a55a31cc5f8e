"""How port types map to Python values at run time.

| .beh type  | Python value                                        |
|------------|-----------------------------------------------------|
| bool       | bool                                                |
| int        | int                                                 |
| float      | float                                               |
| vec3       | numpy float64 array, shape (3,)                     |
| pose       | numpy float64 array, shape (6,): x, y, z, roll, pitch, yaw (m, rad) |
| T[n]...    | numpy array, shape (n, ...) + T's shape; dtype bool, int64 or float64 |

`None` on a port means "no message this cycle". Scalars may also be numpy scalars, and a
`float` port takes an int; an array must have exactly the dtype and shape of the table.
"""

from __future__ import annotations

import numpy as np

from behgraph.compiler.schedule import PortType

_ELEMENT_SHAPE = {"bool": (), "int": (), "float": (), "vec3": (3,), "pose": (6,)}
_DTYPE = {
    "bool": np.bool_,
    "int": np.int64,
    "float": np.float64,
    "vec3": np.float64,
    "pose": np.float64,
}
_SCALAR = {"bool": (bool, np.bool_), "int": (int, np.integer), "float": (float, int, np.floating)}


def value_shape(port_type: PortType) -> tuple[int, ...]:
    """The numpy shape of a value of this type; () for the scalars."""
    return tuple(port_type.shape) + _ELEMENT_SHAPE[port_type.base]


def value_dtype(port_type: PortType) -> type:
    return _DTYPE[port_type.base]


def conforms(value: object, port_type: PortType) -> bool:
    """True if `value` is a valid message of `port_type` (None is always valid: no message)."""
    if value is None:
        return True
    shape = value_shape(port_type)
    if shape == ():
        if port_type.base != "bool" and isinstance(value, bool | np.bool_):
            return False
        return isinstance(value, _SCALAR[port_type.base])
    return (
        isinstance(value, np.ndarray)
        and value.shape == shape
        and value.dtype == _DTYPE[port_type.base]
    )


def zero_value(port_type: PortType) -> object:
    """A neutral value of the type (used for buffers and for recording empty slots)."""
    shape = value_shape(port_type)
    if shape == ():
        return {"bool": False, "int": 0, "float": 0.0}[port_type.base]
    return np.zeros(shape, dtype=value_dtype(port_type))
