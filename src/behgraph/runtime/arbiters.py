"""Priority modules, suppressors and inhibitors, bound to Port objects once.

The rules are docs/language.md's ("Priority modules", "Suppression and inhibition"), pinned by
tests/test_arbiters.py. Each cycle, when the arbiter's `arbitrate` step runs:

- priority: the output receives the message of the first slot (highest priority first) that
  holds one; no slot holds a message -> the output holds none. No memory between cycles.
- suppress (inputs = [suppressor, subsumed]), T = timeout in base cycles, hold starts at 0:
  1. the suppressor holds a message -> output = that message; hold = T;
  2. else hold > 0 -> the output holds nothing (the subsumed message is blocked); hold -= 1;
  3. else -> output = the subsumed message (or nothing).
- inhibit (inputs = [inhibitor, subsumed]): as suppress, except that in case 1 the output holds
  nothing: the inhibitor's value is never passed on (any message inhibits, even `False`).

T is the schedule's `Timeout.cycles`, computed by the compiler for the rate it compiled for
(`--rate` is a compiler input): the runtime never converts seconds itself.
The executor empties every output at the start of a cycle, so "holds nothing" = "write nothing".
"""

from __future__ import annotations

from collections.abc import Sequence

from behgraph.compiler.schedule import Arbiter, Timeout
from behgraph.runtime.behaviour import Port


def timeout_cycles(timeout: Timeout | None) -> int:
    """A timeout in base cycles, as compiled (no timeout = 0: the hold ends with the message's
    cycle). A timeout in seconds without its compiled cycles (a schedule written before they
    were recorded) is refused: converting it here could disagree with the compiler."""
    if timeout is None:
        return 0
    if timeout.cycles is not None:
        return timeout.cycles
    if timeout.unit == "cycles":
        return int(timeout.value)
    raise ValueError(
        f"the timeout of {timeout.value:g} s has no compiled cycles (the schedule predates "
        "them); compile the graph again"
    )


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


class PriorityOfTwo(PriorityArbiter):
    """The same rule for the common two-slot module, without the loop."""

    __slots__ = ("first", "second")

    def __init__(self, path: str, inputs: Sequence[Port], output: Port) -> None:
        super().__init__(path, inputs, output)
        self.first, self.second = self.inputs

    def evaluate(self) -> None:
        value = self.first.value
        self.output.value = value if value is not None else self.second.value


class Suppressor:
    """The suppressor's message replaces the subsumed one and blocks it for T more cycles."""

    __slots__ = ("hold", "output", "path", "subsumed", "suppressor", "timeout")

    def __init__(
        self, path: str, suppressor: Port, subsumed: Port, output: Port, timeout: int
    ) -> None:
        self.path = path
        self.suppressor = suppressor
        self.subsumed = subsumed
        self.output = output
        self.timeout = timeout
        self.hold = 0

    def evaluate(self) -> None:
        value = self.suppressor.value
        if value is not None:
            self.output.value = value
            self.hold = self.timeout
        elif self.hold > 0:
            self.hold -= 1
        else:
            self.output.value = self.subsumed.value


class Inhibitor:
    """The inhibitor's message blocks the subsumed one, and for T more cycles."""

    __slots__ = ("hold", "inhibitor", "output", "path", "subsumed", "timeout")

    def __init__(
        self, path: str, inhibitor: Port, subsumed: Port, output: Port, timeout: int
    ) -> None:
        self.path = path
        self.inhibitor = inhibitor
        self.subsumed = subsumed
        self.output = output
        self.timeout = timeout
        self.hold = 0

    def evaluate(self) -> None:
        if self.inhibitor.value is not None:
            self.hold = self.timeout
        elif self.hold > 0:
            self.hold -= 1
        else:
            self.output.value = self.subsumed.value


BoundArbiter = PriorityArbiter | PriorityOfTwo | Suppressor | Inhibitor


def bind_arbiter(arbiter: Arbiter, ports: Sequence[Port]) -> BoundArbiter:
    """Build the runtime object for a schedule arbiter over the executor's Port table."""
    inputs = [ports[i] for i in arbiter.inputs]
    output = ports[arbiter.output]
    if arbiter.kind == "priority":
        cls = PriorityOfTwo if len(inputs) == 2 else PriorityArbiter
        return cls(arbiter.path, inputs, output)
    if len(inputs) != 2:
        raise ValueError(
            f"{arbiter.kind} arbiter {arbiter.path} needs exactly 2 inputs "
            f"(controlling, subsumed); the schedule gives {len(inputs)}"
        )
    timeout = timeout_cycles(arbiter.timeout)
    if arbiter.kind == "suppress":
        return Suppressor(arbiter.path, inputs[0], inputs[1], output, timeout)
    return Inhibitor(arbiter.path, inputs[0], inputs[1], output, timeout)


def winner(arbiter: BoundArbiter, hold_before: int) -> int | None:
    """Which input decided `arbiter`'s output in the cycle that just ran (read-only, for the
    recorder): its index in the schedule's `inputs`, or None.

    priority: the first slot holding a message (the one passed on); None if no slot held one.
    suppress / inhibit: 0 (the suppressor or inhibitor) when it held a message or its hold
    (`hold_before`, the counter before this cycle) blocked the subsumed input; 1 when the
    subsumed message was passed on; None when there was nothing to pass. Call it only on
    cycles on which the arbitrate step runs (its divisor); the executor's hot path is unchanged.
    """
    if isinstance(arbiter, PriorityArbiter):
        for k, port in enumerate(arbiter.inputs):
            if port.value is not None:
                return k
        return None
    controlling = arbiter.suppressor if isinstance(arbiter, Suppressor) else arbiter.inhibitor
    if controlling.value is not None or hold_before > 0:
        return 0
    return 1 if arbiter.subsumed.value is not None else None
