"""Static posture optimization with an SOS certificate of the support-region margin (Sec. 5.4).

The support region margin (Eq. 5.45) is the radius of the largest horizontal disc about the
CoM projection inside the static support region (Eq. 5.43). With linearized friction cones it
is at least ``eps`` iff (Eq. 5.46)

    a^T v_ij >= 0,  b >= 0,  a^T vbar_j + b >= 0,  a_4^2 + a_5^2 = 1
        =>  (a_3 + a_4 r_y - a_5 r_x) m g + b >= eps m g,

with ``v_ij = [e_ij; p_i x e_ij]`` the wrench rays of the unbounded contacts (Eq. 5.11) and
``vbar_j`` the vertices of the Minkowski sum of the bounded contacts' polytopes (Eq. 5.12).
Without bounded contacts the indeterminate ``b`` disappears (Eq. 5.47). A sufficient condition
is the SOS certificate of Eq. (5.48)-(5.50) with ``l0 = 1``:

    (a_3 + a_4 r_y - a_5 r_x) + b - eps - l1 (a_4^2 + a_5^2 - 1) - sum l2_ij (a^T v_ij)
        - l3 b - sum l4_j (a^T vbar_j + b)   is SOS,                    (Eq. 5.48)

``l2, l3, l4`` SOS (Eq. 5.50) and ``l1`` free, quadratic as in the thesis. Only the part of
those quadratic bases that can be nonzero is kept (multipliers in ``(a_4, a_5)`` only, see
:class:`CertificateLayout`): 3 x 3 multiplier Grams and a 6 x 6 main Gram, with the same bound
as the full bases. Everything is written in a normalized frame: origin ``o`` (near the
contacts), lengths divided by ``L`` and forces by ``m g``, so ``r -> (r - o) / L`` and the
certified radius is ``L eps``.

Three layers:

* :func:`support_region_sos_sdp` -- the certificate at fixed contacts as one SDP
  (cvxpy + Clarabel), returning ``eps`` and every Gram matrix;
* :class:`CasadiSupportCertificate` -- the same polynomial identity with the contact
  positions, contact normals and CoM as casadi expressions, every Gram matrix written
  ``M = N N^T`` with ``N`` a (lower-triangular) decision matrix (Eq. 5.21), so the
  certificate becomes smooth equality constraints of a nonlinear program;
* :func:`optimize_posture` -- the posture NLP (casadi ``Opti`` + IPOPT): configuration ``q``
  (unit quaternion, joint limits), contacts from the forward kinematics on their surfaces
  (fixed planes, or convex polyhedra whose facet is searched with the supporting-hyperplane
  constraints Eq. 5.34-5.36), clearance of other frames above the ground, the certificate,
  and ``max eps``; warm-started from the SDP certificate of the initial posture. The exact
  margin is recomputed afterwards with :func:`cwslib.margin.support_region_margin`.

Two numerical devices, both documented at :func:`optimize_posture`: the main Gram factor keeps
a diagonal ``>= sqrt(min_eig)`` (with a singular factor the Jacobian of ``N N^T`` loses rank
and IPOPT stalls), and facet-search contacts get an elastic first stage (Eq. 5.36 relaxed with
penalized slacks) so that feet can move across stone edges to other facets.

:func:`solo12_flat_problem`, :func:`solo12_stepping_stones_problem` and
:func:`talos_hand_problem` build the scenarios of Sec. 5.4.2 (Solo-12 stands in for Little Dog,
TALOS for Atlas).
"""

from __future__ import annotations

import itertools
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import cvxpy as cp
import numpy as np
import pinocchio as pin
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact, friction_cone_edges
from cwslib.errors import CWSError, EmptyContactSetError, SolverError, UnboundedRegionError
from cwslib.geometry import GRAVITY, tangent_basis
from cwslib.grasp.geometry import ConvexPolyhedron
from cwslib.margin import support_region_halfplanes, support_region_margin
from cwslib.robots import CasadiKinematics, load_robot, robot_data_dir
from cwslib.sos import Monomial, monomial_basis

__all__ = [
    "SupportRegionCertificate",
    "support_region_sos_sdp",
    "CertificateLayout",
    "CasadiSupportCertificate",
    "gram_factor",
    "PlanarSurface",
    "PostureContact",
    "PostureProblem",
    "PostureResult",
    "optimize_posture",
    "solve_stance",
    "shortest_arc_rotation",
    "stepping_stone",
    "RobotContactSpec",
    "RobotSpec",
    "StonesSpec",
    "PatchSpec",
    "TerrainSpec",
    "data_path",
    "nominal_posture",
    "build_posture_problem",
]

_IDX_FZ, _IDX_TX, _IDX_TY = 2, 3, 4  # a_3, a_4, a_5 of Eq. (5.46) (0-based wrench indices)


# ============================================================================ polynomial maps
def _shift_map(src: Sequence[Monomial], e: Monomial, index: dict[Monomial, int]) -> sp.csr_matrix:
    """Sparse map from coefficients on ``src`` to those of ``x^e`` times that polynomial."""
    rows = [index[tuple(a + b for a, b in zip(m, e, strict=True))] for m in src]
    return sp.csr_matrix((np.ones(len(src)), (rows, range(len(src)))), shape=(len(index), len(src)))


def _gram_map(basis: Sequence[Monomial], index: dict[Monomial, int]) -> sp.csr_matrix:
    """Sparse map from ``vec(M)`` (column-major) to the coefficients of ``m^T M m``."""
    n = len(basis)
    rows = [
        index[tuple(a + b for a, b in zip(basis[i], basis[j], strict=True))]
        for j in range(n)
        for i in range(n)
    ]
    return sp.csr_matrix((np.ones(n * n), (rows, range(n * n))), shape=(len(index), n * n))


class CertificateLayout:
    """Monomial bookkeeping of the certificate Eq. (5.48)-(5.50), shared by SDP and NLP.

    Indeterminates ``x = (a_1, ..., a_6[, b])``. Write ``u = (a_4, a_5)`` (the torque
    directions of the CoM disc, Eq. 5.45) and ``y`` for the other indeterminates. The SOS
    multipliers ``l2, l3, l4`` are quadratic forms in ``[1, u]`` (3 x 3 Gram matrices), the
    main polynomial of Eq. (5.48) uses the Gram basis ``[1, u, u^2]`` (6 x 6) and the free
    ``l1`` has the monomials of degree <= 2 in ``u`` plus ``y_k``.

    This is what remains of the full quadratic bases ``[1; x]`` (multipliers) and degree <= 2
    (main) once the forced zeros are removed: every quartic term of Eq. (5.48) comes from
    ``l1 (|u|^2 - 1)``; an SOS polynomial's ``y_k^2`` and ``y_k^2 |u|^2`` coefficients must
    both be >= 0 while ``l1`` gives them opposite signs, so they vanish and so do all Gram
    rows of monomials containing ``y`` (which would also make ``M >= delta I`` infeasible).
    The ``y``-linear part of Eq. (5.48) then has to cancel on the circle ``|u| = 1``
    through ``l1``'s ``y_k`` terms: a force / yaw-moment balance with multipliers depending
    on the disturbance direction ``u``. The reduced bases gave the same bounds as the full
    ones (to the solver's tolerance) on flat, non-coplanar and bounded-hand stances. Rows
    are the monomials occurring in some term: ``u^alpha`` (degree <= 4) and ``y_k u^beta``
    (degree <= 2 in ``u``).

    ``degree = d`` generalizes this: multipliers of degree ``2 d`` in ``u`` (Gram basis
    ``u^{<=d}``), main Gram basis ``u^{<=d+1}``, ``l1`` with ``u^{<=2d}`` and
    ``y_k u^{<=2d-2}``. ``d = 1`` (quadratic multipliers, the thesis's choice) is exact to
    the solver's tolerance without bounded contacts; with a bounded hand it was up to 4 %
    below the exact margin, and ``d = 2`` closes most of that gap.

    Parameters
    ----------
    bounded : bool
        Whether bounded contacts exist (Eq. 5.46, with ``b``) or not (Eq. 5.47).
    degree : int
        Half degree ``d`` of the multipliers in ``u``.
    """

    def __init__(self, bounded: bool, degree: int = 1) -> None:
        if degree < 1:
            raise ValueError(f"degree must be >= 1, got {degree}")
        self.bounded = bool(bounded)
        self.degree = int(degree)
        self.nvars = nv = 7 if bounded else 6
        unit = [tuple(int(i == k) for i in range(nv)) for k in range(nv)]
        zero = (0,) * nv
        a4, a5 = unit[_IDX_TX], unit[_IDX_TY]

        def add(x: Monomial, y: Monomial) -> Monomial:
            return tuple(i + j for i, j in zip(x, y, strict=True))

        def u_monomials(deg: int) -> tuple[Monomial, ...]:
            return tuple(
                tuple(i if k == _IDX_TX else j if k == _IDX_TY else 0 for k in range(nv))
                for t in range(deg + 1)
                for i, j in ((t - s, s) for s in range(t + 1))
            )

        y = [unit[k] for k in range(nv) if k not in (_IDX_TX, _IDX_TY)]
        d = self.degree
        self.mult_basis: tuple[Monomial, ...] = u_monomials(d)
        self.mult_monomials = mm = u_monomials(2 * d)
        self.main_basis: tuple[Monomial, ...] = u_monomials(d + 1)
        self.l1_monomials: tuple[Monomial, ...] = u_monomials(2 * d) + tuple(
            add(yk, m) for yk in y for m in u_monomials(2 * d - 2)
        )
        support = {add(x, y) for x in self.main_basis for y in self.main_basis}
        support |= {add(m, u) for m in mm for u in unit}
        support |= {add(m, e) for m in self.l1_monomials for e in (zero, add(a4, a4), add(a5, a5))}
        self.monomials = tuple(m for m in monomial_basis(nv, 2 * d + 2) if m in support)
        index = {m: i for i, m in enumerate(self.monomials)}
        self.index = index
        #: Gram of a multiplier -> its coefficients (on :attr:`mult_monomials`).
        self.G_mult = _gram_map(self.mult_basis, {m: i for i, m in enumerate(mm)})
        #: Gram of the main polynomial -> coefficients.
        self.G_main = _gram_map(self.main_basis, index)
        #: ``X[k] @ c``: coefficients of ``x_k * l`` for a multiplier ``l`` with coefficients c.
        self.X = [_shift_map(mm, unit[k], index) for k in range(nv)]
        #: ``X[k] @ G_mult``: a multiplier Gram times ``x_k``.
        self.XG = [(X @ self.G_mult).tocsr() for X in self.X]
        l1m = self.l1_monomials
        #: ``P @ c``: coefficients of ``l1 * (a_4^2 + a_5^2 - 1)``.
        self.P_norm = (
            _shift_map(l1m, add(a4, a4), index)
            + _shift_map(l1m, add(a5, a5), index)
            - _shift_map(l1m, zero, index)
        ).tocsr()
        self.i_const = index[zero]
        self.i_fz, self.i_tx, self.i_ty = (index[unit[k]] for k in (_IDX_FZ, _IDX_TX, _IDX_TY))
        self.i_b = index[unit[6]] if bounded else None

    @property
    def num_monomials(self) -> int:
        """Number of coefficient-matching equalities."""
        return len(self.monomials)

    @property
    def mult_size(self) -> int:
        """Side of a multiplier Gram matrix."""
        return len(self.mult_basis)

    @property
    def main_size(self) -> int:
        """Side of the main Gram matrix."""
        return len(self.main_basis)

    def target(self, rx: Any, ry: Any, eps: Any) -> list[tuple[int, Any]]:
        """Nonzero coefficients of ``a_3 + a_4 r_y - a_5 r_x [+ b] - eps`` as (row, value)."""
        out = [(self.i_fz, 1.0), (self.i_tx, ry), (self.i_ty, -rx), (self.i_const, -eps)]
        if self.bounded:
            out.append((self.i_b, 1.0))
        return out


# ============================================================================ wrench data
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


def _default_frame(contacts: Sequence[Contact]) -> tuple[NDArray[np.float64], float]:
    P = np.array([c.position for c in contacts])
    origin = P.mean(axis=0)
    scale = max(float(np.max(np.linalg.norm(P - origin, axis=1))), 0.05)
    return origin, scale


# ============================================================================ the SDP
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
        Coefficients of the free multiplier ``l1`` (:attr:`CertificateLayout.l1_monomials`).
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
    ``(a_4, a_5)``, ``l1`` is free (see :class:`CertificateLayout` for why these bases lose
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
        Half degree of the multipliers (:class:`CertificateLayout`); 1 = quadratic (Eq. 5.50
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
    o_def, l_def = _default_frame(contacts)
    o = o_def if origin is None else np.asarray(origin, dtype=float).reshape(3)
    L = l_def if scale is None else float(scale)
    mg = mass * float(-GRAVITY[2])
    r = (np.asarray(com_xy, dtype=float).reshape(-1)[:2] - o[:2]) / L
    rays = _normalized_rays(contacts, o, L)
    verts = _normalized_vertices(contacts, o, L, mg)
    bounded = len(verts) > 0
    lay = CertificateLayout(bounded, degree)
    nv = lay.nvars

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

    def ray_map(g: NDArray, with_b: bool) -> sp.csr_matrix:
        M = 0.0 * lay.XG[0]
        for k in range(6):
            if g[k] != 0.0:
                M = M + g[k] * lay.XG[k]
        if with_b:
            M = M + lay.XG[6]
        return sp.csr_matrix(M)

    terms = []
    for k, g in enumerate(rays):
        L2 = grams[f"l2_{k}"] = cp.Variable((n1, n1), PSD=True, name=f"l2_{k}")
        terms.append(ray_map(np.pad(g, (0, nv - 6)), False) @ cp.vec(L2, order="F"))
    if bounded:
        L3 = grams["l3"] = cp.Variable((n1, n1), PSD=True, name="l3")
        terms.append(lay.XG[6] @ cp.vec(L3, order="F"))
        for j, v in enumerate(verts):
            L4 = grams[f"l4_{j}"] = cp.Variable((n1, n1), PSD=True, name=f"l4_{j}")
            terms.append(ray_map(np.pad(v, (0, 1)), True) @ cp.vec(L4, order="F"))
    M = grams["main"] = cp.Variable((lay.main_size, lay.main_size), PSD=True, name="main")
    cons = [expr - sum(terms) == lay.G_main @ cp.vec(M, order="F")]
    if min_eig > 0:
        cons.append(M - min_eig * np.eye(lay.main_size) >> 0)
    problem = cp.Problem(cp.Maximize(eps), cons)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=solver)
    except cp.error.SolverError as exc:
        raise SolverError("support_region_sos_sdp", "solver error", str(exc)) from None
    dt = time.perf_counter() - t0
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


# ============================================================================ Gram factors
def gram_factor(M: ArrayLike, kind: str = "triangular") -> NDArray[np.float64]:
    """A factor ``N`` with ``N N^T = M`` of a (numerically) PSD matrix, Eq. (5.21).

    ``M`` is symmetrized and its eigendecomposition ``V Lambda V^T`` clipped to
    ``Lambda >= 0``; ``N = V sqrt(Lambda)`` (``kind="full"``) or the lower-triangular ``L``
    of its LQ factorization ``V sqrt(Lambda) = L Q`` (``kind="triangular"``), so that
    ``L L^T = V Lambda V^T`` exactly (no regularization needed for singular ``M``), with a
    nonnegative diagonal (the Cholesky factor when ``M`` is definite). The thesis takes ``N``
    upper triangular; lower triangular is the same parametrization up to reversing the basis.
    """
    M = np.asarray(M, dtype=float)
    lam, V = np.linalg.eigh(0.5 * (M + M.T))
    F = V * np.sqrt(np.clip(lam, 0.0, None))
    if kind == "full":
        return F
    if kind != "triangular":
        raise ValueError(f"kind must be 'triangular' or 'full', got {kind!r}")
    _, R = np.linalg.qr(F.T)  # F^T = Q R  ->  F = R^T Q^T, R^T lower triangular
    s = np.where(np.diag(R) < 0, -1.0, 1.0)
    return R.T * s


def _dm(A: sp.spmatrix) -> ca.DM:
    return ca.DM(sp.csc_matrix(A))


class CasadiSupportCertificate:
    """The certificate Eq. (5.48)-(5.50) as casadi equalities, Grams ``M = N N^T`` (Eq. 5.21).

    The decision vector ``z`` (a casadi ``SX`` symbol, :attr:`z`) stacks ``eps`` (normalized),
    the coefficients of ``l1`` and the entries of every Gram factor ``N`` (lower triangle
    row by row for ``factor="triangular"``, all entries otherwise), in the order ``l2`` (one
    per ray), ``l3``, ``l4`` (one per vertex), ``main``. :meth:`residual` gives the
    coefficient-matching equalities ``coeffs(Eq. 5.48) - G_main vec(N N^T) = 0`` for wrench
    rays, vertices and CoM given as casadi expressions (in the normalized frame).

    Parameters
    ----------
    num_rays : int
        Wrench rays ``v_ij`` of the unbounded contacts.
    num_vertices : int
        Nonzero Minkowski-sum vertices ``vbar_j`` of the bounded contacts (0: Eq. 5.47).
    factor : {"triangular", "full"}
        Parametrization of ``N``.
    degree : int
        Half degree of the multipliers (:class:`CertificateLayout`).
    """

    def __init__(
        self, num_rays: int, num_vertices: int, factor: str = "triangular", degree: int = 1
    ) -> None:
        if factor not in ("triangular", "full"):
            raise ValueError(f"factor must be 'triangular' or 'full', got {factor!r}")
        self.num_rays = int(num_rays)
        self.num_vertices = int(num_vertices)
        self.factor = factor
        self.layout = lay = CertificateLayout(num_vertices > 0, degree)
        self._names = [f"l2_{k}" for k in range(num_rays)]
        if lay.bounded:
            self._names += ["l3"] + [f"l4_{j}" for j in range(num_vertices)]
        self._names.append("main")
        sizes = [lay.mult_size] * (len(self._names) - 1) + [lay.main_size]
        self._sizes = dict(zip(self._names, sizes, strict=True))
        self._nl1 = len(lay.l1_monomials)
        n_entries = [self._entries(n) for n in sizes]
        self.size = 1 + self._nl1 + int(sum(n_entries))
        self.z = ca.SX.sym("z_cert", self.size)
        self.eps = self.z[0]
        self.l1 = self.z[1 : 1 + self._nl1]
        self._slices: dict[str, slice] = {}
        k = 1 + self._nl1
        for name, ne in zip(self._names, n_entries, strict=True):
            self._slices[name] = slice(k, k + ne)
            k += ne
        self._G_mult = _dm(lay.G_mult)
        self._G_main = _dm(lay.G_main)
        self._XG = [_dm(m) for m in lay.XG]
        self._P = _dm(lay.P_norm)

    def _entries(self, n: int) -> int:
        return n * (n + 1) // 2 if self.factor == "triangular" else n * n

    def _index(self, n: int) -> tuple[NDArray, NDArray]:
        if self.factor == "triangular":
            return np.tril_indices(n)
        return np.unravel_index(np.arange(n * n), (n, n))

    def factor_matrix(self, name: str) -> ca.SX:
        """The factor ``N`` of Gram ``name`` as an SX matrix of :attr:`z`."""
        n = self._sizes[name]
        zz = self.z[self._slices[name]]
        rows, cols = self._index(n)
        N = ca.SX(n, n)
        for k, (i, j) in enumerate(zip(rows, cols, strict=True)):
            N[int(i), int(j)] = zz[k]
        return N

    def diagonal_indices(self, name: str) -> NDArray[np.int64]:
        """Positions in :attr:`z` of the diagonal entries of the factor ``N`` of ``name``."""
        rows, cols = self._index(self._sizes[name])
        return self._slices[name].start + np.flatnonzero(rows == cols)

    def gram_vec(self, name: str) -> ca.SX:
        """``vec(N N^T)`` (column-major) of Gram ``name``."""
        N = self.factor_matrix(name)
        return ca.vec(ca.mtimes(N, N.T))

    def residual(self, rays: ca.SX, vertices: ca.SX | None, r_xy: ca.SX) -> ca.SX:
        """Coefficient residual of Eq. (5.48), one entry per row of :class:`CertificateLayout`.

        Parameters
        ----------
        rays : SX, shape (num_rays, 6)
            ``[e; (p - o)/L x e]`` per row.
        vertices : SX, shape (num_vertices, 6), or None
            Minkowski-sum vertices, forces divided by ``m g``.
        r_xy : SX, shape (2,)
            Normalized horizontal CoM ``(r - o) / L``.
        """
        lay = self.layout
        nm = lay.num_monomials
        t = ca.SX.zeros(nm)
        for row, val in lay.target(r_xy[0], r_xy[1], self.eps):
            t[row] = t[row] + val
        res = t - ca.mtimes(self._P, self.l1)
        if self.num_rays:
            Y = ca.horzcat(*[self.gram_vec(f"l2_{k}") for k in range(self.num_rays)])
            for k in range(6):
                res = res - ca.mtimes(self._XG[k], ca.mtimes(Y, rays[:, k]))
        if lay.bounded:
            res = res - ca.mtimes(self._XG[6], self.gram_vec("l3"))
            Y4 = ca.horzcat(*[self.gram_vec(f"l4_{j}") for j in range(self.num_vertices)])
            for k in range(6):
                res = res - ca.mtimes(self._XG[k], ca.mtimes(Y4, vertices[:, k]))
            res = res - ca.mtimes(self._XG[6], ca.sum2(Y4))
        return res - ca.mtimes(self._G_main, self.gram_vec("main"))

    def pack(self, cert: SupportRegionCertificate) -> NDArray[np.float64]:
        """Initial value of :attr:`z` from an SDP certificate (Gram factors, Eq. 5.21)."""
        z = np.zeros(self.size)
        z[0] = cert.eps / cert.scale
        z[1 : 1 + self._nl1] = cert.l1
        for name in self._names:
            if name not in cert.grams:
                raise ValueError(f"the SDP certificate has no Gram matrix {name!r}")
            N = gram_factor(cert.grams[name], self.factor)
            rows, cols = self._index(self._sizes[name])
            z[self._slices[name]] = N[rows, cols]
        return z


# ============================================================================ surfaces, contacts
def shortest_arc_rotation(c: Any) -> Any:
    """Rotation taking ``e_z`` to the unit vector ``c`` by the shortest arc.

    ``R = I + K + K^2 / (1 + c_z)`` with ``K = [e_z x c]_x``; smooth except at ``c = -e_z``.
    Its columns ``(t1, t2, c)`` orient the friction cone of a contact whose normal ``c`` is a
    decision variable (facet search), the same frame as :func:`cwslib.geometry.tangent_basis`
    with ``tangent = t1``. Works on numpy arrays and casadi expressions.
    """
    if isinstance(c, ca.SX | ca.MX | ca.DM):
        K = ca.vertcat(ca.horzcat(0, 0, c[0]), ca.horzcat(0, 0, c[1]), ca.horzcat(-c[0], -c[1], 0))
        return ca.SX.eye(3) + K + ca.mtimes(K, K) / (1 + c[2])
    c = np.asarray(c, dtype=float).reshape(3)
    K = np.array([[0.0, 0.0, c[0]], [0.0, 0.0, c[1]], [-c[0], -c[1], 0.0]])
    return np.eye(3) + K + K @ K / (1.0 + c[2])


@dataclass(frozen=True)
class PlanarSurface:
    """A flat contact surface ``{x : n^T (x - x0) = 0}``, optionally limited to ``A x <= b``.

    Parameters
    ----------
    point : array_like, shape (3,)
        A point ``x0`` of the plane.
    normal : array_like, shape (3,)
        Unit normal pointing out of the surface, towards the robot: the friction cone axis of
        a contact on it (:attr:`cwslib.contacts.Contact.normal`).
    A, b : array_like, optional
        Admissible region of the contact points, world frame (e.g. the extent of a table).
    """

    point: NDArray[np.float64]
    normal: NDArray[np.float64]
    A: NDArray[np.float64] | None = None
    b: NDArray[np.float64] | None = None

    def __post_init__(self) -> None:
        n = np.asarray(self.normal, dtype=float).reshape(3)
        object.__setattr__(self, "normal", n / np.linalg.norm(n))
        object.__setattr__(self, "point", np.asarray(self.point, dtype=float).reshape(3))
        if (self.A is None) != (self.b is None):
            raise ValueError("give both A and b, or neither")
        if self.A is not None:
            A = np.asarray(self.A, dtype=float).reshape(-1, 3)
            b = np.asarray(self.b, dtype=float).reshape(-1)
            if len(A) != len(b):
                raise ValueError("A and b have different numbers of rows")
            object.__setattr__(self, "A", A)
            object.__setattr__(self, "b", b)

    @classmethod
    def horizontal(
        cls,
        height: float = 0.0,
        x: tuple[float, float] | None = None,
        y: tuple[float, float] | None = None,
    ) -> PlanarSurface:
        """The plane ``z = height`` (normal ``+z``), optionally limited to a box in x and y."""
        rows, rhs = [], []
        for axis, lim in ((0, x), (1, y)):
            if lim is not None:
                e = np.eye(3)[axis]
                rows += [e, -e]
                rhs += [lim[1], -lim[0]]
        A = np.array(rows) if rows else None
        b = np.array(rhs) if rows else None
        return cls(np.array([0.0, 0.0, height]), np.array([0.0, 0.0, 1.0]), A, b)

    def tangents(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """In-plane unit vectors ``(t1, t2)`` of :func:`cwslib.geometry.tangent_basis`."""
        t1, t2, _ = tangent_basis(self.normal)
        return t1, t2


def stepping_stone(
    centre_xy: ArrayLike,
    top_half: float = 0.03,
    bottom_half: float = 0.09,
    height: float = 0.05,
    shrink: float = 0.3,
    yaw: float = 0.0,
) -> ConvexPolyhedron:
    """A stepping stone: square frustum from ``z = 0`` to ``z = height`` (Sec. 5.4.2).

    The top facet is a square of half side ``top_half``, the four side facets slant down to a
    square of half side ``bottom_half`` on the ground; every facet's admissible region is
    shrunk by ``shrink`` (Fig. 5-4) for the supporting-hyperplane search, Eq. (5.34)-(5.36).
    """
    c = np.asarray(centre_xy, dtype=float).reshape(2)
    cz, sz = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[cz, -sz], [sz, cz]])
    sq = np.array([[1, 1], [1, -1], [-1, -1], [-1, 1]], dtype=float)
    top = np.hstack([c + top_half * sq @ Rz.T, np.full((4, 1), height)])
    bot = np.hstack([c + bottom_half * sq @ Rz.T, np.zeros((4, 1))])
    return ConvexPolyhedron(np.vstack([top, bot]), shrink=shrink)


Surface = PlanarSurface | ConvexPolyhedron


@dataclass(frozen=True)
class PostureContact:
    """A contact of the posture problem: points of a robot frame on an environment surface.

    Parameters
    ----------
    frame : str
        Pinocchio frame carrying the contact points.
    surface : PlanarSurface or ConvexPolyhedron
        A fixed plane (constant contact normal), or a convex polyhedron whose contact facet
        is searched with the supporting-hyperplane constraints Eq. (5.34)-(5.36) (single
        point contacts only; the normal is then a decision variable).
    mu : float
        Friction coefficient.
    num_edges : int
        Edges of the linearized friction cone (Eq. 3.2).
    max_force : float or None
        Bounded contact force polytope ``ConvexHull(0, max_force e_k)`` (Eq. 3.3, 5.46).
    points : array_like, shape (k, 3)
        Contact points in the frame (default: its origin); e.g. the four sole corners.
    align : bool
        Constrain the frame's z axis to the surface normal (a flat sole), planar surfaces only.
    min_normal_z : float
        Facet search: lower bound on the z component of the contact normal (rules out the
        stone's bottom facet and the singularity of :func:`shortest_arc_rotation`).
    radius : float
        Radius of a round foot: ``points`` are then the centres of its collision sphere and
        the contact point is ``centre - radius n`` (``n`` the surface or searched facet
        normal), the point where the collision geometry touches the surface.
    side_axis : array_like, shape (3,), optional
        For a foot that is round only about one axis (Solo-12's wheel-shaped foot, a sphere
        cut by two planes normal to this frame axis): keep ``|n . R side_axis| <=
        max_side_cos`` so that the surface touches the round rim, where the contact point
        is ``centre - radius n`` (outside that cone of normals the flat side would touch).
    max_side_cos : float
        See ``side_axis``.
    label : str
        Name in reports (default: ``frame``).
    role : str
        What the contact is (``"foot"``, ``"hand"``; free text, for reports and scenes).
    keep_out : array_like, shape (k, 4)
        Rows ``(x, y, z, h)``: points of the frame (e.g. along a shank) that stay at least
        ``h`` on the robot's side of the contact plane (the surface's plane, or the searched
        supporting plane Eq. 5.34-5.35, outside of which the whole polyhedron lies), so that
        the limb does not dig into the surface next to its foot.
    """

    frame: str
    surface: Surface
    mu: float = 1.0
    num_edges: int = 4
    max_force: float | None = None
    points: NDArray[np.float64] = field(default_factory=lambda: np.zeros((1, 3)))
    align: bool = False
    min_normal_z: float = 0.3
    radius: float = 0.0
    side_axis: NDArray[np.float64] | None = None
    max_side_cos: float = 1.0
    label: str = ""
    role: str = "foot"
    keep_out: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 4)))

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float).reshape(-1, 3)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "keep_out", np.asarray(self.keep_out, float).reshape(-1, 4))
        if self.is_facet_search and (len(pts) != 1 or self.align):
            raise ValueError("facet-search contacts are single points without alignment")
        if self.radius < 0:
            raise ValueError(f"radius must be >= 0, got {self.radius}")
        if self.side_axis is not None:
            a = np.asarray(self.side_axis, dtype=float).reshape(3)
            object.__setattr__(self, "side_axis", a / np.linalg.norm(a))
        if not self.label:
            object.__setattr__(self, "label", self.frame)

    def facet_of(self, centre: ArrayLike) -> int:
        """Facet of a facet-search contact whose sphere centre (or contact point, radius 0)
        is ``centre``: the admissible facet (normal z >= :attr:`min_normal_z`) of largest
        signed distance. For a sphere resting inside facet ``k``'s region this is ``k``
        (distance ``radius`` there, less to every other plane)."""
        poly = self.surface
        if not isinstance(poly, ConvexPolyhedron):
            raise TypeError("facet_of needs a facet-search contact")
        d = poly.facet_normals @ np.asarray(centre, dtype=float).reshape(3) - poly.facet_offsets
        d[poly.facet_normals[:, 2] < self.min_normal_z] = -np.inf
        return int(np.argmax(d))

    @property
    def is_facet_search(self) -> bool:
        """True when the contact facet of a polyhedron is a decision (Eq. 5.34-5.36)."""
        return isinstance(self.surface, ConvexPolyhedron)


def _free_flyer(model: pin.Model) -> bool:
    return model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"


@dataclass
class PostureProblem:
    """Data of a static posture optimization (Sec. 5.4).

    Parameters
    ----------
    model : pinocchio.Model
        Robot (free-flyer root: ``q = [xyz, qx, qy, qz, qw, joints]``).
    contacts : list of PostureContact
        Contacts kept during the optimization.
    q0 : ndarray
        Initial posture (warm start and reference of the posture regularization).
    clearance : list of (frame, float)
        Frames that must stay above a height (no penetration of the ground), ``z >= h``.
    min_distance : list of (frame, frame, float)
        Pairs of frames with a minimum horizontal distance (e.g. the two feet).
    upright : list of (frame, float)
        Frames whose z axis stays within an angle (rad) of the vertical (e.g. the pelvis).
    lower, upper : ndarray, optional
        Extra joint bounds (size ``nq``, ``+-inf`` where free), intersected with the model's
        position limits.
    name : str
        Label for reports.
    """

    model: pin.Model
    contacts: list[PostureContact]
    q0: NDArray[np.float64]
    clearance: list[tuple[str, float]] = field(default_factory=list)
    min_distance: list[tuple[str, str, float]] = field(default_factory=list)
    upright: list[tuple[str, float]] = field(default_factory=list)
    lower: NDArray[np.float64] | None = None
    upper: NDArray[np.float64] | None = None
    name: str = ""
    _kin: CasadiKinematics | None = field(default=None, repr=False)

    @property
    def kinematics(self) -> CasadiKinematics:
        """The casadi kinematics of :attr:`model` (built once)."""
        if self._kin is None:
            self._kin = CasadiKinematics(self.model)
        return self._kin

    @property
    def mass(self) -> float:
        """Total mass (kg)."""
        return float(sum(self.model.inertias[i].mass for i in range(1, self.model.njoints)))

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Bounds on ``q``: the model's position limits (intersected with :attr:`lower`,
        :attr:`upper`); free-flyer translation +-10 m, quaternion entries in [-1, 1]."""
        m = self.model
        lo = np.array(m.lowerPositionLimit, dtype=float)
        hi = np.array(m.upperPositionLimit, dtype=float)
        if _free_flyer(m):
            lo[:3], hi[:3] = -10.0, 10.0
            lo[3:7], hi[3:7] = -1.0, 1.0
        lo = np.where(np.isfinite(lo) & (np.abs(lo) < 1e10), lo, -1e3)
        hi = np.where(np.isfinite(hi) & (np.abs(hi) < 1e10), hi, 1e3)
        if self.lower is not None:
            lo = np.maximum(lo, np.asarray(self.lower, dtype=float))
        if self.upper is not None:
            hi = np.minimum(hi, np.asarray(self.upper, dtype=float))
        return lo, hi

    def frame_points(self, q: ArrayLike) -> list[NDArray[np.float64]]:
        """World positions of each contact's ``points`` (sphere centres for round feet) at
        ``q`` (pinocchio), one (k, 3) array per contact."""
        return [P for P, _ in self._frame_points(q)]

    def _frame_points(self, q: ArrayLike) -> list[tuple[NDArray, NDArray]]:
        m = self.model
        d = m.createData()
        pin.framesForwardKinematics(m, d, np.asarray(q, dtype=float))
        out = []
        for c in self.contacts:
            M = d.oMf[m.getFrameId(c.frame)]
            R = np.asarray(M.rotation)
            out.append((c.points @ R.T + np.asarray(M.translation), R))
        return out

    def contact_normals(
        self, q: ArrayLike, normals: Sequence[NDArray] | None = None
    ) -> list[NDArray[np.float64]]:
        """Unit friction-cone axis per contact at ``q``: the plane's normal, or for
        facet-search contacts ``normals[k]`` (one per facet-search contact, in order) or,
        when not given, the normal of :meth:`PostureContact.facet_of` its sphere centre."""
        out = []
        k = 0
        for spec, P in zip(self.contacts, self.frame_points(q), strict=True):
            if spec.is_facet_search:
                if normals is None:
                    n = spec.surface.facet_normals[spec.facet_of(P[0])]
                else:
                    n = np.asarray(normals[k], dtype=float)
                k += 1
                out.append(n / np.linalg.norm(n))
            else:
                out.append(spec.surface.normal.copy())
        return out

    def contact_points(
        self, q: ArrayLike, normals: Sequence[NDArray] | None = None
    ) -> list[NDArray[np.float64]]:
        """World contact points of each contact at ``q`` (pinocchio), one (k, 3) each: the
        frame points moved by ``-radius n`` (see :class:`PostureContact`), where the
        robot's collision geometry touches the surface. ``normals`` as in
        :meth:`contact_normals`."""
        ns = self.contact_normals(q, normals)
        return [
            P - spec.radius * n
            for spec, P, n in zip(self.contacts, self.frame_points(q), ns, strict=True)
        ]

    def com(self, q: ArrayLike) -> NDArray[np.float64]:
        """CoM at ``q`` (pinocchio)."""
        return np.asarray(
            pin.centerOfMass(self.model, self.model.createData(), np.asarray(q, float))
        )

    def contacts_at(self, q: ArrayLike, normals: Sequence[NDArray] | None = None) -> list[Contact]:
        """:class:`cwslib.contacts.Contact` objects at ``q`` (one per point).

        Facet-search contacts take their normal from ``normals`` (one per facet-search
        contact, in order) or, when not given, from :meth:`PostureContact.facet_of`; their
        tangent is the first column of :func:`shortest_arc_rotation`.
        """
        ns = self.contact_normals(q, normals)
        pts = self.contact_points(q, normals)
        out: list[Contact] = []
        for spec, P, n in zip(self.contacts, pts, ns, strict=True):
            if spec.is_facet_search:
                t = shortest_arc_rotation(n)[:, 0]
                out.append(Contact(P[0], n, spec.mu, spec.num_edges, spec.max_force, t))
            else:
                out.extend(Contact(p, n, spec.mu, spec.num_edges, spec.max_force) for p in P)
        return out


# ============================================================================ NLP pieces
@dataclass
class _Formulation:
    """Symbolic pieces of the posture NLP (all SX expressions of ``q``, ``cd`` and ``z``)."""

    q: ca.SX
    cd: ca.SX
    g_eq: list[ca.SX] = field(default_factory=list)
    g_le: list[ca.SX] = field(default_factory=list)  # g <= 0
    points: list[ca.SX] = field(default_factory=list)  # per contact: 3 x k
    edges: list[Any] = field(default_factory=list)  # per contact: (num_edges x 3) DM or SX
    com: ca.SX | None = None
    cd0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    slack: ca.SX = field(default_factory=lambda: ca.SX.sym("s", 0))


def _cone_edges_sx(c: ca.SX, mu: float, num_edges: int) -> ca.SX:
    """Unit edges (rows) of the linearized cone about a decision normal ``c`` (Eq. 3.2)."""
    R = shortest_arc_rotation(c)
    t1, t2 = R[:, 0], R[:, 1]
    rows = []
    for k in range(num_edges):
        th = 2.0 * np.pi * k / num_edges
        rows.append(((c + mu * (np.cos(th) * t1 + np.sin(th) * t2)) / np.sqrt(1 + mu * mu)).T)
    return ca.vertcat(*rows)


def _formulate(problem: PostureProblem, elastic: bool = False) -> _Formulation:
    """Kinematic and contact constraints of the posture NLP (Eq. 5.34-5.36 for polyhedra).

    With ``elastic``, Eq. (5.36) of facet-search contact ``k`` is relaxed to
    ``A_s p <= b_s + s_k`` with a slack ``s_k >= 0`` (:attr:`_Formulation.slack`)."""
    kin = problem.kinematics
    q = kin.q
    nfs = sum(c.is_facet_search for c in problem.contacts)
    cd = ca.SX.sym("cd", 4 * nfs)
    form = _Formulation(q=q, cd=cd)
    form.slack = ca.SX.sym("s", nfs if elastic else 0)
    model = problem.model
    if _free_flyer(model):
        form.g_eq.append(ca.sumsqr(q[3:7]) - 1.0)  # unit quaternion
    P0 = problem.frame_points(problem.q0)  # sphere centres: their facet starts the search
    cd0 = []
    k_fs = 0
    for spec, p0 in zip(problem.contacts, P0, strict=True):
        R, p = kin.frame_placement_expr(spec.frame)
        centres = ca.horzcat(*[p + ca.mtimes(R, ca.DM(off)) for off in spec.points])
        surf = spec.surface
        if isinstance(surf, PlanarSurface):
            normal: Any = ca.DM(surf.normal)
        else:
            normal = cd[4 * k_fs : 4 * k_fs + 3]
        # round feet: the collision sphere touches the surface at centre - radius n
        pts = centres - spec.radius * ca.repmat(normal, 1, centres.shape[1])
        form.points.append(pts)
        if spec.side_axis is not None:
            side = ca.dot(ca.mtimes(R, ca.DM(spec.side_axis)), normal)
            form.g_le.append(side * side - spec.max_side_cos**2)
        for x, y, z, h in spec.keep_out:  # limb points outside the contact plane
            w = p + ca.mtimes(R, ca.DM([x, y, z]))
            if isinstance(surf, PlanarSurface):
                form.g_le.append(h - ca.dot(normal, w - ca.DM(surf.point)))
            else:
                form.g_le.append(h - (ca.dot(normal, w) + cd[4 * k_fs + 3]))
        if isinstance(surf, PlanarSurface):
            n = surf.normal
            if spec.align:
                if np.ptp(spec.points[:, 2]) > 1e-12:
                    raise ValueError("aligned contact points must share their frame z offset")
                t1, t2 = surf.tangents()
                form.g_eq.append(ca.dot(ca.DM(n), pts[:, 0] - ca.DM(surf.point)))
                form.g_eq += [ca.dot(R[:, 2], ca.DM(t1)), ca.dot(R[:, 2], ca.DM(t2))]
                form.g_le.append(0.5 - ca.dot(R[:, 2], ca.DM(n)))
            else:
                if len(spec.points) > 3:
                    raise ValueError("more than 3 unaligned points on a plane: use align=True")
                for j in range(pts.shape[1]):
                    form.g_eq.append(ca.dot(ca.DM(n), pts[:, j] - ca.DM(surf.point)))
            if surf.A is not None:
                for j in range(pts.shape[1]):
                    form.g_le.append(ca.mtimes(ca.DM(surf.A), pts[:, j]) - ca.DM(surf.b))
            form.edges.append(ca.DM(friction_cone_edges(n, spec.mu, spec.num_edges)))
        else:  # supporting-hyperplane facet search, Eq. (5.34)-(5.36)
            c = cd[4 * k_fs : 4 * k_fs + 3]
            d = cd[4 * k_fs + 3]
            k_fs += 1
            x = pts[:, 0]
            form.g_eq.append(ca.dot(c, x) + d)  # Eq. (5.34)
            form.g_eq.append(ca.sumsqr(c) - 1.0)  # unit normal
            form.g_le.append(ca.mtimes(ca.DM(surf.vertices), c) + d)  # Eq. (5.35)
            shrunk = ca.mtimes(ca.DM(surf.A_s), x) - ca.DM(surf.b_s)  # Eq. (5.36)
            if elastic:
                shrunk = shrunk - form.slack[k_fs - 1]
                form.g_le.append(-form.slack[k_fs - 1])
            form.g_le.append(shrunk)
            form.g_le.append(spec.min_normal_z - c[2])
            form.edges.append(_cone_edges_sx(c, spec.mu, spec.num_edges))
            kf = spec.facet_of(p0[0])
            cd0 += [*surf.facet_normals[kf], -surf.facet_offsets[kf]]
    for frame, h in problem.clearance:
        form.g_le.append(h - kin.frame_placement_expr(frame)[1][2])
    for frame, tilt in problem.upright:
        form.g_le.append(np.cos(tilt) - kin.frame_placement_expr(frame)[0][2, 2])
    for fa, fb, dist in problem.min_distance:
        dxy = kin.frame_placement_expr(fa)[1][:2] - kin.frame_placement_expr(fb)[1][:2]
        form.g_le.append(dist * dist - ca.sumsqr(dxy))
    form.com = kin.com()(q)
    form.cd0 = np.array(cd0, dtype=float)
    return form


def _wrench_data(
    problem: PostureProblem, form: _Formulation, origin: NDArray, scale: float
) -> tuple[ca.SX, ca.SX | None, ca.SX]:
    """Rays, Minkowski vertices (forces / m g) and CoM of the certificate, normalized frame,
    as expressions; the order matches :func:`_normalized_rays` / :func:`_normalized_vertices`
    applied to :meth:`PostureProblem.contacts_at`."""
    mg = problem.mass * float(-GRAVITY[2])
    o = ca.DM(origin)
    rays, per_bounded = [], []
    for spec, pts, E in zip(problem.contacts, form.points, form.edges, strict=True):
        for j in range(pts.shape[1]):
            pn = (pts[:, j] - o) / scale
            vs = [ca.vertcat(E[k, :].T, ca.cross(pn, E[k, :].T)).T for k in range(E.shape[0])]
            if spec.max_force is None:
                rays += vs
            else:
                per_bounded.append([None] + [v * (spec.max_force / mg) for v in vs])
    verts = []
    for combo in list(itertools.product(*per_bounded))[1:] if per_bounded else []:
        terms = [v for v in combo if v is not None]
        verts.append(sum(terms[1:], terms[0]))
    r = (form.com[:2] - o[:2]) / scale
    return (
        ca.vertcat(*rays) if rays else ca.SX(0, 6),
        ca.vertcat(*verts) if verts else None,
        r,
    )


# ============================================================================ the posture NLP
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


def _hrep_margin(contacts: Sequence[Contact], mass: float, com: NDArray) -> float:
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


def _snap_to_facets(
    problem: PostureProblem,
    elastic: dict[str, Any],
    origin: NDArray,
    scale: float,
    min_eig: float,
    degree: int,
) -> dict[str, Any] | None:
    """Feasible restart after the elastic stage: every facet-search contact goes to the
    admissible facet whose normal is closest to its elastic plane ``c``, at the point of that
    facet's shrunk region nearest to its elastic position (:func:`solve_stance`), with the SDP
    certificate of that stance. ``None`` when the stance or the SDP fails."""
    q1, cd1 = elastic["q"], elastic["cd"]
    nfs = [cd1[4 * k : 4 * k + 3] for k in range(len(cd1) // 4)]
    pts = problem.contact_points(q1, nfs)
    targets, planes = {}, []
    k = 0
    for spec, P in zip(problem.contacts, pts, strict=True):
        if not spec.is_facet_search:
            continue
        poly = spec.surface
        c = cd1[4 * k : 4 * k + 3]
        k += 1
        score = poly.facet_normals @ c
        score[poly.facet_normals[:, 2] < spec.min_normal_z] = -np.inf
        j = int(np.argmax(score))
        targets[spec.frame] = poly.project_to_facet(P[0], j, admissible=True)
        planes += [*poly.facet_normals[j], -poly.facet_offsets[j]]
    try:
        q = solve_stance(problem, targets, com_xy=problem.com(q1)[:2], q_ref=q1, q_init=q1)
        cert = support_region_sos_sdp(
            problem.contacts_at(q),
            problem.mass,
            problem.com(q)[:2],
            origin=origin,
            scale=scale,
            min_eig=min_eig,
            degree=degree,
        )
    except (SolverError, CWSError):
        return None
    return {"q": q, "cd": np.array(planes), "cert": cert}


def _exact_margin(contacts: Sequence[Contact], mass: float, com: NDArray) -> float:
    """:func:`support_region_margin`, ``+inf`` for an unbounded region (e.g. force closure)
    and ``-inf`` when no CoM is in static equilibrium."""
    try:
        return float(support_region_margin(contacts, mass, com))
    except UnboundedRegionError:
        return float("inf")
    except CWSError:
        return float("-inf")


def _vertcat(xs: Sequence[ca.SX]) -> ca.SX:
    xs = [ca.vec(x) for x in xs]
    return ca.vertcat(*xs) if xs else ca.SX(0, 1)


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
        Half degree of the multipliers (:class:`CertificateLayout`): 1 = quadratic, as in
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
    t_setup = time.perf_counter()
    q0 = np.asarray(problem.q0, dtype=float).copy()
    mass = problem.mass
    contacts0 = problem.contacts_at(q0)
    com0 = problem.com(q0)
    origin, scale = _default_frame(contacts0)
    margin0 = _exact_margin(contacts0, mass, com0)
    cert0 = support_region_sos_sdp(
        contacts0, mass, com0[:2], origin=origin, scale=scale, min_eig=min_eig, degree=degree
    )
    initial_eps = cert0.eps
    if initial_normals is not None:  # warm-start certificate of the given planes, if any
        try:
            cert0 = support_region_sos_sdp(
                problem.contacts_at(q0, initial_normals),
                mass,
                com0[:2],
                origin=origin,
                scale=scale,
                min_eig=min_eig,
                degree=degree,
            )
        except SolverError:
            pass

    lo, hi = problem.bounds()
    ip = {
        "print_level": print_level,
        "sb": "yes",
        "max_iter": max_iter,
        "tol": tol,
        "max_cpu_time": max_cpu_time,
    }
    ip.update(ipopt_options or {})

    def solve(elastic: bool, init: dict[str, NDArray] | None) -> dict[str, Any]:
        form = _formulate(problem, elastic)
        rays, verts, r = _wrench_data(problem, form, origin, scale)
        nvert = 0 if verts is None else verts.shape[0]
        C = CasadiSupportCertificate(rays.shape[0], nvert, factor, degree)
        residual = C.residual(rays, verts, r)
        g_eq = _vertcat([*form.g_eq, residual])
        g_le = _vertcat(form.g_le)
        args = [form.q, form.cd, form.slack, C.z]
        F_eq = ca.Function("g_eq", args, [g_eq])
        F_le = ca.Function("g_le", args, [g_le])
        F_res = ca.Function("residual", args, [residual])
        opti = ca.Opti()
        qv = opti.variable(problem.model.nq)
        ncd, ns = form.cd.shape[0], form.slack.shape[0]
        cdv = opti.variable(ncd) if ncd else ca.MX(0, 1)
        sv = opti.variable(ns) if ns else ca.MX(0, 1)
        zv = opti.variable(C.size)
        opti.subject_to(F_eq(qv, cdv, sv, zv) == 0)
        if g_le.shape[0]:
            opti.subject_to(F_le(qv, cdv, sv, zv) <= 0)
        opti.subject_to(opti.bounded(lo, qv, hi))
        opti.subject_to(opti.bounded(-10.0, zv[0], 10.0))
        if min_eig > 0 and factor == "triangular":
            diag = C.diagonal_indices("main")
            opti.subject_to(zv[diag.tolist()] >= np.sqrt(min_eig))
        cost = -zv[0] + posture_weight * ca.sumsqr(qv - q0)
        if certificate_weight > 0:
            cost = cost + certificate_weight * ca.sumsqr(zv[1:])
        if z_bound is not None:
            opti.subject_to(opti.bounded(-z_bound, zv[1:], z_bound))
        if ns:
            cost = cost + facet_relaxation * ca.sum1(sv)
        opti.minimize(cost)
        if init is None:
            opti.set_initial(qv, q0)
            if ncd:
                cd0 = form.cd0.copy()
                if initial_normals is not None:
                    P0 = [
                        p[0]
                        for p, c in zip(
                            problem.contact_points(q0, initial_normals),
                            problem.contacts,
                            strict=True,
                        )
                        if c.is_facet_search
                    ]
                    for k, (n, p) in enumerate(zip(initial_normals, P0, strict=True)):
                        n = np.asarray(n, dtype=float) / np.linalg.norm(n)
                        cd0[4 * k : 4 * k + 4] = [*n, -n @ p]
                opti.set_initial(cdv, cd0)
            opti.set_initial(zv, C.pack(cert0))
        else:
            opti.set_initial(qv, init["q"])
            if ncd:
                opti.set_initial(cdv, init["cd"])
            opti.set_initial(zv, init["z"] if "z" in init else C.pack(init["cert"]))
        if ns:
            opti.set_initial(sv, np.zeros(ns))
        opti.solver("ipopt", {"expand": True, "print_time": False}, ip)
        t0 = time.perf_counter()
        try:
            value = opti.solve().value
        except RuntimeError:  # not converged: report the last iterate
            value = opti.debug.value
        out: dict[str, Any] = {"time": time.perf_counter() - t0, "stats": opti.stats()}
        out["q"] = np.asarray(value(qv), dtype=float).reshape(-1)
        out["cd"] = np.asarray(value(cdv), dtype=float).reshape(-1) if ncd else np.zeros(0)
        out["s"] = np.asarray(value(sv), dtype=float).reshape(-1) if ns else np.zeros(0)
        out["z"] = np.asarray(value(zv), dtype=float).reshape(-1)
        vals = [out["q"], out["cd"], out["s"], out["z"]]
        out["residual"] = float(np.max(np.abs(np.asarray(F_res(*vals)))))
        viol_eq = np.abs(np.asarray(F_eq(*vals))).reshape(-1)[: -len(C.layout.monomials)]
        viol_le = np.asarray(F_le(*vals)).reshape(-1)
        viol_q = np.concatenate([lo - out["q"], out["q"] - hi])
        out["violation"] = float(
            max(np.max(viol_eq, initial=0.0), np.max(viol_le, initial=0.0), viol_q.max(), 0.0)
        )
        return out

    has_facets = any(c.is_facet_search for c in problem.contacts)
    setup = time.perf_counter() - t_setup
    stages = [solve(False, None)]
    candidates = [stages[0]]
    if facet_relaxation is not None and has_facets:
        elastic = solve(True, None)
        stages.append(elastic)
        init = _snap_to_facets(problem, elastic, origin, scale, min_eig, degree)
        if init is not None:
            stages.append(solve(False, init))
            candidates.append(stages[-1])

    def quality(st: dict[str, Any]) -> float:
        ok = st["violation"] < 1e-6 and st["residual"] < 1e-6
        return float(st["z"][0]) if ok else -np.inf

    final = max(candidates, key=quality)
    q, cd, z = final["q"], final["cd"], final["z"]
    stats = final["stats"]
    solve_time = sum(st["time"] for st in stages)
    setup = time.perf_counter() - t_setup - solve_time
    iterations = sum(int(st["stats"].get("iter_count", 0)) for st in stages)
    res, violation = final["residual"], final["violation"]
    normals_fs = [cd[4 * k : 4 * k + 3] for k in range(len(cd) // 4)]
    contacts = problem.contacts_at(q, normals_fs)
    com = problem.com(q)
    margin = _exact_margin(contacts, mass, com)
    eps_sdp = None
    if recertify:
        try:
            eps_sdp = support_region_sos_sdp(contacts, mass, com[:2], degree=degree).eps
        except (SolverError, CWSError):
            eps_sdp = float("nan")
    k = 0
    normals = []
    for spec in problem.contacts:
        if spec.is_facet_search:
            normals.append(normals_fs[k] / np.linalg.norm(normals_fs[k]))
            k += 1
        else:
            normals.append(spec.surface.normal.copy())
    return PostureResult(
        q=q,
        eps=float(z[0]) * scale,
        margin=float(margin),
        eps_sdp=eps_sdp,
        initial_eps=initial_eps,
        initial_margin=float(margin0),
        contact_positions=problem.contact_points(q, normals_fs),
        contact_normals=normals,
        com=com,
        contacts=contacts,
        status=str(stats.get("return_status", "")),
        success=bool(stats.get("success", False)),
        iterations=iterations,
        solve_time_s=solve_time,
        setup_time_s=setup,
        certificate_residual=res,
        constraint_violation=violation,
        margin_hrep=_hrep_margin(contacts, mass, com),
        stages=[
            {
                "elastic": bool(st["s"].size),
                "selected": st is final,
                "status": str(st["stats"].get("return_status", "")),
                "iterations": int(st["stats"].get("iter_count", 0)),
                "time_s": st["time"],
                "eps": float(st["z"][0]) * scale,
                "max_slack": float(np.max(st["s"], initial=0.0)),
            }
            for st in stages
        ],
        total_time_s=time.perf_counter() - t_setup,
    )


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
    form = _formulate(problem)
    kin = problem.kinematics
    q_ref = np.asarray(problem.q0 if q_ref is None else q_ref, dtype=float)
    cost = ca.sumsqr(form.q - ca.DM(q_ref))
    at_contact = {spec.frame: pts for spec, pts in zip(problem.contacts, form.points, strict=True)}
    for frame, t in targets.items():
        if frame in at_contact:
            pts = at_contact[frame]
            p = ca.sum2(pts) / pts.shape[1]
        else:
            p = kin.frame_placement_expr(frame)[1]
        cost = cost + target_weight * ca.sumsqr(p - ca.DM(np.asarray(t, dtype=float)))
    if com_xy is not None:
        cost = cost + target_weight * ca.sumsqr(form.com[:2] - ca.DM(np.asarray(com_xy)[:2]))
    args = [form.q, form.cd]
    F = ca.Function("stance", args, [cost, _vertcat(form.g_eq), _vertcat(form.g_le)])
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
        cd0 = form.cd0.copy()
        # start the facet planes at the facet nearest each frame's target
        k = 0
        for spec in problem.contacts:
            if spec.is_facet_search:
                if spec.frame in targets:
                    poly = spec.surface
                    kf = poly.facet_index(np.asarray(targets[spec.frame], dtype=float))
                    cd0[4 * k : 4 * k + 4] = [*poly.facet_normals[kf], -poly.facet_offsets[kf]]
                k += 1
        opti.set_initial(cdv, cd0)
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


# ============================================================================ scenarios
@dataclass(frozen=True)
class RobotContactSpec:
    """A contact of a robot description (:class:`RobotSpec`); see :class:`PostureContact`.

    Parameters
    ----------
    frame : str
        Pinocchio frame carrying the contact points.
    role : {"foot", "hand"}
        Feet go on the ground or on stepping stones, hands on a table or wall
        (:class:`TerrainSpec`).
    points : array_like, shape (k, 3)
        Contact points in the frame (sphere centres for round feet, sole corners).
    radius : float
        Radius of a round foot's collision sphere (contact point ``centre - radius n``).
    align : bool
        Frame z axis along the surface normal (flat soles; a hand touching with its tip).
    side_axis, max_side_cos
        Rim constraint of a foot round only about one axis (see :class:`PostureContact`).
    max_force : float or None
        Bounded force polytope (Eq. 3.3), e.g. a hand's 200 N.
    nominal_xy : array_like, shape (2,), optional
        Where this foot stands in the nominal stance (stone centres, initial stance); by
        default its contact point in the nominal posture.
    keep_out : array_like, shape (k, 4)
        Limb points kept off the contact plane (see :class:`PostureContact`).
    """

    frame: str
    role: str = "foot"
    points: tuple[tuple[float, float, float], ...] = ((0.0, 0.0, 0.0),)
    radius: float = 0.0
    align: bool = False
    side_axis: tuple[float, float, float] | None = None
    max_side_cos: float = 1.0
    max_force: float | None = None
    nominal_xy: tuple[float, float] | None = None
    keep_out: tuple[tuple[float, float, float, float], ...] = ()


@dataclass(frozen=True)
class RobotSpec:
    """A robot for the posture problem, as data (Sec. 5.4.2 uses Atlas and Little Dog).

    Parameters
    ----------
    name : str
        Label (problem names start with it).
    urdf : str
        :func:`cwslib.robots.robot_urdf_path` name, a path, or a path relative to
        :func:`cwslib.robots.robot_data_dir` (e.g. ``go1_description/urdf/go1.urdf``).
    contacts : dict of str to RobotContactSpec
        Contacts by label, in order.
    free_flyer : bool
        Free-flyer root (required: the posture problem moves the base).
    srdf, reference : str, optional
        Nominal posture from an SRDF reference configuration (path as ``urdf``).
    joints : dict of str to float
        Nominal joint values; keys are regular expressions matched (``re.fullmatch``)
        against joint names, applied in order after the SRDF posture.
    base_height : float, optional
        Nominal base height; by default the base is lowered until the lowest foot contact
        point touches ``z = 0``.
    joint_limits : dict of str to (float, float)
        Extra joint bounds, keys as ``joints`` (intersected with the URDF's limits).
    clearance : dict of str to float
        Frames kept above a height (no penetration of the ground).
    upright : dict of str to float
        Frames whose z axis stays within an angle (degrees) of the vertical.
    min_distance : sequence of (str, str, float)
        Frame pairs with a minimum horizontal distance.
    mass_range : (float, float), optional
        Expected total mass (kg): a wrong or broken URDF is reported before any solve.
    """

    name: str
    urdf: str
    contacts: dict[str, RobotContactSpec]
    free_flyer: bool = True
    srdf: str | None = None
    reference: str | None = None
    joints: dict[str, float] = field(default_factory=dict)
    base_height: float | None = None
    joint_limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    clearance: dict[str, float] = field(default_factory=dict)
    upright: dict[str, float] = field(default_factory=dict)
    min_distance: tuple[tuple[str, str, float], ...] = ()
    mass_range: tuple[float, float] | None = None


@dataclass(frozen=True)
class StonesSpec:
    """Stepping stones, one per foot (:func:`stepping_stone` frusta).

    ``centres`` (one (x, y) per foot, in contact order) default to the feet's nominal
    positions (:attr:`RobotContactSpec.nominal_xy`)."""

    top_half: float = 0.03
    bottom_half: float = 0.09
    height: float = 0.05
    shrink: float = 0.3
    centres: tuple[tuple[float, float], ...] | None = None


@dataclass(frozen=True)
class PatchSpec:
    """A bounded flat support for the hands: a table top or a wall.

    The physical support is the axis-aligned slab ``[lower, upper]`` (flat along the axis of
    ``normal``, a signed coordinate axis pointing towards the robot), ``thickness`` deep
    behind its surface. The admissible contact region is the surface inset by
    ``edge_margin`` from its edges, so that the whole hand (TALOS's fingertips spread +-5 cm
    about its contact point) stays on the support. ``target`` is the hand's contact point in
    the initial stance.
    """

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    target: tuple[float, float, float] | None = None
    mu: float = 0.5
    thickness: float = 0.04
    edge_margin: float = 0.05

    @property
    def axis(self) -> int:
        """Coordinate axis of the normal."""
        return int(np.argmax(np.abs(self.normal)))

    def surface(self) -> PlanarSurface:
        """The :class:`PlanarSurface` of the admissible region."""
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        k = self.axis
        rows, rhs = [], []
        for j in range(3):
            if j != k:
                e = np.eye(3)[j]
                rows += [e, -e]
                rhs += [hi[j] - self.edge_margin, -(lo[j] + self.edge_margin)]
        point = 0.5 * (lo + hi)
        return PlanarSurface(point, np.asarray(self.normal, float), np.array(rows), np.array(rhs))

    def slab(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(lower, upper)`` corners of the physical slab."""
        lo, hi = np.array(self.lower, float), np.array(self.upper, float)
        k = self.axis
        top = float(self.lower[k])
        if self.normal[k] > 0:
            lo[k], hi[k] = top - self.thickness, top
        else:
            lo[k], hi[k] = top, top + self.thickness
        return lo, hi


@dataclass(frozen=True)
class TerrainSpec:
    """Where the contacts go (Sec. 5.4.2): feet on the ground or on stepping stones, hands on
    a table or wall; plus the initial stance.

    Parameters
    ----------
    name : str
        Label.
    ground_mu : float
        Friction of the ground (and of the stones).
    stones : StonesSpec, optional
        Feet on stepping stones with facet search (Eq. 5.34-5.36); else on the ground.
    foot_region : float, optional
        Feet on the ground: each foot stays in its nominal quadrant, at least this far from
        the body's axes (and within ``reach``).
    reach : float
        Half extent of the quadrant regions.
    hand : PatchSpec, optional
        The hands' support (required iff the robot has hand contacts).
    stance_scale : float
        Initial stance: feet at this multiple of their nominal positions (on the ground).
    com_offset : (float, float), optional
        Initial stance: horizontal CoM target (a deliberately poor stance).
    """

    name: str
    ground_mu: float = 1.0
    stones: StonesSpec | None = None
    foot_region: float | None = None
    reach: float = 0.6
    hand: PatchSpec | None = None
    stance_scale: float = 1.0
    com_offset: tuple[float, float] | None = None


def data_path(path: str) -> str:
    """A registry name or path, else relative to the example-robot-data directory."""
    from pathlib import Path

    from cwslib.robots import ROBOT_REGISTRY, robot_urdf_path

    if path in ROBOT_REGISTRY:
        return str(robot_urdf_path(path))
    p = Path(path).expanduser()
    if p.is_file():
        return str(p)
    q = robot_data_dir() / path
    if q.is_file():
        return str(q)
    raise FileNotFoundError(f"no file {path!r} (nor {q})")


def _match_joints(model: pin.Model, pattern: str) -> list[int]:
    """``idx_q`` of the one-dof joints whose name fully matches ``pattern``."""
    import re

    rx = re.compile(pattern)
    out = [
        int(model.joints[j].idx_q)
        for j in range(1, model.njoints)
        if model.joints[j].nq == 1 and rx.fullmatch(model.names[j])
    ]
    if not out:
        raise ValueError(f"no joint matches {pattern!r}")
    return out


def nominal_posture(spec: RobotSpec) -> tuple[pin.Model, NDArray[np.float64]]:
    """The robot's pinocchio model (free-flyer) and nominal posture: SRDF reference, joint
    overrides, then the base height (given, or the lowest foot contact at ``z = 0``)."""
    if not spec.free_flyer:
        raise ValueError("the posture problem needs a free-flyer robot")
    model = load_robot(data_path(spec.urdf), floating_base=True)
    q = np.array(pin.neutral(model), dtype=float)
    if spec.srdf is not None:
        pin.loadReferenceConfigurations(model, data_path(spec.srdf), False)
        if spec.reference not in model.referenceConfigurations:
            raise ValueError(f"no reference configuration {spec.reference!r} in {spec.srdf}")
        q = np.array(model.referenceConfigurations[spec.reference], dtype=float)
    for pattern, value in spec.joints.items():
        q[_match_joints(model, pattern)] = value
    names = {f.name for f in model.frames}
    for label, c in spec.contacts.items():
        if c.frame not in names:
            raise ValueError(f"contact {label}: no frame {c.frame!r} in {spec.urdf}")
    if spec.base_height is not None:
        q[2] = spec.base_height
    else:
        d = model.createData()
        pin.framesForwardKinematics(model, d, q)
        zs = [
            (np.asarray(c.points) @ d.oMf[model.getFrameId(c.frame)].rotation.T
             + d.oMf[model.getFrameId(c.frame)].translation)[:, 2] - c.radius
            for c in spec.contacts.values()
            if c.role == "foot"
        ]
        q[2] -= float(np.min(np.concatenate(zs)))
    return model, q


def build_posture_problem(
    robot: RobotSpec, terrain: TerrainSpec, *, num_edges: int = 4, name: str | None = None
) -> PostureProblem:
    """The posture problem of a robot on a terrain, with its initial stance (Sec. 5.4.2).

    Feet stand on the ground (fixed normal ``+z``; flat soles aligned) or each on its own
    stepping stone (facet search, Eq. 5.34-5.36); hands touch ``terrain.hand``. The initial
    posture (:func:`solve_stance`, regularized towards the nominal posture) puts every foot
    at its nominal position times ``stance_scale`` (or at the centre of its stone's top),
    every hand at the patch's target, and the CoM at ``com_offset`` when given.

    Raises
    ------
    ValueError
        When the robot and the terrain do not fit (unknown frames, hands without a support,
        a mass outside ``mass_range``).
    """
    model, q_nom = nominal_posture(robot)
    mass = float(sum(model.inertias[i].mass for i in range(1, model.njoints)))
    if robot.mass_range is not None and not (robot.mass_range[0] <= mass <= robot.mass_range[1]):
        raise ValueError(f"{robot.name}: mass {mass:.2f} kg outside {robot.mass_range}")
    lo = np.full(model.nq, -np.inf)
    hi = np.full(model.nq, np.inf)
    for pattern, (a, b) in robot.joint_limits.items():
        idx = _match_joints(model, pattern)
        lo[idx], hi[idx] = a, b
    d = model.createData()
    pin.framesForwardKinematics(model, d, q_nom)
    feet = [(k, c) for k, c in robot.contacts.items() if c.role == "foot"]
    hands = [(k, c) for k, c in robot.contacts.items() if c.role == "hand"]
    if hands and terrain.hand is None:
        raise ValueError(f"{robot.name} has hand contacts but terrain {terrain.name} no support")
    if not feet:
        raise ValueError(f"{robot.name} has no foot contacts")

    def nominal_xy(c: RobotContactSpec) -> NDArray[np.float64]:
        if c.nominal_xy is not None:
            return np.asarray(c.nominal_xy, dtype=float)
        M = d.oMf[model.getFrameId(c.frame)]
        return (np.asarray(c.points) @ M.rotation.T + M.translation).mean(axis=0)[:2]

    ground = PlanarSurface.horizontal(0.0)
    contacts, targets = [], {}
    stones = terrain.stones
    if stones is not None and stones.centres is not None and len(stones.centres) != len(feet):
        raise ValueError(f"{len(stones.centres)} stone centres for {len(feet)} feet")
    for i, (label, c) in enumerate(feet):
        xy = nominal_xy(c)
        common = {"mu": terrain.ground_mu, "num_edges": num_edges, "max_force": c.max_force,
                  "points": np.asarray(c.points, dtype=float), "radius": c.radius,
                  "side_axis": None if c.side_axis is None else np.asarray(c.side_axis),
                  "max_side_cos": c.max_side_cos, "label": label,
                  "keep_out": np.asarray(c.keep_out, dtype=float).reshape(-1, 4)}
        if stones is not None:
            centre = xy if stones.centres is None else np.asarray(stones.centres[i], float)
            surf: Surface = stepping_stone(centre, stones.top_half, stones.bottom_half,
                                           stones.height, stones.shrink)
            contacts.append(PostureContact(c.frame, surf, **common))
            targets[c.frame] = (*centre, stones.height)
        else:
            surf = ground
            if terrain.foot_region is not None:
                m, r = terrain.foot_region, terrain.reach
                sx, sy = np.sign(xy)
                xlim = (m, r) if sx >= 0 else (-r, -m)
                ylim = (m, r) if sy >= 0 else (-r, -m)
                surf = PlanarSurface.horizontal(0.0, xlim, ylim)
            contacts.append(PostureContact(c.frame, surf, align=c.align, **common))
            targets[c.frame] = (*(terrain.stance_scale * xy), 0.0)
    if hands:
        patch = terrain.hand
        assert patch is not None
        surf = patch.surface()
        for label, c in hands:
            contacts.append(
                PostureContact(
                    c.frame, surf, patch.mu, num_edges, c.max_force,
                    np.asarray(c.points, dtype=float), align=c.align, radius=c.radius,
                    label=label, role="hand",
                    keep_out=np.asarray(c.keep_out, dtype=float).reshape(-1, 4),
                )
            )
            if patch.target is not None:
                targets[c.frame] = tuple(patch.target)
    prob = PostureProblem(
        model,
        contacts,
        q_nom,
        list(robot.clearance.items()),
        min_distance=[tuple(x) for x in robot.min_distance],  # type: ignore[misc]
        upright=[(f, np.deg2rad(a)) for f, a in robot.upright.items()],
        lower=lo,
        upper=hi,
        name=name or f"{robot.name}_{terrain.name}",
    )
    prob.q0 = solve_stance(prob, targets, com_xy=terrain.com_offset, q_ref=q_nom)
    return prob
