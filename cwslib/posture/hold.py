"""Planned contact forces of a posture and the torque-controlled hold that applies them.

The posture NLP (Sec. 5.4) certifies a support-region margin, a dual statement that has no
contact-force variables. The forces that hold a posture are computed afterwards, per posture,
from the static equilibrium at the planned configuration (Eq. 3.8 with the gravity wrench of
Eq. 3.10): :func:`equilibrium_forces` solves, over the edge multipliers ``lambda_ik >= 0`` of
the linearized cones (Eq. 3.2),

    max t   s.t.  sum_i G(p_i) sum_k lambda_ik e_ik + w_g = 0,
                  lambda_ik >= c_i t,   sum_k lambda_ik <= F_i,

(an LP: the forces furthest inside their friction cones, ``c_i t n_i`` being a force along the
normal), then, among the solutions with ``lambda_ik >= c_i t*`` (to a small tolerance), the QP
of the smallest sum of squared forces (unique forces). Contacts on facets steeper than their
friction cone, such as Solo-12's feet on 40 deg stone facets, get the squeezing (internal)
forces equilibrium needs.

:func:`feedforward_hold` turns the forces into the joint torques of the static equilibrium
``tau = g(q) - sum_i J_i(q)^T f_i`` (actuated rows; pinocchio, the free-flyer rows are the
equilibrium residual) and a :class:`cwslib.sim.TorqueHold`: ``tau_ff + Kp (q* - q) - Kd qdot``
in pybullet's torque control, so that the simulated contacts carry the planned forces.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import linprog

from cwslib.contacts import Contact
from cwslib.errors import CWSError
from cwslib.geometry import force_to_wrench, gravity_wrench, skew
from cwslib.posture.problem import PostureProblem
from cwslib.settings import nonnegative, require

if TYPE_CHECKING:
    from cwslib.sim import TorqueHold

__all__ = ["HoldGains", "PlannedForces", "equilibrium_forces", "feedforward_hold",
           "planned_forces"]


def _edge_matrix(contacts: Sequence[Contact]) -> tuple[NDArray, NDArray, list[slice]]:
    """Force generators ``E`` (3n x m, block-diagonal edges), wrench generators ``V`` (6 x m)
    and every contact's column slice."""
    blocks, cols, slices, start = [], [], [], 0
    for c in contacts:
        e = c.edges.T  # 3 x k
        blocks.append(e)
        cols.append(force_to_wrench(c.position) @ e)
        slices.append(slice(start, start + e.shape[1]))
        start += e.shape[1]
    E = np.zeros((3 * len(contacts), start))
    for i, (b, s) in enumerate(zip(blocks, slices, strict=True)):
        E[3 * i:3 * i + 3, s] = b
    return E, np.hstack(cols), slices


def equilibrium_forces(
    contacts: Sequence[Contact],
    mass: float,
    com: ArrayLike,
    *,
    force_cap: float = 2.0,
    depth_tolerance: float = 1e-3,
) -> NDArray[np.float64]:
    """Contact forces (N) of the static equilibrium, as deep inside the cones as possible.

    Parameters
    ----------
    contacts
        Linearized point contacts (Eq. 3.2); a bounded contact's multipliers sum to at most
        its ``max_force`` (Eq. 3.3).
    mass, com
        Robot mass (kg) and CoM (m): the gravity wrench of Eq. (3.10) to balance.
    force_cap
        Bound on the multiplier sum of the unbounded contacts, in units of ``m g`` (keeps the
        LP bounded on vertical walls, where squeezing can grow without limit).
    depth_tolerance
        Relative slack on the optimal depth ``t*`` in the second (QP) stage.

    Returns
    -------
    ndarray, shape (n, 3)
        Force on the robot at every contact (world frame).

    Raises
    ------
    CWSError
        When no force distribution balances gravity (the CoM is outside the support region).
    """
    require([("mass", mass > 0, "must be positive"),
             ("contacts", len(contacts) > 0, "need at least one contact")])
    mg = mass * 9.81
    E, V, slices = _edge_matrix(contacts)
    m = V.shape[1]
    wg = gravity_wrench(mass, com) / mg
    depth = np.zeros(m)  # lambda_ik >= depth_ik t  <=>  f_i - t n_i in cone_i
    caps = np.empty(len(contacts))
    for i, (c, s) in enumerate(zip(contacts, slices, strict=True)):
        k = s.stop - s.start
        depth[s] = math.sqrt(1.0 + c.mu**2) / k
        caps[i] = c.max_force / mg if c.is_bounded else force_cap
    S = np.zeros((len(contacts), m))
    for i, s in enumerate(slices):
        S[i, s] = 1.0
    # stage 1 (LP, in units of m g): max t over (lambda, t)
    A_ub = np.vstack([np.hstack([S, np.zeros((len(contacts), 1))]),
                      np.hstack([-np.eye(m), depth[:, None]])])
    b_ub = np.concatenate([caps, np.zeros(m)])
    A_eq = np.hstack([V, np.zeros((6, 1))])
    c_lp = np.zeros(m + 1)
    c_lp[-1] = -1.0
    lp = linprog(c_lp, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=-wg,
                 bounds=[(0, None)] * m + [(None, None)], method="highs")
    if lp.status != 0 or lp.x[-1] < -1e-9:
        raise CWSError(f"no static equilibrium at this CoM (HiGHS status {lp.status})")
    t_star = max(float(lp.x[-1]), 0.0) * (1.0 - depth_tolerance)
    lam = _min_norm_forces(E, V, S, caps, depth * t_star, -wg, lp.x[:m])
    return (E @ lam).reshape(-1, 3) * mg


def _min_norm_forces(E: NDArray, V: NDArray, S: NDArray, caps: NDArray, lower: NDArray,
                     b_eq: NDArray, start: NDArray) -> NDArray:
    """QP ``min |E lam|^2`` s.t. ``V lam = b_eq``, ``lam >= lower``, ``S lam <= caps``
    (cvxpy + Clarabel); ``start`` (the LP solution) if the QP fails."""
    import cvxpy as cp

    from cwslib.solvers import solver_options

    lam = cp.Variable(E.shape[1])
    prob = cp.Problem(cp.Minimize(cp.sum_squares(E @ lam)),
                      [V @ lam == b_eq, lam >= lower, S @ lam <= caps])
    try:
        prob.solve(solver="CLARABEL", **solver_options("CLARABEL"))
    except cp.SolverError:  # pragma: no cover - the LP solution is feasible
        return start
    if prob.status not in ("optimal", "optimal_inaccurate") or lam.value is None:
        return start  # pragma: no cover
    return np.maximum(np.asarray(lam.value, dtype=float), 0.0)


@dataclass(frozen=True)
class PlannedForces:
    """Planned contact forces of a posture, per contact point.

    Attributes
    ----------
    labels
        Label of the :class:`~cwslib.posture.surfaces.PostureContact` of every point.
    frames
        Its pinocchio frame.
    positions, forces
        ``(n, 3)`` contact points and forces on the robot (world frame, m and N).
    """

    labels: tuple[str, ...]
    frames: tuple[str, ...]
    positions: NDArray[np.float64]
    forces: NDArray[np.float64]

    def rows(self, posture: str) -> list[dict[str, float | str | int]]:
        """Table rows ``posture, contact, label, px, py, pz, fx, fy, fz`` (``contact`` the
        point's index, as in the posture's contacts table)."""
        return [{"posture": posture, "contact": i, "label": lab, "px": p[0], "py": p[1],
                 "pz": p[2], "fx": f[0], "fy": f[1], "fz": f[2]}
                for i, (lab, p, f) in enumerate(zip(self.labels, self.positions, self.forces,
                                                    strict=True))]


def planned_forces(problem: PostureProblem, q: ArrayLike,
                   contacts: Sequence[Contact] | None = None,
                   *, force_cap: float = 2.0) -> PlannedForces:
    """:func:`equilibrium_forces` at the posture ``q`` of ``problem``.

    ``contacts`` are the posture's point contacts (:meth:`PostureProblem.contacts_at`, the
    default, or :attr:`PostureResult.contacts` with the NLP's facet normals); one point per
    facet-search contact, ``len(points)`` per other contact, in problem order.
    """
    cs = list(problem.contacts_at(q) if contacts is None else contacts)
    labels: list[str] = []
    frames: list[str] = []
    for spec in problem.contacts:
        k = 1 if spec.is_facet_search else len(spec.points)
        labels += [spec.label] * k
        frames += [spec.frame] * k
    require([("contacts", len(labels) == len(cs), "one Contact per contact point of the problem")])
    f = equilibrium_forces(cs, problem.mass, problem.com(q), force_cap=force_cap)
    return PlannedForces(tuple(labels), tuple(frames),
                         np.array([c.position for c in cs]), f)


@dataclass(frozen=True)
class HoldGains:
    """Joint gains of the torque-controlled hold, from the joint-space inertia at the posture.

    Per joint ``j``, ``Kp_j = w^2 m_j`` and ``Kd_j = 2 zeta w m_j`` with ``m_j = 1 /
    (M^-1)_jj`` the inertia the joint moves when every other joint and the free-flyer base are
    free (pinocchio's CRBA, actuated block of ``M^-1``). The explicit PD is stable when the
    largest mode of ``M^-1 K`` and of ``M^-1 D`` stay below the integrator's limits: with
    ``rho`` the spectral radius of ``(M^-1)_aa diag(m)``, ``w = stiffness / (dt sqrt(rho))``,
    lowered if needed so that ``2 zeta w dt rho <= 1`` (the damping mode).

    Attributes
    ----------
    stiffness
        ``w dt sqrt(rho)`` of the stiffest mode (dimensionless, < 2).
    damping
        ``zeta``.
    """

    stiffness: float = 0.6
    damping: float = 0.5

    def __post_init__(self) -> None:
        require([("stiffness", 0 < self.stiffness < 2, "w dt must be in (0, 2)")],
                nonnegative(self, "damping"))

    def gains(self, M: NDArray[np.float64], time_step: float) -> tuple[NDArray, NDArray]:
        """``(Kp, Kd)`` of the actuated joints from the full ``nv x nv`` inertia ``M``
        (free-flyer rows first)."""
        Minv = np.linalg.inv(M)[6:, 6:]
        m = 1.0 / np.diag(Minv)
        rho = float(np.max(np.linalg.eigvals(Minv * m[None, :]).real))
        w = self.stiffness / (time_step * math.sqrt(rho))
        if self.damping > 0:
            w = min(w, 1.0 / (2.0 * self.damping * time_step * rho))
        return w * w * m, 2.0 * self.damping * w * m


def _static_torques(model: pin.Model, q: NDArray, planned: PlannedForces,
                    feedforward: bool) -> tuple[NDArray, NDArray, NDArray]:
    """Generalized static torques ``g(q) - sum J_i^T f_i`` (nv), ``M(q)`` and the free-flyer
    rows of the torques."""
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    tau = pin.computeGeneralizedGravity(model, data, q).copy()
    if feedforward:
        for frame, p, f in zip(planned.frames, planned.positions, planned.forces, strict=True):
            fid = model.getFrameId(frame)
            J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            r = p - data.oMf[fid].translation
            Jp = J[:3] - skew(r) @ J[3:]
            tau -= Jp.T @ f
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T  # CRBA fills the upper triangle
    return tau, M, tau[:6].copy()


def feedforward_hold(model: pin.Model, q: ArrayLike, planned: PlannedForces | None,
                     time_step: float, gains: HoldGains | None = None) -> TorqueHold:
    """A :class:`cwslib.sim.TorqueHold` of the posture ``q`` with the planned forces.

    ``tau = tau_ff + Kp (q* - q) - Kd qdot`` with ``tau_ff = [g(q*) - sum_i J_i(q*)^T f_i]``
    on the actuated joints (``planned=None``: gravity compensation only, ``tau_ff = g(q*)``),
    evaluated once at the planned posture ``q*``. The free-flyer rows of ``g - J^T f`` vanish
    when the forces balance gravity: their norm is :attr:`TorqueHold.residual`.

    Parameters
    ----------
    model
        pinocchio model with a free-flyer root and 1-dof joints (``PostureProblem.model``;
        :class:`cwslib.sim.SimRobot` loads the same URDF in the same joint order).
    q
        Planned posture (pinocchio).
    planned
        :func:`planned_forces` at ``q``, or ``None``.
    time_step
        pybullet's step (s), for the gains.
    gains
        :class:`HoldGains` (default).
    """
    from cwslib.sim import TorqueHold

    g = gains if gains is not None else HoldGains()
    qq = np.asarray(q, dtype=float)
    tau, M, base = _static_torques(model, qq, planned if planned is not None else
                                      PlannedForces((), (), np.zeros((0, 3)), np.zeros((0, 3))),
                                      planned is not None)
    idx = [model.idx_vs[j] for j in range(2, model.njoints) if model.nqs[j] > 0]
    require([("model", all(model.nvs[j] == 1 for j in range(2, model.njoints) if model.nqs[j] > 0),
              "1-dof joints only")])
    require([("model", idx == list(range(6, model.nv)), "free flyer first, then the joints")])
    kp, kd = g.gains(M, time_step)
    return TorqueHold(feedforward=tau[6:], kp=kp, kd=kd, residual=float(np.linalg.norm(base)))
