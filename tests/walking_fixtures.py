"""Helpers for driving one walking behaviour by hand in unit tests (no executor, no physics)."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np

from behgraph.runtime.behaviour import Behaviour, Clock, Port
from behgraph.walking.robot_model import kinematics
from behgraph.walking.walk import Step

REFERENCES = kinematics().reference_feet()
# Step's parameters as graphs/levels/walk.beh declares their defaults (no robot: LAURON III)
STEP_DEFAULTS: dict[str, Any] = {
    "diagonal": -1,
    "lift": 0.03,
    "lift_speed": 0.2,
    "swing_speed": 0.4,
    "min_step": 0.03,
    "tie_margin": 0.005,
    "reach_tolerance": 0.015,
    "stride": 0.12,
    "timeout": 1.0,
    "min_margin": 0.03,
    "hang_time": 0.5,
    "touchdown_margin": 0.01,
    "touchdown_delay": 0.05,
}


def ports(**spec: int | None) -> SimpleNamespace:
    """Port namespace: name=None gives one Port, name=n a port array of n Ports."""
    return SimpleNamespace(
        **{
            name: Port(name) if n is None else [Port(f"{name}[{k}]") for k in range(n)]
            for name, n in spec.items()
        }
    )


def bind(
    behaviour: Behaviour,
    params: dict[str, Any],
    inputs: SimpleNamespace,
    outputs: SimpleNamespace,
    dt: float = 0.01,
) -> Behaviour:
    behaviour.params = SimpleNamespace(**params)
    behaviour.clock = Clock(dt)
    behaviour.i = inputs
    behaviour.o = outputs
    behaviour.path = type(behaviour).__name__
    behaviour.setup()
    return behaviour


def clear(namespace: SimpleNamespace) -> None:
    for value in vars(namespace).values():
        for port in value if isinstance(value, list) else [value]:
            port.value = None


def bound_step(
    leg: int = 0,
    diagonal: int = -1,
    neighbours: tuple[int, ...] = (1, 3, -1),
    **params: float,
) -> tuple[Step, SimpleNamespace, SimpleNamespace]:
    """One leg's Step with every port of walk.beh's `Step` but `at_obstacle` (no message on
    any yet), `params` over walk.beh's defaults: (step, inputs, outputs)."""
    inputs = ports(
        loaded=None,
        conflict=None,
        foot_position=None,
        foot_command=None,
        neighbour=3,
        diagonal_progress=None,
        lift_margin=None,
        aep=None,
    )
    outputs = ports(support_progress=None, target=None, phase=None)
    values = {
        **STEP_DEFAULTS,
        **params,
        "leg": leg,
        "neighbours": list(neighbours),
        "diagonal": diagonal,
    }
    step = bind(Step(), values, inputs, outputs)
    assert isinstance(step, Step)
    return step, inputs, outputs


def ready_cycle(
    step: Step,
    inputs: SimpleNamespace,
    leg: int = 0,
    conflict: bool = False,
    foot: np.ndarray | None = None,
) -> None:
    """One cycle of a leg ready to lift: loaded, 4 cm behind its reference (or at `foot`) with
    its AEP 6 cm ahead, the neighbours down and behind it (progress 0)."""
    if foot is None:
        foot = REFERENCES[leg] - (0.04, 0.0, 0.0)
    inputs.foot_position.value = foot
    inputs.foot_command.value = foot
    inputs.loaded.value = True
    inputs.conflict.value = conflict
    inputs.aep.value = REFERENCES[leg] + (0.06, 0.0, 0.0)
    for port in inputs.neighbour:
        port.value = 0.0
    step.sense()
    step.control()
