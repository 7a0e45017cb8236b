"""The chapter-4 CWS planner: a convex QP (polytope CoM region) or SOCP (ellipsoidal region).

Decision variables per knot: CoM ``r``, ``rd``, ``rdd``, angular momentum about the origin
``kO``, ``kOd``, the margin slack ``eps`` (Eq. 4.9) and the CAM bound ``s`` (Eq. 4.19/4.35).
Every constraint family is one cvxpy expression over all knots (sparse matrices built with
numpy), so building costs a small fraction of the solve.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from itertools import product

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import SolverError
from cwslib.geometry import GRAVITY, skew
from cwslib.margin import disturbance_metric
from cwslib.planning.integration import integration_constraints
from cwslib.planning.plan import Plan
from cwslib.planning.schedule import ContactSchedule
from cwslib.solvers import solver_options
from cwslib.wrench_set import contact_wrench_set

__all__ = ["CWSPlannerWeights", "plan_cws", "margin_rows", "SIGNS"]

#: The 8 sign vectors omega_i of Eq. (4.15).
SIGNS = np.array(list(product((1.0, -1.0), repeat=3)))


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
    ``bbar`` the scaled offsets (zero for cones), ``E`` (R x N) maps rows to knots.
    """
    ids, stances = schedule.contact_set_ids()
    pw = schedule.disturbance_points()
    blocks = []
    for u, feet in enumerate(stances):
        contacts = [c for f in feet for c in f.contacts()]
        cws = contact_wrench_set(contacts)
        k0 = int(np.flatnonzero(ids == u)[0])
        S = disturbance_metric(pw[k0], Q_w)
        scale = np.sqrt(np.einsum("ij,jk,ik->i", cws.A, S, cws.A))
        blocks.append((-cws.A / scale[:, None], cws.b / scale))
    Abar = sp.block_diag([blocks[u][0] for u in ids], format="csr")
    bbar = np.concatenate([blocks[u][1] for u in ids])
    counts = np.array([len(blocks[u][1]) for u in ids])
    E = sp.csr_matrix((np.ones(counts.sum()), (np.arange(counts.sum()),
                                                np.repeat(np.arange(len(ids)), counts))),
                      shape=(counts.sum(), len(ids)))
    return Abar, bbar, E


def _cam_polytope_rows(c: NDArray, half: NDArray, mass: float) -> tuple[sp.csr_matrix, ...]:
    """Eq. (4.19): ``omega_i . kO - m (omega_i x v_kj) . rd <= s`` for the 8 box vertices."""
    N = len(c)
    corners = np.array(list(product((1.0, -1.0), repeat=3))) * half  # (8, 3)
    V = c[:, None, :] + corners[None, :, :]  # (N, 8, 3)
    cross = np.cross(SIGNS[None, :, None, :], V[:, None, :, :])  # (N, 8 signs, 8 verts, 3)
    rows = np.arange(N * 64).reshape(N, 8, 8)
    r3 = np.repeat(rows[..., None], 3, axis=-1)
    cols = np.broadcast_to((3 * np.arange(N))[:, None, None, None] + np.arange(3), r3.shape)
    M_kO = sp.csr_matrix((np.broadcast_to(SIGNS[None, :, None, :], r3.shape).ravel(),
                          (r3.ravel(), cols.ravel())), shape=(64 * N, 3 * N))
    M_rd = sp.csr_matrix(((-mass * cross).ravel(), (r3.ravel(), cols.ravel())),
                         shape=(64 * N, 3 * N))
    S = sp.csr_matrix((np.ones(64 * N), (rows.ravel(), np.repeat(np.arange(N), 64))),
                      shape=(64 * N, N))
    return M_kO, M_rd, S


def _cam_ellipsoid_rows(c: NDArray, semi: NDArray, mass: float) -> tuple[sp.csr_matrix, ...]:
    """Eq. (4.35): ``s - omega.kO - m (r* x omega).rd >= m |diag(a) skew(omega) rd|``."""
    N = len(c)
    rows = np.arange(N * 8).reshape(N, 8)
    r3 = np.repeat(rows[..., None], 3, axis=-1)
    cols = np.broadcast_to((3 * np.arange(N))[:, None, None] + np.arange(3), r3.shape)
    M_kO = sp.csr_matrix((np.broadcast_to(SIGNS[None], r3.shape).ravel(),
                          (r3.ravel(), cols.ravel())), shape=(8 * N, 3 * N))
    lin = mass * np.cross(c[:, None, :], SIGNS[None, :, :])  # (N, 8, 3)
    M_rd = sp.csr_matrix((lin.ravel(), (r3.ravel(), cols.ravel())), shape=(8 * N, 3 * N))
    S = sp.csr_matrix((np.ones(8 * N), (rows.ravel(), np.repeat(np.arange(N), 8))),
                      shape=(8 * N, N))
    B = np.array([mass * np.diag(semi) @ skew(w) for w in SIGNS])  # (8, 3, 3)
    # X rows (k, i, :) = B_i rd_k: row index 3 * (8 k + i) + a, column 3 k + b
    kk, ii, aa, bb = np.meshgrid(np.arange(N), np.arange(8), np.arange(3), np.arange(3),
                                 indexing="ij")
    Mx = sp.csr_matrix((B[ii, aa, bb].ravel(), ((3 * (8 * kk + ii) + aa).ravel(),
                                               (3 * kk + bb).ravel())), shape=(24 * N, 3 * N))
    return M_kO, M_rd, S, Mx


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
    with warnings.catch_warnings():  # cvxpy notes it canonicalizes with SciPy here
        warnings.filterwarnings("ignore", message="The problem includes expressions")
        data = problem.get_problem_data(solver)  # canonicalize once; counts the build
    build = time.perf_counter() - t0
    t1 = time.perf_counter()
    try:
        problem.solve(solver=solver, **solver_options(solver))
    except cp.error.SolverError as exc:
        raise SolverError(f"plan_cws[{region}]", "solver error", str(exc)) from exc
    solve = time.perf_counter() - t1
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        knot = _first_infeasible_knot(schedule, mass, c, region, size, weights,
                                      Q_w, initial_com, solver, min_margin)
        where = (f"first knot that cannot be satisfied: {knot} (t = {schedule.t[knot]:.2f} s)"
                 if knot is not None else "could not locate the infeasible knot")
        raise SolverError(f"plan_cws[{region}]", problem.status, where)
    stats = {"status": problem.status, "build_time_s": build, "solve_time_s": solve,
             "n_vars": int(sum(v.size for v in problem.variables())),
             "n_constraints": int(data[0]["A"].shape[0]),
             "solver_time_s": problem.solver_stats.solve_time or np.nan}
    return Plan(schedule.t, *(var[k].value for k in ("r", "rd", "rdd", "kO", "kOd")),
                schedule.disturbance_points(), mass, stats,
                {"eps": var["eps"].value, "cam_bound": var["s"].value})


def _build(schedule: ContactSchedule, mass: float, c: NDArray, region: str,
           size: NDArray, weights: CWSPlannerWeights, Q_w: ArrayLike | None,
           initial_com: ArrayLike | None, relax: bool,
           min_margin: float = 0.0) -> tuple[cp.Problem, dict]:
    """The planner's cvxpy problem; ``relax`` adds a per-knot slack to the margin and region
    constraints and minimizes it instead (to locate infeasibility)."""
    N = schedule.num_knots
    var = {n: cp.Variable((N, 3), name=n) for n in ("r", "rd", "rdd", "kO", "kOd")}
    var["eps"], var["s"] = cp.Variable(N, name="eps"), cp.Variable(N, name="s")
    r, rd, rdd, kO, kOd = (var[k] for k in ("r", "rd", "rdd", "kO", "kOd"))
    eps, s = var["eps"], var["s"]
    sigma = cp.Variable(N, nonneg=True) if relax else np.zeros(N)
    g = float(-GRAVITY[2])
    P = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # r @ P = (r_y, -r_x, 0)
    W = cp.hstack([mass * rdd + mass * np.array([0.0, 0.0, g]), kOd + mass * g * (r @ P)])
    Abar, bbar, E = margin_rows(schedule, Q_w)
    r0 = c[0] if initial_com is None else np.asarray(initial_com, dtype=float)
    cons = integration_constraints(r, rd, rdd, schedule.dt, kO, kOd)
    cons += [
        Abar @ cp.vec(W, order="C") + bbar >= E @ eps,  # (4.9)
        eps >= min_margin - sigma * (mass * g),
        r[0] == r0, rd[0] == 0, rd[N - 1] == 0, rdd[0] == 0,
        kO[0] == 0, kO[N - 1] == 0, kOd[0] == 0,
    ]
    if not relax:  # static end above the final feet (relaxed when locating infeasibility)
        cons.append(r[N - 1] == c[N - 1])
    kO_v, rd_v = cp.vec(kO, order="C"), cp.vec(rd, order="C")
    if region == "polytope":
        grow = size[None, :] + (sigma[:, None] if relax else 0.0)
        cons += [r <= c + grow, r >= c - grow]  # (4.11)
        M_kO, M_rd, S = _cam_polytope_rows(c, size, mass)
        cons.append(M_kO @ kO_v + M_rd @ rd_v <= S @ s)  # (4.19)
    else:
        cons.append(cp.norm((r - c) / size[None, :], 2, axis=1) <= 1 + sigma)  # (4.12)
        M_kO, M_rd, S, Mx = _cam_ellipsoid_rows(c, size, mass)
        X = cp.reshape(Mx @ rd_v, (8 * N, 3), order="C")
        cons.append(cp.SOC(S @ s - M_kO @ kO_v - M_rd @ rd_v, X, axis=1))  # (4.35)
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
        if problem.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            sigma = var["sigma"].value
            break
    if sigma is None:
        return None
    bad = np.flatnonzero(sigma > 1e-6)
    return int(bad[0]) if len(bad) else None
