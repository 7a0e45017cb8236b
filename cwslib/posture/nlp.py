"""One stage of the posture NLP (Sec. 5.4): formulation with the certificate, and its IPOPT solve.

A stage maximizes the certified margin ``eps`` of Eq. (5.48) over the configuration ``q``, the
planes ``cd`` of the facet-search contacts (Eq. 5.34-5.36), optional elastic slacks ``s`` of
Eq. (5.36), and the certificate's decision vector ``z`` (``eps``, ``l1`` and the Gram factors,
Eq. 5.21). :func:`build_stage` assembles it as casadi Functions of ``(q, cd, s, z)``
(:class:`StageNLP`), :func:`solve_stage` solves it with casadi ``Opti`` + IPOPT from a
:class:`StageStart` and evaluates the solution (:class:`StageResult`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from cwslib.posture.certificate import SupportRegionCertificate
from cwslib.posture.formulation import formulate, stack, wrench_data
from cwslib.posture.gram import CasadiSupportCertificate
from cwslib.posture.problem import PostureProblem

__all__ = [
    "NLPSettings",
    "StageNLP",
    "StageResult",
    "StageStart",
    "build_stage",
    "solve_stage",
]


@dataclass(frozen=True)
class NLPSettings:
    """Settings of the posture NLP (see :func:`cwslib.posture.optimize_posture`).

    Attributes
    ----------
    posture_weight : float
        Weight of ``|q - q0|^2``.
    certificate_weight : float
        Weight of ``|z|^2`` on ``l1`` and the Gram factors (``0``: none).
    z_bound : float or None
        Box bound on the entries of ``l1`` and of the Gram factors.
    min_eig : float
        Lower bound ``sqrt(min_eig)`` on the diagonal of the main triangular Gram factor
        (and ``M >= min_eig I`` in the warm-start SDP).
    degree : int
        Half degree of the multipliers (:class:`cwslib.posture.layout.SupportCertificateLayout`).
    factor : {"triangular", "full"}
        Gram factor parametrization.
    facet_relaxation : float or None
        Cost per metre of the elastic slacks (``None``: no elastic stage).
    ipopt : dict
        IPOPT options.
    """

    posture_weight: float = 1e-3
    certificate_weight: float = 1e-6
    z_bound: float | None = 50.0
    min_eig: float = 1e-4
    degree: int = 1
    factor: str = "triangular"
    facet_relaxation: float | None = 1.0
    ipopt: dict[str, Any] = field(default_factory=dict)


@dataclass
class StageStart:
    """Initial point of a stage: configuration, facet planes and the SDP certificate whose
    Gram factors (:meth:`CasadiSupportCertificate.pack`) start ``z``."""

    q: NDArray[np.float64]
    cd: NDArray[np.float64]
    cert: SupportRegionCertificate


@dataclass
class StageNLP:
    """A stage as casadi Functions of ``(q, cd, s, z)``.

    Attributes
    ----------
    certificate : CasadiSupportCertificate
        Layout of ``z``.
    g_eq, g_le : casadi.Function
        Constraints ``= 0`` (kinematic and contact equalities, then the certificate's
        coefficient matching) and ``<= 0``.
    residual : casadi.Function
        The coefficient matching of Eq. (5.48) alone.
    num_cd, num_slack : int
        Sizes of ``cd`` and ``s``.
    """

    certificate: CasadiSupportCertificate
    g_eq: ca.Function
    g_le: ca.Function
    residual: ca.Function
    num_cd: int
    num_slack: int

    @property
    def num_le(self) -> int:
        """Number of inequalities."""
        return int(self.g_le.size1_out(0))


@dataclass
class StageResult:
    """The (last) iterate of a stage and its evaluation.

    Attributes
    ----------
    q, cd, s, z : ndarray
        Configuration, facet planes, elastic slacks (empty when exact), certificate vector
        (``z[0]`` the normalized ``eps``).
    time_s : float
        Wall time of the IPOPT solve.
    stats : dict
        ``Opti.stats()`` (``return_status``, ``success``, ``iter_count``, ...).
    residual : float
        Largest absolute coefficient mismatch of Eq. (5.48).
    violation : float
        Largest violation of the kinematic and contact constraints and of the bounds on ``q``.
    """

    q: NDArray[np.float64]
    cd: NDArray[np.float64]
    s: NDArray[np.float64]
    z: NDArray[np.float64]
    time_s: float
    stats: dict[str, Any]
    residual: float
    violation: float

    @property
    def normals(self) -> list[NDArray[np.float64]]:
        """Plane normals ``c`` of the facet-search contacts (in order), not normalized."""
        return [self.cd[4 * k : 4 * k + 3] for k in range(len(self.cd) // 4)]

    @property
    def certified(self) -> bool:
        """Constraints and certificate hold to 1e-6."""
        return self.violation < 1e-6 and self.residual < 1e-6

    @property
    def quality(self) -> float:
        """Normalized ``eps`` when :attr:`certified`, else ``-inf`` (to pick a stage)."""
        return float(self.z[0]) if self.certified else -np.inf


def build_stage(
    problem: PostureProblem,
    origin: NDArray,
    scale: float,
    settings: NLPSettings,
    elastic: bool = False,
) -> StageNLP:
    """The constraints of one stage: :func:`cwslib.posture.formulation.formulate` and the
    certificate's coefficient matching Eq. (5.48) in the normalized frame ``(origin, scale)``.
    """
    form = formulate(problem, elastic)
    rays, verts, r = wrench_data(problem, form, origin, scale)
    nvert = 0 if verts is None else verts.shape[0]
    C = CasadiSupportCertificate(rays.shape[0], nvert, settings.factor, settings.degree)
    residual = C.residual(rays, verts, r)
    args = [form.q, form.cd, form.slack, C.z]
    return StageNLP(
        certificate=C,
        g_eq=ca.Function("g_eq", args, [stack([*form.g_eq, residual])]),
        g_le=ca.Function("g_le", args, [stack(form.g_le)]),
        residual=ca.Function("residual", args, [residual]),
        num_cd=int(form.cd.shape[0]),
        num_slack=int(form.slack.shape[0]),
    )


def _opti(
    problem: PostureProblem, nlp: StageNLP, settings: NLPSettings
) -> tuple[ca.Opti, list[ca.MX]]:
    """``Opti`` of a stage: variables ``[q, cd, s, z]``, constraints, bounds and the cost
    ``-eps + w_q |q - q0|^2 [+ w_z |z_{1:}|^2] [+ facet_relaxation sum s]``."""
    C = nlp.certificate
    lo, hi = problem.bounds()
    opti = ca.Opti()
    qv = opti.variable(problem.model.nq)
    cdv = opti.variable(nlp.num_cd) if nlp.num_cd else ca.MX(0, 1)
    sv = opti.variable(nlp.num_slack) if nlp.num_slack else ca.MX(0, 1)
    zv = opti.variable(C.size)
    opti.subject_to(nlp.g_eq(qv, cdv, sv, zv) == 0)
    if nlp.num_le:
        opti.subject_to(nlp.g_le(qv, cdv, sv, zv) <= 0)
    opti.subject_to(opti.bounded(lo, qv, hi))
    opti.subject_to(opti.bounded(-10.0, zv[0], 10.0))
    if settings.min_eig > 0 and settings.factor == "triangular":
        diag = C.diagonal_indices("main")
        opti.subject_to(zv[diag.tolist()] >= np.sqrt(settings.min_eig))
    q0 = np.asarray(problem.q0, dtype=float)
    cost = -zv[0] + settings.posture_weight * ca.sumsqr(qv - q0)
    if settings.certificate_weight > 0:
        cost = cost + settings.certificate_weight * ca.sumsqr(zv[1:])
    if settings.z_bound is not None:
        opti.subject_to(opti.bounded(-settings.z_bound, zv[1:], settings.z_bound))
    if nlp.num_slack:
        cost = cost + settings.facet_relaxation * ca.sum1(sv)
    opti.minimize(cost)
    return opti, [qv, cdv, sv, zv]


def _evaluate(
    problem: PostureProblem, nlp: StageNLP, vals: list[NDArray[np.float64]]
) -> tuple[float, float]:
    """Certificate residual and constraint violation at ``vals = [q, cd, s, z]``."""
    lo, hi = problem.bounds()
    q = vals[0]
    residual = float(np.max(np.abs(np.asarray(nlp.residual(*vals)))))
    n_cert = len(nlp.certificate.layout.monomials)
    viol_eq = np.abs(np.asarray(nlp.g_eq(*vals))).reshape(-1)[:-n_cert]
    viol_le = np.asarray(nlp.g_le(*vals)).reshape(-1)
    viol_q = np.concatenate([lo - q, q - hi])
    violation = float(
        max(np.max(viol_eq, initial=0.0), np.max(viol_le, initial=0.0), viol_q.max(), 0.0)
    )
    return residual, violation


def solve_stage(
    problem: PostureProblem, nlp: StageNLP, start: StageStart, settings: NLPSettings
) -> StageResult:
    """Solve a stage with IPOPT from ``start`` (slacks from 0); an unconverged solve reports
    its last iterate."""
    opti, (qv, cdv, sv, zv) = _opti(problem, nlp, settings)
    opti.set_initial(qv, start.q)
    if nlp.num_cd:
        opti.set_initial(cdv, start.cd)
    opti.set_initial(zv, nlp.certificate.pack(start.cert))
    if nlp.num_slack:
        opti.set_initial(sv, np.zeros(nlp.num_slack))
    opti.solver("ipopt", {"expand": True, "print_time": False}, dict(settings.ipopt))
    t0 = time.perf_counter()
    try:
        value = opti.solve().value
    except RuntimeError:  # not converged: report the last iterate
        value = opti.debug.value
    dt = time.perf_counter() - t0
    stats = opti.stats()

    def get(v: ca.MX, n: int) -> NDArray[np.float64]:
        return np.asarray(value(v), dtype=float).reshape(-1) if n else np.zeros(0)

    vals = [get(qv, 1), get(cdv, nlp.num_cd), get(sv, nlp.num_slack), get(zv, 1)]
    residual, violation = _evaluate(problem, nlp, vals)
    return StageResult(*vals, time_s=dt, stats=stats, residual=residual,
                       violation=violation)
