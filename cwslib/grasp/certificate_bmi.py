"""The certificate BMI of Eq. (5.41a) / (5.42a) in the contacts (thesis Sec. 5.3.4-5.3.5).

With the SOS multipliers ``l2`` (``l3``) of a certificate fixed, Eq. (5.41a) (linearized cones,
unit-length edges) or Eq. (5.42a) (second-order cones) is bilinear in the contact points
``p_i`` and cone axes ``c_i`` (through the wrenches ``[e; L p' x e]`` of the normalized frame
``p = centre + L p'``) and in ``l0 eps``. :func:`build_certificate_bmi` poses it as a
:class:`cwslib.bmi.BMIProblem`, the step 2 of Algorithm 1
(:mod:`cwslib.grasp.alternation`, ``eps`` a variable) and the feasibility problem of
Algorithm 2 (:mod:`cwslib.grasp.bisection`, ``eps`` fixed, ``l0`` free). Conventions are
those of :mod:`cwslib.grasp.sos_bound` (whitened wrench frame, torques about the object's
centre); the contacts are parametrized as in :mod:`cwslib.grasp.synthesis`
(:func:`~cwslib.grasp.synthesis.add_contact_variables`: quaternion cones, surface equations,
Eq. 5.34-5.36 for polyhedra).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from cwslib.bmi import BMIProblem
from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact, friction_cone_edges
from cwslib.geometry import skew_expr, tangent_basis
from cwslib.grasp.sos_bound import (
    NVARS,
    GraspSOSCertificate,
    add_certificate,
    linear_form,
    quadratic_form,
)
from cwslib.grasp.synthesis import (
    ContactVariables,
    add_contact_variables,
    characteristic_length,
)
from cwslib.polyhedron import ConvexPolyhedron
from cwslib.sos import Polynomial, SOSProgram

__all__ = [
    "MULTIPLIER_MODES",
    "build_certificate_bmi",
    "edge_multiplier_products",
    "incumbent_point",
]

MULTIPLIER_MODES = ("fixed", "scaled", "scaled_diagonal", "full")
"""How the edge multipliers ``l2_ij`` enter the certificate BMI (:func:`build_certificate_bmi`).

* ``"fixed"``: the incumbent certificate's ``l2_ij`` (step 2 of Algorithm 1; the *reduced*
  Algorithm 2);
* ``"scaled"``: ``l2_ij = s_ij l2_ij^ref`` (``s_ij >= 0``) searched jointly with the contacts
  (the products ``s_ij v~_ij`` lifted, one 8 x 8 block per edge): the certificate's multipliers
  re-weighted, the lightest joint search;
* ``"scaled_diagonal"``: ``l2_ij = s_ij l2_ij^ref + m^T diag(d_ij) m`` (``s, d >= 0``,
  ``m = [1; a~; b]``), searched jointly with the contacts: the products ``s_ij v~_ij`` and
  ``d_ij v~_ij`` are lifted, one 16 x 16 PSD block per edge;
* ``"full"``: ``l2_ij = s_ij l2_ij^ref + m^T Q_ij m`` with a full PSD Gram ``Q_ij`` (the thesis'
  joint search, Algorithm 2): one 44 x 44 block per edge.
"""


def _edge_terms(
    prob: BMIProblem, cv: ContactVariables, Qh: NDArray[np.float64], L: float
) -> list[Polynomial]:
    """``v~_ij^T a~ + b`` with ``v~_ij = Q_w^(1/2) [e_ij; L p' x e_ij]`` (Eq. 5.41a)."""
    terms = []
    for e in cv.edges:
        v = Qh @ cp.hstack([e, L * prob.cross(cv.p, e)])
        terms.append(linear_form(v))
    return terms


def _gram_entries(
    prob: BMIProblem, name: str, mode: str
) -> tuple[list[tuple[cp.Expression, Polynomial]], list[cp.Constraint]]:
    """Entries ``q`` of a Gram matrix of ``m = [1; a~; b]`` with the monomial ``m_k m_l`` each.

    Diagonal (``q >= 0``) or full symmetric (``Q >= 0``); returns ``[(q_kl, (2 - d_kl) m_k
    m_l)]`` and the constraints making ``m^T Q m`` SOS.
    """
    n = NVARS + 1

    def mono(k: int, j: int) -> Polynomial:  # m^T E m, E = e_k e_j^T + e_j e_k^T
        q = np.zeros((n, n))
        q[k, j] = q[j, k] = 1.0
        return Polynomial.quadratic(q[1:, 1:], 2.0 * q[0, 1:], q[0, 0])

    if mode == "scaled":
        return [], []
    if mode == "scaled_diagonal":
        d = prob.variable(f"{name}_d", n, nonneg=True)
        return [(d[k], mono(k, k)) for k in range(n)], []
    pairs = [(k, j) for k in range(n) for j in range(k, n)]
    q = prob.variable(f"{name}_q", len(pairs))
    idx = {kl: t for t, kl in enumerate(pairs)}
    Q = cp.bmat([[q[idx[min(k, j), max(k, j)]] for j in range(n)] for k in range(n)])
    return [(q[idx[kl]], mono(*kl)) for kl in pairs], [Q >> 0]


def edge_multiplier_products(
    prob: BMIProblem,
    u: cp.Variable,
    Qh: NDArray[np.float64],
    l2_ref: Polynomial,
    name: str,
    mode: str,
) -> tuple[Polynomial, list[cp.Constraint]]:
    """``l2 (v~^T a~ + b)``, ``v~ = Q_w^(1/2) u``, ``l2 = s l2_ref + kappa m^T Q m``, searched
    jointly with the edge wrench ``u = [e; L p' x e]``.

    ``u`` is declared (entries of order one, so the rank gaps of the lifted blocks are on the
    scale of ``tol``); every product of a multiplier coefficient with an entry of ``u`` is a
    lifted BMI product (Algorithm 2: "the product of ``l_i(a, b)`` and ``c_i, p_i``",
    Sec. 5.3.4). ``kappa`` is the largest coefficient of ``l2_ref``, so ``s`` and ``Q`` are of
    order one too. Returns the polynomial and the SOS constraints on ``l2``.
    """
    kappa = float(np.max(np.abs(l2_ref.coeffs))) or 1.0
    s = prob.variable(f"{name}_s", nonneg=True)
    total = l2_ref * linear_form(Qh @ prob.product(s, u), s)
    entries, cons = _gram_entries(prob, name, mode)
    for q, mono in entries:
        total = total + (kappa * mono) * linear_form(Qh @ prob.product(q, u), q)
    return total, cons


def _soc_terms(
    prob: BMIProblem, cv: ContactVariables, Qh: NDArray[np.float64], L: float, mu: float
) -> tuple[list[cp.Constraint], Polynomial, Polynomial]:
    """``g_i`` (declared), ``a~^T g_i + b`` and the quadratic term of Eq. (5.42a).

    ``g = Q_w^(1/2) [c; L p' x c]``; the quadratic term is
    ``[a~; b]^T [[(1 + mu^2) g g^T - mu^2 H H^T, g], [g^T, 1]] [a~; b]`` with the lifted
    ``g g^T`` and ``H H^T = Q_w^(1/2) [[I, -L S], [L S, L^2 (tr(P) I - P)]] Q_w^(1/2)``,
    ``S = skew(p')``, ``P = p' p'^T`` (``H (I - c c^T) H^T = H H^T - g g^T`` for unit ``c``).
    """
    i = cv.index
    g = prob.variable(f"g{i}", 6)
    cv.declared[f"g{i}"] = g
    cons = [g == Qh @ cp.hstack([cv.axis, L * prob.cross(cv.p, cv.axis)])]
    lin = linear_form(g)
    GG = prob.bilinear(g, g)
    PP = prob.bilinear(cv.p, cv.p)
    S = skew_expr(cv.p)
    eye = np.eye(3)
    GGt = cp.bmat([[eye, -L * S], [L * S, L**2 * (cp.trace(PP) * eye - PP)]])
    HH = Qh @ GGt @ Qh
    M6 = (1.0 + mu * mu) * GG - mu * mu * HH
    M6 = 0.5 * (M6 + M6.T)
    M = cp.bmat(
        [
            [M6, cp.reshape(g, (6, 1), order="F")],
            [cp.reshape(g, (1, 6), order="F"), np.ones((1, 1))],
        ]
    )
    return cons, lin, quadratic_form(M)


def build_certificate_bmi(
    geometry: ContactGeometry,
    reference: Sequence[Contact],
    Qh: NDArray[np.float64],
    certificate: GraspSOSCertificate,
    *,
    eps: float | None = None,
    eps_floor: float | None = None,
    free_l0: bool = False,
    trust_radius: float | None = None,
    length: float | None = None,
    multipliers: str = "fixed",
) -> tuple[BMIProblem, list[ContactVariables], cp.Variable | None]:
    """The BMI of Eq. (5.41a) / (5.42a) in the contacts with the SOS multipliers fixed.

    Parameters
    ----------
    geometry : ContactGeometry
    reference : sequence of Contact
        The incumbent grasp (number of contacts, ``mu``, cone model, trust-region centre).
    Qh : ndarray
        ``Q_w^(1/2)`` (:func:`cwslib.grasp.sos_bound.whitening`).
    certificate : GraspSOSCertificate
        Supplies the fixed ``l2`` (``l3``) and, unless ``free_l0``, ``l0``.
    eps : float, optional
        Fixed level (Algorithm 2). When None, ``eps`` is a BMI variable (returned) with
        ``eps >= eps_floor`` (Algorithm 1, step 2).
    free_l0 : bool
        ``l0 = 1 + SOS`` free (needs a fixed ``eps``) instead of the certificate's.
    trust_radius : float, optional
        ``|p_i' - p_i'^ref| <= trust_radius`` in the normalized frame.
    length : float, optional
        ``L`` of the normalized frame.
    multipliers : {"fixed", "scaled_diagonal", "full"}
        How ``l2_ij`` enters (:data:`MULTIPLIER_MODES`); anything but ``"fixed"`` needs
        linearized cones (Algorithm 2's joint search with a fixed ``eps``; with ``eps`` a
        variable and ``l0`` fixed, ``l0 eps`` stays linear: Algorithm 1's step 2 with the
        multipliers re-weighted).

    Returns
    -------
    (BMIProblem, list of ContactVariables, eps variable or None)
    """
    reference = list(reference)
    if multipliers not in MULTIPLIER_MODES:
        raise ValueError(f"multipliers must be one of {MULTIPLIER_MODES}, got {multipliers!r}")
    joint = multipliers != "fixed"
    if joint and reference[0].num_edges is None:
        raise ValueError("joint multipliers need linearized cones")
    centre = np.asarray(geometry.centre, float)
    L = characteristic_length(geometry) if length is None else float(length)
    mu = reference[0].mu
    ne = reference[0].num_edges
    prob = BMIProblem()
    prog = SOSProgram(NVARS)
    cons: list[cp.Constraint] = []
    cvs: list[ContactVariables] = []
    lin_terms: list[Polynomial] = []
    quad_terms: list[Polynomial] = []
    products: list[Polynomial] = []
    for i, ref in enumerate(reference):
        cv, ci = add_contact_variables(prob, geometry, i, mu, ne, length=L)
        cons += ci
        if trust_radius is not None:
            p_ref = (ref.position - centre) / L
            cons.append(cp.norm(cv.p - p_ref, 2) <= trust_radius)
        if joint:
            for j, e in enumerate(cv.edges):
                u = prob.variable(f"u{i}_{j}", 6)
                cv.declared[f"u{i}_{j}"] = u
                cons.append(u == cp.hstack([e, L * prob.cross(cv.p, e)]))
                k = i * ne + j
                term, ck = edge_multiplier_products(
                    prob, u, Qh, certificate.l2[k], f"l2_{k}", multipliers
                )
                products.append(term)
                cons += ck
        elif ne is not None:
            lin_terms += _edge_terms(prob, cv, Qh, L)
        else:
            cg, lin, quad = _soc_terms(prob, cv, Qh, L, mu)
            cons += cg
            lin_terms.append(lin)
            quad_terms.append(quad)
        cvs.append(cv)
    eps_var: cp.Variable | None = None
    if eps is None:
        if free_l0:
            raise ValueError("free_l0 needs a fixed eps (l0 eps would be bilinear)")
        eps_var = prob.variable("eps")
        level: Any = eps_var
        if eps_floor is not None:
            cons.append(eps_var >= eps_floor)
    else:
        level = float(eps)
    add_certificate(
        prog,
        level,
        None if free_l0 else certificate.l0,
        lin_terms,
        quad_terms,
        l2=certificate.l2,
        l3=certificate.l3 if quad_terms else None,
        l0_floor=1.0,
        products=products,
    )
    prob.add_constraints(cons, prog.constraints)
    return prob, cvs, eps_var


def _quaternion(R: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unit quaternion ``(w, x, y, z)`` of a rotation matrix (the convention of
    :func:`cwslib.grasp.synthesis.quaternion_rotation`)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


def incumbent_point(
    geometry: ContactGeometry,
    contacts: Sequence[Contact],
    Qh: NDArray[np.float64],
    *,
    length: float | None = None,
    multipliers: str = "fixed",
) -> dict[str, NDArray[np.float64] | float]:
    """Values of the contact variables of :func:`build_certificate_bmi` at ``contacts``.

    The warm start of the certificate BMI (``solve_bmi(..., initial=...)``): normalized
    positions ``p_i'``, rotations ``R_i = [t1, t2, c]`` and quaternions ``z_i``, the
    polyhedron's offsets ``d_i = c_i^T p_i'`` (Eq. 5.34), the second-order ``c_i, g_i``, and
    for a joint search the edge wrenches ``u_ij = [e_ij; L p_i' x e_ij]`` with the multiplier
    scales ``s_ij = 1`` (the incumbent certificate itself); Gram entries start at zero.
    Keep only the names the BMI declares (``prob.variables``; e.g. an ellipsoid has no
    ``p_i``).
    """
    centre = np.asarray(geometry.centre, float)
    L = characteristic_length(geometry) if length is None else float(length)
    out: dict[str, NDArray[np.float64] | float] = {}
    for i, c in enumerate(contacts):
        p = (np.asarray(c.position, float) - centre) / L
        out[f"p{i}"] = p
        n = np.asarray(c.normal, float)
        if c.num_edges is None:
            out[f"c{i}"] = n
            out[f"g{i}"] = Qh @ np.r_[n, L * np.cross(p, n)]
            continue
        t1, t2, nn = tangent_basis(n, c.tangent)
        R = np.column_stack([t1, t2, nn])
        out[f"R{i}"], out[f"z{i}"] = R, _quaternion(R)
        if isinstance(geometry, ConvexPolyhedron):
            out[f"d{i}"] = float(nn @ p)
        if multipliers != "fixed":
            E0 = friction_cone_edges([0.0, 0.0, 1.0], c.mu, c.num_edges, [1.0, 0.0, 0.0])
            for j, e0 in enumerate(E0):
                e = R @ e0
                out[f"u{i}_{j}"] = np.r_[e, L * np.cross(p, e)]
                out[f"l2_{i * c.num_edges + j}_s"] = 1.0
    return out
