"""Hand-built schedules, trivial behaviours and a scripted plant for the runtime's tests.

The behaviours here are registered only in explicit `Registry(TEST_IMPLEMENTATIONS,
use_catalogs=False)` objects handed to the executor: nothing leaks into the product catalogs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from behgraph.compiler.schedule import (
    Arbiter,
    ArbitrateStep,
    ControlStep,
    CopyStep,
    Instance,
    PlantRead,
    PlantWrite,
    Port,
    PortClass,
    PortType,
    Schedule,
    SenseStep,
    Timeout,
)
from behgraph.runtime.behaviour import Behaviour
from behgraph.runtime.plant import Plant
from behgraph.runtime.registry import Registry

FLOAT = PortType(base="float")
BOOL = PortType(base="bool")
VEC3 = PortType(base="vec3")
SI, SO, CI, CO = (
    PortClass.SENSOR_IN,
    PortClass.SENSOR_OUT,
    PortClass.CONTROL_IN,
    PortClass.CONTROL_OUT,
)


class ScheduleBuilder:
    """Builds a Schedule step by step, in the order the test wants them to run."""

    def __init__(self, base_rate_hz: float = 100.0, levels: list[str] | None = None) -> None:
        self.base_rate_hz = base_rate_hz
        self.levels = levels or ["plant", "low", "high"]
        self.ports: list[Port] = []
        self.instances: list[Instance] = []
        self.arbiters: list[Arbiter] = []
        self.steps: list[Any] = []
        self._instance_index: dict[str, int] = {}
        self._port_index: dict[str, int] = {}

    def _port(self, owner: str, name: str, cls: PortClass, ptype: PortType) -> int:
        pid = len(self.ports)
        self.ports.append(Port(id=pid, owner=owner, name=name, port_class=cls, type=ptype))
        self._port_index[f"{owner}.{name}"] = pid
        return pid

    def instance(
        self,
        path: str,
        impl: str,
        ports: dict[str, tuple[PortClass, PortType]],
        *,
        level: str = "low",
        divisor: int = 1,
        params: dict[str, Any] | None = None,
        is_plant: bool = False,
        index: int | None = None,
    ) -> ScheduleBuilder:
        port_ids = {
            name: self._port(path, name, cls, ptype) for name, (cls, ptype) in ports.items()
        }
        self._instance_index[path] = len(self.instances)
        self.instances.append(
            Instance(
                path=path,
                type_name=impl,
                impl=impl,
                level=level,
                divisor=divisor,
                index=index,
                params=params or {},
                ports=port_ids,
                is_plant=is_plant,
            )
        )
        return self

    def arbiter(
        self,
        path: str,
        kind: str,
        port_class: str,
        n_inputs: int,
        *,
        ptype: PortType = FLOAT,
        timeout: tuple[float, str] | None = None,
        level: str = "low",
    ) -> ScheduleBuilder:
        cin, cout = (SI, SO) if port_class == "sensor" else (CI, CO)
        inputs = [self._port(path, f"in[{k}]", cin, ptype) for k in range(n_inputs)]
        output = self._port(path, "out", cout, ptype)
        compiled = None  # the timeout as the compiler gives it: its cycles at this rate
        if timeout is not None:
            value, unit = timeout
            compiled = Timeout.at_rate(value, unit, self.base_rate_hz)  # type: ignore[arg-type]
        self.arbiters.append(
            Arbiter(
                path=path,
                kind=kind,
                port_class=port_class,
                level=level,
                inputs=inputs,
                output=output,
                timeout=compiled,
            )
        )
        return self

    def scripted_plant(self, path: str = "plant") -> ScheduleBuilder:
        """The instance a ScriptedPlant binds to: sensor out `position`, control in `command`."""
        return self.instance(path, "test.plant", plant_ports(), level="plant", is_plant=True)

    def script(
        self, path: str, script: str, *, pass_: str = "control", level: str = "high"
    ) -> ScheduleBuilder:
        """A test.script instance writing SCRIPTS[script] to its float output `out`."""
        out_class = CO if pass_ == "control" else SO
        return self.instance(
            path,
            "test.script",
            {"out": (out_class, FLOAT)},
            params={"script": script, "pass_": pass_},
            level=level,
        )

    def pid(self, port_path: str) -> int:
        return self._port_index[port_path]

    def _pass_of(self, port_path: str) -> str:
        return "sense" if self.ports[self.pid(port_path)].port_class.is_sensor else "control"

    def plant_read(self, path: str = "plant") -> ScheduleBuilder:
        self.steps.append(
            PlantRead(pass_="sense", level="plant", instance=self._instance_index[path])
        )
        return self

    def plant_write(self, path: str = "plant") -> ScheduleBuilder:
        self.steps.append(
            PlantWrite(pass_="control", level="plant", instance=self._instance_index[path])
        )
        return self

    def _behaviour_step(self, step: type[SenseStep | ControlStep], path: str) -> ScheduleBuilder:
        index = self._instance_index[path]
        inst = self.instances[index]
        pass_ = "sense" if step is SenseStep else "control"
        self.steps.append(step(pass_=pass_, level=inst.level, divisor=inst.divisor, instance=index))
        return self

    def sense(self, path: str) -> ScheduleBuilder:
        return self._behaviour_step(SenseStep, path)

    def control(self, path: str) -> ScheduleBuilder:
        return self._behaviour_step(ControlStep, path)

    def copy(
        self, src: str, dst: str, *, delayed: bool = False, divisor: int = 1
    ) -> ScheduleBuilder:
        self.steps.append(
            CopyStep(
                pass_=self._pass_of(dst),
                level="low",
                divisor=divisor,
                src=self.pid(src),
                dst=self.pid(dst),
                delayed=delayed,
            )
        )
        return self

    def arbitrate(self, path: str) -> ScheduleBuilder:
        index = next(k for k, a in enumerate(self.arbiters) if a.path == path)
        arbiter = self.arbiters[index]
        pass_ = "sense" if arbiter.port_class == "sensor" else "control"
        self.steps.append(ArbitrateStep(pass_=pass_, level=arbiter.level, arbiter=index))
        return self

    def build(self) -> Schedule:
        return Schedule(
            source="<test>",
            base_rate_hz=self.base_rate_hz,
            levels=self.levels,
            ports=self.ports,
            instances=self.instances,
            arbiters=self.arbiters,
            steps=self.steps,
        )


# ---- trivial behaviours -------------------------------------------------------------------


class _EmitsInItsPass(Behaviour):
    """Calls `_emit()` in the pass given by params.pass_ ("sense" or "control")."""

    def _emit(self) -> None:
        raise NotImplementedError

    def sense(self) -> None:
        if self.params.pass_ == "sense":
            self._emit()

    def control(self) -> None:
        if self.params.pass_ == "control":
            self._emit()


class Script(_EmitsInItsPass):
    """Writes `SCRIPTS[params.script](cycle)` to its output `out` (None = stay silent)."""

    def _emit(self) -> None:
        self.o.out.value = SCRIPTS[self.params.script](self.clock.cycle)


class Sequence(_EmitsInItsPass):
    """Plays params.values, one per cycle (a negative entry = stay silent)."""

    def _emit(self) -> None:
        values = self.params.values
        value = values[self.clock.cycle] if self.clock.cycle < len(values) else -1.0
        self.o.out.value = None if value < 0 else float(value)


class Probe(Behaviour):
    """Remembers the message on its input `inp` each time it runs (both passes)."""

    def setup(self) -> None:
        self.seen: list[object] = []

    def sense(self) -> None:
        if self.params.pass_ == "sense":
            self.seen.append(self.i.inp.value)

    def control(self) -> None:
        if self.params.pass_ == "control":
            self.seen.append(self.i.inp.value)


class AddOne(Behaviour):
    """out = inp + 1 in the control pass (silent if inp is silent)."""

    def control(self) -> None:
        value = self.i.inp.value
        if value is not None:
            self.o.out.value = value + 1.0


class SenseAddOne(Behaviour):
    """out = inp + 1 in the sense pass."""

    def sense(self) -> None:
        value = self.i.inp.value
        if value is not None:
            self.o.out.value = value + 1.0


class ReusedVector(Behaviour):
    """Writes [c, c + 0.5, -c] to `out` on even cycles, reusing one array (mutated in place)."""

    def setup(self) -> None:
        self.buffer = np.zeros(3)

    def control(self) -> None:
        c = self.clock.cycle
        if c % 2 == 0:
            self.buffer[:] = (c, c + 0.5, -c)
            self.o.out.value = self.buffer


CALL_LOG: list[tuple[str, str]] = []


class Logger(Behaviour):
    """Appends (path, pass) to CALL_LOG every time it runs."""

    def sense(self) -> None:
        CALL_LOG.append((self.path, "sense"))

    def control(self) -> None:
        CALL_LOG.append((self.path, "control"))


class LoggingPlant(Plant):
    """A plant that appends ("plant", "plant_read" / "plant_write") to CALL_LOG."""

    def sense(self) -> None:
        CALL_LOG.append((self.path, "plant_read"))

    def control(self) -> None:
        CALL_LOG.append((self.path, "plant_write"))


class Faulty(Behaviour):
    """Misbehaves at cycle params.at in the way params.how says; fine before."""

    def control(self) -> None:
        if self.clock.cycle < self.params.at:
            self.o.out.value = float(self.clock.cycle)
            return
        how = self.params.how
        if how == "raise":
            raise ZeroDivisionError("the leg is confused")
        self.o.out.value = {
            "vec_nan": np.array([0.0, np.nan, 1.0]),
            "vec2_inf": np.array([[0.0, 1.0, 2.0], [3.0, np.inf, 5.0]]),
            "vec_float32": np.ones(3, dtype=np.float32),
            "vec_float16": np.ones(3, dtype=np.float16),
            "vec_float64": np.ones(3, dtype=np.float64),
            "int2_int32": np.ones(2, dtype=np.int32),
            "int2_int64": np.ones(2, dtype=np.int64),
            "float_numpy": np.float64(1.5),
            "float_int": 2,
            "vec_int": np.ones(3, dtype=np.int64),
            "string": "fast",
            "nan": float("nan"),
            "inf": float("inf"),
            "array": np.zeros(2),
            "bool": True,
        }[how]


class ScriptedPlant(Plant):
    """A plant whose sensor output `position` follows a script and that logs its commands."""

    def __init__(self, script: Callable[[int], float | None] | None = None) -> None:
        self.script = script or (lambda cycle: 0.1 * cycle)
        self.commands: list[object] = []
        self.advanced = 0.0

    def sense(self) -> None:
        self.o.position.value = self.script(self.clock.cycle)

    def control(self) -> None:
        self.commands.append(self.i.command.value)

    def advance(self, seconds: float) -> None:
        self.advanced += seconds


SCRIPTS: dict[str, Callable[[int], object]] = {
    "cycle": lambda c: float(c),
    "even": lambda c: float(c) if c % 2 == 0 else None,
    "never": lambda c: None,
    "at3": lambda c: 100.0 + c if c == 3 else None,
    "at3or4": lambda c: 100.0 + c if c in (3, 4) else None,
    "at2and8": lambda c: 100.0 + c if c in (2, 8) else None,
    "always": lambda c: 1000.0 + c,
    "false_at3": lambda c: False if c == 3 else None,
    "true": lambda c: True,
}

TEST_IMPLEMENTATIONS: dict[str, type[Behaviour]] = {
    "test.script": Script,
    "test.sequence": Sequence,
    "test.probe": Probe,
    "test.add_one": AddOne,
    "test.sense_add_one": SenseAddOne,
    "test.logger": Logger,
    "test.faulty": Faulty,
    "test.reused_vector": ReusedVector,
}


def make_registry() -> Registry:
    return Registry(TEST_IMPLEMENTATIONS, use_catalogs=False)


def plant_ports() -> dict[str, tuple[PortClass, PortType]]:
    return {"position": (SO, FLOAT), "command": (CI, FLOAT)}
