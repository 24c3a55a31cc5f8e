"""Compliance level: ground contact (descend until loaded) and the step-higher reflex."""

from __future__ import annotations

import numpy as np

from behgraph.walking import phases
from behgraph.walking.compliance import GroundContact, StepHigher
from walking_fixtures import bind, ports

GC_PARAMS = {
    "descent_speed": 0.15,
    "support_speed": 0.01,
    "unloaded_ticks": 3,
    "max_depth": 0.12,
    "press_tolerance": 0.01,
}


def _ground_contact():
    inputs = ports(loaded=None, foot_position=None, foot_command=None, phase=None)
    outputs = ports(foot_target=None)
    return bind(GroundContact(), GC_PARAMS, inputs, outputs), inputs, outputs


def _tick(gc, inputs, outputs, command, position, loaded, phase):
    inputs.foot_command.value = command
    inputs.foot_position.value = position
    inputs.loaded.value = loaded
    inputs.phase.value = phase
    outputs.foot_target.value = None
    gc.control()
    return outputs.foot_target.value


def test_descending_foot_goes_down_at_descent_speed_until_loaded_then_snaps() -> None:
    gc, inputs, outputs = _ground_contact()
    command = np.array([0.2, 0.24, -0.14])
    target = _tick(gc, inputs, outputs, command, command, False, phases.DESCEND)
    np.testing.assert_allclose(target, command - (0, 0, 0.0015))
    measured = np.array([0.2, 0.24, -0.170])
    target = _tick(
        gc, inputs, outputs, np.array([0.2, 0.24, -0.176]), measured, True, phases.SUPPORT
    )
    np.testing.assert_allclose(target, measured)  # touch-down: command the real position
    assert _tick(gc, inputs, outputs, measured, measured, True, phases.SUPPORT) is None


def test_a_step_that_ends_on_a_loaded_foot_is_re_seated_where_the_foot_is() -> None:
    # The foot met a block before its AEP: loaded when the step ends. The step's final target
    # (the AEP, inside the block) suppresses ground contact's in that cycle, so the first
    # support cycle must command the real position, or the lag keeps balance waiting.
    gc, inputs, outputs = _ground_contact()
    aep = np.array([0.2, 0.24, -0.14])
    on_block = np.array([0.18, 0.24, -0.09])
    assert _tick(gc, inputs, outputs, aep, on_block, False, phases.TRANSFER) is None
    _tick(gc, inputs, outputs, aep, on_block, True, phases.DESCEND)  # suppressed by the step's
    target = _tick(gc, inputs, outputs, aep, on_block, True, phases.SUPPORT)
    np.testing.assert_allclose(target, on_block)
    assert _tick(gc, inputs, outputs, on_block, on_block, True, phases.SUPPORT) is None


def test_supporting_foot_descends_slowly_and_only_after_several_unloaded_ticks() -> None:
    gc, inputs, outputs = _ground_contact()
    command = np.array([0.0, 0.24, -0.175])
    assert _tick(gc, inputs, outputs, command, command, False, phases.SUPPORT) is None
    assert _tick(gc, inputs, outputs, command, command, False, phases.SUPPORT) is None
    target = _tick(gc, inputs, outputs, command, command, False, phases.SUPPORT)
    np.testing.assert_allclose(target, command - (0, 0, 0.0001))


def test_a_loaded_foot_held_above_its_command_is_commanded_where_it_is() -> None:
    gc, inputs, outputs = _ground_contact()
    on_edge = np.array([0.2, 0.24, -0.117])  # held up by a box edge ...
    pressed = np.array([0.2, 0.24, -0.136])  # ... while commanded 1.9 cm into the box
    target = _tick(gc, inputs, outputs, pressed, on_edge, True, phases.SUPPORT)
    np.testing.assert_allclose(target, on_edge)
    within = np.array([0.2, 0.24, -0.125])  # 8 mm: a loaded leg's ordinary lag, left alone
    assert _tick(gc, inputs, outputs, within, on_edge, True, phases.SUPPORT) is None


def test_descent_stops_at_max_depth() -> None:
    gc, inputs, outputs = _ground_contact()
    command = np.array([0.0, 0.24, -0.10])
    for _ in range(200):
        target = _tick(gc, inputs, outputs, command, command, False, phases.DESCEND)
        command = target
    assert command[2] == -0.10 - 0.12


def test_stepping_leg_is_left_to_the_step() -> None:
    gc, inputs, outputs = _ground_contact()
    command = np.array([0.0, 0.24, -0.14])
    assert _tick(gc, inputs, outputs, command, command, False, phases.TRANSFER) is None


def _step_higher(retreat: float = 0.0):
    inputs = ports(foot_force=None, foot_position=None, step_target=None, phase=None)
    outputs = ports(foot_target=None, conflict=None)
    params = {"force_threshold": 8.0, "raise_by": 0.03, "max_raise": 0.09, "tolerance": 0.01}
    params["retreat"] = retreat
    return bind(StepHigher(), params, inputs, outputs), inputs, outputs


def test_a_foot_raised_against_a_face_first_draws_back_from_it() -> None:
    sh, inputs, outputs = _step_higher(retreat=0.02)
    inputs.step_target.value = np.array([0.1, 0.24, -0.14])
    inputs.phase.value = phases.TRANSFER
    inputs.foot_force.value = np.array([-15.0, 0.0, 1.0])  # a face in front of the foot
    inputs.foot_position.value = np.array([0.05, 0.24, -0.14])
    sh.control()
    np.testing.assert_allclose(outputs.foot_target.value, [0.03, 0.24, -0.11])  # back, up


def _lifting(force: list[float]) -> tuple[np.ndarray | None, bool]:
    """One lift cycle of a foot at (0.05, 0.24, -0.14) under `force`: target, conflict."""
    sh, inputs, outputs = _step_higher(retreat=0.02)
    inputs.step_target.value = np.array([0.05, 0.24, -0.13])
    inputs.phase.value = phases.LIFT
    inputs.foot_force.value = np.array(force)
    inputs.foot_position.value = np.array([0.05, 0.24, -0.14])
    sh.control()
    sh.sense()
    return outputs.foot_target.value, bool(outputs.conflict.value)


def test_a_foot_dragged_up_a_face_while_it_lifts_draws_back_and_lifts_from_there() -> None:
    # The face pushes the foot back (-x) and its friction pulls it down (-z): seed 47 on 8 cm
    # blocks, R1 lifting from a block edge, 85-135 N back and 55-190 N down.
    target, conflict = _lifting([-100.0, 0.0, -150.0])
    assert conflict
    np.testing.assert_allclose(target, [0.03, 0.24, -0.13])
    # A foot lifting off a top, still loaded (internal forces sideways): the step's own lift.
    assert _lifting([-40.0, 10.0, 60.0]) == (None, False)


def test_step_higher_is_silent_without_collision_so_the_step_target_passes() -> None:
    """Which target wins is a suppression in the graph (stacks.beh FourLevels): without a
    collision step higher writes nothing, and the step's own target reaches the leg."""
    sh, inputs, outputs = _step_higher()
    inputs.step_target.value = np.array([0.1, 0.24, -0.14])
    inputs.phase.value = phases.TRANSFER
    inputs.foot_force.value = np.zeros(3)
    inputs.foot_position.value = np.array([0.05, 0.24, -0.14])
    sh.control()
    sh.sense()
    assert outputs.foot_target.value is None
    assert outputs.conflict.value is False


def test_collision_in_transfer_raises_the_foot_then_retries_higher() -> None:
    sh, inputs, outputs = _step_higher()
    target = np.array([0.1, 0.24, -0.14])
    inputs.step_target.value = target
    inputs.phase.value = phases.TRANSFER
    inputs.foot_force.value = np.array([-15.0, 0.0, 1.0])  # something in front of the foot
    inputs.foot_position.value = np.array([0.05, 0.24, -0.14])
    sh.control()
    sh.sense()
    assert outputs.conflict.value is True
    np.testing.assert_allclose(outputs.foot_target.value, [0.05, 0.24, -0.11])  # straight up
    inputs.foot_force.value = np.zeros(3)
    inputs.foot_position.value = np.array([0.05, 0.24, -0.115])  # risen
    sh.control()
    np.testing.assert_allclose(outputs.foot_target.value, [0.1, 0.24, -0.11])  # on, higher
    inputs.phase.value = phases.DESCEND
    inputs.step_target.value = None
    sh.control()
    sh.sense()
    assert outputs.conflict.value is False


def _obstacle_run(force_threshold: float) -> dict[str, float]:
    """9 s of real physics towards a 6 cm block 0.5 m ahead (3 cm steps would run into it).

    The adaptation level's obstacle raise is off in both runs: this test is about the
    compliance level's reflex, and with the body raised by up to 6 cm over the block both runs
    end within 2 cm of each other at 9 s (0.59 vs 0.57 m; without the raise 0.66 vs 0.54 m).
    """
    from pathlib import Path

    from behgraph.compiler.overrides import Overrides
    from behgraph.runs.compile import compile_graph
    from behgraph.runs.session import RunOptions, make_plant
    from behgraph.runtime.executor import Executor
    from behgraph.runtime.runner import run

    graph = Path(__file__).resolve().parent.parent / "graphs" / "lauron.beh"
    plant = make_plant(RunOptions(terrain="obstacle", seconds=9.0))
    threshold = Overrides.of(
        sets={
            "lower.swing.higher[*].force_threshold": force_threshold,
            "lower.adaptation.posture.max_raise": 0.0,
        }
    )
    executor = Executor(compile_graph(graph, threshold), plant)
    conflicts = [executor.port(f"lower.swing.higher[{leg}].conflict") for leg in range(6)]
    seen = {"conflict": 0.0, "foot_on_top": 0.0, "trunk_contact": 0.0, "x": 0.0}

    def watch(_executor: Executor) -> None:
        seen["conflict"] += sum(bool(port.value) for port in conflicts)
        truth = plant.sim.ground_truth()
        on_top = (truth.foot_positions[:, 2] > 0.06 + 0.02) & (truth.foot_forces[:, 2] > 2.0)
        seen["foot_on_top"] += float(on_top.sum())
        seen["trunk_contact"] += float(truth.trunk_contact)
        seen["x"] = float(truth.trunk_position[0])

    run(executor, plant, 900, on_cycle=watch)
    return seen


def test_on_an_obstacle_stepping_higher_gets_the_robot_further() -> None:
    with_reflex = _obstacle_run(force_threshold=8.0)
    without = _obstacle_run(force_threshold=1e9)  # collisions never detected
    assert with_reflex["conflict"] > 0 and without["conflict"] == 0
    assert with_reflex["foot_on_top"] > 0 and with_reflex["trunk_contact"] == 0
    assert with_reflex["x"] > without["x"] + 0.05
