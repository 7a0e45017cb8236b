"""One evaluator for every plan (never the planner's own slacks), chapter 4.

Per knot: the CWS margin Eq. (4.8) of the planned wrench; the friction violation, i.e. the
smallest ``t >= 0`` such that contact forces in the relaxed second-order cones
``|f_t| <= mu f_n + t`` produce the planned wrench (0 when it is feasible with the true
cones, Eq. 3.1); the normalized centroidal angular momentum ``|k_G| / (M V H)`` (Fig. 4-8).
"""

from __future__ import annotations

from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import SolverError
from cwslib.geometry import force_to_wrench
from cwslib.margin import disturbance_metric, margin_from_hrep
from cwslib.planning.plan import Plan
from cwslib.planning.schedule import ContactSchedule
from cwslib.solvers import solver_options
from cwslib.wrench_set import contact_wrench_set

__all__ = ["PlanEvaluation", "evaluate_plan", "friction_violation", "cws_margins", "walking_speed"]


@dataclass
class PlanEvaluation:
    """Per-knot scores of a plan (arrays of length N) and the forces behind the friction
    check (``forces[k]`` is (contacts at k, 3))."""

    margin: NDArray[np.float64]
    friction_violation: NDArray[np.float64]
    normalized_cam: NDArray[np.float64]
    cam_l1: NDArray[np.float64]
    forces: list[NDArray[np.float64]]

    def summary(self) -> dict[str, float]:
        """Scalars reported per case."""
        return {
            "min_margin": float(np.min(self.margin)),
            "negative_margin_knots": int(np.sum(self.margin < 0)),
            "max_friction_violation": float(np.max(self.friction_violation)),
            "max_normalized_cam": float(np.max(self.normalized_cam)),
        }


def cws_margins(schedule: ContactSchedule, wrench: NDArray, pw: NDArray,
                Q_w: ArrayLike | None = None) -> NDArray[np.float64]:
    """Eq. (4.8) at every knot, with the knot's linearized contacts."""
    out = np.empty(schedule.num_knots)
    for knots, contacts in schedule.stances():
        cws = contact_wrench_set(contacts)
        S = np.stack([disturbance_metric(pw[k], Q_w) for k in knots])
        out[knots] = margin_from_hrep(cws, wrench[knots], S)
    return out


def friction_violation(schedule: ContactSchedule, wrench: NDArray,
                       solver: str = "CLARABEL") -> tuple[NDArray, list[NDArray]]:
    """Smallest relaxation ``t_k`` of the second-order friction cones at each knot that lets
    contact forces produce the planned wrench (one SOCP over all knots; knots decouple).

    Returns ``t`` in newtons (0 when feasible) and the forces per knot.
    """
    N = schedule.num_knots
    contacts = [schedule.contacts(k) for k in range(N)]
    counts = np.array([len(c) for c in contacts])
    total = int(counts.sum())
    knot_of = np.repeat(np.arange(N), counts)
    scale = max(1.0, float(np.abs(wrench[:, 2]).max()))
    G = sp.block_diag([np.hstack([force_to_wrench(c.position) for c in cs]) for cs in contacts],
                      format="csr")
    normals = np.array([c.normal for cs in contacts for c in cs])
    mus = np.array([c.mu for cs in contacts for c in cs])
    f = cp.Variable((total, 3))
    t = cp.Variable(N, nonneg=True)
    fn = cp.sum(cp.multiply(f, normals), axis=1)
    ft = f - cp.multiply(fn[:, None], normals)
    cons = [
        G @ cp.vec(f, order="C") == wrench.reshape(-1) / scale,
        cp.SOC(cp.multiply(mus, fn) + t[knot_of], ft, axis=1),
    ]
    prob = cp.Problem(cp.Minimize(cp.sum(t)), cons)
    try:
        prob.solve(solver=solver, **solver_options(solver))
    except cp.error.SolverError as exc:
        raise SolverError("friction_violation", "solver error", str(exc)) from exc
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError("friction_violation", prob.status)
    viol = np.maximum(t.value, 0.0) * scale
    viol[viol < 1e-6 * scale] = 0.0  # below the solver's tolerance
    F = f.value * scale
    return viol, np.split(F, np.cumsum(counts)[:-1])


def walking_speed(plan: Plan, schedule: ContactSchedule) -> float:
    """The walking speed V of the CAM normalization (Fig. 4-3, 4-8): the CoM's horizontal
    travel divided by the time from the first lift-off to the last touchdown (the standing
    phases at both ends excluded; the whole plan when there is no single support)."""
    single = np.flatnonzero(np.array(schedule.phase) == "single")
    if len(single):
        duration = plan.t[single[-1]] - plan.t[single[0]] + schedule.dt[0]
    else:
        duration = plan.t[-1] - plan.t[0]
    return max(float(np.linalg.norm(plan.r[-1, :2] - plan.r[0, :2]) / duration), 1e-9)


def evaluate_plan(plan: Plan, schedule: ContactSchedule, com_height: float,
                  Q_w: ArrayLike | None = None) -> PlanEvaluation:
    """Score ``plan`` with the same tools for every planner.

    ``com_height`` is the normalizing height H, M the plan's mass and V the walking speed
    (:func:`walking_speed`).
    """
    wrench = plan.wrench()
    margin = cws_margins(schedule, wrench, plan.pw, Q_w)
    viol, forces = friction_violation(schedule, wrench)
    kG = plan.centroidal_angular_momentum()
    speed = walking_speed(plan, schedule)
    ncam = np.linalg.norm(kG, axis=1) / (plan.mass * speed * com_height)
    return PlanEvaluation(margin, viol, ncam, np.abs(kG).sum(axis=1), forces)


