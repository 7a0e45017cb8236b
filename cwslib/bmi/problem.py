"""The lifted problem of a bilinear matrix inequality (thesis appendix A.3, Eq. A.16-A.21).

A BMI (Eq. A.16) is a matrix inequality ``F0 + sum_i x_i F_i + sum_ij x_i x_j F_ij >= 0``.
Every product ``x_i x_j`` is replaced by the entry ``X_ij`` of a lifted matrix and the
rank-constrained LMI of Eq. (A.17)-(A.20) is relaxed to ``M = [[X, x], [x^T, 1]] >= 0``, one
block per connected component of the product graph (Eq. A.21,
:mod:`cwslib.bmi.components`).

:class:`BMIProblem` holds the problem data: the decision variables (:meth:`BMIProblem.variable`),
the bilinear products (:meth:`BMIProblem.bilinear` for ``u v^T``, :meth:`BMIProblem.product` for
``u * v`` entrywise, :meth:`BMIProblem.cross` for ``u x v``), returned as cvxpy expressions in
the lifted entries, ordinary cvxpy constraints (linear, SOC, LMI) written in both, an optional
objective, and the compiled SDP (:meth:`BMIProblem.compile`) with the directions ``w_k`` as
Parameters. The algorithm that solves it, Algorithm 4, is :mod:`cwslib.bmi.sequential`
(:meth:`BMIProblem.solve`).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Iterable, Mapping
from typing import Any

import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from cwslib.bmi.affine import affine_coefficients, rowwise_kron_terms
from cwslib.bmi.components import (
    DeclaredVariable,
    LiftedComponent,
    LiftedProduct,
    lift_components,
    product_components,
    scalar_label,
    tie_products,
)
from cwslib.bmi.sequential import solve_bmi

__all__ = ["BMIProblem"]


def _as_expr(u: Any) -> cp.Expression:
    return u if isinstance(u, cp.Expression) else cp.Constant(u)


class BMIProblem:
    """A bilinear matrix inequality problem (Eq. A.16), lifted into one SDP (Eq. A.21).

    Declare variables with :meth:`variable`, products with :meth:`bilinear` / :meth:`product`,
    constraints with :meth:`add_constraints` (any cvxpy constraints in the variables and the
    product expressions) and optionally an objective with :meth:`minimize` / :meth:`maximize`;
    then call :meth:`solve` (Algorithm 4, :func:`cwslib.bmi.sequential.solve_bmi`).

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

    # Algorithm 4 lives apart from the problem data: prob.solve(...) is solve_bmi(prob, ...)
    solve = solve_bmi

    def __init__(self) -> None:
        self._declared: list[DeclaredVariable] = []
        self._by_id: dict[int, DeclaredVariable] = {}
        self._names: set[str] = set()
        self._nscalar = 0
        self._products: list[LiftedProduct] = []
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
        d = DeclaredVariable(var, name, self._nscalar)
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
        rows, ii, jj, vals = rowwise_kron_terms(A, B)
        lifted = self._register(rows, ii, jj, vals, m)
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

    def component_points(self, values: Mapping[str, Any]) -> list[NDArray[np.float64]]:
        """``x_k`` of every component at the point ``values`` (declared name -> value).

        Declared variables missing from ``values`` count as zero. Used as the directions
        ``w_k`` of a warm-started step 0 (``solve_bmi(..., initial=values)``).
        """
        flat = np.zeros(self._nscalar)
        names = {d.name: d for d in self._declared}
        for name, val in values.items():
            if name not in names:
                raise KeyError(f"no declared variable {name!r}")
            d = names[name]
            arr = np.asarray(val, dtype=float)
            if arr.size != d.var.size:
                raise ValueError(f"{name!r} needs {d.var.size} entries, got {arr.size}")
            flat[d.offset : d.offset + d.var.size] = arr.reshape(-1, order="F")
        return [flat[c.indices] for c in self.components]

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
        groups = product_components(self._products, self._nscalar)
        self._components, cons, obj_terms = lift_components(groups, self._declared, self._label)
        cons += tie_products(self._products, self._components, self._nscalar)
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

    def canonicalize(self, solver: str, solver_opts: Mapping[str, Any]) -> float:
        """Canonicalize the SDP for ``solver`` once; seconds it took (0 when already done).

        Later solves with the same solver only substitute the Parameters ``w_k`` (DPP).
        """
        prob = self.sdp
        if self._canonicalized_for == solver:
            return 0.0
        t0 = time.perf_counter()
        prob.get_problem_data(solver, solver_opts=solver_opts)
        self._canonicalized_for = solver
        return time.perf_counter() - t0

    # ------------------------------------------------------------------ iterates
    def snapshot(self) -> dict[int, Any]:
        """Copies of the values of every SDP variable (to :meth:`restore` an iterate)."""
        return {
            v.id: (None if v.value is None else np.array(v.value, copy=True))
            for v in self._all_variables()
        }

    def restore(self, snap: Mapping[int, Any]) -> None:
        """Put back the variable values of a :meth:`snapshot`."""
        for v in self._all_variables():
            if v.id in snap:
                v.save_value(snap[v.id])

    def declared_values(self) -> dict[str, float | NDArray[np.float64] | None]:
        """Current values of the declared variables by name (floats for scalars)."""
        return {d.name: _value(d.var) for d in self._declared}

    def rank_one_check(self) -> tuple[float, float | None]:
        """Set the lifted entries to exact products of ``x``; user constraint violation.

        Returns
        -------
        (residual, objective)
            Largest violation of the user's constraints (``nan`` if it cannot be evaluated)
            and the user objective (None without one).
        """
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

    # ------------------------------------------------------------------ helpers
    def _invalidate(self) -> None:
        self._sdp = None
        self._components = []
        self._canonicalized_for = None

    def _label(self, g: int) -> str:
        return scalar_label(self._declared, g)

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
        return affine_coefficients(expr, local2global, self._nscalar)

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
        self._products.append(LiftedProduct(lifted, pairs))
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


def _value(var: cp.Variable) -> float | NDArray[np.float64] | None:
    if var.value is None:
        return None
    if var.ndim == 0:
        return float(var.value)
    return np.array(var.value, dtype=float, copy=True)
