"""The three phases of Sec. 5.5.2: unoptimized motion, multipliers, optimized motion.

1. :func:`initial_trajectory`: the transcription (:class:`~cwslib.walls.transcription.
   Transcription`) with contact forces in the linearized friction cones (bounded for the
   hands, Eq. 3.3) summing to the contact wrench: margin >= 0, ``c_eps = 0``.
2. :func:`knot_multipliers`: at every knot of phase 1, the SDP of Eq. (5.19) (cvxpy +
   Clarabel), backed off to 0.9 of its best ``eps`` and centred
   (:func:`~cwslib.walls.multipliers.backed_off_certificate`).
3. :func:`optimized_trajectory`: the transcription with the certificate of every knot as
   equalities over ``eps``, ``l1`` and the Gram factors ``N`` (Eq. 5.21), maximizing
   ``c_eps sum eps[i]`` with the same costs (Eq. 5.57), warm-started from phases 1-2.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from cwslib.walls.casadi_certificate import CasadiCertificate
from cwslib.walls.certificate import (
    CertificateLayout,
    GramCertificate,
    KnotWrenchData,
    NormalizedFrame,
)
from cwslib.walls.collision import SceneCollisions
from cwslib.walls.errors import WallsInfeasibleError, diagnose
from cwslib.walls.multipliers import backed_off_certificate
from cwslib.walls.nlp import NLPSolution
from cwslib.walls.robot import WallsRobot, WholeBody
from cwslib.walls.scene import WallsScene
from cwslib.walls.trajectory import Trajectory
from cwslib.walls.transcription import SolverOptions, Transcription, Weights

__all__ = [
    "SolverOptions",
    "certificate_rays",
    "initial_trajectory",
    "knot_multipliers",
    "knot_wrench_data",
    "optimized_trajectory",
    "reach_check",
]


def _extract(tr: Transcription, sol: NLPSolution, phase: str) -> Trajectory:
    """Knot arrays of a solution."""
    sl = tr.slices()
    x = sol.x

    def block(name: str) -> NDArray[np.float64]:
        return x[sl[name]]

    N = tr.N
    q = np.array([block(f"q{i}") for i in range(N)])
    v = np.array([block(f"v{i}") for i in range(N)])
    r = np.array([block(f"r{i}") for i in range(N)])
    h = np.array([block(f"h{i}") for i in range(N)]) * tr.mass
    w = np.array([block(f"w{i}") for i in range(N)]) * tr.mg
    dt = np.array([0.0] + [float(block(f"dt{i}")[0]) for i in range(1, N)])
    t = np.cumsum(dt)
    s = t / t[-1] if t[-1] > 0 else np.zeros(N)
    p_w = r[0] + s[:, None] * (r[-1] - r[0])
    stats = dict(sol.stats)
    stats["max_violation"] = float(sol.violation.max(initial=0.0))
    return Trajectory(phase, q, v, r, h, w, dt, p_w, np.full(N, np.nan), tr.mass, stats)


def _check_solved(tr: Transcription, sol: NLPSolution, phase: str, tol: float) -> None:
    if sol.violation.max(initial=0.0) > tol:
        raise WallsInfeasibleError(phase, sol.stats["status"], diagnose(tr, sol.violation))


# ============================================================================ phase 1
def _phase1_transcription(
    robot: WholeBody, scene: WallsScene, body: WallsRobot, opts: SolverOptions,
    weights: Weights, elastic: bool,
) -> Transcription:
    """The transcription with contact forces in the (bounded) friction cones."""
    tr = Transcription(robot, scene, body, opts, weights, elastic)
    for i in range(tr.N):
        tr.contact_forces(i, weights.forces)
    tr.add_costs()
    return tr


def initial_trajectory(
    robot: WholeBody,
    scene: WallsScene,
    body: WallsRobot,
    weights: Weights,
    opts: SolverOptions,
    guess: Mapping[str, NDArray] | None = None,
    collisions: SceneCollisions | None = None,
) -> Trajectory:
    """Phase 1: a feasible motion with the contact sequence (margin >= 0, ``c_eps = 0``).

    Forces: per active contact point ``f = s sum_e lambda_e e`` with ``lambda >= 0``
    (``s = m g``), and ``s = max_force`` with ``sum_e lambda_e <= 1`` for bounded contacts;
    the contact wrench ``w = sum [f; p x f]`` (Eq. 3.5-3.7). ``collisions``: keep the links off
    the walls and the floor (:meth:`Transcription.add_collisions`, screened at the guess).

    Raises
    ------
    WallsInfeasibleError
        When IPOPT ends with violated constraints; the message names the knot and contact of
        the worst one.
    """
    tr = _phase1_transcription(robot, scene, body, opts, weights, False)
    for name, value in (guess or {}).items():
        tr.set_initial(name, value)
    pairs = 0
    if collisions is not None:
        qs = [(guess or {}).get(f"q{i}", robot.q_nominal) for i in range(tr.N)]
        pairs = tr.add_collisions(collisions, np.array(qs))
    sol = tr.solve(opts.ipopt(), "walls_initial")
    _check_solved(tr, sol, "initial trajectory", 1e-5)
    traj = _extract(tr, sol, "initial")
    traj.stats["collision_pairs"] = pairs
    return traj


def reach_check(
    robot: WholeBody,
    scene: WallsScene,
    body: WallsRobot,
    weights: Weights,
    opts: SolverOptions,
    knots: tuple[int, ...] = (0,),
    tol: float = 1e-3,
) -> None:
    """A static posture with the contacts of each of ``knots`` where every contact may miss
    its surface by a slack that is minimized (an elastic one-knot phase 1): fails fast when a
    contact cannot reach, e.g. a wall placed too far, naming the knot and the contact.

    Raises
    ------
    WallsInfeasibleError
    """
    for k in knots:
        sub = scene.single_knot(k)
        tr = _phase1_transcription(robot, sub, body, opts, weights, True)
        for _, _, s in tr.slacks:
            tr.nlp.minimize(1e3 * s)
        sol = tr.solve(replace(opts, max_iter=min(opts.max_iter, 300)).ipopt(), "walls_reach")
        sl = tr.slices()
        gaps = [(float(sol.x[sl[f"slack_{c}0"]][0]), c) for c, _, _ in tr.slacks]
        gap, name = max(gaps)
        if gap > tol:
            plane = scene.plane(next(c for c in scene.contacts if c.name == name))
            raise WallsInfeasibleError(
                "static reach check", sol.stats["status"],
                f"contact {name} does not reach its surface {plane.name} at knot {k} "
                f"({gap:.3f} m short)")
        if sol.violation.max(initial=0.0) > 1e-5:
            raise WallsInfeasibleError("static reach check", sol.stats["status"],
                                       diagnose(tr, sol.violation).replace("knot 0",
                                                                           f"knot {k}"))


# ============================================================================ wrench data
def _edges(scene: WallsScene, c) -> NDArray[np.float64]:  # noqa: ANN001
    """Unit cone edges (rows) of a contact on its plane (world-fixed)."""
    return c.contacts(np.zeros((1, 3)), scene.plane(c))[0].edges


def certificate_rays(scene: WallsScene, knot: int, points: Mapping[str, Any], p_w: Any,
                     mg: float, length: float, stack: Any) -> tuple[Any, Any]:
    """Normalized rays ``[e; (p - p_w) / L x e]`` of the unbounded contacts and scaled rays
    ``max_force / (m g) [e; ...]`` of the bounded ones at ``knot``, contact by contact (the
    active order), point by point, edge by edge; columns of ``stack`` (numpy or casadi
    ``horzcat``). ``points[name]`` is 3 x k."""
    rays, hands = [], []
    for c in scene.active(knot):
        E = _edges(scene, c)
        scale = c.max_force / mg if c.is_bounded else 1.0
        P = points[c.name]
        for k in range(len(c.points)):
            d = (P[:, k] - p_w) / length
            for e in E:
                col = [scale * e[j] for j in range(3)]
                cr = [d[1] * e[2] - d[2] * e[1], d[2] * e[0] - d[0] * e[2],
                      d[0] * e[1] - d[1] * e[0]]
                col += [scale * x for x in cr]
                (hands if c.is_bounded else rays).append(stack(col))
    return rays, hands


def knot_wrench_data(
    robot: WholeBody, scene: WallsScene, traj: Trajectory, knot: int, length: float = 1.0,
    Q_w: NDArray | None = None,
) -> KnotWrenchData:
    """The certificate's data at a knot of a trajectory (normalized frame at ``p_w``)."""
    mg = traj.mass * 9.81
    frame = NormalizedFrame(traj.p_w[knot], mg, length)
    pts = {c.name: robot.points(traj.q[knot], c.frame, c.points).T for c in scene.active(knot)}
    rays, hands = certificate_rays(scene, knot, pts, traj.p_w[knot], mg, length, np.array)
    hand_rays = []
    k = 0
    for c in scene.active(knot):
        if c.is_bounded:
            for _ in c.points:
                hand_rays.append(np.array(hands[k : k + c.num_edges]))
                k += c.num_edges
    return KnotWrenchData(frame.wrench(traj.w[knot]), np.array(rays).reshape(-1, 6),
                          hand_rays, frame.metric(Q_w))


# ============================================================================ phase 2
def knot_multipliers(
    robot: WholeBody, scene: WallsScene, traj: Trajectory, opts: SolverOptions,
    Q_w: NDArray | None = None, solver: str = "CLARABEL",
) -> tuple[list[GramCertificate], NDArray[np.float64], float]:
    """Phase 2: the backed-off, centred certificate of every knot of ``traj``.

    Returns
    -------
    (list of GramCertificate, ndarray, float)
        Certificates (``eps`` = the backed-off target, over ``m g``), the best certified
        margin per knot (N) and the total SDP time.
    """
    certs, best, t = [], [], 0.0
    for i in range(traj.num_knots):
        data = knot_wrench_data(robot, scene, traj, i, opts.length, Q_w)
        lay = CertificateLayout(bool(data.hand_rays))
        cert, eps = backed_off_certificate(lay, data, opts.backoff, solver)
        certs.append(cert)
        best.append(eps * traj.mass * 9.81)
        t += cert.solve_time_s
    return certs, np.array(best), t


# ============================================================================ phase 3
def _certificate_function(
    tr: Transcription, knot: int, C: CasadiCertificate, length: float
) -> ca.Function:
    """``cert(w, p_w, R, p, z, fixed) -> residual`` of Eq. (5.19a) at a knot's contacts, on
    the knot's variable blocks (normalized frame at the disturbance point ``p_w``)."""
    scene = tr.scene
    w, p_w = ca.SX.sym("w", 6), ca.SX.sym("p_w", 3)
    R, p = ca.SX.sym("R", tr.R[0].numel()), ca.SX.sym("p", tr.p[0].numel())
    z, fixed = ca.SX.sym("z", C.size), ca.SX.sym("fixed", C.fixed_size)
    pts = {}
    for c in scene.active(knot):
        k = tr._frame_index[c.frame]
        Rf, pf = ca.reshape(R[9 * k : 9 * k + 9], 3, 3), p[3 * k : 3 * k + 3]
        pts[c.name] = ca.repmat(pf, 1, len(c.points)) + ca.mtimes(Rf, ca.DM(c.points.T))
    w_hat = ca.vertcat(w[:3], (w[3:] - ca.cross(p_w, w[:3])) / length)
    rays, hands = certificate_rays(scene, knot, pts, p_w, tr.mg, length,
                                   lambda col: ca.vertcat(*col))
    res = C.function()(w_hat, ca.horzcat(*rays), ca.horzcat(*hands) if hands else ca.SX(6, 0),
                       z, fixed)
    names = "_".join(c.name for c in scene.active(knot))
    return ca.Function(f"cert_{names}_{C.name}", [w, p_w, R, p, z, fixed], [res])


def optimized_trajectory(
    robot: WholeBody,
    scene: WallsScene,
    body: WallsRobot,
    weights: Weights,
    opts: SolverOptions,
    initial: Trajectory,
    certs: list[GramCertificate],
    Q_w: NDArray | None = None,
    collisions: SceneCollisions | None = None,
) -> Trajectory:
    """Phase 3: maximize ``c_eps sum eps[i]`` (Eq. 5.57) with the certificate of Eq. (5.19) at
    every knot as equalities over ``eps``, ``l1`` and the Gram factors (Eq. 5.21), warm-started
    from the phase-1 motion and the phase-2 certificates. The disturbance points are variables
    tied to the first and last CoM: ``T (p_w[i] - r[0]) = t[i] (r[-1] - r[0])``.
    ``collisions``: keep the links off the walls and the floor
    (:meth:`Transcription.add_collisions`, screened at the phase-1 knots; beyond the thesis).

    Raises
    ------
    WallsInfeasibleError
        When IPOPT ends with violated constraints.
    """
    tr = Transcription(robot, scene, body, opts, weights)
    N, mg, L = tr.N, tr.mg, opts.length
    for i in range(N):
        for name, value in (("q", initial.q[i]), ("v", initial.v[i]), ("r", initial.r[i]),
                            ("w", initial.w[i] / mg), ("h", initial.h[i] / tr.mass)):
            tr.set_initial(f"{name}{i}", value)
        pl = robot.placements(initial.q[i])
        tr.set_initial(f"R{i}", np.concatenate([np.asarray(pl[f].rotation).reshape(-1, order="F")
                                                for f in robot.frames]))
        tr.set_initial(f"p{i}", np.concatenate([np.asarray(pl[f].translation)
                                                for f in robot.frames]))
        if i:
            tr.set_initial(f"dt{i}", initial.dt[i])
            tr.set_initial(f"dv{i}", initial.v[i] * initial.dt[i])
    S = NormalizedFrame(np.zeros(3), mg, L).metric(Q_w)
    modes: dict[tuple, CasadiCertificate] = {}
    fns: dict[tuple, ca.Function] = {}
    z_info = []
    T = tr.time(N - 1)
    for i in range(N):
        key = scene.mode(i)
        if key not in modes:
            modes[key] = CasadiCertificate(*key, S, opts.fixed_multipliers)
        C = modes[key]
        fkey = tuple(c.name for c in scene.active(i))
        if fkey not in fns:
            fns[fkey] = _certificate_function(tr, i, C, L)
        z0, fixed = C.pack(certs[i])
        lb, ub = np.full(C.size, -opts.z_bound), np.full(C.size, opts.z_bound)
        lb[0], ub[0] = opts.min_eps, 1.0
        if opts.keep_phase2_eps:
            lb[0] = max(lb[0], certs[i].eps)
        lb[C.diagonal_indices("main")] = opts.min_diag
        z = tr.variable(f"z{i}", C.size, lb, ub, np.clip(z0, lb, ub))
        fx = tr.variable(f"fixed{i}", C.fixed_size, fixed, fixed, fixed)
        p_w = tr.variable(f"pw{i}", 3, -10.0, 10.0, initial.p_w[i])
        tr.constrain("disturbance", T * (p_w - tr.r[0]) - tr.time(i) * (tr.r[-1] - tr.r[0]),
                     knot=i)
        tr.nlp.constrain_call(fns[fkey], [tr.w[i], p_w, tr.R[i], tr.p[i], z, fx], 0.0, 0.0,
                              ("cert", "", i))
        tr.nlp.minimize(-weights.margin * z[0] + 1e-6 * ca.sumsqr(z[1:]))
        z_info.append((C, fixed))
    pairs = tr.add_collisions(collisions, initial.q) if collisions is not None else 0
    if opts.torque_limit > 0:
        tr.add_torque_limits(opts.torque_limit)
    tr.add_costs()
    ip = opts.ipopt()
    ip["fixed_variable_treatment"] = "make_parameter"
    sol = tr.solve(ip, "walls_optimized")
    _check_solved(tr, sol, "optimized trajectory", 1e-5)
    traj = _extract(tr, sol, "optimized")
    sl = tr.slices()
    traj.p_w = np.array([sol.x[sl[f"pw{i}"]] for i in range(N)])
    traj.eps = np.array([sol.x[sl[f"z{i}"]][0] for i in range(N)]) * mg
    traj.stats["certificates"] = [
        C.unpack(sol.x[sl[f"z{i}"]], fixed) for i, (C, fixed) in enumerate(z_info)
    ]
    res_max = 0.0
    for (kind, _, _), rows in zip(tr.meta, tr.constraint_slices(), strict=True):
        if kind == "cert":
            res_max = max(res_max, float(np.abs(sol.g[rows]).max()))
    traj.stats["certificate_residual"] = res_max
    traj.stats["collision_pairs"] = pairs
    return traj
