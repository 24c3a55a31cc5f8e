"""Checked Graph -> Schedule: the flat, deterministic list of steps (docs/schedule.md).

Order: delayed copies; plant_read; sense steps bottom-up; control steps top-down; plant_write.
Every step is preceded by the arbiter evaluations behind its inputs, then by the copies that
fill its inputs (an arbiter's own input copies likewise come right before its arbitrate step).
Ties are broken by declaration order, never by object identity.
"""

from __future__ import annotations

from typing import Any, TypeVar

from behgraph.compiler import schedule as s
from behgraph.compiler.graph import Copy, Graph
from behgraph.compiler.passes import CONTROL, SENSE
from behgraph.compiler.paths import PathValue
from behgraph.compiler.schedule import ParamValue
from behgraph.compiler.trusted import trusted

_S = TypeVar("_S", bound=s.CopyStep | s.SenseStep | s.ControlStep)


class _Planner:
    def __init__(self, graph: Graph, orders: dict[str, list[int]]) -> None:
        self.graph = graph
        self.orders = orders
        self.steps: list[s.Step] = []
        self.writer: dict[int, Copy] = {c.dst: c for c in graph.copies}
        self.arbiter_level: dict[int, str] = {}
        self.inputs_of = self._inputs_of_instances()

    def _inputs_of_instances(self) -> list[list[int]]:
        inputs: list[list[int]] = [[] for _ in self.graph.instances]
        for port in self.graph.ports:
            if port.owner_kind == "i" and port.is_input:
                inputs[port.owner_index].append(port.id)
        return inputs

    def plan(self) -> list[s.Step]:
        graph = self.graph
        for copy in graph.copies:
            if copy.delayed:
                level = self._owner_level(copy.dst)
                self.steps.append(
                    s.CopyStep(pass_=SENSE, level=level, src=copy.src, dst=copy.dst, delayed=True)
                )
        plant = next((k for k, inst in enumerate(graph.instances) if inst.is_plant), None)
        if plant is not None:
            self.steps.append(s.PlantRead(pass_=SENSE, level="plant", instance=plant))
        for k in self.orders[SENSE]:
            self._feed(
                self.inputs_of[k],
                sensor=True,
                pass_=SENSE,
                level=graph.level_name(graph.instances[k].level),
            )
            self.steps.append(
                _step(
                    s.SenseStep,
                    "sense",
                    SENSE,
                    self._level(k),
                    graph.instances[k].divisor,
                    instance=k,
                )
            )
        self._leftover_arbiters("sensor", SENSE)
        for k in self.orders[CONTROL]:
            self._feed(self.inputs_of[k], sensor=False, pass_=CONTROL, level=self._level(k))
            self.steps.append(
                _step(
                    s.ControlStep,
                    "control",
                    CONTROL,
                    self._level(k),
                    graph.instances[k].divisor,
                    instance=k,
                )
            )
        if plant is not None:
            self._feed(self.inputs_of[plant], sensor=False, pass_=CONTROL, level="plant")
        self._leftover_arbiters("control", CONTROL)
        if plant is not None:
            self.steps.append(s.PlantWrite(pass_=CONTROL, level="plant", instance=plant))
        return self.steps

    def _level(self, instance: int) -> str:
        return self.graph.level_name(self.graph.instances[instance].level)

    def _owner_level(self, port_id: int) -> str:
        port = self.graph.ports[port_id]
        if port.owner_kind == "i":
            return self._level(port.owner_index)
        return self.arbiter_level.get(port.owner_index, self._fallback_level())

    def _fallback_level(self) -> str:
        return self.graph.levels[0] if self.graph.levels else "plant"

    def _feed(self, inputs: list[int], sensor: bool, pass_: s.PassName, level: str) -> None:
        """Emit the copies that fill `inputs`, preceded by the arbiters behind them.

        All arbiters first, then all copies: the copies into one consumer (an instance or an
        arbiter) come right before its step, with nothing in between."""
        copies = [
            copy
            for port_id in inputs
            if self.graph.ports[port_id].is_sensor == sensor
            and (copy := self.writer.get(port_id)) is not None
            and not copy.delayed
        ]
        for copy in copies:
            src = self.graph.ports[copy.src]
            if src.owner_kind == "a":
                self._arbiter(src.owner_index, sensor, pass_, level)
        for copy in copies:
            self.steps.append(
                _step(
                    s.CopyStep, "copy", pass_, level, 1, src=copy.src, dst=copy.dst, delayed=False
                )
            )

    def _arbiter(self, index: int, sensor: bool, pass_: s.PassName, level: str) -> None:
        if index in self.arbiter_level:
            return
        self.arbiter_level[index] = level
        self._feed(self.graph.arbiters[index].inputs, sensor, pass_, level)
        self.steps.append(s.ArbitrateStep(pass_=pass_, level=level, arbiter=index))

    def _leftover_arbiters(self, port_class: str, pass_: s.PassName) -> None:
        """Arbiters no instance reads in this pass (dangling, or read through a delayed edge)."""
        for index, arbiter in enumerate(self.graph.arbiters):
            if arbiter.port_class == port_class and index not in self.arbiter_level:
                level = (
                    self.graph.levels[-1 if pass_ == SENSE else 0] if self.graph.levels else "plant"
                )
                self._arbiter(index, port_class == "sensor", pass_, level)


def _step(
    cls: type[_S], kind: str, pass_: s.PassName, level: str, divisor: int, **fields: Any
) -> _S:
    return trusted(
        cls, {"pass_": pass_, "level": level, "divisor": divisor, "kind": kind, **fields}
    )


def build_schedule(graph: Graph, orders: dict[str, list[int]]) -> s.Schedule:
    """`orders`: the instances of each pass in execution order (passes.check_cycles)."""
    steps = _Planner(graph, orders).plan()
    planner_levels = _arbiter_levels(graph, steps)
    ports = [
        trusted(
            s.Port,
            {
                "id": p.id,
                "owner": p.owner,
                "name": p.name,
                "port_class": p.port_class,
                "type": p.type,
                "required": p.required,
            },
        )
        for p in graph.ports
    ]
    instances = [
        trusted(
            s.Instance,
            {
                "path": i.path,
                "type_name": i.type_name,
                "impl": i.impl,
                "level": graph.level_name(i.level),
                "divisor": i.divisor,
                "index": i.index,
                "params": {name: _plain(value) for name, value in i.params.items()},
                "paths": _path_params(i.params),
                "ports": i.ports,
                "is_plant": i.is_plant,
                "span": i.span,
            },
        )
        for i in graph.instances
    ]
    arbiters = [
        s.Arbiter(
            path=a.path,
            kind=a.kind,
            port_class=a.port_class,
            level=planner_levels.get(k, "plant"),
            inputs=a.inputs,
            output=a.output,
            timeout=a.timeout,
            span=a.span,
        )
        for k, a in enumerate(graph.arbiters)
    ]
    return s.Schedule(
        source=graph.source,
        base_rate_hz=graph.base_rate_hz,
        overrides=graph.overrides,
        levels=["plant", *graph.levels],
        ports=ports,
        instances=instances,
        arbiters=arbiters,
        steps=steps,
    )


def _plain(value: ParamValue) -> ParamValue:
    """A parameter value with the compiler's string kinds (Text, PathValue) as plain strings."""
    if isinstance(value, str):
        return str(value)
    if isinstance(value, list):
        return [_plain(item) for item in value]
    return value


def _path_params(params: dict[str, ParamValue]) -> list[str]:
    """The parameters holding a file (a non-empty `path` value), sorted."""
    return sorted(name for name, value in params.items() if isinstance(value, PathValue) and value)


def _arbiter_levels(graph: Graph, steps: list[s.Step]) -> dict[int, str]:
    return {step.arbiter: step.level for step in steps if isinstance(step, s.ArbitrateStep)}
