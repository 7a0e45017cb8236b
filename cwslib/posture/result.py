"""Result of the posture optimization (Sec. 5.4): :class:`PostureResult`.

:func:`posture_result` evaluates the selected stage of :func:`cwslib.posture.optimize_posture`:
its contacts, the exact support-region margin twice (:func:`exact_margin`, Eq. 5.45, and
:func:`hrep_margin` from the half-planes), and optionally the SDP bound at the solution.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cwslib.contacts import Contact
from cwslib.errors import CWSError, SolverError, UnboundedRegionError
from cwslib.margin import support_region_halfplanes, support_region_margin
from cwslib.posture.certificate import support_region_sos_sdp
from cwslib.posture.nlp import StageResult
from cwslib.posture.problem import PostureProblem

__all__ = ["PostureResult", "exact_margin", "hrep_margin", "posture_result"]


@dataclass
class PostureResult:
    """Result of :func:`optimize_posture`.

    Attributes
    ----------
    q : ndarray
        Optimized configuration.
    eps : float
        Support region margin certified by the NLP's SOS certificate (metres), Eq. (5.48).
    margin : float
        Exact support region margin at the solution (:func:`support_region_margin`).
    eps_sdp : float or None
        SOS bound re-certified by the SDP at the solution's contacts (if requested).
    initial_eps, initial_margin : float
        Warm-start SDP certificate (with ``min_eig``, so slightly below the plain SDP) and
        exact margin of the initial posture.
    contact_positions : list of ndarray
        Contact points per :class:`PostureContact`, shape (k, 3) each.
    contact_normals : list of ndarray
        Friction cone axis per contact (the searched facet normal for polyhedra).
    com : ndarray
        CoM at the solution.
    contacts : list of Contact
        The solution's contacts (those used for :attr:`margin`).
    status : str
        IPOPT return status.
    success : bool
        IPOPT reported success.
    iterations : int
        IPOPT iterations, summed over the stages.
    solve_time_s : float
        Wall time of the IPOPT solves (all stages).
    setup_time_s : float
        Wall time to build the NLP and the warm start (SDP included).
    certificate_residual : float
        Largest absolute coefficient mismatch of Eq. (5.48) at the solution.
    constraint_violation : float
        Largest violation of the kinematic and contact constraints.
    margin_hrep : float
        Second evaluation of the exact margin: the smallest normalized slack of the CoM in the
        support region's half-planes (:func:`cwslib.margin.support_region_halfplanes`), exact
        for a CoM inside the region (every valid half-plane contains the inscribed disc) and
        independent of the polygon's vertex enumeration.
    stages : list of dict
        Per IPOPT solve (elastic facet stage, then exact): status, iterations, time, eps.
    total_time_s : float
        Wall time of the whole call (SDPs, NLP construction and solves, re-evaluation).
    """

    q: NDArray[np.float64]
    eps: float
    margin: float
    eps_sdp: float | None
    initial_eps: float
    initial_margin: float
    contact_positions: list[NDArray[np.float64]]
    contact_normals: list[NDArray[np.float64]]
    com: NDArray[np.float64]
    contacts: list[Contact] = field(repr=False)
    status: str = ""
    success: bool = False
    iterations: int = 0
    solve_time_s: float = 0.0
    setup_time_s: float = 0.0
    certificate_residual: float = float("nan")
    constraint_violation: float = float("nan")
    margin_hrep: float = float("nan")
    stages: list[dict[str, Any]] = field(default_factory=list)
    total_time_s: float = 0.0

    @property
    def certified(self) -> bool:
        """IPOPT converged and the certificate and constraints hold to 1e-6, so :attr:`eps`
        is a valid lower bound of the margin (up to that tolerance)."""
        return (
            self.success and self.certificate_residual < 1e-6 and self.constraint_violation < 1e-6
        )


def hrep_margin(contacts: Sequence[Contact], mass: float, com: NDArray) -> float:
    """``min_i (h_i - G_i r) / |G_i|`` over the support region's half-planes ``G r <= h``."""
    try:
        G, h = support_region_halfplanes(contacts, mass)
    except UnboundedRegionError:
        return float("inf")
    except CWSError:
        return float("-inf")
    norms = np.linalg.norm(G, axis=1)
    keep = norms > 1e-12
    if np.any(~keep & (h < 0)):
        return float("-inf")
    if not np.any(keep):
        return float("inf")
    return float(np.min((h[keep] - G[keep] @ np.asarray(com)[:2]) / norms[keep]))


def exact_margin(contacts: Sequence[Contact], mass: float, com: NDArray) -> float:
    """:func:`support_region_margin`, ``+inf`` for an unbounded region (e.g. force closure)
    and ``-inf`` when no CoM is in static equilibrium."""
    try:
        return float(support_region_margin(contacts, mass, com))
    except UnboundedRegionError:
        return float("inf")
    except CWSError:
        return float("-inf")


def _stage_row(st: StageResult, final: StageResult, scale: float) -> dict[str, Any]:
    """One entry of :attr:`PostureResult.stages`."""
    return {
        "elastic": bool(st.s.size),
        "selected": st is final,
        "status": str(st.stats.get("return_status", "")),
        "iterations": int(st.stats.get("iter_count", 0)),
        "time_s": st.time_s,
        "eps": float(st.z[0]) * scale,
        "max_slack": float(np.max(st.s, initial=0.0)),
    }


def posture_result(
    problem: PostureProblem,
    final: StageResult,
    stages: Sequence[StageResult],
    *,
    scale: float,
    initial_eps: float,
    initial_margin: float,
    degree: int,
    recertify: bool,
    t_start: float,
) -> PostureResult:
    """Evaluate the selected stage ``final`` of ``stages``.

    Parameters
    ----------
    problem : PostureProblem
    final : StageResult
        The selected stage.
    stages : sequence of StageResult
        Every stage, in order.
    scale : float
        Length unit of the normalized frame (``eps = L z[0]``).
    initial_eps, initial_margin : float
        Warm-start certificate and exact margin of the initial posture.
    degree : int
        Half degree of the multipliers of the recertifying SDP.
    recertify : bool
        Solve the SDP at the solution's contacts (:attr:`PostureResult.eps_sdp`).
    t_start : float
        ``time.perf_counter()`` at the start of the optimization (setup and total times).
    """
    solve_time = sum(st.time_s for st in stages)
    setup = time.perf_counter() - t_start - solve_time
    q, mass = final.q, problem.mass
    normals_fs = final.normals
    contacts = problem.contacts_at(q, normals_fs)
    com = problem.com(q)
    margin = exact_margin(contacts, mass, com)
    eps_sdp = None
    if recertify:
        try:
            eps_sdp = support_region_sos_sdp(contacts, mass, com[:2], degree=degree).eps
        except (SolverError, CWSError):
            eps_sdp = float("nan")
    stats = final.stats
    return PostureResult(
        q=q,
        eps=float(final.z[0]) * scale,
        margin=float(margin),
        eps_sdp=eps_sdp,
        initial_eps=initial_eps,
        initial_margin=float(initial_margin),
        contact_positions=problem.contact_points(q, normals_fs),
        contact_normals=problem.contact_normals(q, normals_fs),
        com=com,
        contacts=contacts,
        status=str(stats.get("return_status", "")),
        success=bool(stats.get("success", False)),
        iterations=sum(int(st.stats.get("iter_count", 0)) for st in stages),
        solve_time_s=solve_time,
        setup_time_s=setup,
        certificate_residual=final.residual,
        constraint_violation=final.violation,
        margin_hrep=hrep_margin(contacts, mass, com),
        stages=[_stage_row(st, final, scale) for st in stages],
        total_time_s=time.perf_counter() - t_start,
    )
