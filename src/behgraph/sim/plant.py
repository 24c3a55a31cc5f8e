"""The LAURON plant: the DART simulation behind the runtime's Plant interface.

    from behgraph.sim.plant import LauronPlant
    from behgraph.sim.world import Simulation
    from behgraph.sim.terrain import RampTerrain

    plant = LauronPlant(Simulation.create(terrain=RampTerrain(angle_deg=10), seed=1))
    executor = Executor(schedule, registry, plant=plant)   # binds plant.i / plant.o / params
    run(executor, plant, cycles=1000)                      # sense -> passes -> control -> advance
    truth = plant.sim.ground_truth()                       # metrics, never the controller

Ports (graphs/plant.beh, docs/architecture.md): sensor outs `joint_angles[6]`,
`joint_torques[6]`, `foot_force[6]`, `ground_contact[6]`, `inclination`, `ir_forward`,
`ir_down`, `yaw_rate`, `heading`; control in `joint_targets[6]`. `expected_ports` lists
them: the executor refuses (BindError) a plant declaration with a port missing, extra, or of
another class, type or array length. A `joint_targets[k]` without a message keeps leg k's last
target (its velocity feed-forward ends one command interval after the last command).
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from behgraph.robot.config import LEG_COUNT, LEG_NAMES
from behgraph.runtime.behaviour import ExpectedPort, Port
from behgraph.runtime.plant import Plant
from behgraph.sim.world import Simulation

LEG_PORT_ARRAYS = ("joint_angles", "joint_torques", "foot_force", "ground_contact")
SCALAR_PORTS = ("inclination", "ir_forward", "ir_down", "yaw_rate", "heading")


class PlantCommandError(ValueError):
    """A joint target the simulation cannot take (wrong shape, not finite)."""


class LauronPlant(Plant):
    """The simulated LAURON III. Without a Simulation, one on flat ground is created."""

    expected_ports: ClassVar[dict[str, ExpectedPort]] = {
        "joint_angles": ExpectedPort("sensor_out", "float[3]", count=LEG_COUNT),
        "joint_torques": ExpectedPort("sensor_out", "float[3]", count=LEG_COUNT),
        "foot_force": ExpectedPort("sensor_out", "vec3", count=LEG_COUNT),
        "ground_contact": ExpectedPort("sensor_out", "bool", count=LEG_COUNT),
        "inclination": ExpectedPort("sensor_out", "float[2]"),
        "ir_forward": ExpectedPort("sensor_out", "float"),
        "ir_down": ExpectedPort("sensor_out", "float"),
        "yaw_rate": ExpectedPort("sensor_out", "float"),
        "heading": ExpectedPort("sensor_out", "float"),
        "joint_targets": ExpectedPort("control_in", "float[3]", count=LEG_COUNT),
    }

    # the robot file the session built `sim` from, if the graph names one (runs/session.plant_robot)
    path_params: ClassVar[frozenset[str]] = frozenset({"robot"})

    def __init__(self, sim: Simulation | None = None) -> None:
        self.sim = sim if sim is not None else Simulation.create()
        self._leg_outputs: dict[str, list[Port]] = {}
        self._scalar_outputs: dict[str, Port] = {}
        self._targets: list[Port] = []

    def setup(self) -> None:
        self._leg_outputs = {name: getattr(self.o, name) for name in LEG_PORT_ARRAYS}
        self._scalar_outputs = {name: getattr(self.o, name) for name in SCALAR_PORTS}
        self._targets = list(self.i.joint_targets)

    def sense(self) -> None:
        readings = self.sim.read_sensors()
        outputs = self._leg_outputs
        for name in ("joint_angles", "joint_torques", "foot_force"):
            for port, row in zip(outputs[name], getattr(readings, name), strict=True):
                port.value = row
        # plain bools: what a `bool` port holds, and cheaper to check and to test than numpy's
        for port, flag in zip(
            outputs["ground_contact"], readings.ground_contact.tolist(), strict=True
        ):
            port.value = flag
        scalars = self._scalar_outputs
        scalars["inclination"].value = readings.inclination
        scalars["ir_forward"].value = float(readings.ir_forward)
        scalars["ir_down"].value = float(readings.ir_down)
        scalars["yaw_rate"].value = readings.yaw_rate
        scalars["heading"].value = readings.heading

    def control(self) -> None:
        servos, now = self.sim.servos, self.sim.time  # one time for all legs: nothing steps
        for leg, port in enumerate(self._targets):
            target = port.value
            if target is None:
                continue  # the servos keep the last target
            q = np.asarray(target, dtype=float)
            if q.shape != (3,) or not all(map(math.isfinite, q.tolist())):
                raise PlantCommandError(
                    f"joint_targets[{leg}] ({LEG_NAMES[leg]}): expected 3 finite angles (rad), "
                    f"got {target!r}"
                )
            servos.set_leg_target(leg, q, now)

    def advance(self, seconds: float) -> None:
        self.sim.advance(seconds)
