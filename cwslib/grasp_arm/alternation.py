"""Algorithm 1 with the robot's kinematics in the contact step: the arm + hand grasp (Sec. 5.3.5).

Starting from a force-closure posture ``q_0`` (the "tip" grasp, Fig. 5-21), repeat

1. fix the fingertip contacts of ``q_k`` (forward kinematics); maximize the SOS bound
   ``eps`` over the multipliers (Eq. 5.41, :func:`cwslib.grasp.steps.certify`, ``l0`` fixed
   once as in :func:`cwslib.grasp.alternation.bilinear_alternation`);
2. fix the multipliers ``l0, l2``; search the contacts, the cone axes, ``eps >= eps_k`` and the
   joint half-angles together subject to Eq. (5.41a), the cylinder constraints
   (:func:`cwslib.grasp.certificate_bmi.build_certificate_bmi`) and the kinematics of
   Eq. (5.23)-(5.26) (:class:`cwslib.ik.TreeKinematics`) tying every
   fingertip sphere centre to its contact, ``FK_i(q) = p_i - r_t c_i``; trust regions on the
   contacts (``rho``, normalized frame) and on the half-angles (``joint_rho``); with link
   spheres, the conservative half-space cuts keeping every link out of the cylinder
   (:func:`cwslib.grasp_arm.collision.collision_cuts`, linearized at ``q_k``). A BMI, solved
   by Algorithm 4 (:meth:`cwslib.bmi.BMIProblem.solve`).

The posture ``q_{k+1}`` is the joint angles recovered from the BMI; its contacts come from
pinocchio's forward kinematics (not from the BMI's contact variables), step 1 certifies them,
and the iteration is accepted only when both the SOS bound and the exact metric are no smaller
than before (and, with link spheres, every sphere is outside the cylinder by FK); otherwise
both trust regions are halved and step 2 retried. Every posture is
re-verified (:func:`cwslib.grasp_arm.verify.check_grasp`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import CONVERGED
from cwslib.contacts import Contact
from cwslib.errors import SolverError
from cwslib.grasp.certificate_bmi import build_certificate_bmi
from cwslib.grasp.quadrics import Cylinder
from cwslib.grasp.sos_bound import GraspSOSCertificate, grasp_epsilon_sos, whitening
from cwslib.grasp.steps import certify
from cwslib.grasp.synthesis import characteristic_length
from cwslib.grasp_arm.collision import BallSet, LinkKinematics, collision_cuts, push_out
from cwslib.grasp_arm.model import ArmHand
from cwslib.grasp_arm.verify import GraspCheck, check_grasp, fingertip_contacts
from cwslib.settings import at_least, nonnegative, positive, require

__all__ = ["ArmGraspIteration", "ArmGraspResult", "ArmGraspSettings", "arm_grasp_alternation"]


@dataclass(frozen=True)
class ArmGraspSettings:
    """Settings of :func:`arm_grasp_alternation` (thesis code values as defaults), with their
    range checks.

    Attributes
    ----------
    max_iterations : int
        Alternations (thesis code: up to 50).
    bmi_tol, bmi_iterations, alpha, restarts : float, int, float, int
        Algorithm 4 in the contact step (thesis code: res_tol 0.001, 150 iterations,
        alpha 0.05).
    stall_iterations : int or None
    trust_radius, min_trust_radius : float
        Contact trust region (normalized frame) and the smallest before giving up.
    joint_trust : float
        Half-angle trust region at ``trust_radius`` (scaled with it).
    objective_weight : float
        Weight of ``-eps`` in the BMI objective.
    rtol : float
        Stop when an accepted iteration improves the SOS bound by less (relative).
    accept_tol : float
        Relative slack of the monotonicity test.
    solver : str
    time_limit_s : float or None
        No new iteration after this wall time (None: no limit).
    collision_margin_m : float
        Clearance the collision cuts ask of every ball (m, :mod:`cwslib.grasp_arm.collision`).
    collision_activation_m : float
        Balls closer than this to the cylinder at the iterate get a cut.
    collision_penalty : float
        Weight of the cuts' common slack (m) against ``eps`` in the BMI objective (the step
        stays feasible; a posture with a ball inside the cylinder is rejected); 0: no cuts in
        the BMI (the default: see :mod:`cwslib.grasp_arm.collision`).
    push_out_evaluations : int
        Residual evaluations of the least-squares push-out after the BMI
        (:func:`cwslib.grasp_arm.collision.push_out`).
    """

    max_iterations: int = 50
    bmi_tol: float = 1e-3
    bmi_iterations: int = 150
    alpha: float = 0.05
    restarts: int = 0
    stall_iterations: int | None = 10
    trust_radius: float = 0.3
    min_trust_radius: float = 0.02
    joint_trust: float = 0.15
    objective_weight: float = 2.0
    rtol: float = 1e-3
    accept_tol: float = 1e-9
    solver: str = "CLARABEL"
    time_limit_s: float | None = None
    collision_margin_m: float = 1e-3
    collision_activation_m: float = 0.05
    collision_penalty: float = 0.0
    push_out_evaluations: int = 100

    def __post_init__(self) -> None:
        require(at_least(self, 1, "max_iterations", "bmi_iterations"),
                positive(self, "bmi_tol", "alpha", "joint_trust", "collision_activation_m",
                         "push_out_evaluations"),
                nonnegative(self, "restarts", "accept_tol", "collision_margin_m",
                            "collision_penalty"),
                [("trust_radius", self.trust_radius >= self.min_trust_radius > 0,
                  "trust_radius >= min_trust_radius > 0"),
                 ("stall_iterations", self.stall_iterations is None or self.stall_iterations >= 1,
                  f"must be >= 1 or null, got {self.stall_iterations}"),
                 ("time_limit_s", self.time_limit_s is None or self.time_limit_s > 0,
                  f"must be > 0 or null, got {self.time_limit_s}")])


@dataclass
class ArmGraspIteration:
    """One iteration: posture, contacts, SOS bound and its verification."""

    iteration: int
    q: NDArray[np.float64]
    contacts: list[Contact]
    sos_eps: float
    check: GraspCheck
    accepted: bool
    bmi_status: str = ""
    num_sdp: int = 0
    attempts: int = 0
    time_s: float = 0.0
    note: str = ""

    @property
    def exact_eps(self) -> float:
        """The epsilon metric of the posture's contacts (qhull)."""
        return self.check.exact_eps

    @property
    def contact_height_m(self) -> float:
        """Mean |z| of the contacts in the object frame (0 = the middle of the cylinder)."""
        return float(np.mean([abs(c.position[2]) for c in self.contacts]))


@dataclass
class ArmGraspResult:
    """The iterations (the first is the start) and the run's wall time."""

    history: list[ArmGraspIteration] = field(default_factory=list)
    wall_time_s: float = 0.0
    stop_reason: str = ""

    @property
    def accepted(self) -> list[ArmGraspIteration]:
        """The start and the accepted iterations, in order."""
        return [h for h in self.history if h.accepted]


@dataclass
class _Context:
    robot: ArmHand
    free: list[str]
    geometry: Cylinder
    Q: NDArray[np.float64]
    Qh: NDArray[np.float64]
    l0: object
    s: ArmGraspSettings
    mu: float
    num_edges: int
    balls: BallSet | None = None


def _contact_step(ctx: _Context, best: ArmGraspIteration, cert: GraspSOSCertificate,
                  rho: float, seed: int) -> tuple[str, int, NDArray | None, list | None]:
    """Step 2: the certificate BMI with the kinematics; status, SDPs, posture, cone axes."""
    prob, cvs, eps_var = build_certificate_bmi(ctx.geometry, best.contacts, ctx.Qh, cert,
                                               eps_floor=best.sos_eps, trust_radius=rho)
    assert eps_var is not None
    kin = LinkKinematics(prob, ctx.robot, ctx.free, best.q,
                         joint_trust=ctx.s.joint_trust * rho / ctx.s.trust_radius)
    if ctx.balls is None or ctx.s.collision_penalty == 0:
        prob.maximize(eps_var, weight=ctx.s.objective_weight)
    else:  # links out of the cylinder: conservative cuts, an exact-penalty slack
        slack = prob.variable("collision_slack", nonneg=True)
        prob.add_constraints(collision_cuts(kin, ctx.balls, best.q, ctx.geometry,
                                            ctx.s.collision_margin_m,
                                            ctx.s.collision_activation_m, slack))
        prob.maximize(eps_var - ctx.s.collision_penalty * slack,
                      weight=ctx.s.objective_weight)
    L = characteristic_length(ctx.geometry)
    c0 = np.asarray(ctx.geometry.centre, dtype=float)
    rt = ctx.robot.tip_radius
    prob.add_constraints([tip == c0 + L * cv.p - rt * cv.axis
                          for tip, cv in zip(kin.tips, cvs, strict=True)])
    prob.compile()
    res = prob.solve(solver=ctx.s.solver, tol=ctx.s.bmi_tol, max_iterations=ctx.s.bmi_iterations,
                     restarts=ctx.s.restarts, alpha=ctx.s.alpha, seed=seed,
                     stall_iterations=ctx.s.stall_iterations)
    if res.status != CONVERGED:
        return res.status, res.num_sdp, None, None
    axes = [np.asarray(cv.axis.value, dtype=float).reshape(3) for cv in cvs]
    return res.status, res.num_sdp, kin.configuration(), axes


def _posture(ctx: _Context, q: NDArray, cert: GraspSOSCertificate, axes: Sequence | None,
             it: int, accepted: bool) -> ArmGraspIteration:
    contacts = fingertip_contacts(ctx.robot, q, ctx.geometry, ctx.mu, ctx.num_edges)
    axes = [c.normal for c in contacts] if axes is None else axes
    chk = check_grasp(ctx.robot, q, ctx.geometry, axes, cert.eps, ctx.Q, ctx.mu, ctx.num_edges,
                      ctx.balls)
    return ArmGraspIteration(it, q, contacts, cert.eps, chk, accepted)


def _iteration(ctx: _Context, best: ArmGraspIteration, cert: GraspSOSCertificate, rho: float,
               it: int, seed: int) -> tuple[ArmGraspIteration, GraspSOSCertificate | None, float]:
    """Attempts at shrinking trust regions until one is accepted (or the radius is too small)."""
    n_sdp, attempts, status = 0, 0, ""
    notes: list[str] = []
    while rho >= ctx.s.min_trust_radius:
        attempts += 1
        status, k, q, axes = _contact_step(ctx, best, cert, rho, seed + attempts)
        n_sdp += k
        if q is None:
            notes.append(f"BMI {status} at rho={rho:g}")
            rho *= 0.5
            continue
        if ctx.balls is not None:  # links out of the cylinder (FK least squares)
            pushed = push_out(ctx.robot, q, ctx.free, ctx.geometry, ctx.balls,
                              ctx.s.collision_margin_m, ctx.s.push_out_evaluations)
            if pushed is not q:
                q, axes = pushed, None  # the radial normals of the moved contacts
        contacts = fingertip_contacts(ctx.robot, q, ctx.geometry, ctx.mu, ctx.num_edges)
        try:
            new_cert = certify(contacts, ctx.Q, ctx.geometry, ctx.l0, ctx.s.solver)
        except SolverError as exc:
            notes.append(f"step 1 failed at rho={rho:g}: {exc}")
            rho *= 0.5
            continue
        n_sdp += new_cert.num_sdp
        rec = _posture(ctx, q, new_cert, axes, it, True)
        tol = 1.0 - ctx.s.accept_tol
        clear = rec.check.clearance_m >= 0.0  # every ball outside (FK), when balls are given
        if (new_cert.eps >= best.sos_eps * tol and rec.exact_eps >= best.exact_eps * tol
                and clear):
            rec.bmi_status, rec.num_sdp, rec.attempts = status, n_sdp, attempts
            rec.note = "; ".join(notes)
            return rec, new_cert, rho
        notes.append(f"rejected at rho={rho:g}: sos {new_cert.eps:.6g} exact {rec.exact_eps:.6g} "
                     f"(incumbent {best.sos_eps:.6g}, {best.exact_eps:.6g}), clearance "
                     f"{rec.check.clearance_m:.3g} m")
        rho *= 0.5
    out = ArmGraspIteration(it, best.q, best.contacts, best.sos_eps, best.check, False, status,
                            n_sdp, attempts, note="; ".join(notes) or "trust region below minimum")
    return out, None, rho


def arm_grasp_alternation(robot: ArmHand, free: Sequence[str], start: ArrayLike,
                          geometry: Cylinder, Q_w: ArrayLike, mu: float, num_edges: int,
                          settings: ArmGraspSettings | None = None, seed: int = 0,
                          progress: Callable[[ArmGraspIteration], None] | None = None,
                          balls: BallSet | None = None) -> ArmGraspResult:
    """Algorithm 1 with the kinematic BMI constraints in the contact step (module docstring).

    Parameters
    ----------
    robot : ArmHand
        Placed in the object frame.
    free : sequence of str
        Joints the contact step moves (the hand's; the arm's too in the full profile).
    start : array_like
        A force-closure posture (configuration vector).
    geometry : Cylinder
    Q_w : array_like
        Disturbance metric (thesis code: diag(10, 10, 10, 500, 500, 500)).
    mu, num_edges : float, int
        Friction and edges of the linearized cones.
    balls : BallSet, optional
        Link spheres kept out of the cylinder (collision cuts in every contact step, every
        accepted posture's balls outside by FK); None: contacts only (the thesis code).

    Raises
    ------
    ValueError
        If the start is not in force closure (no SOS certificate).
    """
    s = settings or ArmGraspSettings()
    t0 = time.perf_counter()
    Q = np.asarray(Q_w, dtype=float)
    q = np.asarray(start, dtype=float).copy()
    contacts = fingertip_contacts(robot, q, geometry, mu, num_edges)
    cert = grasp_epsilon_sos(contacts, Q, reference_point=geometry, l0="auto", solver=s.solver)
    if not np.isfinite(cert.eps) or cert.eps <= 0:
        raise ValueError("the start posture has no positive SOS certificate (force closure?)")
    ctx = _Context(robot, list(free), geometry, Q, whitening(Q), cert.l0, s, mu, num_edges,
                   balls)
    out = ArmGraspResult()
    first = _posture(ctx, q, cert, None, 0, True)
    first.num_sdp, first.time_s = cert.num_sdp, time.perf_counter() - t0
    out.history.append(first)
    if progress:
        progress(first)
    rho = s.trust_radius
    out.stop_reason = "max_iterations"
    for it in range(1, s.max_iterations + 1):
        if s.time_limit_s is not None and time.perf_counter() - t0 > s.time_limit_s:
            out.stop_reason = "time_limit"
            break
        t_it = time.perf_counter()
        best = out.accepted[-1]
        rec, new_cert, rho = _iteration(ctx, best, cert, rho, it, seed + 100 * it)
        rec.time_s = time.perf_counter() - t_it
        out.history.append(rec)
        if progress:
            progress(rec)
        if new_cert is None:
            out.stop_reason = "no improving step"
            break
        cert = new_cert
        if rec.sos_eps - best.sos_eps < s.rtol * max(abs(best.sos_eps), 1e-12):
            out.stop_reason = "converged (rtol)"
            break
        rho = min(s.trust_radius, 2.0 * rho)
    out.wall_time_s = time.perf_counter() - t0
    return out
