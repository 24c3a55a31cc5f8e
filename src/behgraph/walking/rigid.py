"""Rigid-body math of the balance level: the least-squares fit of feet to their references.

Frames: every point is in the trunk frame. A *body step* is a pose (dx, dy, dz, rx, ry, rz): the
new trunk frame's origin and rotation vector expressed in the old trunk frame. A foot fixed on the
ground at p (old frame) is at R_bᵀ (p − t_b) in the new frame.

The balance target (paper, section 2) minimises the sum of distances of the supporting feet to
their reference positions. By default we minimise the sum of *squared* distances (a weighted
Kabsch fit): it has a closed form, is exact for six DOF at once, and each per-DOF behaviour takes
one component. `body_correction(..., distances=True)` minimises the paper's sum of distances
itself, by iteratively reweighted least squares.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

_SVD_GUFUNC: np.ufunc | None
try:  # numpy's private LAPACK gufunc behind np.linalg.svd (numpy 1.26 and 2.x)
    from numpy.linalg import _umath_linalg

    _SVD_GUFUNC = _umath_linalg.svd_f
except (ImportError, AttributeError):  # a numpy without it: np.linalg.svd, the same result
    _SVD_GUFUNC = None

FloatArray = NDArray[np.float64]

_SMALL_ANGLE = 1e-9
_sum = np.add.reduce


def rotation_matrix(rotvec: FloatArray) -> FloatArray:
    """Rodrigues: the rotation matrix of a rotation vector (axis × angle, rad)."""
    x, y, z = rotvec.tolist()  # plain floats: numpy's scalar arithmetic is slower
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < _SMALL_ANGLE:
        return np.array(((1.0, -z, y), (z, 1.0, -x), (-y, x, 1.0)))
    kx, ky, kz = x / angle, y / angle, z / angle
    c, s = math.cos(angle), math.sin(angle)
    v = 1.0 - c
    return np.array(
        (
            (c + kx * kx * v, kx * ky * v - kz * s, kx * kz * v + ky * s),
            (ky * kx * v + kz * s, c + ky * ky * v, ky * kz * v - kx * s),
            (kz * kx * v - ky * s, kz * ky * v + kx * s, c + kz * kz * v),
        )
    )


def rotation_vector(rotation: FloatArray) -> FloatArray:
    """The rotation vector (axis × angle) of a rotation matrix, angle in [0, π)."""
    return np.array(_rotation_vector_values(rotation))


def _rotation_vector_values(rotation: FloatArray) -> list[float]:
    """`rotation_vector` as plain floats."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()  # plain floats
    trace = r00 + r11 + r22
    angle = math.acos(max(-1.0, min(1.0, (trace - 1.0) / 2.0)))
    axis = (r21 - r12, r02 - r20, r10 - r01)
    if angle < 1e-6:
        return [a / 2.0 for a in axis]
    scale = angle / (2.0 * math.sin(angle))
    return [a * scale for a in axis]


def rigid_fit(
    points: FloatArray, targets: FloatArray, weights: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Rotation R and translation t minimising Σ wᵢ |R pᵢ + t − qᵢ|² (weighted Kabsch).

    With fewer than three weighted points (or collinear ones) the rotation is left at identity
    and only the translation is fitted.
    """
    total = float(_sum(weights))  # what ndarray.sum calls, without its Python wrapper
    if total <= 0.0:
        return np.eye(3), np.zeros(3)
    w = weights / total
    # ndarray.dot: the same BLAS calls as `@`, without the matmul ufunc's overhead
    centre_p = w.dot(points)
    centre_q = w.dot(targets)
    if np.count_nonzero(weights) < 3:
        return np.eye(3), centre_q - centre_p
    a = points - centre_p
    a *= w[:, None]  # in place: one temporary fewer
    covariance = a.T.dot(targets - centre_q)
    u, singular, vt = svd3(covariance)
    if singular[1] < 1e-12:  # collinear: the rotation is not determined
        return np.eye(3), centre_q - centre_p
    v = vt.T.copy()
    if _det3(v) * _det3(u) < 0:  # a reflection: flip the axis of the smallest singular value
        v = v * _FLIP_LAST
    rotation = v.dot(u.T)
    return rotation, centre_q - rotation.dot(centre_p)


_FLIP_LAST = np.array((1.0, 1.0, -1.0))


def svd3(matrix: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """`np.linalg.svd(matrix)` of a float64 3 × 3 matrix: the same LAPACK call (numpy's own
    gufunc), without the wrapper's checks, casts and error-state context (~2/3 of its cost).
    A matrix that is not finite, or a result that is not (LAPACK did not converge), goes
    through np.linalg.svd, which raises its LinAlgError."""
    total = float(_sum(matrix, axis=None))
    if _SVD_GUFUNC is not None and total - total == 0.0:  # NaN or ±inf makes the sum so
        u, singular, vt = _SVD_GUFUNC(matrix, signature="d->ddd")
        if all(map(math.isfinite, singular.tolist())):
            return u, singular, vt
    return np.linalg.svd(matrix)


def _det3(m: FloatArray) -> float:
    """Determinant of a 3 × 3 matrix in plain floats (np.linalg.det's overhead is ~10 µs)."""
    (a, b, c), (d, e, f), (g, h, i) = m.tolist()
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def rigid_fit_distances(
    points: FloatArray,
    targets: FloatArray,
    weights: FloatArray,
    iterations: int = 6,
    floor: float = 1e-4,
) -> tuple[FloatArray, FloatArray]:
    """R, t (approximately) minimising Σ wᵢ |R pᵢ + t − qᵢ| — the paper's sum of distances.

    Iteratively reweighted least squares: each Kabsch fit weighs a foot by 1 / its distance from
    the previous fit (at least `floor`, so a foot already at its target does not dominate).
    """
    rotation, translation = rigid_fit(points, targets, weights)
    for _ in range(iterations):
        residual = points @ rotation.T + translation - targets
        distance = np.maximum(np.sqrt((residual * residual).sum(axis=1)), floor)
        rotation, translation = rigid_fit(points, targets, weights / distance)
    return rotation, translation


def body_correction(
    points: FloatArray, targets: FloatArray, weights: FloatArray, distances: bool = False
) -> FloatArray:
    """The body step (x, y, z, rx, ry, rz) after which the feet best match their targets.

    `distances`: minimise the sum of distances (the paper's criterion) instead of the sum of
    squared distances (closed form, the default).
    """
    fit = rigid_fit_distances if distances else rigid_fit
    rotation, translation = fit(points, targets, weights)
    body_rotation = rotation.T
    shift = body_rotation.dot(translation).tolist()
    return np.array((-shift[0], -shift[1], -shift[2], *_rotation_vector_values(body_rotation)))


def feet_after_body_step(feet: FloatArray, body_step: FloatArray) -> FloatArray:
    """Where ground-fixed feet (n, 3) appear in the trunk frame after the body moves by a step."""
    rotation = rotation_matrix(body_step[3:])
    return (feet - body_step[:3]).dot(rotation)


def offset_targets(references: FloatArray, offset: FloatArray) -> FloatArray:
    """Foot targets that put the body at `offset` (a pose) relative to the referenced stance."""
    return feet_after_body_step(references, offset)
