"""Phase 2 of Sec. 5.5.2: the SOS multipliers of every knot by semidefinite programming.

At fixed contacts and wrench the certificate of Eq. (5.19) (``l0 = 1``, the layout of
:class:`~cwslib.walls.certificate.CertificateLayout`) is linear in ``eps``, ``l1`` and the
Gram matrices; :func:`certificate_sdp` maximizes ``eps`` (cvxpy + Clarabel).
:func:`backed_off_certificate` then fixes ``eps`` to a fraction of that best value (0.9 in
the thesis code) and maximizes the smallest eigenvalue ``t`` shared by all Gram matrices
(``M = P + t I``, ``P >= 0``), so that the factors ``N`` of the warm start (Eq. 5.21) are
well conditioned.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from cwslib.errors import SolverError
from cwslib.sos import solve_sdp
from cwslib.walls.certificate import CertificateLayout, GramCertificate, KnotWrenchData

__all__ = ["certificate_sdp", "backed_off_certificate", "ray_map", "vertex_map"]


def ray_map(layout: CertificateLayout, ray: np.ndarray) -> sp.csr_matrix:
    """``vec(L2) -> `` coefficients of ``l2 (a^T v)`` for a ray ``v``."""
    M = sp.csr_matrix(layout.XG_ray[0].shape)
    for k in range(6):
        if ray[k] != 0.0:
            M = M + ray[k] * layout.XG_ray[k]
    return M.tocsr()


def vertex_map(layout: CertificateLayout, vertex: np.ndarray) -> sp.csr_matrix:
    """``vec(L4) -> `` coefficients of ``l4 (a^T vbar + b)`` for a vertex ``vbar``."""
    M = layout.XG_bnd[6].copy()
    for k in range(6):
        if vertex[k] != 0.0:
            M = M + vertex[k] * layout.XG_bnd[k]
    return M.tocsr()


def _gram_names(num_rays: int, num_vertices: int, bounded: bool) -> list[str]:
    names = [f"l2_{r}" for r in range(num_rays)]
    if bounded:
        names += ["l3"] + [f"l4_{j}" for j in range(num_vertices)]
    return names + ["main"]


def _solve(
    layout: CertificateLayout,
    data: KnotWrenchData,
    eps_fixed: float | None,
    solver: str,
) -> GramCertificate:
    verts = data.vertices
    names = _gram_names(len(data.rays), len(verts), layout.bounded)
    sizes = {n: len(layout.ray_basis) for n in names if n.startswith("l2")}
    sizes.update({n: len(layout.bnd_basis) for n in names if n[:2] in ("l3", "l4")})
    sizes["main"] = len(layout.main_basis)
    centred = eps_fixed is not None
    t = cp.Variable(name="t") if centred else None
    P = {n: cp.Variable((s, s), PSD=True, name=n) for n, s in sizes.items()}

    def vec(name: str) -> cp.Expression:
        M = P[name] + t * np.eye(sizes[name]) if centred else P[name]
        return cp.vec(M, order="F")

    eps = cp.Variable(name="eps") if eps_fixed is None else eps_fixed
    l1 = cp.Variable(len(layout.l1_monomials), name="l1")
    e0 = np.zeros(layout.num_monomials)
    e0[layout.i_const] = 1.0
    terms = [layout.target(data.wrench) - e0 * eps - layout.l1_map(data.S) @ l1]
    for r, ray in enumerate(data.rays):
        terms.append(-(ray_map(layout, ray) @ vec(f"l2_{r}")))
    if layout.bounded:
        terms.append(-(layout.XG_bnd[6] @ vec("l3")))
        for j, v in enumerate(verts):
            terms.append(-(vertex_map(layout, v) @ vec(f"l4_{j}")))
    cons = [sum(terms) == layout.G_main @ vec("main")]
    if centred:
        cons.append(t <= 1.0)
        problem = cp.Problem(cp.Maximize(t), cons)
    else:
        problem = cp.Problem(cp.Maximize(eps), cons)
    status, dt = solve_sdp(problem, solver)
    if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        what = "centring the multipliers" if centred else "maximizing eps"
        raise SolverError("certificate_sdp", status, what)
    grams = {}
    for n in names:
        M = np.asarray(P[n].value, dtype=float)
        if centred:
            M = M + float(t.value) * np.eye(sizes[n])
        grams[n] = 0.5 * (M + M.T)
    return GramCertificate(
        eps=float(eps_fixed if eps_fixed is not None else eps.value),
        l1=np.asarray(l1.value, dtype=float).reshape(-1),
        grams=grams,
        status=status,
        solve_time_s=dt,
    )


def certificate_sdp(
    layout: CertificateLayout, data: KnotWrenchData, solver: str = "CLARABEL"
) -> GramCertificate:
    """Maximize the certified margin of one knot, Eq. (5.19) with ``l0 = 1``.

    Returns
    -------
    GramCertificate
        ``eps`` over ``m g`` (the frame's force unit) and every Gram matrix.

    Raises
    ------
    SolverError
        When the SDP is not solved.
    """
    return _solve(layout, data, None, solver)


def backed_off_certificate(
    layout: CertificateLayout,
    data: KnotWrenchData,
    backoff: float = 0.9,
    solver: str = "CLARABEL",
) -> tuple[GramCertificate, float]:
    """The thesis's phase 2: best ``eps``, then a centred certificate at ``backoff`` of it.

    For a negative best value the target is ``eps* - (1 - backoff) |eps*|``.

    Returns
    -------
    (GramCertificate, float)
        The centred certificate (``eps`` = the target) and the best ``eps``.
    """
    best = certificate_sdp(layout, data, solver)
    target = best.eps - (1.0 - backoff) * abs(best.eps)
    try:
        cert = _solve(layout, data, target, solver)
    except SolverError:
        cert = best
    cert.solve_time_s += best.solve_time_s
    return cert, best.eps
