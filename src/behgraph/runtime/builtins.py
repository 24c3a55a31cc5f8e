"""Behaviours the runtime itself provides (the `builtin` catalog): generic building blocks.

    behaviour Hold   { impl "builtin.constant"; param value: vec3; control out out: vec3; }
    behaviour Wire   { impl "builtin.relay"; sensor in inp: float; sensor out out: float; }

Both work in either pass: they run their step in the sense and in the control pass alike, so
the port classes the .beh type declares decide when their message is seen.
"""

from __future__ import annotations

import numpy as np

from behgraph.runtime.behaviour import Behaviour, declare_ports


class Constant(Behaviour):
    """Writes `params.value` to `out` every cycle (a list parameter becomes a numpy array)."""

    expected_ports = declare_ports("any out out: any")

    def setup(self) -> None:
        value = self.params.value
        self.message = np.asarray(value, dtype=np.float64) if isinstance(value, list) else value

    def sense(self) -> None:
        self.o.out.value = self.message

    def control(self) -> None:
        self.o.out.value = self.message


class Relay(Behaviour):
    """Passes the message on `inp` to `out` unchanged (silent when `inp` is)."""

    expected_ports = declare_ports("any in inp: any", "any out out: any")

    def sense(self) -> None:
        self.o.out.value = self.i.inp.value

    def control(self) -> None:
        self.o.out.value = self.i.inp.value
