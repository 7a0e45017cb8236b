"""The chapter-4 CWS planner: a convex QP (polytope CoM region) or SOCP (ellipsoidal region).

Decision variables per knot: CoM ``r``, ``rd``, ``rdd``, angular momentum about the origin
``kO``, ``kOd``, the margin slack ``eps`` (Eq. 4.9) and the CAM bound ``s`` (Eq. 4.19/4.35);
the polytope's CAM bound adds 6 auxiliaries per knot (:mod:`cwslib.planning.cam_bound`).
Every constraint family is one cvxpy expression over all knots (sparse matrices built with
numpy), so building costs a small fraction of the solve.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import SolverError
from cwslib.geometry import GRAVITY
from cwslib.margin import disturbance_metric
from cwslib.planning.cam_bound import SIGNS, cam_ellipsoid_constraints, cam_polytope_constraints
from cwslib.planning.integration import integration_constraints
from cwslib.planning.plan import Plan, planned_wrench
from cwslib.planning.schedule import ContactSchedule
from cwslib.planning.solve import SOLVED, compile_problem, solve_compiled, solve_stats
from cwslib.solvers import solver_options
from cwslib.wrench_set import contact_wrench_set

__all__ = ["CWSPlannerWeights", "plan_cws", "margin_rows", "SIGNS", "PLANNER_CLARABEL_OPTIONS"]

#: Clarabel options of the plan (over :data:`cwslib.solvers.CLARABEL_OPTIONS`): no iterative
#: refinement of the KKT solves. Same interior-point iterations and the optimum to the same
#: tolerances at half the time per iteration (``benchmarks/walking.py``); a solve that does
#: not reach optimality is repeated with the defaults before the plan is declared infeasible.
PLANNER_CLARABEL_OPTIONS = {"iterative_refinement_enable": False}


@dataclass(frozen=True)
class CWSPlannerWeights:
    """Cost weights of Eq. (4.36): ``sum c_s s - c_eps eps + c_rdd |rdd|^2``."""

    cam: float = 1.0
    margin: float = 1.0
    acceleration: float = 100.0


def margin_rows(
    schedule: ContactSchedule, Q_w: ArrayLike | None = None
) -> tuple[sp.csr_matrix, NDArray, sp.csr_matrix]:
    """Eq. (4.8)-(4.9) rows for every knot: ``Abar w + bbar >= E eps``.

    ``Abar`` (R x 6N) holds each knot's facets ``-a_i / sqrt(a_i^T S a_i)`` on its wrench,
    ``bbar`` the scaled offsets (zero for cones), ``E`` (R x N) maps rows to knots. The
    H-representation and its scaling are computed once per distinct stance.
    """
    pw = schedule.disturbance_points()
    per_knot: dict[int, tuple[NDArray, NDArray]] = {}
    for knots, contacts in schedule.stances():
        cws = contact_wrench_set(contacts)
        S = disturbance_metric(pw[knots[0]], Q_w)
        scale = np.sqrt(np.einsum("ij,jk,ik->i", cws.A, S, cws.A))
        per_knot.update(dict.fromkeys(knots.tolist(), (-cws.A / scale[:, None], cws.b / scale)))
    blocks = [per_knot[k] for k in range(schedule.num_knots)]
    A = np.concatenate([a for a, _ in blocks])
    bbar = np.concatenate([b for _, b in blocks])
    knot = np.repeat(np.arange(len(blocks)), [len(b) for _, b in blocks])
    rows = np.repeat(np.arange(len(A)), 6)
    cols = (6 * knot[:, None] + np.arange(6)).ravel()
    Abar = sp.csr_matrix((A.ravel(), (rows, cols)), shape=(len(A), 6 * len(blocks)))
    Abar.eliminate_zeros()
    E = sp.csr_matrix((np.ones(len(A)), (np.arange(len(A)), knot)),
                      shape=(len(A), len(blocks)))
    return Abar, bbar, E


def plan_cws(
    schedule: ContactSchedule,
    mass: float,
    com_height: float,
    region: str,
    region_size: ArrayLike,
    weights: CWSPlannerWeights | None = None,
    Q_w: ArrayLike | None = None,
    initial_com: ArrayLike | None = None,
    solver: str = "CLARABEL",
    min_margin: float = 0.0,
    height_smoothing: float = 0.0,
) -> Plan:
    """Plan CoM and angular momentum maximizing the CWS margin (chapter 4).

    Parameters
    ----------
    schedule : ContactSchedule
    mass : float
        Robot mass (kg).
    com_height : float
        Nominal CoM height above the mean of the active soles (region centre ``r*``).
    region : {"polytope", "ellipsoid"}
        CoM region relative to the feet: the box ``|r - r*| <= region_size`` (Eq. 4.11) or the
        ellipsoid with semi-axes ``region_size`` (Eq. 4.12).
    weights : CWSPlannerWeights
        Cost of Eq. (4.36).
    Q_w : (6, 6) array, optional
        Disturbance metric of the margin (identity).
    initial_com : (3,), optional
        CoM at knot 0 (default: the region centre).
    min_margin : float
        Lower bound on the margin slack at every knot (Eq. 4.9 has 0), newtons.
    height_smoothing : float
        Window (s) smoothing the region centre's height, see
        :meth:`ContactSchedule.region_centers`.

    Raises
    ------
    SolverError
        Infeasible or failed solve; for infeasible plans the message names the first knot
        whose constraints cannot hold.
    """
    weights = weights or CWSPlannerWeights()
    if region not in ("polytope", "ellipsoid"):
        raise ValueError(f"region must be 'polytope' or 'ellipsoid', got {region!r}")
    size = np.asarray(region_size, dtype=float).reshape(3)
    t0 = time.perf_counter()
    c = schedule.region_centers(com_height, height_smoothing)
    problem, var = _build(schedule, mass, c, region, size, weights, Q_w,
                          initial_com, relax=False, min_margin=min_margin)
    fast = PLANNER_CLARABEL_OPTIONS if solver.upper() == "CLARABEL" else {}
    compiled = compile_problem(problem, solver, **fast)
    build = time.perf_counter() - t0
    where = f"plan_cws[{region}]"
    solve = solve_compiled(compiled, where)
    if problem.status not in SOLVED and fast:  # a second try with Clarabel's defaults
        solve += solve_compiled(compile_problem(problem, solver), where)
    if problem.status not in SOLVED:
        knot = _first_infeasible_knot(schedule, mass, c, region, size, weights,
                                      Q_w, initial_com, solver, min_margin)
        at = (f"first knot that cannot be satisfied: {knot} (t = {schedule.t[knot]:.2f} s)"
              if knot is not None else "could not locate the infeasible knot")
        raise SolverError(where, problem.status, at)
    stats = solve_stats(compiled, sum(v.size for v in var.values()), build, solve)
    return Plan(schedule.t, *(var[k].value for k in ("r", "rd", "rdd", "kO", "kOd")),
                schedule.disturbance_points(), mass, stats,
                {"eps": var["eps"].value, "cam_bound": var["s"].value})


def _build(schedule: ContactSchedule, mass: float, c: NDArray, region: str,
           size: NDArray, weights: CWSPlannerWeights, Q_w: ArrayLike | None,
           initial_com: ArrayLike | None, relax: bool,
           min_margin: float = 0.0) -> tuple[cp.Problem, dict]:
    """The planner's cvxpy problem and its decision variables (the CAM bound's auxiliaries
    left out); ``relax`` adds a per-knot slack ``var["sigma"]`` to the margin and region
    constraints and minimizes it instead (to locate infeasibility)."""
    N = schedule.num_knots
    var = {n: cp.Variable((N, 3), name=n) for n in ("r", "rd", "rdd", "kO", "kOd")}
    var["eps"], var["s"] = cp.Variable(N, name="eps"), cp.Variable(N, name="s")
    r, rd, rdd, kO, kOd = (var[k] for k in ("r", "rd", "rdd", "kO", "kOd"))
    eps, s = var["eps"], var["s"]
    sigma = cp.Variable(N, nonneg=True) if relax else np.zeros(N)
    g = float(-GRAVITY[2])
    Abar, bbar, E = margin_rows(schedule, Q_w)
    r0 = c[0] if initial_com is None else np.asarray(initial_com, dtype=float)
    cons = integration_constraints(r, rd, rdd, schedule.dt, kO, kOd)
    cons += [
        Abar @ cp.vec(planned_wrench(mass, r, rdd, kOd), order="C") + bbar >= E @ eps,  # (4.9)
        eps >= min_margin - sigma * (mass * g),
        r[0] == r0, rd[0] == 0, rd[N - 1] == 0, rdd[0] == 0,
        kO[0] == 0, kO[N - 1] == 0, kOd[0] == 0,
    ]
    if not relax:  # static end above the final feet (relaxed when locating infeasibility)
        cons.append(r[N - 1] == c[N - 1])
    if region == "polytope":
        grow = size[None, :] + (sigma[:, None] if relax else 0.0)
        cons += [r <= c + grow, r >= c - grow]  # (4.11)
        cons += cam_polytope_constraints(kO, rd, s, c, size, mass)  # (4.19)
    else:
        cons.append(cp.norm((r - c) / size[None, :], 2, axis=1) <= 1 + sigma)  # (4.12)
        cons += cam_ellipsoid_constraints(kO, rd, s, c, size, mass)  # (4.35)
    if relax:
        cost = cp.sum(sigma) + 1e-8 * cp.sum_squares(rdd)
        var["sigma"] = sigma
    else:
        cost = (weights.cam * cp.sum(s) - weights.margin * cp.sum(eps)
                + weights.acceleration * cp.sum_squares(rdd))  # (4.36)
    return cp.Problem(cp.Minimize(cost), cons), var


def _first_infeasible_knot(schedule: ContactSchedule, mass: float, c: NDArray,
                           region: str, size: NDArray, weights: CWSPlannerWeights,
                           Q_w: ArrayLike | None, initial_com: ArrayLike | None,
                           solver: str, min_margin: float = 0.0) -> int | None:
    """Relax every knot's margin and region constraints by a slack and minimize the slack
    sum; the first knot that needs a positive slack is the one reported."""
    problem, var = _build(schedule, mass, c, region, size, weights, Q_w,
                          initial_com, relax=True, min_margin=min_margin)
    sigma = None
    for name in dict.fromkeys((solver, "CLARABEL", "SCS")):  # a second opinion on failure
        try:
            problem.solve(solver=name, **solver_options(name))
        except cp.error.SolverError:
            continue
        if problem.status in SOLVED:
            sigma = var["sigma"].value
            break
    if sigma is None:
        return None
    bad = np.flatnonzero(sigma > 1e-6)
    return int(bad[0]) if len(bad) else None
