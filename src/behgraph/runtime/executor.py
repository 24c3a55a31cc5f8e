"""The executor: binds a Schedule to behaviour objects once, then runs cycles in a tight loop.

Binding (`Executor(...)`) resolves every implementation through the Registry, constructs one
object per instance, gives it its Port objects, parameters and the clock, builds the arbiters
and compiles the schedule's steps into plain lists of callables, one list per phase of the
multi-rate period. `cycle()` then does, without building any per-cycle structure:

  1. delayed copies (the previous cycle's message) — or their clearing on cycles they skip —
     as (source, destination) pairs in one loop (a source that never holds a message clears);
  2. every other port becomes empty;
  3. the phase's steps in schedule order: plant read, sense pass, control pass, plant write,
     with a check of the messages written at the end of the sense pass and right before the
     plant write (validation.PassCheck).

A non-delayed copy whose destination has no other writer is not executed at all: the
destination is bound to the source's Port object (an alias), so the message is shared for free.
A step whose behaviour does not override `sense()`/`control()` (the base class's no-op) is left
out of the lists as well.
"""

from __future__ import annotations

import copy
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, Protocol

from behgraph.compiler.file_access import graph_root, rooted_path
from behgraph.compiler.schedule import (
    SCHEDULE_FORMAT,
    ArbitrateStep,
    ControlStep,
    CopyStep,
    Instance,
    ParamValue,
    PlantRead,
    PlantWrite,
    PortClass,
    Schedule,
    SenseStep,
)
from behgraph.compiler.schedule import Port as PortSpec
from behgraph.runtime.arbiters import BoundArbiter, bind_arbiter
from behgraph.runtime.behaviour import Behaviour, Clock, Port
from behgraph.runtime.bind_checks import (
    BindError,
    check_expected_ports,
    check_path_params,
    check_schedule,
)
from behgraph.runtime.faults import BehaviourFault, NonFinitePolicy
from behgraph.runtime.plant import Plant
from behgraph.runtime.registry import Registry, RegistryError
from behgraph.runtime.validation import CheckedPort, PassCheck, make_checker

Op = Callable[[], None]

# Phase tables longer than this many op references fall back to a per-step divisor test.
_MAX_PHASE_TABLE = 200_000
_ARRAY_PORT = re.compile(r"^(?P<base>[A-Za-z_]\w*)\[(?P<index>\d+)\]$")


@dataclass(frozen=True)
class StepInfo:
    """Where an op comes from, for fault messages."""

    path: str
    pass_: str


class _Message(Protocol):
    """What a delayed copy reads: a Port, or a source that holds a message only on some cycles."""

    @property
    def value(self) -> Any: ...


# The source of a delayed copy on the cycles it skips: its destination becomes empty.
_NO_MESSAGE = Port("<no message>")


class _OnItsCycles:
    """A delayed copy's source seen through its divisor (for schedules without phase tables)."""

    __slots__ = ("clock", "divisor", "source")

    def __init__(self, source: Port, divisor: int, clock: Clock) -> None:
        self.source, self.divisor, self.clock = source, divisor, clock

    @property
    def value(self) -> Any:
        return self.source.value if self.clock.cycle % self.divisor == 0 else None


@dataclass
class _Phase:
    delayed: list[tuple[_Message, Port]]  # (source, destination) in step order
    clear: list[Port]
    ops: list[Op]


class Executor:
    """A schedule bound to behaviour objects and a plant, ready to run `cycle()`.

    registry: resolves implementation names (default: the installed catalogs).
    plant: the object bound to the schedule's plant instance (required if there is one).
    clock: the simulated clock (default: a new Clock with dt = 1 / base_rate_hz).
    validate: check type and shape of every message a step writes (cheap; on by default).
    nonfinite: what a NaN/infinity in a float message does (stop, warn, ignore).
    root: the directory the schedule's path parameters are relative to (default: the graph's
      root directory, found from `schedule.source` as the compiler found it).
    """

    def __init__(
        self,
        schedule: Schedule,
        plant: Plant | None = None,
        *,
        registry: Registry | None = None,
        clock: Clock | None = None,
        validate: bool = True,
        nonfinite: NonFinitePolicy | str = NonFinitePolicy.STOP,
        root: str | None = None,
    ) -> None:
        self.schedule = schedule
        self._root = root
        self.clock = self._checked_clock(schedule, clock)
        check_schedule(schedule)
        self.plant = plant
        self._registry = registry if registry is not None else Registry()
        self._validate = validate
        self._nonfinite = NonFinitePolicy(nonfinite)
        self._op_info: dict[int, StepInfo] = {}
        self._op_cache: dict[object, Op] = {}
        self.ports: list[Port] = self._bind_ports()
        self.behaviours: dict[str, Behaviour] = self._bind_instances()
        self.arbiters: dict[str, BoundArbiter] = self._bind_arbiters()
        self._checks = self._pass_checks() if validate else {}
        self._period, self._phases = self._compile_phases()
        self._setup_behaviours()

    # ---- public API -------------------------------------------------------------------------

    def cycle(self) -> None:
        """Run one cycle at the clock's current cycle number (the runner advances the clock)."""
        phase = self._phases[self.clock.cycle % self._period]
        for source, destination in phase.delayed:  # a loop, not one op each: ~40 % cheaper
            destination.value = source.value
        for port in phase.clear:
            port.value = None
        op: Op | None = None
        try:
            for op in phase.ops:  # after a raise, `op` is the failing step
                op()
        except BehaviourFault:
            raise
        except Exception as exc:
            raise self._fault_from(op, exc) from exc

    def check_messages(self) -> None:
        """Check every output message written so far this cycle (BehaviourFault if bad)."""
        for check in self._checks.values():
            check.raise_first_bad()

    def port(self, ref: int | str) -> Port:
        """The bound Port object of a schedule port, by id or by path ("owner.name")."""
        if isinstance(ref, int):
            return self.ports[ref]
        for spec in self.schedule.ports:
            if spec.path == ref:
                return self.ports[spec.id]
        raise KeyError(f"no port {ref!r} in the schedule")

    def values(self) -> list[object]:
        """Every port's message, in port-id order (None = no message). For tests and tools."""
        return [port.value for port in self.ports]

    # ---- binding ----------------------------------------------------------------------------

    @staticmethod
    def _checked_clock(schedule: Schedule, clock: Clock | None) -> Clock:
        if schedule.format != SCHEDULE_FORMAT:
            raise BindError(
                f"schedule format {schedule.format} is not supported (this runtime "
                f"runs format {SCHEDULE_FORMAT}): recompile the graph"
            )
        if not schedule.base_rate_hz > 0:
            raise BindError(
                f"the schedule's base rate must be positive, not {schedule.base_rate_hz}"
            )
        period = 1.0 / schedule.base_rate_hz
        if clock is None:
            return Clock(period)
        if not math.isclose(clock.dt, period, rel_tol=1e-9):
            raise BindError(
                f"the clock's period {clock.dt} s is not the schedule's base period "
                f"{period} s ({schedule.base_rate_hz} Hz)"
            )
        return clock

    def _bind_ports(self) -> list[Port]:
        ports = [Port(spec.path) for spec in self.schedule.ports]
        self._aliased_dsts: set[int] = set()
        for copy_step in self._aliasable_copies():
            ports[copy_step.dst] = ports[copy_step.src]
            self._aliased_dsts.add(copy_step.dst)
        return ports

    def _aliasable_copies(self) -> list[CopyStep]:
        """Copies whose destination can share the source's Port object: not delayed, running
        every cycle, the destination's only writer. Then the destination holds exactly what a
        copy would have put there, every cycle, and recordings cannot tell the difference."""
        writers: dict[int, int] = {}
        for step in self.schedule.steps:
            if isinstance(step, CopyStep):
                writers[step.dst] = writers.get(step.dst, 0) + 1
        return [
            step
            for step in self.schedule.steps
            if isinstance(step, CopyStep)
            and not step.delayed
            and step.divisor == 1
            and writers[step.dst] == 1
        ]

    def _bind_instances(self) -> dict[str, Behaviour]:
        behaviours: dict[str, Behaviour] = {}
        plants = [inst for inst in self.schedule.instances if inst.is_plant]
        if len(plants) > 1:
            raise BindError(f"the schedule has {len(plants)} plant instances; at most one")
        if plants and self.plant is None:
            raise BindError(
                f"the schedule's plant {plants[0].path} ({plants[0].impl}) needs a "
                "Plant object: pass plant=... to the Executor"
            )
        if not plants and self.plant is not None:
            raise BindError("a plant was given but the schedule declares no plant instance")
        if plants:
            self._check_plant_impl(plants[0])
        for inst in self.schedule.instances:
            obj = self.plant if inst.is_plant else self._construct(inst)
            assert obj is not None
            self._attach(obj, inst)
            behaviours[inst.path] = obj
        return behaviours

    def _check_plant_impl(self, inst: Instance) -> None:
        """The caller supplies the plant object; its `impl` may name any plant, or nothing the
        registry knows, but not a behaviour."""
        try:
            cls = self._registry.resolve(inst.impl)
        except RegistryError:
            return
        if not issubclass(cls, Plant):
            raise BindError(
                f"{_where(inst)}{inst.path}: `{inst.impl}` is a behaviour, not a plant "
                f"({cls.__qualname__} does not derive from Plant)"
            )

    def _construct(self, inst: Instance) -> Behaviour:
        try:
            cls = self._registry.resolve(inst.impl)
        except RegistryError as exc:
            raise BindError(f"{inst.path}: {exc}") from exc
        if issubclass(cls, Plant):
            raise BindError(
                f"{_where(inst)}{inst.path}: `{inst.impl}` is a plant, not a behaviour: "
                "declare it with `plant` and bind it as the graph's plant"
            )
        try:
            return cls()
        except Exception as exc:
            raise BehaviourFault(
                inst.path,
                "setup",
                0,
                0.0,
                f"constructing {cls.__qualname__} raised {type(exc).__name__}: {exc}",
            ) from exc

    def _attach(self, obj: Behaviour, inst: Instance) -> None:
        check_expected_ports(inst, self.schedule, type(obj).expected_ports)
        inputs: dict[str, int] = {}
        outputs: dict[str, int] = {}
        for name, pid in inst.ports.items():
            spec = self.schedule.ports[pid]
            (inputs if spec.port_class.is_input else outputs)[name] = pid
        obj.path = inst.path
        obj.index = inst.index
        check_path_params(inst, type(obj).path_params)
        obj.params = SimpleNamespace(**self._params(inst))
        obj.clock = self.clock
        obj.i = self._namespace(inst.path, inputs)
        obj.o = self._namespace(inst.path, outputs)

    def _params(self, inst: Instance) -> dict[str, ParamValue]:
        """The instance's parameters, its path parameters joined to the graph's root."""
        params = copy.deepcopy(inst.params)
        if inst.paths and self._root is None:
            self._root = graph_root(self.schedule.source)
        for name in inst.paths:
            params[name] = rooted_path(self._root or "", str(params[name]))
        return params

    def _namespace(self, path: str, named_ports: dict[str, int]) -> SimpleNamespace:
        plain: dict[str, Port] = {}
        arrays: dict[str, dict[int, Port]] = {}
        for name, pid in named_ports.items():
            match = _ARRAY_PORT.match(name)
            if match:
                arrays.setdefault(match["base"], {})[int(match["index"])] = self.ports[pid]
            else:
                plain[name] = self.ports[pid]
        namespace: dict[str, Port | list[Port]] = dict(plain)
        for base, members in arrays.items():
            if base in plain or sorted(members) != list(range(len(members))):
                raise BindError(
                    f"{path}: port array {base} has indices {sorted(members)}; "
                    f"expected 0..{len(members) - 1} and no plain port {base!r}"
                )
            namespace[base] = [members[k] for k in range(len(members))]
        return SimpleNamespace(**namespace)

    def _bind_arbiters(self) -> dict[str, BoundArbiter]:
        arbiters: dict[str, BoundArbiter] = {}
        for arbiter in self.schedule.arbiters:
            try:
                arbiters[arbiter.path] = bind_arbiter(arbiter, self.ports)
            except (ValueError, IndexError) as exc:
                raise BindError(f"arbiter {arbiter.path}: {exc}") from exc
        return arbiters

    def _setup_behaviours(self) -> None:
        for path, obj in self.behaviours.items():
            try:
                obj.setup()
            except Exception as exc:
                raise BehaviourFault(
                    path,
                    "setup",
                    self.clock.cycle,
                    self.clock.t,
                    f"setup() raised {type(exc).__name__}: {exc}",
                ) from exc

    # ---- compiling the steps ----------------------------------------------------------------

    def _compile_phases(self) -> tuple[int, list[_Phase]]:
        steps = self.schedule.steps
        period = math.lcm(1, *(step.divisor for step in steps))
        if period * len(steps) > _MAX_PHASE_TABLE:
            return 1, [self._phase(None)]
        return period, [self._phase(phase) for phase in range(period)]

    def _phase(self, phase: int | None) -> _Phase:
        """The ops of one phase; phase None = all steps, each guarded by its divisor."""
        delayed: list[tuple[_Message, Port]] = []
        delayed_dsts: set[int] = set()
        ops: list[Op] = []
        pending_checks = dict(self._checks)
        for step in self.schedule.steps:
            runs = phase is None or phase % step.divisor == 0
            if isinstance(step, CopyStep) and step.delayed:
                delayed_dsts.add(id(self.ports[step.dst]))
                delayed.append(self._delayed_pair(step, phase))
                continue
            if step.pass_ == "control" and "sense" in pending_checks:
                ops.append(pending_checks.pop("sense").op)
            if isinstance(step, PlantWrite) and "control" in pending_checks:
                ops.append(pending_checks.pop("control").op)
            if runs and not self._is_free(step):
                ops.append(self._guard(self._step_op(step), step.divisor, phase))
        ops.extend(check.op for check in pending_checks.values())
        clear = self._unique_ports(exclude=delayed_dsts)
        return _Phase(delayed=delayed, clear=clear, ops=ops)

    def _is_free(self, step: object) -> bool:
        """Steps that need no op: aliased copies, and behaviour steps that are base no-ops."""
        if isinstance(step, CopyStep):
            return step.dst in self._aliased_dsts
        if isinstance(step, PlantRead | SenseStep | PlantWrite | ControlStep):
            obj = self.behaviours[self.schedule.instances[step.instance].path]
            sense = isinstance(step, PlantRead | SenseStep)
            method = type(obj).sense if sense else type(obj).control
            return method is (Behaviour.sense if sense else Behaviour.control)
        return False

    def _delayed_pair(self, step: CopyStep, phase: int | None) -> tuple[_Message, Port]:
        """A delayed copy carries the message on its cycles and empties its input otherwise."""
        src, dst = self.ports[step.src], self.ports[step.dst]
        if phase is not None:
            return (src if phase % step.divisor == 0 else _NO_MESSAGE), dst
        if step.divisor == 1:
            return src, dst
        return _OnItsCycles(src, step.divisor, self.clock), dst

    def _guard(self, op: Op, divisor: int, phase: int | None) -> Op:
        if phase is not None or divisor == 1:
            return op
        clock = self.clock

        def guarded() -> None:
            if clock.cycle % divisor == 0:
                op()

        self._op_info[id(guarded)] = self._op_info.get(id(op), StepInfo("?", "?"))
        return guarded

    def _step_op(self, step: object) -> Op:
        if isinstance(step, PlantRead | SenseStep):
            return self._behaviour_op(step.instance, "sense")
        if isinstance(step, PlantWrite | ControlStep):
            return self._behaviour_op(step.instance, "control")
        if isinstance(step, CopyStep):
            return self._copy(step)
        if isinstance(step, ArbitrateStep):
            return self._arbitrate(step)
        raise BindError(f"unknown step {step!r}")

    def _behaviour_op(self, index: int, pass_: str) -> Op:
        inst = self.schedule.instances[index]
        obj = self.behaviours[inst.path]
        method = obj.sense if pass_ == "sense" else obj.control
        return self._cached_op(method, StepInfo(inst.path, pass_))

    def _pass_checks(self) -> dict[str, PassCheck]:
        """One check per pass over the outputs its steps write, in step order."""
        written: dict[str, list[CheckedPort]] = {"sense": [], "control": []}
        seen: set[tuple[int, str]] = set()
        for step in self.schedule.steps:
            if not isinstance(step, PlantRead | SenseStep | ControlStep | PlantWrite):
                continue
            pass_ = "sense" if isinstance(step, PlantRead | SenseStep) else "control"
            if (step.instance, pass_) in seen:
                continue
            seen.add((step.instance, pass_))
            writes = PortClass.SENSOR_OUT if pass_ == "sense" else PortClass.CONTROL_OUT
            inst = self.schedule.instances[step.instance]
            for pid in inst.ports.values():
                spec = self.schedule.ports[pid]
                if spec.port_class is writes:
                    written[pass_].append(self._checked(spec, inst.path, pass_))
        return {
            pass_: PassCheck(ports, self.clock, self._nonfinite)
            for pass_, ports in written.items()
            if ports
        }

    def _checked(self, spec: PortSpec, writer: str, pass_: str) -> CheckedPort:
        finite = self._nonfinite is not NonFinitePolicy.IGNORE
        checker = make_checker(spec.type, finite)
        return CheckedPort(self.ports[spec.id], checker, spec.path, spec.type, writer, pass_)

    def _cached_op(self, op: Op, info: StepInfo, key: object = None) -> Op:
        """One op object per step, shared by all phases (faults are looked up by its id)."""
        cache_key = key if key is not None else (info.path, info.pass_)
        op = self._op_cache.setdefault(cache_key, op)
        self._op_info[id(op)] = info
        return op

    def _copy(self, step: CopyStep) -> Op:
        src, dst = self.ports[step.src], self.ports[step.dst]

        def copy_message() -> None:
            dst.value = src.value

        spec = self.schedule.ports[step.dst]
        return self._cached_op(
            copy_message, StepInfo(spec.path, step.pass_), key=("copy", step.src, step.dst)
        )

    def _arbitrate(self, step: ArbitrateStep) -> Op:
        arbiter = self.schedule.arbiters[step.arbiter]
        bound = self.arbiters[arbiter.path]
        return self._cached_op(
            bound.evaluate, StepInfo(arbiter.path, step.pass_), key=("arbiter", arbiter.path)
        )

    def _unique_ports(self, exclude: set[int]) -> list[Port]:
        seen: set[int] = set(exclude)
        unique: list[Port] = []
        for port in self.ports:
            if id(port) not in seen:
                seen.add(id(port))
                unique.append(port)
        return unique

    # ---- faults -----------------------------------------------------------------------------

    def _fault_from(self, op: Op | None, exc: Exception) -> BehaviourFault:
        """The fault for a step that raised — unless an earlier step wrote a bad message
        (a likely cause), which is then the fault reported."""
        info = self._op_info.get(id(op), StepInfo("<unknown step>", "?"))
        raised = f"raised {type(exc).__name__}: {exc}"
        try:
            self.check_messages()
        except BehaviourFault as earlier:
            return BehaviourFault(
                earlier.path,
                earlier.pass_,
                earlier.cycle,
                earlier.t,
                f"{earlier.reason}; then {info.path} ({info.pass_} pass) {raised}",
                port=earlier.port,
            )
        return BehaviourFault(info.path, info.pass_, self.clock.cycle, self.clock.t, raised)


def _where(inst: Instance) -> str:
    """The instance's "file:line:col: " prefix, or nothing if the schedule has no span."""
    return f"{inst.span}: " if inst.span is not None else ""
