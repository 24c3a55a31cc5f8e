"""Run-stopping faults: a behaviour that raises, writes a malformed message, or a non-finite one.

A `BehaviourFault` names where and when it happened: the instance (or arbiter) path, the pass
("sense" or "control"), the cycle and the simulated time. Its `str()` is one readable line meant
to be printed as is (the CLI prints it without a traceback); the original exception, if any, is
chained as `__cause__`.
"""

from __future__ import annotations

import warnings
from enum import StrEnum


class NonFinitePolicy(StrEnum):
    """What a NaN or infinity in a float message does."""

    STOP = "stop"  # raise BehaviourFault
    WARN = "warn"  # emit a NonFiniteWarning once per port, keep running
    IGNORE = "ignore"  # no check at all (cheapest)


class BehaviourFault(RuntimeError):
    """A behaviour stopped the run. Fields say where and when; `reason` says what."""

    def __init__(
        self,
        path: str,
        pass_: str,
        cycle: int,
        t: float,
        reason: str,
        *,
        port: str | None = None,
    ) -> None:
        self.path = path
        self.pass_ = pass_
        self.cycle = cycle
        self.t = t
        self.reason = reason
        self.port = port
        super().__init__(self._message())

    def _message(self) -> str:
        return (
            f"behaviour fault in {self.path} ({self.pass_} pass) at cycle {self.cycle}, "
            f"t = {self.t:.6g} s: {self.reason}"
        )


class NonFiniteWarning(RuntimeWarning):
    """A NaN or infinity was written to a port while the policy is `warn`."""


def warn_nonfinite(port_path: str, pass_: str, cycle: int, t: float) -> None:
    warnings.warn(
        f"non-finite value on {port_path} ({pass_} pass) at cycle {cycle}, t = {t:.6g} s",
        NonFiniteWarning,
        stacklevel=3,
    )
