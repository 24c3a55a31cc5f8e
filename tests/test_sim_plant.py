"""The LAURON plant end to end: graphs/plant.beh compiled, bound by the executor, run."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import ClassVar

import numpy as np
import pytest

from behgraph.compiler import compile_text
from behgraph.robot.config import RobotConfig
from behgraph.robot.kinematics import HexapodKinematics
from behgraph.runtime.behaviour import Behaviour, Port
from behgraph.runtime.executor import BindError, Executor
from behgraph.runtime.registry import Registry
from behgraph.runtime.runner import run
from behgraph.sim.plant import LEG_PORT_ARRAYS, SCALAR_PORTS, LauronPlant, PlantCommandError
from behgraph.sim.world import Simulation

GRAPHS = Path(__file__).resolve().parents[1] / "graphs"
REFERENCE = HexapodKinematics(RobotConfig()).reference_joint_angles()

GRAPH = """
import "plant.beh";
rate 100 Hz;
levels legs;

behaviour Hold {
    impl "test.hold";
    param index: int;
    sensor in contact: bool;
    sensor in force: vec3 (N);
    control out target: float[3] (rad);
}

plant = Lauron();
hold[6] = Hold(index = $i) at legs;
plant.ground_contact[*] -> hold[*].contact;
plant.foot_force[*] -> hold[*].force;
hold[*].target -> plant.joint_targets[*];
"""


class Hold(Behaviour):
    """Holds the reference pose; leg 0 lifts after cycle 10; silent on odd cycles."""

    seen: ClassVar[dict[int, list[tuple[bool, np.ndarray]]]] = {}

    def sense(self) -> None:
        Hold.seen.setdefault(self.params.index, []).append(
            (self.i.contact.value, self.i.force.value)
        )

    def control(self) -> None:
        if self.clock.cycle % 2:
            return  # no message: the plant keeps the last target
        q = REFERENCE[self.params.index].copy()
        if self.params.index == 0 and self.clock.cycle >= 10:
            q[1] += 0.4
        self.o.target.value = q


@pytest.fixture(scope="module")
def ran() -> LauronPlant:
    result = compile_text(GRAPH, str(GRAPHS / "plant_test.beh"))
    assert result.ok, [d.message for d in result.errors]
    plant = LauronPlant(Simulation.create(settle_time=0.2))
    executor = Executor(result.schedule, plant, registry=Registry({"test.hold": Hold}))
    Hold.seen = {}
    run(executor, plant, cycles=60)
    return plant


def test_plant_ports_carry_typed_sensor_messages(ran: LauronPlant) -> None:
    contact, force = Hold.seen[3][-1]
    assert isinstance(contact, bool | np.bool_) and contact
    assert isinstance(force, np.ndarray) and force.shape == (3,) and force[2] > 2.0


def test_commands_reach_the_servos_and_silence_keeps_the_target(ran: LauronPlant) -> None:
    truth = ran.sim.ground_truth()
    assert truth.joint_targets[0, 1] == pytest.approx(REFERENCE[0, 1] + 0.4)
    assert truth.joint_angles[0, 1] == pytest.approx(REFERENCE[0, 1] + 0.4, abs=0.01)
    contact, force = Hold.seen[0][-1]
    assert not contact and np.allclose(force, 0.0)
    assert ran.sim.time == pytest.approx(0.6)


def test_a_bad_joint_target_is_a_clear_error() -> None:
    plant = LauronPlant(Simulation.create(settle_time=0.0))
    plant.i = SimpleNamespace(joint_targets=[Port(f"joint_targets[{k}]") for k in range(6)])
    legs = {name: [Port(f"{name}[{k}]") for k in range(6)] for name in LEG_PORT_ARRAYS}
    plant.o = SimpleNamespace(**legs, **{name: Port(name) for name in SCALAR_PORTS})
    plant.setup()
    plant.i.joint_targets[2].value = np.array((0.0, np.nan, 0.0))
    with pytest.raises(PlantCommandError, match=r"joint_targets\[2\] \(L3\)"):
        plant.control()


ODD_PLANT = """
rate 100 Hz; levels top;
plant Rig { impl "sim.lauron"; sensor out foo: float; control in bar: float; }
behaviour K { impl "builtin.constant"; param value: float; control out out: float; }
plant = Rig();
k = K(value = 1) at top;
k.out -> plant.bar;
"""

PLANT_AS_BEHAVIOUR = """
import "plant.beh";
rate 100 Hz; levels top;
behaviour K { impl "sim.lauron"; param value: float[3]; control out out: float[3] (rad); }
plant = Lauron();
k = K(value = [0, 0, 0]) at top;
k.out -> plant.joint_targets[*];
"""

BEHAVIOUR_AS_PLANT = """
rate 100 Hz; levels top;
plant Rig { impl "builtin.relay"; sensor out inp: float; control in out: float; }
behaviour K { impl "builtin.constant"; param value: float; control out out: float; }
plant = Rig();
k = K(value = 1) at top;
k.out -> plant.out;
"""


def bind(text: str) -> Executor:
    result = compile_text(text, str(GRAPHS / "plant_test.beh"))
    assert result.ok, [d.message for d in result.errors]
    return Executor(result.schedule, LauronPlant(Simulation.create(settle_time=0.0)))


def test_a_plant_declaration_that_does_not_match_sim_lauron_is_refused() -> None:
    with pytest.raises(BindError) as error:
        bind(ODD_PLANT)
    message = str(error.value)
    assert "plant_test.beh:5:1: plant (sim.lauron)" in message  # the instance's span
    assert "missing sensor out joint_angles[6]: float[3]" in message
    assert "missing control in joint_targets[6]: float[3]" in message
    assert "not declared by the implementation: foo (sensor out foo: float)" in message
    assert "bar (control in bar: float)" in message


def test_sim_lauron_as_a_behaviour_is_refused() -> None:
    with pytest.raises(BindError, match=r"`sim\.lauron` is a plant, not a behaviour"):
        bind(PLANT_AS_BEHAVIOUR)


def test_a_behaviour_implementation_as_the_plant_is_refused() -> None:
    with pytest.raises(BindError, match=r"`builtin\.relay` is a behaviour, not a plant"):
        bind(BEHAVIOUR_AS_PLANT)
