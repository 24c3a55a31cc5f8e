"""The protocol every behaviour implementation follows.

A behaviour is an MCA2 module: it has input and output ports in four classes (sensor in/out,
control in/out), parameters, and two steps. Each cycle the executor calls `sense()` in the
bottom-up sense pass and `control()` in the top-down control pass.

    class GroundContact(Behaviour):
        def control(self) -> None:
            force = self.i.foot_force.value          # None: no message this cycle
            if force is not None and force[2] < self.params.threshold:
                self.o.foot_target.value = self.i.foot_position.value - [0, 0, 0.001]

- `self.i.<port>` / `self.o.<port>` are Port objects bound once by the executor; read and write
  their `.value`. Outputs start each cycle empty (None); a behaviour may stay silent.
- `self.params.<name>` holds the instance's parameters (defaults applied, constants resolved).
- `self.clock` gives simulated time (`t`, seconds), the cycle number and the period `dt`.
  Behaviours never read wall time.
- `self.path` is the instance path (`"leg[3].gc"`), `self.index` its position in its instance
  array (None outside one).
- `setup()` runs once after binding; keep per-cycle work allocation-free where it matters.
- `expected_ports`: the ports the implementation uses, by name, written once as class data
  (`declare_ports("sensor in foot_force: vec3", ...)`). The executor checks at bind time that
  the instance declares exactly these ports (class, base type and shape, port array length)
  and raises a BindError listing every difference. Every shipped implementation declares its
  ports; a class that leaves it None is not checked.
- `path_params`: the parameters the implementation reads as files (`frozenset({"robot"})`).
  The .beh file must declare them `path`, so the compiler resolves and checks the file
  (compiler/paths.py); the behaviour gets the path joined to the graph's root directory. A
  non-empty value the schedule does not list as a path is a BindError.

Implementations are registered by name in a catalog (see behgraph.runtime.registry); a .beh file
names the implementation, never Python code.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Any, ClassVar


class Port:
    """One message slot. `value` is None when the port holds no message this cycle."""

    __slots__ = ("name", "value")

    def __init__(self, name: str) -> None:
        self.name = name
        self.value: Any = None


class Clock:
    """Simulated time, advanced by the runner, read by behaviours."""

    __slots__ = ("cycle", "dt", "t")

    def __init__(self, dt: float) -> None:
        self.dt = dt
        self.cycle = 0
        self.t = 0.0

    def advance(self) -> None:
        self.cycle += 1
        self.t = self.cycle * self.dt


PORT_CLASSES = ("sensor_in", "sensor_out", "control_in", "control_out")
ANY_CLASS = {"in": ("sensor_in", "control_in"), "out": ("sensor_out", "control_out")}
ANY_TYPE = "any"


@dataclass(frozen=True)
class ExpectedPort:
    """One port an implementation needs: `ExpectedPort("sensor_out", "float[3]", count=6)`.

    port_class: "sensor_in", "sensor_out", "control_in" or "control_out"; "in" or "out" for
      either class (a generic behaviour whose .beh type decides the pass, like builtin.relay).
    type: base type and shape as a .beh file writes them, without the unit ("vec3", "float[2]");
      "any" for any type.
    count: the length of a port array (`foot_force[6]`); None for a single port.
    required: False if the instance may leave the port out.
    """

    port_class: str
    type: str
    count: int | None = None
    required: bool = True

    def __post_init__(self) -> None:
        if self.port_class not in PORT_CLASSES and self.port_class not in ANY_CLASS:
            raise ValueError(f"unknown port class {self.port_class!r}")

    def describe(self, name: str) -> str:
        """As a .beh declaration: "sensor out foot_force[6]: vec3"."""
        dims = f"[{self.count}]" if self.count is not None else ""
        return f"{self.port_class.replace('_', ' ')} {name}{dims}: {self.type}"

    def accepts(self, port_class: str, type_text: str, count: int | None) -> bool:
        """True if a port (array) of this class, type and length is what the declaration says."""
        classes = ANY_CLASS.get(self.port_class, (self.port_class,))
        return (
            port_class in classes
            and self.type in (ANY_TYPE, type_text)
            and self.count == count
        )


_DECLARATION = re.compile(
    r"^(?P<cls>sensor|control|any) +(?P<dir>in|out) +(?P<name>[A-Za-z_]\w*)"
    r"(?:\[(?P<count>\d+)\])?(?P<omittable>\?)? *: *(?P<type>[A-Za-z_]\w*(?:\[\d+\])*)$"
)


def declare_ports(*declarations: str) -> dict[str, ExpectedPort]:
    """`expected_ports` written as a .beh file declares the ports, one string a port:

        expected_ports = declare_ports(
            "sensor in foot_force: vec3",
            "sensor in phase[6]: int",        # a port array of 6
            "control in aep?: vec3",          # `?`: the instance may leave the port out
            "control out foot_target: vec3",
            "any in inp: any",                # either class, any type (generic behaviours)
        )

    No units and no `optional` (whether a port must be wired is the .beh file's business).
    """
    ports: dict[str, ExpectedPort] = {}
    for text in declarations:
        match = _DECLARATION.match(text.strip())
        if match is None:
            raise ValueError(
                f"port declaration {text!r}: expected `sensor|control|any in|out "
                "NAME[N]?: TYPE`"
            )
        name = match["name"]
        if name in ports:
            raise ValueError(f"port {name!r} is declared twice")
        direction = match["dir"]
        ports[name] = ExpectedPort(
            direction if match["cls"] == "any" else f"{match['cls']}_{direction}",
            match["type"],
            int(match["count"]) if match["count"] is not None else None,
            required=match["omittable"] is None,
        )
    return ports


class Behaviour:
    """Base class for behaviour implementations. Override `sense`, `control`, `setup`."""

    expected_ports: ClassVar[dict[str, ExpectedPort] | None] = None
    path_params: ClassVar[frozenset[str]] = frozenset()

    path: str
    index: int | None
    params: SimpleNamespace
    clock: Clock
    i: SimpleNamespace
    o: SimpleNamespace

    def setup(self) -> None:
        """Called once, after the executor has bound ports, parameters and the clock."""

    def sense(self) -> None:
        """Read sensor inputs, write sensor outputs (the bottom-up pass)."""

    def control(self) -> None:
        """Read sensor and control inputs, write control outputs (the top-down pass)."""
