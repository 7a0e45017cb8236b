"""Unit quaternions ``[x, y, z, w]`` (pybullet's and pinocchio's order) and their rotations.

The roll-pitch-yaw convention is the one of :func:`cwslib.contact_sets.rpy_to_rotation`
(``Rz(yaw) Ry(pitch) Rx(roll)``, URDF's); this module only converts it to a quaternion.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contact_sets import rpy_to_rotation

__all__ = [
    "quaternion_conjugate",
    "quaternion_from_rpy",
    "quaternion_multiply",
    "rotation_matrices",
    "rotation_matrix",
]


def quaternion_from_rpy(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Quaternion ``[x, y, z, w]`` of the rotation ``Rz(yaw) Ry(pitch) Rx(roll)``.

    Parameters
    ----------
    roll, pitch, yaw
        Fixed-axis angles (rad) about x, then y, then z (pybullet's and URDF's convention,
        :func:`cwslib.contact_sets.rpy_to_rotation`).

    Returns
    -------
    numpy.ndarray
        Unit quaternion ``[qx, qy, qz, qw]`` with ``qw >= 0`` (pybullet and pinocchio ``q``
        ordering).
    """
    from scipy.spatial.transform import Rotation  # scipy.spatial takes ~0.3 s to import

    return Rotation.from_matrix(rpy_to_rotation(roll, pitch, yaw)).as_quat(canonical=True)


def rotation_matrices(quats: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices ``(n, 3, 3)`` of unit quaternions ``(n, 4)`` ``[x, y, z, w]``."""
    quats = np.asarray(quats, dtype=float)
    x, y, z, w = quats.T
    r = np.empty((quats.shape[0], 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - z * w)
    r[:, 0, 2] = 2 * (x * z + y * w)
    r[:, 1, 0] = 2 * (x * y + z * w)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - x * w)
    r[:, 2, 0] = 2 * (x * z - y * w)
    r[:, 2, 1] = 2 * (y * z + x * w)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def rotation_matrix(quat: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix of one unit quaternion ``[x, y, z, w]``."""
    return rotation_matrices(np.asarray(quat, dtype=float).reshape(1, 4))[0]


def quaternion_multiply(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product ``a * b`` of quaternions ``[x, y, z, w]``."""
    ax, ay, az, aw = np.asarray(a, dtype=float)
    bx, by, bz, bw = np.asarray(b, dtype=float)
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quaternion_conjugate(a: ArrayLike) -> NDArray[np.float64]:
    """Conjugate ``[-x, -y, -z, w]`` (the inverse of a unit quaternion)."""
    x, y, z, w = np.asarray(a, dtype=float)
    return np.array([-x, -y, -z, w])
