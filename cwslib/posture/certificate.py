"""The support-region SOS certificate at fixed contacts as one SDP, Eq. (5.46)-(5.50).

:func:`support_region_sos_sdp` maximizes the certified margin ``eps`` with cvxpy + Clarabel
over the multipliers of :class:`cwslib.posture.layout.SupportCertificateLayout`, in the normalized
frame of :func:`default_frame` (origin near the contacts, lengths divided by ``L``, forces by
``m g``), and returns every Gram matrix in a :class:`SupportRegionCertificate`.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.errors import EmptyContactSetError, SolverError
from cwslib.geometry import GRAVITY
from cwslib.posture.layout import SupportCertificateLayout
from cwslib.solvers import solve_accepting_inaccurate

__all__ = ["SupportRegionCertificate", "default_frame", "support_region_sos_sdp"]


def _normalized_rays(
    contacts: Sequence[Contact], origin: NDArray, scale: float
) -> NDArray[np.float64]:
    """Rays ``[e; (p - o) / L x e]`` of the unbounded contacts, contact by contact (R, 6)."""
    rays = []
    for c in contacts:
        if c.is_bounded:
            continue
        p = (c.position - origin) / scale
        for e in c.edges:
            rays.append(np.concatenate([e, np.cross(p, e)]))
    return np.array(rays).reshape(-1, 6)


def _normalized_vertices(
    contacts: Sequence[Contact], origin: NDArray, scale: float, mg: float
) -> NDArray[np.float64]:
    """Nonzero vertices of the Minkowski sum of the bounded polytopes (Eq. 5.12), forces / m g.

    Order: ``itertools.product`` over (zero vertex, edge 1, ..., edge n_e) of each bounded
    contact, the all-zero combination dropped.
    """
    per = []
    for c in contacts:
        if not c.is_bounded:
            continue
        p = (c.position - origin) / scale
        v = [np.concatenate([e, np.cross(p, e)]) * (c.max_force / mg) for e in c.edges]
        per.append([np.zeros(6), *v])
    out = [np.sum(combo, axis=0) for combo in itertools.product(*per)][1:] if per else []
    return np.array(out).reshape(-1, 6)


def default_frame(contacts: Sequence[Contact]) -> tuple[NDArray[np.float64], float]:
    """Normalized frame of the certificate: origin ``o`` at the contacts' centroid, length
    ``L`` their largest distance to it (at least 5 cm)."""
    P = np.array([c.position for c in contacts])
    origin = P.mean(axis=0)
    scale = max(float(np.max(np.linalg.norm(P - origin, axis=1))), 0.05)
    return origin, scale


# ============================================================================ the SDP
def _ray_map(lay: SupportCertificateLayout, g: NDArray, with_b: bool) -> sp.csr_matrix:
    """Gram of a multiplier -> coefficients of that multiplier times ``a^T g [+ b]``."""
    M = 0.0 * lay.XG[0]
    for k in range(6):
        if g[k] != 0.0:
            M = M + g[k] * lay.XG[k]
    if with_b:
        M = M + lay.XG[6]
    return sp.csr_matrix(M)


def _certificate_sdp(
    lay: SupportCertificateLayout,
    rays: NDArray[np.float64],
    verts: NDArray[np.float64],
    r: NDArray[np.float64],
    min_eig: float,
) -> tuple[cp.Problem, cp.Variable, cp.Variable, dict[str, cp.Variable]]:
    """``max eps`` s.t. Eq. (5.48) is ``m^T M m`` with ``M >= min_eig I`` and the multipliers
    ``l2`` (one per ray), ``l3``, ``l4`` (one per vertex) SOS, Eq. (5.50); normalized frame,
    CoM ``r``. Returns the problem, ``eps``, ``l1`` and the Gram variables by name."""
    nv = lay.nvars
    bounded = lay.bounded
    eps = cp.Variable(name="eps")
    l1 = cp.Variable(len(lay.l1_monomials), name="l1")
    n1 = lay.mult_size
    grams: dict[str, cp.Variable] = {}
    t = np.zeros(lay.num_monomials)
    t[lay.i_fz] = 1.0
    t[lay.i_tx] = r[1]
    t[lay.i_ty] = -r[0]
    if bounded:
        t[lay.i_b] = 1.0
    e_const = np.zeros(lay.num_monomials)
    e_const[lay.i_const] = 1.0
    expr = t - e_const * eps - lay.P_norm @ l1
    terms = []
    for k, g in enumerate(rays):
        L2 = grams[f"l2_{k}"] = cp.Variable((n1, n1), PSD=True, name=f"l2_{k}")
        terms.append(_ray_map(lay, np.pad(g, (0, nv - 6)), False) @ cp.vec(L2, order="F"))
    if bounded:
        L3 = grams["l3"] = cp.Variable((n1, n1), PSD=True, name="l3")
        terms.append(lay.XG[6] @ cp.vec(L3, order="F"))
        for j, v in enumerate(verts):
            L4 = grams[f"l4_{j}"] = cp.Variable((n1, n1), PSD=True, name=f"l4_{j}")
            terms.append(_ray_map(lay, np.pad(v, (0, 1)), True) @ cp.vec(L4, order="F"))
    M = grams["main"] = cp.Variable((lay.main_size, lay.main_size), PSD=True, name="main")
    cons = [expr - sum(terms) == lay.G_main @ cp.vec(M, order="F")]
    if min_eig > 0:
        cons.append(M - min_eig * np.eye(lay.main_size) >> 0)
    return cp.Problem(cp.Maximize(eps), cons), eps, l1, grams


@dataclass
class SupportRegionCertificate:
    """Result of :func:`support_region_sos_sdp`.

    Attributes
    ----------
    eps : float
        Certified lower bound on the support region margin (metres, Eq. 5.45).
    status : str
        cvxpy status of the SDP.
    grams : dict of str to ndarray
        Gram matrices (normalized frame): ``"main"`` (Eq. 5.48), ``"l2_<r>"`` per wrench ray
        (contact by contact, edge by edge), and with bounded contacts ``"l3"`` (times ``b``)
        and ``"l4_<j>"`` per Minkowski-sum vertex (Eq. 5.50).
    l1 : ndarray
        Coefficients of the free multiplier ``l1`` (:attr:`SupportCertificateLayout.l1_monomials`).
    origin : ndarray, shape (3,)
        Origin ``o`` of the normalized frame.
    scale : float
        Length unit ``L`` of the normalized frame.
    solve_time_s : float
        Wall time of the solver call.
    """

    eps: float
    status: str
    grams: dict[str, NDArray[np.float64]] = field(repr=False)
    l1: NDArray[np.float64] = field(repr=False)
    origin: NDArray[np.float64] = field(repr=False)
    scale: float = 1.0
    solve_time_s: float = 0.0


def support_region_sos_sdp(
    contacts: Sequence[Contact],
    mass: float,
    com_xy: ArrayLike,
    *,
    origin: ArrayLike | None = None,
    scale: float | None = None,
    min_eig: float = 0.0,
    degree: int = 1,
    solver: str = "CLARABEL",
) -> SupportRegionCertificate:
    """SOS lower bound of the support region margin as one SDP, Eq. (5.46)-(5.50).

    The multiplier ``l0`` is fixed to 1 (Eq. 5.50 ``l0 - 1`` SOS holds trivially), so the
    certificate is linear in ``eps``, which the SDP maximizes. Multipliers ``l2`` (one per
    wrench ray), ``l3`` and ``l4`` (bounded contacts only) are SOS quadratics in
    ``(a_4, a_5)``, ``l1`` is free (see :class:`SupportCertificateLayout` for why these bases lose
    nothing against full quadratics in ``(a, b)``). The bound is valid up to the SDP
    solver's tolerance (Clarabel: it exceeded the exact margin by at most ~1e-7 relative on
    random stances).

    Parameters
    ----------
    contacts : sequence of Contact
        Linearized contacts; bounded ones (``max_force``) enter through the vertices of
        Eq. (5.12) and the indeterminate ``b`` (Eq. 5.46), otherwise Eq. (5.47) is used.
    mass : float
        Robot mass (kg).
    com_xy : array_like
        Horizontal CoM position (first two entries are used).
    origin, scale
        Normalized frame (default: the contacts' centroid and their largest distance to it,
        at least 5 cm). The certificate is invariant to them up to round-off.
    min_eig : float
        Require the main Gram matrix ``M >= min_eig I`` (normalized frame) instead of
        ``M >= 0``: a slightly weaker bound whose Gram matrix is well conditioned, used to
        warm-start the NLP (see :func:`optimize_posture`).
    degree : int
        Half degree of the multipliers (:class:`SupportCertificateLayout`); 1 = quadratic (Eq. 5.50
        as in the thesis).
    solver : str
        cvxpy SDP solver.

    Returns
    -------
    SupportRegionCertificate

    Raises
    ------
    SolverError
        When the SDP is infeasible, unbounded (no static equilibrium direction bounds the
        region) or fails.
    """
    contacts = list(contacts)
    if not contacts:
        raise EmptyContactSetError("the contact set is empty")
    if any(not c.is_linearized for c in contacts):
        raise NotImplementedError("support_region_sos_sdp needs linearized friction cones")
    if not mass > 0:
        raise ValueError(f"mass must be > 0, got {mass}")
    o_def, l_def = default_frame(contacts)
    o = o_def if origin is None else np.asarray(origin, dtype=float).reshape(3)
    L = l_def if scale is None else float(scale)
    mg = mass * float(-GRAVITY[2])
    r = (np.asarray(com_xy, dtype=float).reshape(-1)[:2] - o[:2]) / L
    rays = _normalized_rays(contacts, o, L)
    verts = _normalized_vertices(contacts, o, L, mg)
    bounded = len(verts) > 0
    lay = SupportCertificateLayout(bounded, degree)
    problem, eps, l1, grams = _certificate_sdp(lay, rays, verts, r, min_eig)
    # the solver's own defaults (not solver_options): the bounds of results/posture
    out = solve_accepting_inaccurate(problem, solver, options={})
    if out.status.startswith("solver error: "):
        raise SolverError("support_region_sos_sdp", "solver error",
                          out.status.removeprefix("solver error: "))
    dt = out.wall_time_s
    if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError("support_region_sos_sdp", str(problem.status), "maximizing eps")
    return SupportRegionCertificate(
        eps=float(eps.value) * L,
        status=str(problem.status),
        grams={k: np.asarray(v.value, dtype=float) for k, v in grams.items()},
        l1=np.asarray(l1.value, dtype=float).reshape(-1),
        origin=o,
        scale=L,
        solve_time_s=dt,
    )

