"""Unit quaternions as the thesis writes them (Eq. 5.24, 5.25), scalar first.

A quaternion is ``z = (z_1, z_2, z_3, z_4) = z_1 + z_2 i + z_3 j + z_4 k``. The Hamilton product
(Eq. 5.25) is bilinear, ``q ⊗ p = L(q) p = R(p) q`` with the 4 x 4 matrices of
:func:`left_matrix` and :func:`right_matrix`; the rotation matrix ``R(z)`` (Eq. 5.24) is a
quadratic form in ``z``, so ``R(z) v`` is linear in the lifted ``Z = z z^T``
(:func:`rotation_forms`). These are the pieces the maximal-coordinate kinematics of
:mod:`cwslib.ik.formulation` is written with (Eq. 5.23).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "axis_quaternion",
    "hamilton",
    "left_matrix",
    "quaternion_from_matrix",
    "right_matrix",
    "rotation_forms",
    "rotation_matrix",
]


def left_matrix(q: ArrayLike) -> NDArray[np.float64]:
    """``L(q)`` with ``q ⊗ p = L(q) p`` (Eq. 5.25)."""
    a, b, c, d = np.asarray(q, dtype=float)
    return np.array([[a, -b, -c, -d], [b, a, -d, c], [c, d, a, -b], [d, -c, b, a]])


def right_matrix(p: ArrayLike) -> NDArray[np.float64]:
    """``R(p)`` with ``q ⊗ p = R(p) q`` (Eq. 5.25)."""
    a, b, c, d = np.asarray(p, dtype=float)
    return np.array([[a, -b, -c, -d], [b, a, d, -c], [c, -d, a, b], [d, c, -b, a]])


def hamilton(q: ArrayLike, p: ArrayLike) -> NDArray[np.float64]:
    """The Hamilton product ``q ⊗ p`` (Eq. 5.25)."""
    return left_matrix(q) @ np.asarray(p, dtype=float)


def rotation_matrix(z: ArrayLike) -> NDArray[np.float64]:
    """``R(z)`` of Eq. (5.24): homogeneous quadratic in ``z`` (a rotation when ``|z| = 1``)."""
    z1, z2, z3, z4 = np.asarray(z, dtype=float)
    return np.array([
        [z2 * z2 + z1 * z1 - z4 * z4 - z3 * z3, 2 * z2 * z3 - 2 * z1 * z4,
         2 * z2 * z4 + 2 * z1 * z3],
        [2 * z2 * z3 + 2 * z1 * z4, z3 * z3 + z1 * z1 - z2 * z2 - z4 * z4,
         2 * z3 * z4 - 2 * z1 * z2],
        [2 * z2 * z4 - 2 * z1 * z3, 2 * z3 * z4 + 2 * z1 * z2,
         z4 * z4 + z1 * z1 - z2 * z2 - z3 * z3],
    ])


def rotation_forms(v: ArrayLike) -> NDArray[np.float64]:
    """Symmetric ``T`` (3 x 4 x 4) with ``(R(z) v)_a = z^T T[a] z`` (Eq. 5.24).

    So ``R(z) v = sum_jk T[:, j, k] Z_jk`` is linear in the lifted ``Z = z z^T``.
    """
    v = np.asarray(v, dtype=float)
    E = np.eye(4)
    T = np.zeros((3, 4, 4))
    for j in range(4):
        T[:, j, j] = rotation_matrix(E[j]) @ v
    for j in range(4):
        for k in range(j + 1, 4):
            both = rotation_matrix(E[j] + E[k]) @ v
            T[:, j, k] = T[:, k, j] = 0.5 * (both - T[:, j, j] - T[:, k, k])
    return T


def axis_quaternion(axis: ArrayLike, angle: float) -> NDArray[np.float64]:
    """``(cos(angle/2), sin(angle/2) axis)``, the rotation by ``angle`` about a unit ``axis``."""
    a = np.asarray(axis, dtype=float)
    return np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * a / np.linalg.norm(a)])


def quaternion_from_matrix(R: ArrayLike) -> NDArray[np.float64]:
    """The unit quaternion (scalar first, ``z_1 >= 0``) of a rotation matrix."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R)
    cand = np.array([1 + tr, 1 + 2 * R[0, 0] - tr, 1 + 2 * R[1, 1] - tr, 1 + 2 * R[2, 2] - tr])
    i = int(np.argmax(cand))
    s = 2.0 * np.sqrt(max(cand[i], 0.0))
    if i == 0:
        z = [s / 4, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif i == 1:
        z = [(R[2, 1] - R[1, 2]) / s, s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif i == 2:
        z = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s]
    else:
        z = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4]
    z = np.asarray(z)
    z /= np.linalg.norm(z)
    return z if z[0] >= 0 else -z
