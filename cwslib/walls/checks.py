"""Independent checks of a walls trajectory (every run, in the pipeline).

None of these uses the NLP's own slacks or certificate:

* :func:`knot_contacts` / :func:`exact_margins`: the contacts from pinocchio's forward
  kinematics at the tabulated ``q`` and the exact margin Eq. (4.8) of the tabulated wrench
  (:func:`cwslib.cws_margin`, double description);
* :func:`recertify`: the library's SOS certificate (:func:`cwslib.sos_cws_margin_lower_bound`,
  full quadratic bases, its own normalization) at the final motion;
* :func:`dynamics_residuals`: CoM and centroidal momentum from pinocchio (``centerOfMass``,
  ``computeCentroidalMomentum``) against the NLP's, and the backward-Euler residuals of
  Eq. (5.51)-(5.52) with ``pinocchio.difference``;
* :func:`contact_errors`: contact points on their surfaces, fixed during stances;
* :func:`force_lp`: a contact-force LP at the worst-case disturbance of a given size.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray
from scipy.optimize import linprog

from cwslib import Contact, contact_wrench_set, cws_margin, sos_cws_margin_lower_bound
from cwslib.errors import CWSError
from cwslib.geometry import force_to_wrench
from cwslib.margin import disturbance_metric
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import WallsScene
from cwslib.walls.trajectory import Trajectory

__all__ = [
    "DynamicsResiduals",
    "knot_contacts",
    "exact_margins",
    "recertify",
    "dynamics_residuals",
    "contact_errors",
    "worst_direction",
    "force_lp",
    "force_lp_check",
]


def knot_contacts(
    robot: WholeBody, scene: WallsScene, q: NDArray[np.float64], knot: int
) -> tuple[list[Contact], list[str]]:
    """Active contacts at ``knot`` from pinocchio's kinematics at ``q`` (unbounded first)."""
    pts = {c.name: robot.points(q, c.frame, c.points) for c in scene.active(knot)}
    return scene.contact_set(knot, pts)


def exact_margins(
    robot: WholeBody, scene: WallsScene, traj: Trajectory, Q_w: NDArray | None = None
) -> NDArray[np.float64]:
    """Exact CWS margin Eq. (4.8) at every knot (N)."""
    out = []
    for i in range(traj.num_knots):
        contacts, _ = knot_contacts(robot, scene, traj.q[i], i)
        out.append(float(cws_margin(contacts, traj.w[i], traj.p_w[i], Q_w)))
    return np.array(out)


def recertify(
    robot: WholeBody, scene: WallsScene, traj: Trajectory, Q_w: NDArray | None = None
) -> NDArray[np.float64]:
    """The library's SOS lower bound (Eq. 5.19, ``l0 = 1``) at every knot (N); ``nan`` where
    its SDP fails."""
    out = []
    for i in range(traj.num_knots):
        contacts, _ = knot_contacts(robot, scene, traj.q[i], i)
        try:
            out.append(sos_cws_margin_lower_bound(contacts, traj.w[i], traj.p_w[i], Q_w).eps)
        except CWSError:
            out.append(np.nan)
    return np.array(out)


@dataclass
class DynamicsResiduals:
    """Largest deviations over the knots (SI units).

    Attributes
    ----------
    com, momentum : float
        pinocchio CoM / centroidal momentum ``[m rdot; k_G]`` against the NLP's values.
    euler_q, euler_r, euler_h : float
        Backward-Euler residuals: ``difference(q[i-1], q[i]) / dt - v[i]`` (per s),
        ``r[i] - r[i-1] - rdot[i] dt`` (m), ``h_O[i] - h_O[i-1] - hdot_O[i] dt`` (N s).
    """

    com: float
    momentum: float
    euler_q: float
    euler_r: float
    euler_h: float

    @property
    def max_euler(self) -> float:
        """Largest backward-Euler residual."""
        return max(self.euler_q, self.euler_r, self.euler_h)


def dynamics_residuals(robot: WholeBody, traj: Trajectory) -> DynamicsResiduals:
    """Pinocchio against the NLP, and the backward-Euler residuals, Eq. (5.51)-(5.55)."""
    m = traj.mass
    com = max(float(np.abs(robot.com(q) - r).max()) for q, r in zip(traj.q, traj.r, strict=True))
    mom = max(float(np.abs(robot.momentum(q, v) - h).max())
              for q, v, h in zip(traj.q, traj.v, traj.h, strict=True))
    g = np.array([0.0, 0.0, -9.81])
    e_q = e_r = e_h = 0.0
    h_o = np.hstack([traj.h[:, :3], traj.h[:, 3:] + np.cross(traj.r, traj.h[:, :3])])
    for i in range(1, traj.num_knots):
        dt = traj.dt[i]
        dq = pin.difference(robot.model, traj.q[i - 1], traj.q[i]) / dt
        e_q = max(e_q, float(np.abs(dq - traj.v[i]).max()))
        e_r = max(e_r, float(np.abs(traj.r[i] - traj.r[i - 1] - traj.h[i, :3] / m * dt).max()))
        wg = np.concatenate([m * g, np.cross(traj.r[i], m * g)])
        e_h = max(e_h, float(np.abs(h_o[i] - h_o[i - 1] - (traj.w[i] + wg) * dt).max()))
    return DynamicsResiduals(com, mom, e_q, e_r, e_h)


def contact_errors(
    robot: WholeBody, scene: WallsScene, traj: Trajectory
) -> dict[str, float]:
    """Per contact, the largest distance (m) of its points to its surface at active knots and
    their largest drift within a stance."""
    out = {}
    for c in scene.contacts:
        plane = scene.plane(c)
        dist, drift = 0.0, 0.0
        for a, b in c.stances:
            P0 = robot.points(traj.q[a], c.frame, c.points)
            for i in range(a, b + 1):
                P = robot.points(traj.q[i], c.frame, c.points)
                dist = max(dist, float(np.abs(plane.distance(P)).max()))
                drift = max(drift, float(np.abs(P - P0).max()))
        out[c.name] = max(dist, drift)
    return out


def worst_direction(
    contacts: Sequence[Contact], wrench: NDArray, p_w: NDArray, Q_w: NDArray | None = None
) -> NDArray[np.float64]:
    """Unit (in the ``Q_w`` metric) world wrench direction along which ``wrench`` leaves the
    CWS first: ``S a / sqrt(a^T S a)`` for the facet ``a`` attaining the margin."""
    cws = contact_wrench_set(contacts)
    S = disturbance_metric(p_w, Q_w)
    scale = np.sqrt(np.einsum("ij,jk,ik->i", cws.A, S, cws.A))
    k = int(np.argmin((cws.b - cws.A @ wrench) / scale))
    return S @ cws.A[k] / scale[k]


def force_lp(contacts: Sequence[Contact], wrench: NDArray, force_unit: float) -> bool:
    """Whether forces in the (bounded) linearized cones produce ``wrench`` (HiGHS LP)."""
    cols, rows_ub = [], []
    for c in contacts:
        G = force_to_wrench(c.position) @ c.edges.T / force_unit  # 6 x ne
        if c.is_bounded:
            G = G * c.max_force
            rows_ub.append((len(cols), c.num_edges))
        cols.extend(G.T)
    A_eq = np.array(cols).T
    n = A_eq.shape[1]
    A_ub = np.zeros((len(rows_ub), n))
    for r, (start, ne) in enumerate(rows_ub):
        A_ub[r, start : start + ne] = 1.0
    res = linprog(np.zeros(n), A_ub=A_ub if len(rows_ub) else None,
                  b_ub=np.ones(len(rows_ub)) if len(rows_ub) else None,
                  A_eq=A_eq, b_eq=wrench / force_unit, bounds=(0, None), method="highs")
    return bool(res.status == 0)


def force_lp_check(
    robot: WholeBody,
    scene: WallsScene,
    traj: Trajectory,
    certified: NDArray[np.float64],
    exact: NDArray[np.float64],
    Q_w: NDArray | None = None,
) -> tuple[int, int]:
    """At every knot: LP feasible at the worst-case disturbance of size ``0.99 eps`` (the
    certified margin, clipped at 0) and infeasible at ``1.01`` times the exact margin.

    Returns
    -------
    (int, int)
        Knots where the LP is feasible at ``0.99 eps`` and infeasible at ``1.01 margin``
        (both should equal the number of knots).
    """
    mg = traj.mass * 9.81
    ok_in, ok_out = 0, 0
    for i in range(traj.num_knots):
        contacts, _ = knot_contacts(robot, scene, traj.q[i], i)
        d = worst_direction(contacts, traj.w[i], traj.p_w[i], Q_w)
        eps = max(float(certified[i]), 0.0)
        ok_in += force_lp(contacts, traj.w[i] + 0.99 * eps * d, mg)
        ok_out += not force_lp(contacts, traj.w[i] + 1.01 * max(exact[i], 1e-6) * d, mg)
    return ok_in, ok_out
