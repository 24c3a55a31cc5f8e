"""What the executor verifies before binding: the schedule's indices and the declared ports.

A schedule read from JSON may have been edited by hand, or written by another tool: every
index it holds (port ids, step instances and arbiters, copy ends, arbiter inputs and outputs)
is checked here, so that a bad one is a `BindError` naming the entry, never an IndexError in
the middle of binding. `check_expected_ports` compares an instance's ports with the ports its
implementation declares (`Behaviour.expected_ports`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from behgraph.compiler.schedule import (
    ArbitrateStep,
    ControlStep,
    CopyStep,
    Instance,
    PlantRead,
    PlantWrite,
    PortType,
    Schedule,
    SenseStep,
)
from behgraph.runtime.behaviour import ExpectedPort

_ARRAY_PORT = re.compile(r"^(?P<base>[A-Za-z_]\w*)\[(?P<index>\d+)\]$")


class BindError(ValueError):
    """The schedule cannot be bound: unknown implementation, missing plant, malformed ports."""


def check_schedule(schedule: Schedule) -> None:
    """Every index and divisor in the schedule is in range (BindError naming the first bad one)."""
    _check_port_ids(schedule)
    _check_instances(schedule)
    _check_arbiters(schedule)
    for position, step in enumerate(schedule.steps):
        _check_step(schedule, position, step)


def _in_range(index: int, count: int) -> bool:
    return 0 <= index < count


def _check_port_ids(schedule: Schedule) -> None:
    for position, spec in enumerate(schedule.ports):
        if spec.id != position:
            raise BindError(
                f"port {spec.path} has id {spec.id} at position {position}; "
                "schedule port ids must be 0..n-1 in order"
            )


def _check_instances(schedule: Schedule) -> None:
    n_ports = len(schedule.ports)
    paths: set[str] = set()
    for inst in schedule.instances:
        if inst.path in paths:
            raise BindError(f"instance path {inst.path} appears twice in the schedule")
        paths.add(inst.path)
        if inst.divisor < 1:
            raise BindError(f"instance {inst.path}: divisor {inst.divisor} (must be >= 1)")
        for name, pid in inst.ports.items():
            if not _in_range(pid, n_ports):
                raise BindError(
                    f"instance {inst.path}: port {name} has id {pid}; the schedule has "
                    f"ports 0..{n_ports - 1}"
                )
            spec = schedule.ports[pid]
            if (spec.owner, spec.name) != (inst.path, name):
                raise BindError(
                    f"instance {inst.path}: port {name} has id {pid}, which is {spec.path}"
                )


def _check_arbiters(schedule: Schedule) -> None:
    n_ports = len(schedule.ports)
    for arbiter in schedule.arbiters:
        if not arbiter.inputs:
            raise BindError(f"arbiter {arbiter.path} has no inputs")
        for pid in [*arbiter.inputs, arbiter.output]:
            if not _in_range(pid, n_ports):
                raise BindError(
                    f"arbiter {arbiter.path}: port id {pid} is out of range (the schedule "
                    f"has ports 0..{n_ports - 1})"
                )
            if schedule.ports[pid].owner != arbiter.path:
                raise BindError(
                    f"arbiter {arbiter.path}: port id {pid} is {schedule.ports[pid].path}, "
                    "not one of the arbiter's ports"
                )


def _check_step(schedule: Schedule, position: int, step: object) -> None:
    where = f"steps[{position}] ({getattr(step, 'kind', '?')})"
    divisor = getattr(step, "divisor", 1)
    if divisor < 1:
        raise BindError(f"{where}: divisor {divisor} (must be >= 1)")
    if isinstance(step, PlantRead | PlantWrite | SenseStep | ControlStep):
        _check_behaviour_step(schedule, where, step)
    elif isinstance(step, CopyStep):
        for end, pid in (("src", step.src), ("dst", step.dst)):
            if not _in_range(pid, len(schedule.ports)):
                raise BindError(
                    f"{where}: {end} port {pid} is out of range (the schedule has ports "
                    f"0..{len(schedule.ports) - 1})"
                )
    elif isinstance(step, ArbitrateStep):
        if not _in_range(step.arbiter, len(schedule.arbiters)):
            raise BindError(
                f"{where}: arbiter {step.arbiter} is out of range (the schedule has "
                f"{len(schedule.arbiters)} arbiter(s))"
            )
    else:
        raise BindError(f"{where}: unknown step {step!r}")


def _check_behaviour_step(
    schedule: Schedule, where: str, step: PlantRead | PlantWrite | SenseStep | ControlStep
) -> None:
    if not _in_range(step.instance, len(schedule.instances)):
        raise BindError(
            f"{where}: instance {step.instance} is out of range (the schedule has "
            f"{len(schedule.instances)} instance(s))"
        )
    inst = schedule.instances[step.instance]
    plant_step = isinstance(step, PlantRead | PlantWrite)
    if plant_step and not inst.is_plant:
        raise BindError(f"{where}: instance {step.instance} ({inst.path}) is not the plant")
    if not plant_step and inst.is_plant:
        raise BindError(
            f"{where}: instance {step.instance} is the plant {inst.path}; "
            "the plant runs only in plant_read and plant_write steps"
        )


# ---- declared ports -------------------------------------------------------------------------


def check_expected_ports(
    inst: Instance, schedule: Schedule, expected: Mapping[str, ExpectedPort] | None
) -> None:
    """The instance's ports match its implementation's declaration (None: not checked)."""
    if expected is None:
        return
    actual = _port_groups(inst, schedule)
    problems = [
        problem
        for name, want in expected.items()
        if (problem := _port_problem(name, want, actual.get(name))) is not None
    ]
    unknown = [f"{name} ({actual[name].describe(name)})" for name in actual if name not in expected]
    if unknown:
        problems.append("not declared by the implementation: " + ", ".join(unknown))
    if problems:
        where = f"{inst.span}: " if inst.span is not None else ""
        raise BindError(
            f"{where}{inst.path} ({inst.impl}): its ports do not match the implementation: "
            + "; ".join(problems)
        )


def _port_problem(name: str, want: ExpectedPort, got: ExpectedPort | None) -> str | None:
    if got is None:
        return f"missing {want.describe(name)}" if want.required else None
    if not want.accepts(got.port_class, got.type, got.count):
        return f"{name} is {got.describe(name)}, the implementation expects {want.describe(name)}"
    return None


def _port_groups(inst: Instance, schedule: Schedule) -> dict[str, ExpectedPort]:
    """Port (or port array) name -> what the instance declares, as an ExpectedPort."""
    counts: dict[str, int] = {}
    kinds: dict[str, tuple[str, PortType]] = {}
    plain: set[str] = set()
    for name, pid in inst.ports.items():
        spec = schedule.ports[pid]
        match = _ARRAY_PORT.match(name)
        base = match["base"] if match else name
        if match:
            counts[base] = counts.get(base, 0) + 1
        else:
            plain.add(base)
        kinds.setdefault(base, (spec.port_class.value, spec.type))
    return {
        base: ExpectedPort(port_class, _type_text(ptype), None if base in plain else counts[base])
        for base, (port_class, ptype) in kinds.items()
    }


def _type_text(port_type: PortType) -> str:
    return port_type.base + "".join(f"[{n}]" for n in port_type.shape)


def check_path_params(inst: Instance, path_params: frozenset[str]) -> None:
    """Every parameter the implementation reads as a file and the instance gives a file came
    through the compiler's file-access policy: the graph declares it `path` (compiler/paths.py).
    An empty value names no file and is not checked."""
    unchecked = sorted(
        name for name in path_params if inst.params.get(name) and name not in inst.paths
    )
    if unchecked:
        where = f"{inst.span}: " if inst.span is not None else ""
        names = ", ".join(f"`{name}`" for name in unchecked)
        raise BindError(
            f"{where}{inst.path} ({inst.impl}): parameter {names} names a file, but the graph "
            "does not declare it `path` (so the compiler did not check it); declare it "
            "`param NAME: path` and compile again"
        )
