"""Priority modules, suppressors and inhibitors, bound to Port objects once.

The rules (docs/language.md defines them; tests/test_arbiters.py pins them):

- priority: the first input slot (highest priority first) holding a message this cycle passes
  to the output; all others are ignored; nothing in -> nothing out.
- suppress (inputs = [suppressor, subsumed]): a suppressor message replaces the subsumed
  message. With a timeout, the suppression holds after the last suppressor message: while it
  holds, the subsumed message is blocked (the output is empty unless the suppressor speaks).
- inhibit (inputs = [inhibitor, subsumed]): an inhibitor message blocks the subsumed message
  (the output is empty); with a timeout the block holds after the last inhibitor message.
  The inhibitor's content never reaches the output.

A hold that starts at cycle c with a timeout of n cycles covers cycles c .. c+n-1 after the
message's own cycle... see `Hold` for the exact arithmetic.
"""

from __future__ import annotations

from collections.abc import Sequence

from behgraph.compiler.schedule import Arbiter, Timeout
from behgraph.runtime.behaviour import Clock, Port


class Hold:
    """How long suppression/inhibition lasts after the last controlling message.

    `start()` is called in the cycle of a controlling message; `active()` in a later cycle tells
    whether that message still holds. With a timeout of n cycles, a message at cycle c holds in
    cycles c+1 .. c+n (n further cycles); at cycle c+n+1 the subsumed input passes again.
    A timeout in seconds is converted to cycles at bind time: n = ceil(seconds / dt), so the
    hold lasts at least the given simulated time.
    """

    __slots__ = ("_clock", "_cycles", "_until")

    def __init__(self, cycles: int, clock: Clock) -> None:
        self._cycles = cycles
        self._clock = clock
        self._until = -1

    def start(self) -> None:
        self._until = self._clock.cycle + self._cycles

    def active(self) -> bool:
        return self._clock.cycle <= self._until


def timeout_cycles(timeout: Timeout | None, dt: float) -> int:
    """The number of cycles a timeout holds for (0 = no hold beyond the message's cycle)."""
    if timeout is None:
        return 0
    if timeout.unit == "cycles":
        return int(timeout.value)
    cycles = timeout.value / dt
    nearest = round(cycles)
    # seconds that are a whole number of periods up to float noise count as exactly that many
    return int(nearest) if abs(cycles - nearest) < 1e-9 * max(1.0, cycles) else int(cycles) + 1


class PriorityArbiter:
    """First slot with a message wins; nothing in -> nothing out."""

    __slots__ = ("inputs", "output", "path")

    def __init__(self, path: str, inputs: Sequence[Port], output: Port) -> None:
        self.path = path
        self.inputs = tuple(inputs)
        self.output = output

    def evaluate(self) -> None:
        for port in self.inputs:
            value = port.value
            if value is not None:
                self.output.value = value
                return


class Suppressor:
    """The suppressor's message replaces the subsumed one, and blocks it while the hold lasts."""

    __slots__ = ("hold", "output", "path", "subsumed", "suppressor")

    def __init__(
        self, path: str, suppressor: Port, subsumed: Port, output: Port, hold: Hold
    ) -> None:
        self.path = path
        self.suppressor = suppressor
        self.subsumed = subsumed
        self.output = output
        self.hold = hold

    def evaluate(self) -> None:
        value = self.suppressor.value
        if value is not None:
            self.output.value = value
            self.hold.start()
        elif not self.hold.active():
            self.output.value = self.subsumed.value


class Inhibitor:
    """The inhibitor's message blocks the subsumed one, also while the hold lasts."""

    __slots__ = ("hold", "inhibitor", "output", "path", "subsumed")

    def __init__(
        self, path: str, inhibitor: Port, subsumed: Port, output: Port, hold: Hold
    ) -> None:
        self.path = path
        self.inhibitor = inhibitor
        self.subsumed = subsumed
        self.output = output
        self.hold = hold

    def evaluate(self) -> None:
        if self.inhibitor.value is not None:
            self.hold.start()
        elif not self.hold.active():
            self.output.value = self.subsumed.value


BoundArbiter = PriorityArbiter | Suppressor | Inhibitor


def bind_arbiter(arbiter: Arbiter, ports: Sequence[Port], clock: Clock) -> BoundArbiter:
    """Build the runtime object for a schedule arbiter over the executor's Port table."""
    inputs = [ports[i] for i in arbiter.inputs]
    output = ports[arbiter.output]
    if arbiter.kind == "priority":
        return PriorityArbiter(arbiter.path, inputs, output)
    if len(inputs) != 2:
        raise ValueError(
            f"{arbiter.kind} arbiter {arbiter.path} needs exactly 2 inputs "
            f"(controlling, subsumed), the schedule gives {len(inputs)}"
        )
    hold = Hold(timeout_cycles(arbiter.timeout, clock.dt), clock)
    if arbiter.kind == "suppress":
        return Suppressor(arbiter.path, inputs[0], inputs[1], output, hold)
    return Inhibitor(arbiter.path, inputs[0], inputs[1], output, hold)
