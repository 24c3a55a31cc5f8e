"""One leg as a chain of revolute joints, and its forward and inverse kinematics.

A `LegChain` is the leg as loaded: for each joint (from the trunk outwards) its frame in the
previous link's frame (the first in the trunk frame), its axis in that frame, its limits; and
the foot point in the last link's frame. Any axes and offsets.

`leg_solver(chain)` picks the kinematics:

- `PlanarLeg` when the chain is yaw-pitch-pitch (the second and third axes parallel, both
  perpendicular to the first): closed-form FK and IK in the leg's plane, plain floats (cheap in
  a 100 Hz loop). The knee bends the way it bends in the zero pose; the foot stays on the
  outer side of the first axis.
- `NumericLeg` otherwise: FK by composing the transforms, IK by damped least squares from a few
  fixed seeds, clamped to the joint limits (deterministic: no warm start).

Both report an unreachable target with the reason (`solve` returns the closest configuration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from math import acos, atan2, cos, hypot, sin, sqrt
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
Point = tuple[float, float, float]

_REACH_EPS = 1e-9
_ABOVE_ONE, _BELOW_MINUS_ONE = 1 + _REACH_EPS, -1 - _REACH_EPS  # cos of a reachable bend
_PARALLEL_EPS = 1e-9
JOINT_LABELS = ("alpha", "beta", "gamma")


@dataclass(frozen=True)
class LegChain:
    """A leg's joints from the trunk outwards and its foot (SI units, radians)."""

    name: str
    joint_names: tuple[str, ...]
    origins: tuple[FloatArray, ...]  # (4, 4) each: joint frame in the previous link's frame
    axes: FloatArray  # (n, 3) unit axes, each in its joint frame
    limits: FloatArray  # (n, 2) radians
    effort: FloatArray  # (n,) N*m
    velocity: FloatArray  # (n,) rad/s
    foot: FloatArray  # (3,) foot point (sphere centre) in the last link's frame
    foot_radius: float

    @property
    def joint_count(self) -> int:
        return len(self.joint_names)

    def zero_pose_frames(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Joint origins (n, 3), axes (n, 3) in the trunk frame at q = 0, and the foot (3,)."""
        origins, axes = [], []
        frame = np.eye(4)
        for origin, axis in zip(self.origins, self.axes, strict=True):
            frame = frame @ origin
            origins.append(frame[:3, 3].copy())
            axes.append(frame[:3, :3] @ axis)
        foot = frame[:3, :3] @ self.foot + frame[:3, 3]
        return np.array(origins), np.array(axes), foot


class LegSolver(Protocol):
    chain: LegChain
    yaw_origin: FloatArray
    neutral_heading: float

    def foot_position(self, q: FloatArray) -> FloatArray: ...
    def foot_positions(self, q: FloatArray) -> FloatArray: ...
    def joint_points(self, q: FloatArray) -> FloatArray: ...
    def joint_axes(self, q: FloatArray) -> tuple[FloatArray, FloatArray]: ...
    def joint_frames(self, q: FloatArray) -> tuple[list[Point], list[Point]]: ...
    def jacobian(self, q: FloatArray) -> FloatArray: ...
    def solve(self, position: FloatArray) -> tuple[FloatArray, str | None]: ...


def leg_solver(chain: LegChain) -> LegSolver:
    """The closed-form solver for a yaw-pitch-pitch chain, else the numerical one."""
    if chain.joint_count == 3 and is_yaw_pitch_pitch(chain):
        return PlanarLeg(chain)
    return NumericLeg(chain)


def is_yaw_pitch_pitch(chain: LegChain) -> bool:
    _, axes, _ = chain.zero_pose_frames()
    parallel = float(np.linalg.norm(np.cross(axes[1], axes[2]))) < _PARALLEL_EPS
    perpendicular = abs(float(axes[0] @ axes[1])) < _PARALLEL_EPS
    return parallel and perpendicular


def _point_of(vector: FloatArray) -> Point:
    x, y, z = vector.tolist()
    return float(x), float(y), float(z)


_PI, _TAU = math.pi, 2 * math.pi
_FLOAT64 = np.dtype(np.float64)


def _wrap(angle: float) -> float:
    return (angle + _PI) % _TAU - _PI


def _limit_reason(q: FloatArray, limits: FloatArray) -> str | None:
    outside = (q < limits[:, 0] - _REACH_EPS) | (q > limits[:, 1] + _REACH_EPS)
    if not outside.any():
        return None
    names = ", ".join(
        f"{JOINT_LABELS[j] if j < 3 else f'joint {j}'} {math.degrees(q[j]):.1f} deg"
        for j in np.flatnonzero(outside)
    )
    return f"joint limits exceeded ({names})"


class PlanarLeg:
    """Yaw-pitch-pitch leg: the pitch joints move the foot in a plane the yaw joint turns.

    Leg-plane coordinates about the first joint's origin o0: e_z along the yaw axis, e_w along
    the pitch axes (signed so that the zero-pose foot lies at +u), e_u = e_w × e_z. Under pitch
    the w coordinate of every point is constant; (u, z) angles decrease by the rotation.
    """

    def __init__(self, chain: LegChain) -> None:
        self.chain = chain
        origins, axes, foot = chain.zero_pose_frames()
        o0 = origins[0]
        e_z = axes[0] / np.linalg.norm(axes[0])
        e_w = axes[1] / np.linalg.norm(axes[1])
        e_u = np.cross(e_w, e_z)
        if float((foot - o0) @ e_u) < 0.0:
            e_w, e_u = -e_w, -e_u
        self.s1 = 1.0 if float(axes[1] @ e_w) > 0 else -1.0
        self.s2 = 1.0 if float(axes[2] @ e_w) > 0 else -1.0
        basis = np.stack((e_u, e_w, e_z))  # rows
        u1, w1, z1 = basis @ (origins[1] - o0)
        u2, w2, z2 = basis @ (origins[2] - o0)
        up, wp, zp = basis @ (foot - o0)
        self.o0, self.e_u, self.e_w, self.e_z = o0, e_u, e_w, e_z
        self._to_leg_plane = np.ascontiguousarray(basis.T)  # columns e_u, e_w, e_z
        self.u1, self.w1, self.z1 = float(u1), float(w1), float(z1)
        self.w2, self.wp = float(w2), float(wp)
        self.femur = hypot(u2 - u1, z2 - z1)
        self.tibia = hypot(up - u2, zp - z2)
        self.femur0 = atan2(z2 - z1, u2 - u1)
        self.tibia0 = atan2(zp - z2, up - u2)
        # the IK's law of cosines, its constant terms once
        self._femur2, self._tibia2 = self.femur**2, self.tibia**2
        self._bend_divisor = 2 * self.femur * self.tibia
        bend = _wrap(self.tibia0 - self.femur0)
        self.knee_sign = 1.0 if bend > 0 else -1.0
        self.yaw_origin = o0
        self.neutral_heading = atan2(float(e_u[1]), float(e_u[0]))
        self.limits = chain.limits
        self._bounds = [(float(low), float(high)) for low, high in chain.limits]
        self._reach_bounds = [(low - _REACH_EPS, high + _REACH_EPS) for low, high in self._bounds]
        self._wp2 = self.wp * self.wp
        o, u, w, z = (_point_of(v) for v in (o0, e_u, e_w, e_z))
        self._e: tuple[Point, Point, Point, Point] = (o, u, w, z)

    def _angles(self, beta: float, gamma: float) -> tuple[float, float]:
        femur = self.femur0 - self.s1 * beta
        return femur, self.tibia0 - self.s1 * beta - self.s2 * gamma

    def _point(self, c: float, s: float, u: float, w: float, z: float) -> Point:
        """The trunk-frame point (u, w, z) of the leg plane turned by alpha (c, s its cos, sin)."""
        x, y = u * c - w * s, u * s + w * c
        (ox, oy, oz), (ux, uy, uz), (wx, wy, wz), (zx, zy, zz) = self._e
        return (
            ox + x * ux + y * wx + z * zx,
            oy + x * uy + y * wy + z * zy,
            oz + x * uz + y * wz + z * zz,
        )

    def planar(self, q: FloatArray) -> tuple[float, float, float, float]:
        """(u, z) of the knee and of the foot in the leg plane."""
        femur, tibia = self._angles(float(q[1]), float(q[2]))
        ku = self.u1 + self.femur * cos(femur)
        kz = self.z1 + self.femur * sin(femur)
        return ku, kz, ku + self.tibia * cos(tibia), kz + self.tibia * sin(tibia)

    def foot_position(self, q: FloatArray) -> FloatArray:
        """`planar` then `_to_trunk`, written out (every leg, several times a cycle)."""
        beta = float(q[1])
        femur = self.femur0 - self.s1 * beta
        tibia = self.tibia0 - self.s1 * beta - self.s2 * float(q[2])
        ku = self.u1 + self.femur * cos(femur)
        kz = self.z1 + self.femur * sin(femur)
        u, z = ku + self.tibia * cos(tibia), kz + self.tibia * sin(tibia)
        alpha, w = float(q[0]), self.wp
        c, s = cos(alpha), sin(alpha)
        x, y = u * c - w * s, u * s + w * c
        (ox, oy, oz), (ux, uy, uz), (wx, wy, wz), (zx, zy, zz) = self._e
        return np.array(
            (
                ox + x * ux + y * wx + z * zx,
                oy + x * uy + y * wy + z * zy,
                oz + x * uz + y * wz + z * zz,
            )
        )

    def foot_positions(self, q: FloatArray) -> FloatArray:
        """`foot_position` of many configurations at once: (n, 3) angles, (n, 3) feet."""
        femur = self.femur0 - self.s1 * q[:, 1]
        tibia = self.tibia0 - self.s1 * q[:, 1] - self.s2 * q[:, 2]
        ku = self.u1 + self.femur * np.cos(femur)
        kz = self.z1 + self.femur * np.sin(femur)
        fu, fz = ku + self.tibia * np.cos(tibia), kz + self.tibia * np.sin(tibia)
        c, s = np.cos(q[:, 0]), np.sin(q[:, 0])
        x, y = fu * c - self.wp * s, fu * s + self.wp * c
        o, e_u, e_w, e_z = (np.array(v) for v in self._e)
        return o + x[:, None] * e_u + y[:, None] * e_w + fz[:, None] * e_z

    def joint_points(self, q: FloatArray) -> FloatArray:
        return np.array(self._joint_points(q))

    def _joint_points(self, q: FloatArray) -> tuple[Point, Point, Point, Point]:
        alpha = float(q[0])
        c, s = cos(alpha), sin(alpha)
        ku, kz, fu, fz = self.planar(q)
        return (
            self._e[0],
            self._point(c, s, self.u1, self.w1, self.z1),
            self._point(c, s, ku, self.w2, kz),
            self._point(c, s, fu, self.wp, fz),
        )

    def joint_axes(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        origins, axes = self.joint_frames(q)
        return np.array(origins), np.array(axes)

    def joint_frames(self, q: FloatArray) -> tuple[list[Point], list[Point]]:
        """`joint_axes` as plain floats: numpy's overhead dominates on 3-vectors.

        The same arithmetic as `_joint_points` and `planar` (the knee only, not the foot),
        written out: this runs for every leg in contact, every cycle.
        """
        alpha, beta = float(q[0]), float(q[1])
        c, s = cos(alpha), sin(alpha)
        femur = self.femur0 - self.s1 * beta
        ku = self.u1 + self.femur * cos(femur)
        kz = self.z1 + self.femur * sin(femur)
        o, (ux, uy, uz), (wx, wy, wz), e_z = self._e
        ox, oy, oz = o
        zx, zy, zz = e_z
        points: list[Point] = [o]
        for u, w, z in ((self.u1, self.w1, self.z1), (ku, self.w2, kz)):
            x, y = u * c - w * s, u * s + w * c
            points.append(
                (
                    ox + x * ux + y * wx + z * zx,
                    oy + x * uy + y * wy + z * zy,
                    oz + x * uz + y * wz + z * zz,
                )
            )
        px, py, pz = -s * ux + c * wx, -s * uy + c * wy, -s * uz + c * wz  # e_w turned by alpha
        s1, s2 = self.s1, self.s2
        axes = [e_z, (s1 * px, s1 * py, s1 * pz), (s2 * px, s2 * py, s2 * pz)]
        return points, axes

    def jacobian(self, q: FloatArray) -> FloatArray:
        return _jacobian_from_axes(self, q)

    def solve(self, position: FloatArray) -> tuple[FloatArray, str | None]:
        if type(position) is not np.ndarray or position.dtype is not _FLOAT64:
            position = np.asarray(position, dtype=float)
        # (u, w, z) = (position - o0)·(e_u, e_w, e_z) in one BLAS call (on the OpenBLAS
        # measured, the same bits as three `ndarray.dot`s; a plain-float sum differs)
        hu, hw, zt = (position - self.o0).dot(self._to_leg_plane).tolist()
        rho2 = hu * hu + hw * hw
        # builtin max and min cost ~0.2 µs a call, more than the arithmetic: written out as
        # they compare (max(a, b) is b only if b > a), so NaN and -0.0 come out the same
        rest = rho2 - self._wp2
        u = sqrt(0.0 if rest < 0.0 else rest)  # max(rest, 0.0)
        alpha = (atan2(hw, hu) - atan2(self.wp, u) + _PI) % _TAU - _PI  # _wrap, written out
        du, dz = u - self.u1, zt - self.z1
        reach = hypot(du, dz)
        cos_bend = (reach * reach - self._femur2 - self._tibia2) / self._bend_divisor
        above_minus_one = cos_bend if cos_bend > -1.0 else -1.0  # max(-1.0, cos_bend)
        bend = self.knee_sign * acos(above_minus_one if above_minus_one < 1.0 else 1.0)
        femur = atan2(dz, du) - atan2(self.tibia * sin(bend), self.femur + self.tibia * cos(bend))
        tibia = femur + bend
        beta = (self.s1 * (self.femur0 - femur) + _PI) % _TAU - _PI
        gamma = (self.s2 * (self.tibia0 - self.s1 * beta - tibia) + _PI) % _TAU - _PI
        # plain floats: np.clip and the array comparisons cost more than the whole IK
        (low0, high0), (low1, high1), (low2, high2) = self._bounds
        within = low0 <= alpha <= high0 and low1 <= beta <= high1 and low2 <= gamma <= high2
        if within and rho2 >= self._wp2 and _BELOW_MINUS_ONE <= cos_bend <= _ABOVE_ONE:
            return np.array((alpha, beta, gamma)), None  # reachable: no reason, no clipping
        q = (alpha, beta, gamma)
        reason = self._unreachable(rho2, reach, cos_bend, q)
        clipped = (
            min(max(alpha, low0), high0),
            min(max(beta, low1), high1),
            min(max(gamma, low2), high2),
        )
        return np.array(clipped), reason

    def _unreachable(self, rho2: float, reach: float, cos_bend: float, q: Point) -> str | None:
        """Why `solve` found no exact configuration (None: within `_REACH_EPS` of one)."""
        if rho2 < self._wp2:
            return (
                f"{sqrt(rho2):.4f} m from the alpha axis, closer than the leg's sideways "
                f"offset {abs(self.wp):.4f} m"
            )
        if cos_bend > _ABOVE_ONE:
            return f"{reach:.4f} m from the beta axis, more than the leg's reach"
        if cos_bend < _BELOW_MINUS_ONE:
            return f"{reach:.4f} m from the beta axis, closer than the folded leg"
        alpha, beta, gamma = q
        (low0, high0), (low1, high1), (low2, high2) = self._reach_bounds
        if low0 <= alpha <= high0 and low1 <= beta <= high1 and low2 <= gamma <= high2:
            return None
        return _limit_reason(np.array(q), self.limits)


def _rotation(axis: FloatArray, angle: float) -> FloatArray:
    x, y, z = axis
    c, s = cos(angle), sin(angle)
    t = 1.0 - c
    return np.array(
        (
            (t * x * x + c, t * x * y - s * z, t * x * z + s * y),
            (t * x * y + s * z, t * y * y + c, t * y * z - s * x),
            (t * x * z - s * y, t * y * z + s * x, t * z * z + c),
        )
    )


def _jacobian_from_axes(solver: LegSolver, q: FloatArray) -> FloatArray:
    """Columns a_j × (foot − o_j): the foot's velocity per unit joint speed."""
    origins, axes = solver.joint_axes(q)
    foot = solver.foot_position(q)
    return np.cross(axes, foot - origins).T


class NumericLeg:
    """Any chain of revolute joints: composed transforms, damped-least-squares IK."""

    DAMPING = 1e-3  # m: the damping of the least-squares step
    ITERATIONS = 100
    TOLERANCE = 1e-10  # m

    def __init__(self, chain: LegChain) -> None:
        self.chain = chain
        origins, _, foot = chain.zero_pose_frames()
        self.yaw_origin = origins[0]
        outward = foot - origins[0]
        self.neutral_heading = atan2(float(outward[1]), float(outward[0]))
        self.limits = chain.limits
        low, high = chain.limits[:, 0], chain.limits[:, 1]
        middle = np.where(np.isfinite(low + high), (low + high) / 2, 0.0)
        self.seeds = (np.clip(np.zeros(chain.joint_count), low, high), middle)

    def _frames(self, q: FloatArray) -> tuple[list[FloatArray], FloatArray]:
        frame = np.eye(4)
        frames = []
        for origin, axis, angle in zip(self.chain.origins, self.chain.axes, q, strict=True):
            frame = frame @ origin
            frames.append(frame)
            moved = np.eye(4)
            moved[:3, :3] = _rotation(axis, float(angle))
            frame = frame @ moved
        return frames, frame[:3, :3] @ self.chain.foot + frame[:3, 3]

    def foot_position(self, q: FloatArray) -> FloatArray:
        return self._frames(q)[1]

    def foot_positions(self, q: FloatArray) -> FloatArray:
        return np.array([self.foot_position(angles) for angles in q]).reshape(len(q), 3)

    def joint_points(self, q: FloatArray) -> FloatArray:
        frames, foot = self._frames(q)
        return np.array([*(f[:3, 3] for f in frames[:3]), foot])

    def joint_axes(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        frames, _ = self._frames(q)
        origins = np.array([f[:3, 3] for f in frames])
        axes = np.array([f[:3, :3] @ a for f, a in zip(frames, self.chain.axes, strict=True)])
        return origins, axes

    def joint_frames(self, q: FloatArray) -> tuple[list[Point], list[Point]]:
        origins, axes = self.joint_axes(q)
        return [_point_of(o) for o in origins], [_point_of(a) for a in axes]

    def jacobian(self, q: FloatArray) -> FloatArray:
        return _jacobian_from_axes(self, q)

    def solve(self, position: FloatArray) -> tuple[FloatArray, str | None]:
        target = np.asarray(position, dtype=float)
        low, high = self.limits[:, 0], self.limits[:, 1]
        best_q, best_error = self.seeds[0], math.inf
        for seed in self.seeds:
            q = seed.copy()
            for _ in range(self.ITERATIONS):
                error = target - self.foot_position(q)
                size = float(np.linalg.norm(error))
                if size < self.TOLERANCE:
                    break
                jacobian = self.jacobian(q)
                step = jacobian.T @ np.linalg.solve(
                    jacobian @ jacobian.T + self.DAMPING**2 * np.eye(3), error
                )
                q = np.clip(q + step, low, high)
            size = float(np.linalg.norm(target - self.foot_position(q)))
            if size < best_error:
                best_q, best_error = q, size
            if size < self.TOLERANCE:
                break
        reason = None
        if best_error > 1e-6:
            reason = (
                f"out of reach or beyond the joint limits (numerical IK: the closest foot "
                f"position is {best_error * 1000:.1f} mm away)"
            )
        return best_q, reason
