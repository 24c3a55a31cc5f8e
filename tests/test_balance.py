"""Balance level: the rigid fit, the per-DOF steps, and the coordination mechanism."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from behgraph.walking import balance, phases
from behgraph.walking.rigid import (
    body_correction,
    feet_after_body_step,
    rotation_matrix,
    rotation_vector,
    svd3,
)
from behgraph.walking.robot_model import kinematics
from walking_fixtures import bind, clear, ports

REFERENCES = kinematics().reference_feet()
small = st.floats(-0.05, 0.05)


@settings(max_examples=40, deadline=None)
@given(st.tuples(small, small, small, small, small, small))
def test_fit_recovers_the_body_displacement_exactly(step: tuple[float, ...]) -> None:
    feet = feet_after_body_step(REFERENCES, -np.array(step))  # body displaced by -step
    correction = body_correction(feet, REFERENCES, np.ones(6))
    np.testing.assert_allclose(feet_after_body_step(feet, correction), REFERENCES, atol=1e-9)


def test_rotation_vector_round_trip() -> None:
    for rotvec in ([0.1, -0.2, 0.3], [0.0, 0.0, 1e-8], [0.0, 0.0, 3.0]):
        np.testing.assert_allclose(
            rotation_vector(rotation_matrix(np.array(rotvec))), rotvec, atol=1e-9
        )


def test_fit_ignores_feet_that_do_not_support() -> None:
    feet = REFERENCES.copy()
    feet[0] += (0.05, 0.0, 0.03)  # a lifted leg, far from its reference
    weights = np.array([0.0, 1, 1, 1, 1, 1])
    np.testing.assert_allclose(body_correction(feet, REFERENCES, weights), 0.0, atol=1e-12)


def test_body_step_keeps_the_feet_mutual_distances() -> None:
    moved = feet_after_body_step(REFERENCES, np.array([0.01, -0.02, 0.003, 0.02, 0.01, -0.05]))
    before = np.linalg.norm(REFERENCES[:, None] - REFERENCES[None], axis=2)
    after = np.linalg.norm(moved[:, None] - moved[None], axis=2)
    np.testing.assert_allclose(after, before, atol=1e-12)


def test_limited_step_is_a_fraction_clamped_in_size_and_change() -> None:
    assert balance.limited_step(0.001, 0.2, 0.01, 0.0, 1.0) == pytest.approx(0.0002)
    assert balance.limited_step(1.0, 0.2, 0.002, 0.0, 1.0) == pytest.approx(0.002)
    assert balance.limited_step(1.0, 0.2, 0.002, 0.0, 0.0005) == pytest.approx(0.0005)
    assert balance.limited_step(-1.0, 0.2, 0.002, 0.0015, 0.0005) == pytest.approx(0.001)


def _balance_legs(coordinated: bool) -> tuple[balance.BalanceLegs, object, object]:
    inputs = ports(foot_position=6, foot_command=6, lag=6, loaded=6, dof=6, phase=6)
    outputs = ports(foot_target=6)
    legs = bind(balance.BalanceLegs(), {"coordinated": coordinated}, inputs, outputs)
    return legs, inputs, outputs


def _lag_watch(coordinated: bool) -> tuple[balance.LagWatch, object, object]:
    inputs = ports(foot_position=6, foot_command=6, lag=6, loaded=6, dof=6, phase=6)
    outputs = ports(wait=None)
    watch = bind(
        balance.LagWatch(), {"coordinated": coordinated, "threshold": 0.005}, inputs, outputs
    )
    return watch, inputs, outputs


def _feed(inputs, measured: np.ndarray, commanded: np.ndarray, dx: float) -> None:
    clear(inputs)
    for leg in range(6):
        inputs.foot_position[leg].value = measured[leg]
        inputs.foot_command[leg].value = commanded[leg]
        inputs.lag[leg].value = float(np.linalg.norm(commanded[leg] - measured[leg]))
        inputs.loaded[leg].value = True
        inputs.phase[leg].value = phases.SUPPORT
    inputs.dof[0].value = dx


def test_coordinated_commands_continue_from_the_last_command() -> None:
    legs, inputs, outputs = _balance_legs(coordinated=True)
    measured = REFERENCES.copy()
    measured[2, 0] -= 0.003  # leg L3 lags 3 mm behind (below the wait threshold)
    _feed(inputs, measured, REFERENCES, dx=0.001)
    legs.control()
    target = outputs.foot_target[2].value
    np.testing.assert_allclose(target, REFERENCES[2] - (0.001, 0, 0), atol=1e-12)


def test_uncoordinated_commands_start_from_the_measured_feet() -> None:
    legs, inputs, outputs = _balance_legs(coordinated=False)
    measured = REFERENCES.copy()
    measured[2, 0] -= 0.003
    _feed(inputs, measured, REFERENCES, dx=0.001)
    legs.control()
    np.testing.assert_allclose(
        outputs.foot_target[2].value, measured[2] - (0.001, 0, 0), atol=1e-12
    )


def test_the_watch_says_wait_while_one_supporting_leg_lags_beyond_the_threshold() -> None:
    watch, inputs, outputs = _lag_watch(coordinated=True)
    measured = REFERENCES.copy()
    measured[4, 1] += 0.008  # R2 lags 8 mm
    _feed(inputs, measured, REFERENCES, dx=0.001)
    watch.control()
    assert outputs.wait.value is True
    # below the threshold: no message (an inhibitor is inhibited by any message)
    clear(outputs)
    _feed(inputs, REFERENCES + 0.003 * np.array([0.0, 1.0, 0.0]), REFERENCES, dx=0.001)
    watch.control()
    assert outputs.wait.value is None
    # without coordination nobody waits
    watch, inputs, outputs = _lag_watch(coordinated=False)
    _feed(inputs, measured, REFERENCES, dx=0.001)
    watch.control()
    assert outputs.wait.value is None


def test_a_lagging_leg_in_the_air_does_not_make_the_others_wait() -> None:
    watch, inputs, outputs = _lag_watch(coordinated=True)
    measured = REFERENCES.copy()
    measured[4, 1] += 0.05
    _feed(inputs, measured, REFERENCES, dx=0.001)
    inputs.phase[4].value = phases.TRANSFER
    watch.control()
    assert outputs.wait.value is None


def test_the_legs_move_whenever_a_body_step_reaches_them() -> None:
    """BalanceLegs decides no waiting of its own: a lagging leg does not stop it (the graph
    inhibits its input instead, graphs/levels/balance.beh)."""
    legs, inputs, outputs = _balance_legs(coordinated=True)
    measured = REFERENCES.copy()
    measured[4, 1] += 0.008
    _feed(inputs, measured, REFERENCES, dx=0.001)
    legs.control()
    assert all(port.value is not None for port in outputs.foot_target)
    clear(outputs)
    _feed(inputs, measured, REFERENCES, dx=0.001)
    inputs.dof[0].value = None  # no body step: no command
    legs.control()
    assert all(port.value is None for port in outputs.foot_target)


def test_fit_and_dofs_bring_a_displaced_body_back_in_small_steps() -> None:
    """Closed loop without physics: the feet follow their commands exactly."""
    fit_in = ports(foot_position=6, foot_command=6, loaded=6, phase=6, offset=None)
    fit_out = ports(correction=None)
    fit = bind(balance.BalanceFit(), {"coordinated": True}, fit_in, fit_out)
    dofs = []
    for k in range(6):
        out = ports(step=None)
        limit = 0.0015 if k < 3 else 0.003
        dofs.append(
            (
                bind(
                    balance.BalanceDof(),
                    {"dof": k, "gain": 0.2, "max_step": limit, "max_change": limit / 5},
                    ports(correction=None),
                    out,
                ),
                out,
            )
        )
    legs, legs_in, legs_out = _balance_legs(coordinated=True)
    feet = feet_after_body_step(REFERENCES, np.array([0.04, -0.03, 0.0, 0.0, 0.0, 0.15]))
    largest_step = 0.0
    for _ in range(600):
        _feed(legs_in, feet, feet, dx=0.0)
        clear(fit_in)
        for leg in range(6):
            fit_in.foot_position[leg].value = feet[leg]
            fit_in.foot_command[leg].value = feet[leg]
            fit_in.loaded[leg].value = True
        fit.control()
        for k, (dof, out) in enumerate(dofs):
            dof.i.correction.value = fit_out.correction.value
            out.step.value = None
            dof.control()
            legs_in.dof[k].value = out.step.value
        clear(legs_out)
        legs.control()
        if legs_out.foot_target[0].value is not None:
            new = np.array([p.value for p in legs_out.foot_target])
            largest_step = max(largest_step, float(np.abs(new - feet).max()))
            feet = new
    np.testing.assert_allclose(feet, REFERENCES, atol=2e-4)
    assert largest_step < 0.0025  # small movements every cycle (1.5 mm + rotation)


def _sum_of_distances(feet: np.ndarray, correction: np.ndarray) -> float:
    return float(np.linalg.norm(feet_after_body_step(feet, correction) - REFERENCES, axis=1).sum())


def test_the_distances_criterion_minimises_the_papers_sum_of_distances() -> None:
    feet = feet_after_body_step(REFERENCES, np.array([0.02, -0.01, 0.0, 0.0, 0.0, 0.05]))
    feet[0] += (0.08, 0.02, 0.0)  # one foot far from the rigid pattern (an AEP, an odd foothold)
    squares = body_correction(feet, REFERENCES, np.ones(6))
    distances = body_correction(feet, REFERENCES, np.ones(6), distances=True)
    assert _sum_of_distances(feet, distances) < _sum_of_distances(feet, squares) - 1e-3
    # an exact rigid displacement is recovered by both
    exact = feet_after_body_step(REFERENCES, np.array([0.01, 0.0, 0.0, 0.0, 0.0, -0.03]))
    np.testing.assert_allclose(
        body_correction(exact, REFERENCES, np.ones(6), distances=True),
        body_correction(exact, REFERENCES, np.ones(6)),
        atol=1e-6,
    )


def test_an_unknown_criterion_is_refused_at_setup() -> None:
    inputs = ports(foot_position=6, foot_command=6, loaded=6)
    with pytest.raises(ValueError, match="criterion"):
        bind(
            balance.BalanceFit(),
            {"coordinated": True, "criterion": "median"},
            inputs,
            ports(correction=None),
        )


def test_svd3_is_numpys_svd_bit_for_bit() -> None:
    """The fit's SVD calls numpy's LAPACK gufunc without np.linalg.svd's wrapper: the same
    factors exactly, on random and on rank-deficient matrices; a matrix LAPACK cannot
    factor raises np.linalg.svd's LinAlgError."""
    rng = np.random.default_rng(3)
    matrices = list(rng.normal(size=(300, 3, 3)))
    matrices += [np.outer(rng.normal(size=3), rng.normal(size=3)), np.zeros((3, 3))]
    for matrix in matrices:
        for ours, numpys in zip(svd3(matrix), np.linalg.svd(matrix), strict=True):
            assert np.array_equal(ours, numpys)
    with pytest.raises(np.linalg.LinAlgError):
        svd3(np.full((3, 3), np.nan))


def test_svd3_without_numpys_private_gufunc_is_np_linalg_svd(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # a numpy that no longer has numpy.linalg._umath_linalg.svd_f: the public call, same result
    from behgraph.walking import rigid

    monkeypatch.setattr(rigid, "_SVD_GUFUNC", None)
    matrix = np.random.default_rng(3).normal(size=(3, 3))
    for ours, numpys in zip(svd3(matrix), np.linalg.svd(matrix), strict=True):
        assert np.array_equal(ours, numpys)
    with pytest.raises(np.linalg.LinAlgError):
        svd3(np.full((3, 3), np.nan))
