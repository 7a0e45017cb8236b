"""Initial stances of the posture problem: :func:`solve_stance` (IPOPT, no certificate).

A configuration satisfying every kinematic and contact constraint of the posture NLP
(:func:`cwslib.posture.formulation.formulate`) near given frame positions and CoM, used to
build (deliberately poor) initial stances and to snap contacts onto facets between the stages
of :func:`cwslib.posture.optimize_posture`.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import SolverError
from cwslib.posture.formulation import Formulation, formulate, stack
from cwslib.posture.problem import PostureProblem

__all__ = ["solve_stance"]


def _stance_cost(
    problem: PostureProblem,
    form: Formulation,
    targets: dict[str, ArrayLike],
    com_xy: ArrayLike | None,
    q_ref: NDArray[np.float64],
    weight: float,
) -> ca.SX:
    """``|q - q_ref|^2 + weight (sum |p_f - t_f|^2 + |com_xy - c|^2)``, ``p_f`` the mean
    contact point of a contact's frame, else the frame origin."""
    kin = problem.kinematics
    cost = ca.sumsqr(form.q - ca.DM(q_ref))
    at_contact = {spec.frame: pts for spec, pts in zip(problem.contacts, form.points, strict=True)}
    for frame, t in targets.items():
        if frame in at_contact:
            pts = at_contact[frame]
            p = ca.sum2(pts) / pts.shape[1]
        else:
            p = kin.frame_placement_expr(frame)[1]
        cost = cost + weight * ca.sumsqr(p - ca.DM(np.asarray(t, dtype=float)))
    if com_xy is not None:
        cost = cost + weight * ca.sumsqr(form.com[:2] - ca.DM(np.asarray(com_xy)[:2]))
    return cost


def _target_planes(
    problem: PostureProblem, cd0: NDArray[np.float64], targets: dict[str, ArrayLike]
) -> NDArray[np.float64]:
    """Initial facet planes: ``cd0``, with each targeted facet-search contact's plane moved
    to the facet nearest its target."""
    cd = cd0.copy()
    k = 0
    for spec in problem.contacts:
        if spec.is_facet_search:
            if spec.frame in targets:
                poly = spec.surface
                kf = poly.facet_index(np.asarray(targets[spec.frame], dtype=float))
                cd[4 * k : 4 * k + 4] = [*poly.facet_normals[kf], -poly.facet_offsets[kf]]
            k += 1
    return cd


def solve_stance(
    problem: PostureProblem,
    targets: dict[str, ArrayLike],
    *,
    com_xy: ArrayLike | None = None,
    q_ref: ArrayLike | None = None,
    q_init: ArrayLike | None = None,
    target_weight: float = 1e3,
    max_iter: int = 500,
) -> NDArray[np.float64]:
    """A posture satisfying every constraint of :func:`optimize_posture` except the
    certificate, close to given frame positions: ``min |q - q_ref|^2 + w (sum |p_f - t_f|^2
    + |com_xy - c|^2)`` (IPOPT). Used to build (deliberately poor) initial stances.

    Parameters
    ----------
    problem : PostureProblem
        Its ``q0`` is the initial guess (and ``q_ref`` by default).
    targets : dict of str to array_like
        Desired world positions (3,): of the contact point (the mean of its contact points,
        radius offsets included) for a contact's frame, of the frame origin otherwise.
    com_xy : array_like, optional
        Desired horizontal CoM.
    q_ref : array_like, optional
        Reference posture of the regularization.
    q_init : array_like, optional
        Initial guess (default ``problem.q0``).
    target_weight : float
        Weight of the target terms.

    Returns
    -------
    ndarray
        The configuration (quaternion normalized).

    Raises
    ------
    SolverError
        When IPOPT does not find a feasible stance.
    """
    form = formulate(problem)
    q_ref = np.asarray(problem.q0 if q_ref is None else q_ref, dtype=float)
    cost = _stance_cost(problem, form, targets, com_xy, q_ref, target_weight)
    args = [form.q, form.cd]
    F = ca.Function("stance", args, [cost, stack(form.g_eq), stack(form.g_le)])
    opti = ca.Opti()
    qv = opti.variable(problem.model.nq)
    cdv = opti.variable(form.cd.shape[0]) if form.cd.shape[0] else ca.MX(0, 1)
    J, geq, gle = F(qv, cdv)
    opti.minimize(J)
    if geq.shape[0]:
        opti.subject_to(geq == 0)
    if gle.shape[0]:
        opti.subject_to(gle <= 0)
    lo, hi = problem.bounds()
    opti.subject_to(opti.bounded(lo, qv, hi))
    opti.set_initial(qv, problem.q0 if q_init is None else np.asarray(q_init, dtype=float))
    if form.cd.shape[0]:
        opti.set_initial(cdv, _target_planes(problem, form.cd0, targets))
    opti.solver(
        "ipopt",
        {"expand": True, "print_time": False},
        {"print_level": 0, "sb": "yes", "max_iter": max_iter, "tol": 1e-9},
    )
    try:
        sol = opti.solve()
    except RuntimeError as exc:
        status = str(opti.stats().get("return_status"))
        raise SolverError("solve_stance", status, str(exc)) from None
    q = np.asarray(sol.value(qv), dtype=float).reshape(-1)
    return np.asarray(pin.normalize(problem.model, q), dtype=float)
