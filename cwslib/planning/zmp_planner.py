"""The ZMP planner baseline of chapter 4 (Tedrake et al. [156]) on the same knots.

Linear inverted pendulum: ``zmp = r_xy - (h / g) rdd_xy`` with constant height ``h``; the plan
minimizes the squared distance of the ZMP to the centre of the foot region plus CoM
acceleration. The CoM height tracks the nominal profile (mean sole height + ``h``) that also
centres the CWS planner's region; the centroidal angular momentum is zero, so
``kO = m r x rd`` and ``kOd = m r x rdd``.
"""

from __future__ import annotations

import time

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike

from cwslib.errors import SolverError
from cwslib.geometry import GRAVITY
from cwslib.planning.integration import integration_constraints
from cwslib.planning.plan import Plan
from cwslib.planning.schedule import ContactSchedule
from cwslib.planning.solve import SOLVED, compile_problem, solve_compiled, solve_stats

__all__ = ["plan_zmp", "zmp_reference"]


def zmp_reference(schedule: ContactSchedule) -> np.ndarray:
    """Desired ZMP per knot: the centre of the active soles (stance foot in single
    support, midpoint of the feet in double support), shape (N, 2)."""
    return schedule.support_center()[:, :2]


def plan_zmp(
    schedule: ContactSchedule,
    mass: float,
    com_height: float,
    zmp_weight: float = 1.0,
    acceleration_weight: float = 1e-3,
    height_weight: float = 100.0,
    initial_com: ArrayLike | None = None,
    solver: str = "CLARABEL",
    height_smoothing: float = 0.0,
) -> Plan:
    """ZMP-tracking CoM plan (a QP), evaluated later like every other plan.

    Cost: ``sum dt (zmp_weight |zmp - zmp_ref|^2 + acceleration_weight |rdd|^2
    + height_weight (z - z_nom)^2)`` with ``z_nom`` the nominal height profile shared with
    the CWS planner (:meth:`ContactSchedule.region_centers`, smoothed over
    ``height_smoothing`` seconds).
    """
    t0 = time.perf_counter()
    N = schedule.num_knots
    g = float(-GRAVITY[2])
    z_nom = schedule.region_centers(com_height, height_smoothing)[:, 2]
    ref = zmp_reference(schedule)
    r, rd, rdd = (cp.Variable((N, 3), name=n) for n in ("r", "rd", "rdd"))
    zmp = r[:, :2] - (com_height / g) * rdd[:, :2]
    w = np.r_[schedule.dt[0], schedule.dt]  # quadrature weights
    r0 = (np.r_[ref[0], z_nom[0]] if initial_com is None
          else np.asarray(initial_com, dtype=float))
    cons = integration_constraints(r, rd, rdd, schedule.dt)
    cons += [r[0] == r0, rd[0] == 0, rd[N - 1] == 0, rdd[0] == 0]
    cost = (zmp_weight * cp.sum(cp.multiply(w, cp.sum(cp.square(zmp - ref), axis=1)))
            + acceleration_weight * cp.sum(cp.multiply(w, cp.sum(cp.square(rdd), axis=1)))
            + height_weight * cp.sum(cp.multiply(w, cp.square(r[:, 2] - z_nom))))
    problem = cp.Problem(cp.Minimize(cost), cons)
    compiled = compile_problem(problem, solver)
    build = time.perf_counter() - t0
    solve = solve_compiled(compiled, "plan_zmp")
    if problem.status not in SOLVED:
        raise SolverError("plan_zmp", problem.status)
    R, Rd, Rdd = r.value, rd.value, rdd.value
    stats = solve_stats(compiled, sum(v.size for v in problem.variables()), build, solve)
    return Plan(schedule.t, R, Rd, Rdd, mass * np.cross(R, Rd), mass * np.cross(R, Rdd),
                schedule.disturbance_points(), mass, stats,
                {"zmp": R[:, :2] - (com_height / g) * Rdd[:, :2], "zmp_ref": ref})
