"""The posture optimization of Sec. 5.4: :func:`optimize_posture` (Eq. 5.46-5.50).

Maximize the SOS-certified support-region margin over the posture: a warm start from the SDP
certificate of the initial posture (:func:`cwslib.posture.certificate.support_region_sos_sdp`),
then the stages of :mod:`cwslib.posture.nlp` (exact; with facet-search contacts also elastic,
snapped to facets by :func:`cwslib.posture.stance.solve_stance`, and exact again), and the
evaluation of the best certified stage (:func:`cwslib.posture.result.posture_result`).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.errors import CWSError, SolverError
from cwslib.posture.certificate import (
    SupportRegionCertificate,
    default_frame,
    support_region_sos_sdp,
)
from cwslib.posture.nlp import NLPSettings, StageResult, StageStart, build_stage, solve_stage
from cwslib.posture.problem import PostureProblem
from cwslib.posture.result import PostureResult, exact_margin, posture_result
from cwslib.posture.stance import solve_stance

__all__ = ["WarmStart", "optimize_posture", "run_stages", "snap_to_facets", "warm_start"]


@dataclass
class WarmStart:
    """What every stage shares: the normalized frame (fixed from the initial contacts) and
    the initial point of the first stages.

    Attributes
    ----------
    origin, scale
        Normalized frame of the certificate.
    start : StageStart
        ``q0``, its facet planes and the warm-start SDP certificate.
    initial_eps, initial_margin : float
        SDP certificate (with ``min_eig``) and exact margin of ``q0``.
    """

    origin: NDArray[np.float64]
    scale: float
    start: StageStart
    initial_eps: float
    initial_margin: float


def _initial_planes(
    problem: PostureProblem, normals: Sequence[ArrayLike] | None
) -> NDArray[np.float64]:
    """Facet planes at ``q0``: the facets of the contacts, or the given normals ``c`` with
    ``d = -c^T p(q0)``."""
    q0 = np.asarray(problem.q0, dtype=float)
    cd0 = problem.facet_planes(q0)
    if normals is None or not cd0.size:
        return cd0
    P0 = [
        p[0]
        for p, c in zip(problem.contact_points(q0, normals), problem.contacts, strict=True)
        if c.is_facet_search
    ]
    for k, (n, p) in enumerate(zip(normals, P0, strict=True)):
        n = np.asarray(n, dtype=float) / np.linalg.norm(n)
        cd0[4 * k : 4 * k + 4] = [*n, -n @ p]
    return cd0


def _sdp(
    problem: PostureProblem,
    q: NDArray[np.float64],
    origin: NDArray[np.float64],
    scale: float,
    settings: NLPSettings,
    normals: Sequence[ArrayLike] | None = None,
) -> SupportRegionCertificate:
    """The warm-start SDP certificate (``M >= min_eig I``) of the contacts at ``q``."""
    return support_region_sos_sdp(
        problem.contacts_at(q, normals),
        problem.mass,
        problem.com(q)[:2],
        origin=origin,
        scale=scale,
        min_eig=settings.min_eig,
        degree=settings.degree,
    )


def warm_start(
    problem: PostureProblem,
    settings: NLPSettings,
    initial_normals: Sequence[ArrayLike] | None = None,
) -> WarmStart:
    """Normalized frame, exact margin and SDP certificate of ``problem.q0`` (the certificate
    of ``initial_normals`` instead when given and its SDP succeeds).

    Raises
    ------
    SolverError
        When the SDP at ``q0`` fails.
    """
    q0 = np.asarray(problem.q0, dtype=float).copy()
    contacts0 = problem.contacts_at(q0)
    origin, scale = default_frame(contacts0)
    margin0 = exact_margin(contacts0, problem.mass, problem.com(q0))
    cert0 = _sdp(problem, q0, origin, scale, settings)
    initial_eps = cert0.eps
    if initial_normals is not None:
        try:
            cert0 = _sdp(problem, q0, origin, scale, settings, initial_normals)
        except SolverError:
            pass
    start = StageStart(q0, _initial_planes(problem, initial_normals), cert0)
    return WarmStart(origin, scale, start, initial_eps, margin0)


def snap_to_facets(
    problem: PostureProblem, elastic: StageResult, warm: WarmStart, settings: NLPSettings
) -> StageStart | None:
    """Feasible restart after the elastic stage: every facet-search contact goes to the
    admissible facet whose normal is closest to its elastic plane ``c``, at the point of that
    facet's shrunk region nearest to its elastic position (:func:`solve_stance`), with the SDP
    certificate of that stance. ``None`` when the stance or the SDP fails."""
    q1 = elastic.q
    pts = problem.contact_points(q1, elastic.normals)
    targets, planes = {}, []
    k = 0
    for spec, P in zip(problem.contacts, pts, strict=True):
        if not spec.is_facet_search:
            continue
        poly = spec.surface
        c = elastic.normals[k]
        k += 1
        score = poly.facet_normals @ c
        score[poly.facet_normals[:, 2] < spec.min_normal_z] = -np.inf
        j = int(np.argmax(score))
        targets[spec.frame] = poly.project_to_facet(P[0], j, admissible=True)
        planes += [*poly.facet_normals[j], -poly.facet_offsets[j]]
    try:
        q = solve_stance(problem, targets, com_xy=problem.com(q1)[:2], q_ref=q1, q_init=q1)
        cert = _sdp(problem, q, warm.origin, warm.scale, settings)
    except (SolverError, CWSError):
        return None
    return StageStart(q, np.array(planes), cert)


def run_stages(
    problem: PostureProblem, settings: NLPSettings, warm: WarmStart
) -> tuple[list[StageResult], list[StageResult]]:
    """The exact stage from ``q0``; with facet-search contacts and a ``facet_relaxation``
    also the elastic stage and the exact stage from its snapped stance. Returns every stage
    and the candidates (the exact ones)."""
    exact = build_stage(problem, warm.origin, warm.scale, settings)
    stages = [solve_stage(problem, exact, warm.start, settings)]
    candidates = [stages[0]]
    if settings.facet_relaxation is not None and any(c.is_facet_search for c in problem.contacts):
        elastic_nlp = build_stage(problem, warm.origin, warm.scale, settings, elastic=True)
        elastic = solve_stage(problem, elastic_nlp, warm.start, settings)
        stages.append(elastic)
        start = snap_to_facets(problem, elastic, warm, settings)
        if start is not None:
            stages.append(solve_stage(problem, exact, start, settings))
            candidates.append(stages[-1])
    return stages, candidates


def optimize_posture(
    problem: PostureProblem,
    *,
    posture_weight: float = 1e-3,
    certificate_weight: float = 1e-6,
    z_bound: float | None = 50.0,
    min_eig: float = 1e-4,
    degree: int = 1,
    factor: str = "triangular",
    max_iter: int = 300,
    tol: float = 1e-7,
    max_cpu_time: float = 120.0,
    recertify: bool = True,
    initial_normals: Sequence[ArrayLike] | None = None,
    facet_relaxation: float | None = 1.0,
    print_level: int = 0,
    ipopt_options: dict[str, Any] | None = None,
) -> PostureResult:
    """Maximize the certified support region margin over the posture, Sec. 5.4 (Eq. 5.46-5.50).

    Decision variables: the configuration ``q``; for every facet-search contact a plane
    ``(c, d)`` (Eq. 5.34-5.36); the certificate's ``eps``, ``l1`` and one Gram factor ``N``
    per SOS polynomial, each Gram written ``N N^T`` (Eq. 5.21). Constraints: unit quaternion,
    joint limits, contacts on their surfaces (aligned soles, regions), clearance of listed
    frames above the ground, minimum frame distances, and the coefficient matching of
    Eq. (5.48) with contact positions, normals and CoM from the forward kinematics. Objective:
    ``max eps - posture_weight |q - q0|^2`` (plus the small ``certificate_weight`` term).

    The NLP is warm-started at ``q0`` with the SDP certificate of that posture
    (:func:`support_region_sos_sdp`, factored by :func:`gram_factor`), so the initial point is
    feasible for the certificate. The normalized frame (origin, length) is fixed from the
    initial contacts.

    Parameters
    ----------
    problem : PostureProblem
    posture_weight : float
        Weight of the posture regularization (per rad^2 / m^2; the objective's eps is in
        units of the normalized length).
    min_eig : float
        Conditioning of the main Gram matrix (normalized frame): the warm-start SDP imposes
        ``M >= min_eig I`` and the NLP keeps the diagonal of its triangular factor
        ``>= sqrt(min_eig)``, so ``N`` stays invertible and the coefficient-matching
        equalities keep full rank (with a singular ``N`` the Jacobian of ``N N^T`` loses rank
        and IPOPT stalls). Costs about ``min_eig`` (normalized) of certified margin.
    degree : int
        Half degree of the multipliers (:class:`SupportCertificateLayout`): 1 = quadratic, as in
        the thesis; 2 is tighter with bounded contacts (a larger NLP).
    factor : {"triangular", "full"}
        Gram factor parametrization (Eq. 5.21 uses triangular).
    max_iter, tol, max_cpu_time, print_level, ipopt_options
        IPOPT settings.
    recertify : bool
        Also solve the SDP at the solution's contacts (:attr:`PostureResult.eps_sdp`).
    initial_normals : sequence of array_like, optional
        Initial planes ``c`` of the facet-search contacts (in order; ``d = -c^T p(q0)``),
        also used for the warm-start certificate. By default the facet nearest each contact.
    facet_relaxation : float or None
        Facet switching for facet-search contacts. With hard constraints the admissible
        ``(p, c)`` of different facets are disconnected (going from one facet to the next
        means crossing an edge, which is outside ``P_s``), so IPOPT started on a facet stays
        on it. Besides the exact NLP from ``q0``, an elastic NLP is solved where Eq. (5.36)
        of contact ``k`` has a slack ``s_k >= 0`` costing ``facet_relaxation * s_k``
        (``s`` in metres, against ``eps`` in normalized units), so a foot can cross an edge
        when that pays (as in an SQP solver's elastic mode); every contact is then snapped
        to the facet nearest its elastic plane (:func:`solve_stance`, SDP warm start) and the
        exact NLP is solved again from there. The better certified of the two exact
        solutions is returned (see :attr:`PostureResult.stages`). ``None``: exact NLP only.
    certificate_weight : float
        Weight of ``|z|^2`` on the certificate's ``l1`` and Gram factors (keeps the
        non-unique factors from drifting; ``0`` to disable).
    z_bound : float or None
        Box bound on the entries of ``l1`` and of the Gram factors.

    Returns
    -------
    PostureResult
        ``eps`` (certified, NLP) and ``margin`` (exact, recomputed); ``eps <= margin`` up to
        the NLP's constraint tolerance when :attr:`PostureResult.certified`.

    Raises
    ------
    SolverError
        When the warm-start SDP at ``q0`` fails (e.g. no static equilibrium at ``q0``).
    """
    t_start = time.perf_counter()
    ipopt: dict[str, Any] = {
        "print_level": print_level,
        "sb": "yes",
        "max_iter": max_iter,
        "tol": tol,
        "max_cpu_time": max_cpu_time,
    }
    ipopt.update(ipopt_options or {})
    settings = NLPSettings(posture_weight=posture_weight, certificate_weight=certificate_weight,
                           z_bound=z_bound, min_eig=min_eig, degree=degree, factor=factor,
                           facet_relaxation=facet_relaxation, ipopt=ipopt)
    warm = warm_start(problem, settings, initial_normals)
    stages, candidates = run_stages(problem, settings, warm)
    final = max(candidates, key=lambda st: st.quality)
    return posture_result(
        problem, final, stages, scale=warm.scale, initial_eps=warm.initial_eps,
        initial_margin=warm.initial_margin, degree=degree, recertify=recertify, t_start=t_start,
    )
