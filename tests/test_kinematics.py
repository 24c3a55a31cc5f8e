"""Leg kinematics in the trunk frame: conventions, IK/FK round trips, reachability."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from behgraph.robot.config import RobotConfig
from behgraph.robot.kinematics import HexapodKinematics, UnreachableError
from behgraph.robot.lauron import lauron_chain, translation
from behgraph.robot.leg_chain import PlanarLeg, leg_solver

KIN = HexapodKinematics(RobotConfig())
ALPHA, BETA, GAMMA = (tuple(limits) for limits in KIN.limits[0])


def angles(low: float, high: float) -> st.SearchStrategy[float]:
    return st.floats(low, high, allow_nan=False)


def test_zero_pose_points_the_leg_straight_out() -> None:
    cfg = RobotConfig().leg
    reach = cfg.coxa_length + cfg.femur_length
    left = KIN.foot_position(0, np.zeros(3))
    right = KIN.foot_position(3, np.zeros(3))
    assert left == pytest.approx((0.20, 0.10 + reach, -cfg.tibia_length))
    assert right == pytest.approx((0.20, -0.10 - reach, -cfg.tibia_length))


def test_sign_conventions() -> None:
    zero = KIN.foot_position(1, np.zeros(3))
    alpha = KIN.foot_position(1, np.array((0.2, 0.0, 0.0)))
    assert alpha[0] < zero[0]  # left leg, positive alpha (counter-clockwise): backwards
    assert KIN.foot_position(4, np.array((0.2, 0.0, 0.0)))[0] > zero[0]  # right leg: forwards
    assert KIN.foot_position(1, np.array((0.0, 0.2, 0.0)))[2] > zero[2]  # beta lifts
    assert KIN.foot_position(1, np.array((0.0, 0.0, 0.2)))[1] > zero[1]  # gamma extends outwards


def test_reference_stance_matches_its_definition() -> None:
    feet = KIN.reference_feet()
    assert feet[:, 2] == pytest.approx(-(0.20 - 0.025))
    assert feet[:3, 1] == pytest.approx(0.243)
    assert feet[3:, 1] == pytest.approx(-0.243)
    q = KIN.reference_joint_angles()
    assert KIN.foot_positions(q) == pytest.approx(feet, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    leg=st.integers(0, 5),
    alpha=angles(*ALPHA),
    beta=angles(*BETA),
    gamma=angles(GAMMA[0], min(GAMMA[1], 0.0)),
)
def test_ik_inverts_fk_for_knee_up_poses(leg: int, alpha: float, beta: float, gamma: float) -> None:
    q = np.array((alpha, beta, gamma))
    foot = KIN.foot_position(leg, q)
    heading = KIN.base_heading[leg] + alpha
    outward = (foot - KIN.mounts[leg])[:2] @ (np.cos(heading), np.sin(heading))
    assume(outward > 0.02)  # IK places feet outward of the alpha axis; on it alpha is undefined
    solved, reason = KIN.solve(leg, foot)
    assert reason is None
    assert KIN.foot_position(leg, solved) == pytest.approx(foot, abs=1e-9)
    if gamma < -0.05:  # away from the stretched leg, the knee-up solution is unique
        assert solved == pytest.approx(q, abs=1e-6)


def test_vectorised_forward_kinematics_equals_per_leg() -> None:
    rng = np.random.default_rng(1)
    q = rng.uniform(KIN.limits[..., 0], KIN.limits[..., 1], size=(6, 3))
    single = np.array([KIN.foot_position(leg, q[leg]) for leg in range(6)])
    assert KIN.foot_positions(q) == pytest.approx(single, abs=1e-12)
    _, reachable = KIN.joint_angles_all(single)
    assert reachable.shape == (6,)


def test_joint_points_end_at_the_foot() -> None:
    q = np.array((0.1, 0.3, -0.4))
    points = KIN.joint_points(5, q)
    assert points[-1] == pytest.approx(KIN.foot_position(5, q))
    cfg = RobotConfig().leg
    lengths = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert lengths == pytest.approx((cfg.coxa_length, cfg.femur_length, cfg.tibia_length))


def test_vectorised_joint_points_equal_per_leg() -> None:
    q = np.random.default_rng(2).uniform(KIN.limits[..., 0], KIN.limits[..., 1], size=(6, 3))
    single = np.array([KIN.joint_points(leg, q[leg]) for leg in range(6)])
    assert KIN.joint_points_all(q) == pytest.approx(single, abs=1e-12)


def test_jacobian_matches_finite_differences() -> None:
    q = np.array((0.2, -0.1, -0.3))
    eps = 1e-7
    numeric = np.column_stack(
        [
            (KIN.foot_position(2, q + eps * e) - KIN.foot_position(2, q - eps * e)) / (2 * eps)
            for e in np.eye(3)
        ]
    )
    assert KIN.jacobian(2, q) == pytest.approx(numeric, abs=1e-6)


def test_too_far_is_unreachable_with_a_clear_message() -> None:
    with pytest.raises(UnreachableError, match=r"leg L1 \(0\).*more than the leg's reach"):
        KIN.joint_angles(0, np.array((0.2, 0.8, -0.1)))


def test_joint_limit_violation_is_unreachable_and_clamped() -> None:
    # Reachable in the plane but behind the mount: alpha would be far beyond 40 degrees.
    target = np.array((0.20 - 0.20, 0.15, -0.15))
    q, reason = KIN.solve(0, target)
    assert reason is not None and "alpha" in reason
    assert KIN.limits[0, 0, 0] <= q[0] <= KIN.limits[0, 0, 1]
    with pytest.raises(UnreachableError):
        KIN.joint_angles(0, target)


def test_unreachable_legs_are_flagged_in_the_vectorised_call() -> None:
    feet = KIN.reference_feet()
    feet[4] = (0.0, -1.0, -0.1)
    _, reachable = KIN.joint_angles_all(feet)
    assert reachable.tolist() == [True, True, True, True, False, True]
    assert math.isfinite(KIN.joint_angles_all(feet)[0].sum())


def test_vectorised_foot_velocities_are_jacobian_times_joint_speeds() -> None:
    rng = np.random.default_rng(3)
    q = rng.uniform(KIN.limits[..., 0], KIN.limits[..., 1], size=(6, 3))
    dq = rng.normal(size=(6, 3))
    expected = np.array([KIN.jacobian(leg, q[leg]) @ dq[leg] for leg in range(6)])
    assert KIN.foot_velocities(q, dq) == pytest.approx(expected, abs=1e-12)


def test_batched_forward_kinematics_and_float_joint_frames_agree_with_single_poses() -> None:
    """The vectorised FK (ground-truth feet) and the plain-float joint frames (contact
    torques) are speed paths: they must give what the one-pose numpy calls give."""
    rng = np.random.default_rng(5)
    q = rng.uniform(-0.6, 0.6, size=(50, 6, 3))
    many = KIN.foot_positions_many(q)
    assert many.shape == (50, 6, 3)
    assert np.array_equal(many, np.array([KIN.foot_positions(pose) for pose in q]))
    for leg in range(6):
        origins, axes = KIN.joint_frames(leg, q[0, leg])
        array_origins, array_axes = KIN.joint_axes(leg, q[0, leg])
        assert np.array_equal(np.array(origins), array_origins)
        assert np.array_equal(np.array(axes), array_axes)


def test_written_out_fk_and_joint_frames_equal_the_composed_plain_float_path() -> None:
    """`foot_position` and `joint_frames` write out `planar` and `_point` (the path of
    `joint_points`) for speed: bit for bit the same points, on random poses of every leg."""
    rng = np.random.default_rng(11)
    for q in rng.uniform(-1.5, 1.5, size=(400, 6, 3)):
        for leg, solver in enumerate(KIN.legs):
            points = solver.joint_points(q[leg])
            assert np.array_equal(KIN.foot_position(leg, q[leg]), points[3])
            origins, _ = KIN.joint_frames(leg, q[leg])
            assert np.array_equal(np.array(origins), points[:3])


def test_ik_of_a_list_equals_ik_of_an_array() -> None:
    """The IK converts only what is not already a float64 array: lists and int arrays give the
    same angles."""
    target = KIN.reference_feet()[2]
    q, reason = KIN.solve(2, target)
    q_list, reason_list = KIN.solve(2, target.tolist())
    assert reason is None and reason_list is None
    assert np.array_equal(q, q_list)
    q_int, _ = KIN.solve(2, np.array((0, 1, 0)))
    q_float, _ = KIN.solve(2, np.array((0.0, 1.0, 0.0)))
    assert np.array_equal(q_int, q_float)


def test_a_target_inside_the_folded_leg_is_unreachable_with_its_reason() -> None:
    leg = KIN.legs[0]
    near_the_beta_axis = leg.o0 + leg.e_u * (leg.u1 + 0.001) + leg.e_z * leg.z1
    q, reason = KIN.solve(0, near_the_beta_axis)
    assert reason == "0.0010 m from the beta axis, closer than the folded leg"
    assert np.all((KIN.limits[0, :, 0] <= q) & (q <= KIN.limits[0, :, 1]))


def test_a_target_nearer_the_alpha_axis_than_the_sideways_offset_is_unreachable() -> None:
    chain = lauron_chain(RobotConfig(), 0)
    knee = translation(RobotConfig().leg.femur_length, 0.02, 0.0)  # 2 cm along the pitch axis
    leg = leg_solver(dataclasses.replace(chain, origins=(*chain.origins[:2], knee)))
    assert isinstance(leg, PlanarLeg)
    q, reason = leg.solve(leg.o0 + leg.e_u * 0.01 - leg.e_z * 0.15)
    assert reason == "0.0100 m from the alpha axis, closer than the leg's sideways offset 0.0200 m"
    assert np.all((chain.limits[:, 0] <= q) & (q <= chain.limits[:, 1]))
    assert leg.solve(leg.o0 + leg.e_u * 0.25 - leg.e_z * 0.15)[1] is None


def test_a_pose_within_rounding_of_a_joint_limit_is_reachable_and_clamped_to_it() -> None:
    """Up to 1e-9 rad beyond a limit counts as on it: no reason, the angle clamped; further
    beyond is a joint-limit violation naming the joint."""
    high = KIN.limits[0, 0, 1]
    q, reason = KIN.solve(0, KIN.foot_position(0, np.array((high + 5e-10, 0.2, -0.5))))
    assert reason is None and q[0] == high
    q, reason = KIN.solve(0, KIN.foot_position(0, np.array((high + 1e-6, 0.2, -0.5))))
    assert reason is not None and reason.startswith("joint limits exceeded (alpha 40.0 deg")
    assert q[0] == high
