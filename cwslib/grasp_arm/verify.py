"""Fingertip contacts from forward kinematics and the checks of every grasp iteration.

A fingertip is a sphere (radius ``r_t``, centre ``c`` from pinocchio's forward kinematics) and
touches the cylinder side when its centre is at ``r + r_t`` from the axis; the contact point is
the projection of ``c`` onto the side surface and the contact normal is radial
(:func:`fingertip_contacts`). :func:`check_grasp` verifies an iteration outside the BMI:

* ``fk_error_m``: the largest ``| dist(c, axis) - (r + r_t) |`` plus how far the projected
  point's height leaves the grasp band;
* ``normal_error_deg``: the largest angle between the cone axis used by the BMI and the
  radial inward normal at the forward-kinematics contact;
* ``exact_eps``: the epsilon metric by qhull with ``Q_w`` (Eq. 5.37-5.39,
  :func:`cwslib.grasp.sos_bound.exact_epsilon`) and ``sos_excess_rel``, the SOS bound's
  relative excess over it (<= 0 when the bound is valid);
* ``joint_limit_violation``: the largest excursion beyond the joint limits (rad);
* ``clearance_m``: with link spheres, the smallest clearance of a sphere from the cylinder
  (pinocchio FK, :func:`cwslib.grasp_arm.collision.cylinder_clearance`; ``inf`` without).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp.sos_bound import exact_epsilon
from cwslib.grasp_arm.collision import BallSet, ball_centres, cylinder_clearance
from cwslib.grasp_arm.model import ArmHand

__all__ = ["GraspCheck", "check_grasp", "fingertip_contacts", "radial_normals"]


def radial_normals(geometry: Cylinder, centres: ArrayLike) -> NDArray[np.float64]:
    """Inward radial directions (towards the axis) at the given points, shape (n, 3)."""
    R = geometry.rotation
    out = []
    for c in np.atleast_2d(np.asarray(centres, dtype=float)):
        y = R.T @ (c - geometry.centre)
        d = np.array([-y[0], -y[1], 0.0])
        out.append(R @ (d / np.linalg.norm(d)))
    return np.array(out)


def fingertip_contacts(robot: ArmHand, q: ArrayLike, geometry: Cylinder, mu: float,
                       num_edges: int | None) -> list[Contact]:
    """The contacts of the fingertip spheres at ``q``: projected points, radial normals."""
    centres = robot.fingertip_centres(q)
    normals = radial_normals(geometry, centres)
    return [Contact(geometry.project(c), n, mu, num_edges) for c, n in
            zip(centres, normals, strict=True)]


@dataclass(frozen=True)
class GraspCheck:
    """The verification of one iteration (see the module docstring)."""

    fk_error_m: float
    normal_error_deg: float
    exact_eps: float
    sos_eps: float
    sos_excess_rel: float
    joint_limit_violation: float
    clearance_m: float = float("inf")

    @property
    def ok(self) -> bool:
        """Whether the SOS bound is below the exact metric and the joints within limits."""
        return self.sos_excess_rel <= 1e-6 and self.joint_limit_violation <= 1e-9


def check_grasp(robot: ArmHand, q: ArrayLike, geometry: Cylinder, axes: Sequence[ArrayLike],
                sos_eps: float, Q_w: ArrayLike, mu: float, num_edges: int | None,
                balls: BallSet | None = None) -> GraspCheck:
    """Verify the posture ``q`` (see the module docstring); ``axes`` are the cone axes the
    BMI used (the radial normals for a grasp built from forward kinematics); ``balls`` the
    link spheres whose clearance is checked."""
    centres = robot.fingertip_centres(q)
    R = geometry.rotation
    err = 0.0
    lo, hi = geometry.band
    for c in centres:
        y = R.T @ (c - geometry.centre)
        radial = abs(np.hypot(y[0], y[1]) - (geometry.radius + robot.tip_radius))
        band = max(0.0, lo - y[2], y[2] - hi)
        err = max(err, radial + band)
    normals = radial_normals(geometry, centres)
    ang = 0.0
    for a, n in zip(axes, normals, strict=True):
        a = np.asarray(a, dtype=float)
        cosang = float(np.clip(a @ n / np.linalg.norm(a), -1.0, 1.0))
        ang = max(ang, float(np.degrees(np.arccos(cosang))))
    contacts = fingertip_contacts(robot, q, geometry, mu, num_edges)
    exact, _ = exact_epsilon(contacts, Q_w, geometry)
    excess = (sos_eps - exact) / max(abs(exact), 1e-12)
    clear = float("inf")
    if balls is not None and len(balls):
        X = ball_centres(robot.model, q, balls)
        clear = float(np.min(cylinder_clearance(geometry, X, balls.radii)[0]))
    return GraspCheck(float(err), ang, float(exact), float(sos_eps), float(excess),
                      robot.within_limits(q), clear)
