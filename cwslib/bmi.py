"""Bilinear matrix inequalities solved as a sequence of SDPs (thesis appendix A.3, sec. 5.2.2).

A BMI (Eq. A.16) is a matrix inequality ``F0 + sum_i x_i F_i + sum_ij x_i x_j F_ij >= 0``.
Every product ``x_i x_j`` is replaced by the entry ``X_ij`` of a lifted matrix and the
rank-constrained LMI of Eq. (A.17)-(A.20) is relaxed to ``M = [[X, x], [x^T, 1]] >= 0``.
Variables that never multiply each other need no common block: the graph whose vertices are
the scalar variables and whose edges are the products splits into connected components, and
each component ``I_k`` gets its own block ``M_k`` (Eq. A.21).

:class:`BMIProblem` collects the decision variables (:meth:`BMIProblem.variable`), the bilinear
products (:meth:`BMIProblem.bilinear` for ``u v^T``, :meth:`BMIProblem.product` for ``u * v``
entrywise, :meth:`BMIProblem.cross` for ``u x v``), returned as cvxpy expressions in the
lifted entries, and ordinary cvxpy constraints (linear, SOC, LMI) written in both.
:meth:`BMIProblem.solve` runs Algorithm 4:

0. minimize ``sum_k trace(X_k)`` (the trace heuristic). An infeasible relaxation certifies that
   the BMI itself is infeasible, because the relaxation contains every lifted BMI solution;
1. repeatedly minimize ``sum_k trace(X_k) - 2 w_k^T x_k`` where ``w_k`` is a sample of
   ``N(x_k, alpha (X_k - x_k x_k^T + max(|1.1 lambda_min|, 1e-4) I))`` around the previous
   iterate (the randomization of [71]), until the rank gap ``sum_k trace(X_k) - x_k^T x_k``
   falls below ``tol``; ``t_k`` of Lemma 3 is recorded at every iteration.

The SDP is built once with the directions ``w_k`` as cvxpy Parameters (the problem is DPP), so
every iteration only changes parameter values and re-solves without re-canonicalizing.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.sparse.csgraph import connected_components

from cwslib.errors import SolverError
from cwslib.solvers import solver_options as default_solver_options

__all__ = [
    "CONVERGED",
    "CERTIFIED_INFEASIBLE",
    "NOT_CONVERGED",
    "BMIProblem",
    "BMIResult",
    "LiftedComponent",
]

CONVERGED = "converged"
"""Status: the rank gap fell below ``tol``; ``x`` satisfies the BMI up to that gap."""
CERTIFIED_INFEASIBLE = "certified_infeasible"
"""Status: the convex relaxation (step 0 of Algorithm 4) is infeasible, hence so is the BMI."""
NOT_CONVERGED = "not_converged"
"""Status: no iterate reached the gap tolerance; nothing can be inferred (Lemma 3)."""

_USABLE = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


@dataclass(frozen=True)
class _Declared:
    var: cp.Variable
    name: str
    offset: int  # first global scalar index; entries are numbered in column-major order


@dataclass(frozen=True)
class _Product:
    lifted: cp.Variable  # one entry per distinct unordered scalar pair
    pairs: NDArray[np.int64]  # (P, 2) global indices, pairs[:, 0] <= pairs[:, 1]


@dataclass(frozen=True)
class LiftedComponent:
    """One connected component ``I_k`` of the product graph and its PSD block (Eq. A.21).

    Attributes
    ----------
    index : int
        Position ``k`` of the component.
    indices : ndarray of int
        Global scalar indices of the component's variables, sorted.
    labels : tuple of str
        Their names, e.g. ``("p[0]", "p[1]", "c[2]")``.
    matrix : cvxpy.Variable
        ``M_k = [[X_k, x_k], [x_k^T, 1]]``, shape ``(n_k + 1, n_k + 1)``.
    direction : cvxpy.Parameter
        ``w_k`` of the linearized objective ``trace(X_k) - 2 w_k^T x_k``, shape ``(n_k,)``.
    """

    index: int
    indices: NDArray[np.int64]
    labels: tuple[str, ...]
    matrix: cp.Variable
    direction: cp.Parameter

    @property
    def size(self) -> int:
        """Number ``n_k`` of scalar variables in the component."""
        return len(self.indices)

    @property
    def block_size(self) -> int:
        """Side ``n_k + 1`` of the PSD block ``M_k``."""
        return len(self.indices) + 1

    def split(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(X_k, x_k)`` from the current value of ``M_k``."""
        m = np.asarray(self.matrix.value, dtype=float)
        n = self.size
        X = 0.5 * (m[:n, :n] + m[:n, :n].T)
        return X, m[:n, n].copy()


@dataclass
class BMIResult:
    """Outcome of :meth:`BMIProblem.solve`.

    Attributes
    ----------
    status : str
        ``"converged"``, ``"certified_infeasible"`` or ``"not_converged"``.
    x : dict of str to float or ndarray
        Declared variables at the returned iterate (the converged one, else the one of smallest
        rank gap); empty when the step-0 relaxation is infeasible or could not be solved.
    t_history : list of float
        ``t_k = sum_k trace(X^(k)) - 2 w^(k-1)T x^(k) + w^(k-1)T w^(k-1)`` (Lemma 3) for every
        SDP solved, in order; entry 0 is step 0 (``w = 0``, so ``t_0 = trace X^(0)``). With the
        randomization ``w`` is a sample around ``x^(k-1)``, so ``t_k`` need not be monotone.
    gap_history : list of float
        Rank gap ``sum_k trace(X_k) - x_k^T x_k`` (zero iff every ``M_k`` has rank one) for
        every SDP solved, aligned with ``t_history``.
    num_sdp : int
        SDPs solved (step 0 once plus every linearized iteration of every restart).
    solve_time_s : float
        Wall time of :meth:`BMIProblem.solve`, canonicalization included.
    solver : str
        The SDP solver.
    iterations : list of int
        Linearized iterations run in each restart.
    sdp_times_s : list of float
        Wall time of each SDP re-solve (parameter update, solver, unpacking).
    compile_time_s : float
        Time spent canonicalizing the SDP (zero when it was already compiled for ``solver``).
    gap : float
        Rank gap of the returned iterate (``inf`` when infeasible).
    residual : float
        Largest violation of the user's constraints at ``x`` with every lifted product replaced
        by the exact product of the returned values (``nan`` if it cannot be evaluated).
    objective : float or None
        The user objective at that point, if one was set.
    message : str
        Human-readable detail (why it stopped, solver trouble).
    psd_sizes : list of int
        Side of every PSD constraint of the SDP (lifted blocks and the user's LMIs), the
        size measure of Fig. 5-9 to 5-11.
    """

    status: str
    x: dict[str, Any]
    t_history: list[float]
    gap_history: list[float]
    num_sdp: int
    solve_time_s: float
    solver: str
    iterations: list[int] = field(default_factory=list)
    sdp_times_s: list[float] = field(default_factory=list)
    compile_time_s: float = 0.0
    gap: float = float("inf")
    residual: float = float("nan")
    objective: float | None = None
    message: str = ""
    psd_sizes: list[int] = field(default_factory=list)

    @property
    def converged(self) -> bool:
        """Whether ``status == "converged"``."""
        return self.status == CONVERGED


@dataclass
class _Iterate:
    gap: float
    snapshot: dict[int, Any]
    status: str


def _as_expr(u: Any) -> cp.Expression:
    return u if isinstance(u, cp.Expression) else cp.Constant(u)


def _affine_internal(
    expr: cp.Expression, local2global: Mapping[int, int], nglobal: int
) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
    """``expr`` (flattened column-major) as ``A x + a`` via cvxpy's canonicalization backend."""
    from cvxpy.cvxcore.python import canonInterface
    from cvxpy.reductions.inverse_data import InverseData

    variables = expr.variables()
    _, offsets, nlocal, _ = InverseData.get_var_offsets(variables)
    m = expr.size
    tensor = canonInterface.get_problem_matrix(
        [expr.canonical_form[0]], nlocal, offsets, {-1: 1}, {-1: 0}, m, None
    )
    tensor = sp.coo_matrix(tensor)
    k = tensor.row.astype(np.int64)  # flat index col * m + row of the (m, nlocal + 1) matrix
    col, row, val = k // m, k % m, tensor.data
    const = col == nlocal
    a = np.zeros(m)
    np.add.at(a, row[const], val[const])
    # local column -> global index
    lmap = np.empty(nlocal, dtype=np.int64)
    for v in variables:
        lmap[offsets[v.id] : offsets[v.id] + v.size] = local2global[v.id] + np.arange(v.size)
    A = sp.csr_matrix(
        (val[~const], (row[~const], lmap[col[~const]])), shape=(m, nglobal), dtype=float
    )
    A.sum_duplicates()
    return A, a


def _affine_by_evaluation(
    expr: cp.Expression, local2global: Mapping[int, int], nglobal: int
) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
    """``expr`` as ``A x + a`` by evaluating it at 0 and at unit vectors (public API only)."""
    variables = expr.variables()
    saved = [v.value for v in variables]
    try:
        for v in variables:
            v.save_value(np.zeros(v.shape))
        a = np.ravel(np.asarray(expr.value, dtype=float), order="F").copy()
        rows, cols, vals = [], [], []
        for v in variables:
            for j in range(v.size):
                e = np.zeros(v.size)
                e[j] = 1.0
                v.save_value(e.reshape(v.shape, order="F"))
                d = np.ravel(np.asarray(expr.value, dtype=float), order="F") - a
                nz = np.flatnonzero(d)
                rows.extend(nz.tolist())
                cols.extend([local2global[v.id] + j] * len(nz))
                vals.extend(d[nz].tolist())
            v.save_value(np.zeros(v.shape))
    finally:
        for v, val in zip(variables, saved, strict=True):
            v.save_value(val)  # bypasses validation, restores None too
    A = sp.csr_matrix((vals, (rows, cols)), shape=(expr.size, nglobal), dtype=float)
    return A, a


class BMIProblem:
    """A bilinear matrix inequality problem (Eq. A.16) and its sequential-SDP solver.

    Declare variables with :meth:`variable`, products with :meth:`bilinear` / :meth:`product`,
    constraints with :meth:`add_constraints` (any cvxpy constraints in the variables and the
    product expressions) and optionally an objective with :meth:`minimize` / :meth:`maximize`;
    then call :meth:`solve`.

    Examples
    --------
    >>> prob = BMIProblem()
    >>> x, y = prob.variable("x"), prob.variable("y")
    >>> prob.add_constraints(prob.product(x, y) == 1, x + y == 2.5)
    >>> res = prob.solve()
    >>> res.status
    'converged'

    Notes
    -----
    Every product returns ``A_u X A_v^T``-type linear combinations of fresh "lifted" variables,
    one per distinct unordered pair of scalar variables, plus the exact linear terms coming from
    constant offsets in the operands. At compile time those lifted variables are tied by linear
    equalities to the entries ``X_ij`` of their component's block ``M_k``, and ``x_k`` (the last
    column of ``M_k``) to the declared variables themselves. After :meth:`solve` the declared
    variables hold the returned ``x`` and the lifted variables hold the exact products of it,
    so ``expr.value`` of any product expression is its true value at ``x``.
    """

    def __init__(self) -> None:
        self._declared: list[_Declared] = []
        self._by_id: dict[int, _Declared] = {}
        self._names: set[str] = set()
        self._nscalar = 0
        self._products: list[_Product] = []
        self._constraints: list[cp.Constraint] = []
        self._objective: cp.Expression | None = None
        self._objective_weight = 1.0
        self._reported_objective: cp.Expression | None = None
        self._sdp: cp.Problem | None = None
        self._components: list[LiftedComponent] = []
        self._canonicalized_for: str | None = None
        self._sdp_variables: list[cp.Variable] = []

    # ------------------------------------------------------------------ declarations
    def variable(
        self, name: str, shape: int | tuple[int, ...] = (), **attributes: Any
    ) -> cp.Variable:
        """Declare a decision variable of the BMI and return it.

        Parameters
        ----------
        name : str
            Unique name, the key of the variable in :attr:`BMIResult.x`.
        shape : int or tuple of int
            ``()`` for a scalar, ``n`` for a vector, ``(m, n)`` for a matrix.
        **attributes
            cvxpy Variable attributes (e.g. ``nonneg=True``, ``bounds=[lb, ub]``).

        Returns
        -------
        cvxpy.Variable
        """
        if name in self._names:
            raise ValueError(f"variable {name!r} already declared")
        shp = (shape,) if isinstance(shape, int | np.integer) else tuple(shape)
        var = cp.Variable(shp, name=name, **attributes)
        d = _Declared(var, name, self._nscalar)
        self._declared.append(d)
        self._by_id[var.id] = d
        self._names.add(name)
        self._nscalar += var.size
        self._invalidate()
        return var

    def bilinear(self, u: Any, v: Any) -> cp.Expression:
        """Expression standing for the outer product ``u v^T`` (entries ``u_i v_j``).

        Parameters
        ----------
        u, v : cvxpy expressions, scalar or 1-D
            Affine in the declared variables (constants allowed, Parameters not).

        Returns
        -------
        cvxpy.Expression
            Shape ``u.shape + v.shape`` (so scalar for two scalars); linear in the lifted
            entries ``X_ij`` and the variables.
        """
        u, v = _as_expr(u), _as_expr(v)
        if u.ndim > 1 or v.ndim > 1:
            raise ValueError("bilinear() takes scalars or vectors; use cp.vec() on matrices")
        A, a = self._affine(u)
        B, b = self._affine(v)
        m, n = u.size, v.size
        N = self._nscalar
        K = sp.coo_matrix(sp.kron(B, A))  # row c*m + r, column j*N + i: B[c, j] A[r, i]
        lifted = self._register(K.row, K.col % N, K.col // N, K.data, m * n)
        out_shape = u.shape + v.shape
        parts: list[cp.Expression | NDArray] = []
        if lifted is not None:
            parts.append(lifted)
        if np.any(b):
            parts.append(cp.reshape(u, (m, 1), order="F") @ b.reshape(1, n))
        if np.any(a):
            parts.append(a.reshape(m, 1) @ cp.reshape(v, (1, n), order="F"))
            if np.any(b):
                parts.append(-np.outer(a, b))
        return self._assemble(parts, (m, n), out_shape)

    def product(self, u: Any, v: Any) -> cp.Expression:
        """Expression standing for the entrywise product ``u * v``.

        Only the pairs ``(u_r, v_r)`` become edges of the product graph, so e.g.
        ``product(c, s)`` for joint cosines and sines does not couple different joints.

        Parameters
        ----------
        u, v : cvxpy expressions of the same shape, or one of them scalar
            Affine in the declared variables (constants allowed, Parameters not).

        Returns
        -------
        cvxpy.Expression
            Shape of the broadcast operands.
        """
        u, v = _as_expr(u), _as_expr(v)
        if u.shape != v.shape and u.size != 1 and v.size != 1:
            raise ValueError(f"product() shapes {u.shape} and {v.shape} do not match")
        out_shape = u.shape if u.size >= v.size else v.shape
        m = max(u.size, v.size)
        A, a = self._affine(u)
        B, b = self._affine(v)
        if u.size != m:
            A, a = sp.csr_matrix(A[np.zeros(m, dtype=int)]), np.full(m, a[0])
        if v.size != m:
            B, b = sp.csr_matrix(B[np.zeros(m, dtype=int)]), np.full(m, b[0])
        rows, ii, jj, vals = [], [], [], []
        for r in range(m):  # row-wise Kronecker (Khatri-Rao) product of A and B
            ia, va = A.indices[A.indptr[r] : A.indptr[r + 1]], A.data[A.indptr[r] : A.indptr[r + 1]]
            ib, vb = B.indices[B.indptr[r] : B.indptr[r + 1]], B.data[B.indptr[r] : B.indptr[r + 1]]
            if len(ia) and len(ib):
                rows.append(np.full(len(ia) * len(ib), r))
                ii.append(np.repeat(ia, len(ib)))
                jj.append(np.tile(ib, len(ia)))
                vals.append(np.outer(va, vb).ravel())
        cat = (lambda xs: np.concatenate(xs)) if rows else (lambda xs: np.zeros(0))
        lifted = self._register(cat(rows), cat(ii), cat(jj), cat(vals), m)
        parts: list[cp.Expression | NDArray] = []
        if lifted is not None:
            parts.append(lifted)
        if np.any(b):
            parts.append(cp.multiply(cp.reshape(u, (u.size,), order="F"), b))
        if np.any(a):
            parts.append(cp.multiply(a, cp.reshape(v, (v.size,), order="F")))
            if np.any(b):
                parts.append(-a * b)
        return self._assemble(parts, (m,), out_shape)

    def cross(self, u: Any, v: Any) -> cp.Expression:
        """Expression standing for the cross product ``u x v`` of two 3-vectors.

        Built from two :meth:`product` calls, so only the pairs ``(u_i, v_j)``, ``i != j``,
        become edges (e.g. ``c_i x p_i`` or ``p_i x e_ij`` in force-closure grasps).
        """
        u, v = _as_expr(u), _as_expr(v)
        if u.shape != (3,) or v.shape != (3,):
            raise ValueError("cross() takes two 3-vectors")
        i, j = [1, 2, 0], [2, 0, 1]
        return self.product(u[i], v[j]) - self.product(u[j], v[i])

    def add_constraints(self, *constraints: cp.Constraint | Iterable[cp.Constraint]) -> None:
        """Add cvxpy constraints (linear, SOC, PSD) in the variables and product expressions."""
        for c in constraints:
            if isinstance(c, cp.Constraint):
                self._constraints.append(c)
            else:
                self._constraints.extend(c)
        self._invalidate()

    def minimize(self, objective: Any, weight: float = 1.0) -> None:
        """Set an objective to minimize, added with ``weight`` to the Algorithm-4 costs.

        The objective (typically linear in the variables and lifted entries) biases which
        rank-one point the iterations reach; without one the problem is a feasibility BMI.
        """
        self._set_objective(_as_expr(objective), weight, 1.0)

    def maximize(self, objective: Any, weight: float = 1.0) -> None:
        """Set an objective to maximize (see :meth:`minimize`)."""
        self._set_objective(_as_expr(objective), weight, -1.0)

    def _set_objective(self, obj: cp.Expression, weight: float, sign: float) -> None:
        internal = obj if sign > 0 else -obj
        if obj.size != 1 or not internal.is_convex():
            raise ValueError("the objective must be a scalar expression, convex once minimized")
        if weight < 0:
            raise ValueError("the objective weight must be nonnegative")
        self._objective, self._objective_weight = internal, float(weight)
        self._reported_objective = obj
        self._invalidate()

    # ------------------------------------------------------------------ compiled problem
    @property
    def variables(self) -> dict[str, cp.Variable]:
        """Declared variables by name."""
        return {d.name: d.var for d in self._declared}

    @property
    def sdp(self) -> cp.Problem:
        """The SDP of Algorithm 4 (built on first access), with Parameters ``w_k``."""
        if self._sdp is None:
            self.compile()
        assert self._sdp is not None
        return self._sdp

    @property
    def components(self) -> list[LiftedComponent]:
        """Connected components of the product graph and their PSD blocks (Eq. A.21)."""
        if self._sdp is None:
            self.compile()
        return list(self._components)

    @property
    def psd_block_sizes(self) -> list[int]:
        """Sides ``n_k + 1`` of the blocks ``M_k``."""
        return [c.block_size for c in self.components]

    def is_dpp(self) -> bool:
        """Whether the SDP is DPP, i.e. re-solves only substitute parameter values."""
        return self.sdp.is_dpp()

    def compile(self) -> cp.Problem:
        """Lift the products into per-component blocks ``M_k >= 0`` and build the SDP.

        The vertices of the product graph are the scalar variables, its edges the products;
        each connected component ``I_k`` (``scipy.sparse.csgraph.connected_components``) gets
        ``M_k = [[X_k, x_k], [x_k^T, 1]] >= 0`` (Eq. A.21), with ``x_k`` tied to the declared
        variables and ``X_k`` to the lifted product entries by linear equalities. Variables in
        no product are in no block. The objective is
        ``sum_k trace(X_k) - 2 w_k^T x_k + weight * f`` with Parameters ``w_k`` (``w = 0`` is
        step 0 of Algorithm 4).

        Returns
        -------
        cvxpy.Problem
        """
        N = self._nscalar
        if self._products:
            pairs = np.vstack([p.pairs for p in self._products])
        else:
            pairs = np.zeros((0, 2), dtype=np.int64)
        adj = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(N, N))
        _, labels = connected_components(adj, directed=False)
        involved = np.unique(pairs)
        comp_labels = list(dict.fromkeys(labels[involved].tolist()))  # by first index
        comp_of = np.full(N, -1, dtype=np.int64)
        pos = np.full(N, -1, dtype=np.int64)
        cons: list[cp.Constraint] = []
        obj_terms: list[cp.Expression] = []
        self._components = []
        for k, lab in enumerate(comp_labels):
            idx = involved[labels[involved] == lab]
            n = len(idx)
            comp_of[idx] = k
            pos[idx] = np.arange(n)
            M = cp.Variable((n + 1, n + 1), symmetric=True, name=f"M_{k}")
            w = cp.Parameter(n, name=f"w_{k}", value=np.zeros(n))
            cons += [M >> 0, M[n, n] == 1]
            for d in self._declared:
                sel = idx[(idx >= d.offset) & (idx < d.offset + d.var.size)]
                if len(sel):
                    flat = cp.reshape(d.var, (d.var.size,), order="F")
                    cons.append(M[pos[sel], n] == flat[sel - d.offset])
            obj_terms.append(cp.trace(M[:n, :n]) - 2 * (w @ M[:n, n]))
            self._components.append(
                LiftedComponent(k, idx, tuple(self._label(i) for i in idx), M, w)
            )
        for p in self._products:
            owner = comp_of[p.pairs[:, 0]]  # a product's pairs may span several components
            for k in np.unique(owner):
                sel = np.flatnonzero(owner == k)
                M = self._components[k].matrix
                cons.append(p.lifted[sel] == M[pos[p.pairs[sel, 0]], pos[p.pairs[sel, 1]]])
        if self._objective is not None:
            obj_terms.append(self._objective_weight * self._objective)
        objective = cp.Minimize(cp.sum(cp.hstack(obj_terms)) if obj_terms else cp.Constant(0.0))
        self._sdp = cp.Problem(objective, self._constraints + cons)
        self._sdp_variables = self._sdp.variables()
        self._canonicalized_for = None
        if not self._sdp.is_dpp():
            warnings.warn(
                "the BMI's SDP is not DPP (parameters in the user constraints/objective?): "
                "every iteration will re-canonicalize it",
                stacklevel=2,
            )
        return self._sdp

    # ------------------------------------------------------------------ Algorithm 4
    def solve(
        self,
        solver: str = "CLARABEL",
        tol: float = 1e-3,
        max_iterations: int = 200,
        restarts: int = 3,
        alpha: float = 0.01,
        restart_alpha: float = 1.0,
        randomize: bool = True,
        seed: int | None = 0,
        stall_iterations: int | None = None,
        stop_on: str = "gap",
        solver_options: Mapping[str, Any] | None = None,
    ) -> BMIResult:
        """Run Algorithm 4 (trace heuristic, then linearized iterations with randomization).

        Parameters
        ----------
        solver : str
            ``"CLARABEL"`` (default) or ``"SCS"`` (any cvxpy SDP solver name works).
        tol : float
            Stop when the rank gap ``sum_k trace(X_k) - x_k^T x_k`` is below ``tol``. Since
            ``X_k - x_k x_k^T >= 0``, every lifted entry is then within ``tol`` of the product.
        max_iterations : int
            Linearized iterations per restart.
        restarts : int
            Extra attempts after the first, each with a fresh random stream, when not converged.
        alpha : float
            Scale of the randomization: ``w ~ N(x, alpha (X - x x^T + s I))`` with
            ``s = max(|1.1 lambda_min(X - x x^T)|, 1e-4)``.
        restart_alpha : float
            The same scale for the first direction of each restart after the first (they all
            start from the step-0 solution, so a wider first sample diversifies them;
            ``1.0`` samples the full covariance as in [71]).
        randomize : bool
            If False, ``w`` is the previous ``x`` (plain Algorithm 4; restarts are then
            pointless and skipped).
        seed : int or None
            Seed of the random streams (one per restart).
        stall_iterations : int or None
            If given, abandon a restart once its smallest gap has not improved by 1 % over this
            many iterations (not in the thesis; saves time on hopeless instances).
        stop_on : {"gap", "t"}
            Quantity compared with ``tol``: the rank gap (the thesis code's criterion) or
            ``t_k`` of Lemma 3, which is ``gap + |x^(k) - w^(k-1)|^2`` and hence stricter.
        solver_options : mapping, optional
            Keyword arguments passed to ``cvxpy.Problem.solve``.

        Returns
        -------
        BMIResult

        Raises
        ------
        cwslib.errors.SolverError
            If the step-0 relaxation is unbounded (only possible through the user objective).

        Notes
        -----
        ``"certified_infeasible"`` is reported only for the solver status ``infeasible`` (a
        Farkas certificate from Clarabel/SCS), never for ``infeasible_inaccurate``. Convergence
        is claimed only from an SDP solved to status ``optimal``. Every restart starts from the
        step-0 solution, which is computed once; the SDP is canonicalized once per solver
        (``compile_time_s``) and every later SDP only changes the Parameters ``w_k``.
        """
        if tol <= 0 or max_iterations < 0 or restarts < 0:
            raise ValueError("need tol > 0, max_iterations >= 0 and restarts >= 0")
        if stop_on not in ("gap", "t"):
            raise ValueError("stop_on must be 'gap' or 't'")
        start = time.perf_counter()
        solver = solver.upper()
        opts = default_solver_options(solver, **(solver_options or {}))
        prob = self.sdp
        compile_time = 0.0
        if self._canonicalized_for != solver:
            t0 = time.perf_counter()
            prob.get_problem_data(solver, solver_opts=opts)
            compile_time = time.perf_counter() - t0
            self._canonicalized_for = solver
        comps = self._components
        t_hist: list[float] = []
        gap_hist: list[float] = []
        sdp_times: list[float] = []
        iterations: list[int] = []
        notes: list[str] = []

        def run(ws: Sequence[NDArray[np.float64]]) -> str:
            for c, w in zip(comps, ws, strict=True):
                c.direction.value = w
            t0 = time.perf_counter()
            try:
                with warnings.catch_warnings():  # inaccuracy is judged from the status
                    warnings.filterwarnings("ignore", message="Solution may be inaccurate")
                    prob.solve(solver=solver, **opts)
                status = prob.status
            except cp.error.SolverError as err:
                status = f"solver_error: {err}"
            sdp_times.append(time.perf_counter() - t0)
            return status

        def measure(ws: Sequence[NDArray[np.float64]]) -> tuple[float, float]:
            t = gap = 0.0
            for c, w in zip(comps, ws, strict=True):
                X, x = c.split()
                tr = float(np.trace(X))
                t += tr - 2.0 * float(w @ x) + float(w @ w)
                gap += tr - float(x @ x)
            return t, gap

        def finish(status: str, best: _Iterate | None, message: str) -> BMIResult:
            res = BMIResult(
                status=status,
                x={},
                t_history=t_hist,
                gap_history=gap_hist,
                num_sdp=len(sdp_times),
                solve_time_s=0.0,
                solver=solver,
                iterations=iterations,
                sdp_times_s=sdp_times,
                compile_time_s=compile_time,
                message=message,
                psd_sizes=[int(c.args[0].shape[0]) for c in prob.constraints
                           if isinstance(c, cp.constraints.PSD)],
            )
            if best is not None:
                self._restore(best.snapshot)
                res.x = {d.name: _value(d.var) for d in self._declared}
                res.gap = best.gap
                res.residual, res.objective = self._rank_one_check()
            res.solve_time_s = time.perf_counter() - start
            return res

        # step 0: trace heuristic
        zeros = [np.zeros(c.size) for c in comps]
        status0 = run(zeros)
        if status0 == cp.INFEASIBLE:
            t_hist.append(float("nan"))
            gap_hist.append(float("nan"))
            return finish(
                CERTIFIED_INFEASIBLE, None, "step-0 relaxation infeasible: the BMI is infeasible"
            )
        if status0 not in _USABLE:
            if status0 in (cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
                raise SolverError("bmi step 0", status0, "relaxation unbounded (objective?)")
            t_hist.append(float("nan"))
            gap_hist.append(float("nan"))
            return finish(NOT_CONVERGED, None, f"step-0 relaxation: solver status {status0!r}")
        t0_, gap0 = measure(zeros)
        t_hist.append(t0_)
        gap_hist.append(gap0)
        best = _Iterate(gap0, self._snapshot(), status0)
        if (gap0 if stop_on == "gap" else t0_) < tol and status0 == cp.OPTIMAL:
            return finish(CONVERGED, best, "step-0 solution has rank one")
        step0 = [c.split() for c in comps]

        streams = np.random.SeedSequence(seed).spawn(restarts + 1)
        n_runs = restarts + 1 if randomize else 1
        for r in range(n_runs):
            rng = np.random.default_rng(streams[r])
            state = step0
            run_best = np.inf
            since = 0
            k = 0
            for k in range(1, max_iterations + 1):
                a = restart_alpha if (r > 0 and k == 1) else alpha
                ws = (
                    [_sample(rng, X, x, a) for X, x in state]
                    if randomize
                    else [x for _, x in state]
                )
                status = run(ws)
                if status not in _USABLE:
                    t_hist.append(float("nan"))
                    gap_hist.append(float("nan"))
                    notes.append(f"restart {r} iteration {k}: solver status {status!r}")
                    break
                t_k, gap_k = measure(ws)
                t_hist.append(t_k)
                gap_hist.append(gap_k)
                if gap_k < best.gap:
                    best = _Iterate(gap_k, self._snapshot(), status)
                crit = gap_k if stop_on == "gap" else t_k
                if crit < tol and status == cp.OPTIMAL:
                    iterations.append(k)
                    best = _Iterate(gap_k, self._snapshot(), status)
                    return finish(
                        CONVERGED,
                        best,
                        f"{stop_on} {crit:.2e} < {tol:g} (restart {r}, iteration {k})",
                    )
                state = [c.split() for c in comps]
                if gap_k < 0.99 * run_best:
                    run_best, since = gap_k, 0
                else:
                    since += 1
                if stall_iterations is not None and since >= stall_iterations:
                    notes.append(f"restart {r} stalled at gap {run_best:.3g}")
                    break
            iterations.append(k)
        msg = f"best gap {best.gap:.3g} >= tol {tol:g} after {len(sdp_times)} SDPs"
        return finish(NOT_CONVERGED, best, "; ".join([msg, *notes]))

    # ------------------------------------------------------------------ helpers
    def _invalidate(self) -> None:
        self._sdp = None
        self._components = []
        self._canonicalized_for = None

    def _label(self, g: int) -> str:
        for d in reversed(self._declared):
            if g >= d.offset:
                j = g - d.offset
                if d.var.ndim == 0:
                    return d.name
                idx = np.unravel_index(j, d.var.shape, order="F")
                return f"{d.name}[{','.join(str(int(i)) for i in idx)}]"
        raise IndexError(g)

    def _affine(self, expr: cp.Expression) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
        if expr.parameters():
            raise ValueError("product operands may not contain cvxpy Parameters")
        if not expr.is_affine():
            raise ValueError("product operands must be affine in the declared variables")
        local2global = {}
        for v in expr.variables():
            if v.id not in self._by_id:
                raise ValueError(
                    f"variable {v.name()!r} in a product was not declared with variable()"
                )
            local2global[v.id] = self._by_id[v.id].offset
        if not local2global:
            return sp.csr_matrix((expr.size, self._nscalar)), np.ravel(
                np.asarray(expr.value, dtype=float), order="F"
            )
        try:
            return _affine_internal(expr, local2global, self._nscalar)
        except Exception:  # cvxpy internals changed: take the public route
            return _affine_by_evaluation(expr, local2global, self._nscalar)

    def _register(
        self,
        rows: NDArray,
        ii: NDArray,
        jj: NDArray,
        vals: NDArray,
        out_size: int,
    ) -> cp.Expression | None:
        """Lifted variables for the scalar pairs (ii, jj) and ``C @ lifted`` (flat, F order)."""
        rows, vals = np.asarray(rows, dtype=np.int64), np.asarray(vals, dtype=float)
        lo = np.minimum(ii, jj).astype(np.int64)
        hi = np.maximum(ii, jj).astype(np.int64)
        keys, inv = np.unique(lo * self._nscalar + hi, return_inverse=True)
        C = sp.csc_matrix((vals, (rows, inv.ravel())), shape=(out_size, len(keys)))
        C.sum_duplicates()
        C.eliminate_zeros()
        keep = np.flatnonzero(np.diff(C.indptr))
        if not len(keep):
            return None
        C = C[:, keep]
        keys = keys[keep]
        pairs = np.column_stack([keys // self._nscalar, keys % self._nscalar])
        lifted = cp.Variable(len(keys), name=f"lifted_{len(self._products)}")
        self._products.append(_Product(lifted, pairs))
        self._invalidate()
        return sp.csr_matrix(C) @ lifted

    @staticmethod
    def _assemble(
        parts: list[cp.Expression | NDArray],
        work_shape: tuple[int, ...],
        out_shape: tuple[int, ...],
    ) -> cp.Expression:
        total: cp.Expression | None = None
        for p in parts:
            e = p if isinstance(p, cp.Expression) else cp.Constant(p)
            if e.shape != work_shape:
                e = cp.reshape(e, work_shape, order="F")
            total = e if total is None else total + e
        if total is None:
            total = cp.Constant(np.zeros(work_shape))
        if total.shape != out_shape:
            total = cp.reshape(total, out_shape, order="F")
        return total

    def _all_variables(self) -> list[cp.Variable]:
        if self._sdp is None:
            self.compile()
        return self._sdp_variables

    def _snapshot(self) -> dict[int, Any]:
        return {
            v.id: (None if v.value is None else np.array(v.value, copy=True))
            for v in self._all_variables()
        }

    def _restore(self, snap: Mapping[int, Any]) -> None:
        for v in self._all_variables():
            if v.id in snap:
                v.save_value(snap[v.id])

    def _rank_one_check(self) -> tuple[float, float | None]:
        """Set the lifted entries to exact products of ``x``; user constraint violation."""
        xs = np.zeros(self._nscalar)
        for d in self._declared:
            if d.var.value is not None:
                xs[d.offset : d.offset + d.var.size] = np.ravel(d.var.value, order="F")
        for p in self._products:
            p.lifted.save_value(xs[p.pairs[:, 0]] * xs[p.pairs[:, 1]])
        try:
            viol = [float(np.max(np.atleast_1d(c.violation()))) for c in self._constraints]
            residual = max(viol, default=0.0)
        except (ValueError, TypeError):
            residual = float("nan")
        objective = None
        rep = self._reported_objective
        if rep is not None and rep.value is not None:
            objective = float(rep.value)
        return residual, objective


def _value(var: cp.Variable) -> float | NDArray[np.float64] | None:
    if var.value is None:
        return None
    if var.ndim == 0:
        return float(var.value)
    return np.array(var.value, dtype=float, copy=True)


def _sample(
    rng: np.random.Generator, X: NDArray[np.float64], x: NDArray[np.float64], alpha: float
) -> NDArray[np.float64]:
    """Random direction ``w ~ N(x, alpha (X - x x^T + max(|1.1 lambda_min|, 1e-4) I))``."""
    cov = X - np.outer(x, x)
    cov = 0.5 * (cov + cov.T)
    lam, vec = np.linalg.eigh(cov)
    shift = max(abs(1.1 * lam[0]), 1e-4)
    std = np.sqrt(np.maximum(alpha * (lam + shift), 0.0))
    return x + vec @ (std * rng.standard_normal(len(x)))
