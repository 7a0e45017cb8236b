"""Small rigid-body helpers: skew matrices and wrench transforms (thesis Eq. 3.12, 3.13, 5.16)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "GRAVITY",
    "skew",
    "skew_expr",
    "wrench_transform",
    "force_to_wrench",
    "gravity_wrench",
    "tangent_basis",
    "random_rotation",
]

#: Gravitational acceleration in the world frame, m/s^2.
GRAVITY = np.array([0.0, 0.0, -9.81])


def skew(x: ArrayLike) -> NDArray[np.float64]:
    """Skew-symmetric cross-product matrix, Eq. (3.13): ``skew(x) @ y == cross(x, y)``."""
    x1, x2, x3 = np.asarray(x, dtype=float).reshape(3)
    return np.array([[0.0, -x3, x2], [x3, 0.0, -x1], [-x2, x1, 0.0]])


def skew_expr(x: Any) -> Any:
    """:func:`skew` of a cvxpy 3-vector expression, Eq. (3.13), as a ``cvxpy.bmat``.

    cvxpy is imported on the first call only, so this module needs numpy alone.
    """
    import cvxpy as cp

    z = cp.Constant(0.0)
    return cp.bmat([[z, -x[2], x[1]], [x[2], z, -x[0]], [-x[1], x[0], z]])


def wrench_transform(x: ArrayLike, rotation: ArrayLike | None = None) -> NDArray[np.float64]:
    """Wrench transform ``T(x, R)`` of Eq. (3.12).

    Maps a wrench ``[f; tau]`` expressed at point ``x`` in a frame rotated by ``R`` to the
    equivalent wrench at the origin: ``[R f; skew(x) R f + R tau]``.
    """
    R = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    T = np.zeros((6, 6))
    T[:3, :3] = R
    T[3:, :3] = skew(x) @ R
    T[3:, 3:] = R
    return T


def force_to_wrench(p: ArrayLike) -> NDArray[np.float64]:
    """``G(p) = [I; skew(p)]`` of Eq. (5.16): a force at ``p`` to a wrench at the origin."""
    return np.vstack([np.eye(3), skew(p)])


def gravity_wrench(mass: float, com: ArrayLike) -> NDArray[np.float64]:
    """Gravitational wrench ``w_g = [m g; r x m g]`` of Eq. (3.10) about the world origin."""
    f = mass * GRAVITY
    return np.concatenate([f, np.cross(np.asarray(com, dtype=float), f)])


def tangent_basis(
    normal: ArrayLike, tangent: ArrayLike | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Orthonormal frame ``(t1, t2, n)`` with ``n`` the unit normal.

    ``t1`` is ``tangent`` projected onto the plane normal to ``n`` when given; otherwise the
    world x axis projected onto that plane (the world y axis when the normal is near x).
    ``t2 = n x t1`` so ``(t1, t2, n)`` is right-handed.
    """
    n = np.asarray(normal, dtype=float).reshape(3)
    norm = np.linalg.norm(n)
    if not np.isfinite(norm) or norm < 1e-12:
        raise ValueError(f"contact normal must be a non-zero finite vector, got {n}")
    n = n / norm
    if tangent is None:
        seed = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    else:
        seed = np.asarray(tangent, dtype=float).reshape(3)
    t1 = seed - seed.dot(n) * n
    if np.linalg.norm(t1) < 1e-9:
        raise ValueError("contact tangent must not be parallel to the normal")
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1), n


def random_rotation(rng: np.random.Generator) -> NDArray[np.float64]:
    """A uniformly random rotation matrix (QR of a Gaussian matrix, sign-fixed)."""
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    q = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q
