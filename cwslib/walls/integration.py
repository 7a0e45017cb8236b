"""Backward-Euler integration of the configuration, Eq. (5.51), as pinocchio's ``integrate``.

``q[i] = q[i-1] (+) v[i] dt[i]``: for a free-flyer the base placement moves by the SE(3)
exponential of the local twist ``v dt`` (``M exp6(v dt)``), as ``pinocchio.integrate``;
one-degree-of-freedom joints add ``v dt``. The exponential's coefficients ``sin t / t``,
``(1 - cos t) / t^2``, ... are written as power series in ``t^2`` (exact to round-off for
``t < 1.5`` rad per step and smooth at ``t = 0``), so the map is a polynomial casadi
expression with clean derivatives.
"""

from __future__ import annotations

import math

import casadi as ca
import pinocchio as pin

from cwslib.robots.casadi_model import skew_sx
from cwslib.robots.models import has_free_flyer

__all__ = ["configuration_integrator"]

_TERMS = 12
_SIMPLE = ("JointModelR", "JointModelP", "JointModelRevoluteUnaligned",
           "JointModelPrismaticUnaligned")


def _series(t2: ca.SX, start: int, scale: float = 1.0) -> ca.SX:
    """``sum_k (-1)^k (scale^2 t2)^k / (2k + start)!``."""
    out = 0
    x = scale * scale * t2
    for k in range(_TERMS):
        out = out + (-1) ** k * x**k / math.factorial(2 * k + start)
    return out


def _quat_mul(a: ca.SX, b: ca.SX) -> ca.SX:
    """Hamilton product of quaternions stored ``(x, y, z, w)``."""
    va, wa, vb, wb = a[0:3], a[3], b[0:3], b[3]
    v = wa * vb + wb * va + ca.cross(va, vb)
    return ca.vertcat(v, wa * wb - ca.dot(va, vb))


def _quat_rot(q: ca.SX) -> ca.SX:
    """Rotation matrix of a unit quaternion ``(x, y, z, w)`` (Eigen's formula)."""
    x, y, z, w = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
        ca.horzcat(2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
        ca.horzcat(2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)),
    )


def _free_flyer_step(q: ca.SX, nu: ca.SX) -> ca.SX:
    """``[p; quat] (+) nu`` for the local twist ``nu = [v; w]`` (pinocchio's exp6)."""
    p, quat = q[0:3], q[3:7]
    v, w = nu[0:3], nu[3:6]
    t2 = ca.dot(w, w)
    W = skew_sx(w)
    V = ca.SX.eye(3) + _series(t2, 2) * W + _series(t2, 3) * ca.mtimes(W, W)
    half_sinc = 0.5 * _series(t2, 1, 0.5)  # sin(t/2) / t
    dq = ca.vertcat(half_sinc * w, _series(t2, 0, 0.5))  # cos(t/2)
    p_new = p + ca.mtimes(_quat_rot(quat), ca.mtimes(V, v))
    return ca.vertcat(p_new, _quat_mul(quat, dq))


def configuration_integrator(model: pin.Model) -> ca.Function:
    """casadi Function ``integrate(q, dv) -> q (+) dv`` (Eq. 5.51 with ``dv = v dt``).

    Parameters
    ----------
    model
        A model whose joints are a free-flyer (joint 1, optional) and one-dof revolute or
        prismatic joints (``nq = nv`` after the base).

    Raises
    ------
    NotImplementedError
        For other joint types (spherical, continuous, planar, ...).
    """
    for j in range(2 if has_free_flyer(model) else 1, model.njoints):
        name = model.joints[j].shortname()
        if not (name.startswith(_SIMPLE) and model.joints[j].nq == 1):
            raise NotImplementedError(f"joint {model.names[j]!r} ({name}) is not supported")
    q = ca.SX.sym("q", model.nq)
    dv = ca.SX.sym("dv", model.nv)
    if has_free_flyer(model):
        out = ca.vertcat(_free_flyer_step(q[0:7], dv[0:6]), q[7:] + dv[6:])
    else:
        out = q + dv
    return ca.Function("integrate", [q, dv], [out], ["q", "dv"], ["q_next"])

