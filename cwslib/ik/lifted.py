"""A lifted SDP whose only variables are its blocks ``M_k``, solved by Clarabel directly.

The relaxation of Algorithm 4 (thesis App. A.3, Eq. A.17-A.21) for a BMI whose constraints are
linear in the entries of per-component blocks ``M_k = [[X_k, x_k], [x_k^T, 1]] >= 0``. Writing
the constraints straight in those entries (no declared or lifted variables tied to them by
equalities, as :class:`cwslib.bmi.BMIProblem` builds them through cvxpy) gives the smallest
conic program; it is assembled once and every re-solve only changes the right-hand side
(a parameter such as an IK target) and the linear cost (the directions ``w_k``), through
``clarabel.DefaultSolver.update`` without any canonicalization.

:class:`BlockSDP` follows the protocol :func:`cwslib.bmi.solve_bmi` uses on a
:class:`~cwslib.bmi.BMIProblem` (``sdp``, ``components`` as
:class:`~cwslib.bmi.LiftedComponent` whose ``matrix`` values this module sets, ``canonicalize``,
``snapshot``/``restore``, ``declared_values``, ``rank_one_check``), so the same Algorithm 4
runs on it: ``solve_bmi(block_sdp, ...)``.

Linear forms are numpy rows of length ``nvar + 1`` (coefficients of the block entries, then the
constant): :meth:`BlockSDP.entry`, :meth:`BlockSDP.x` and :meth:`BlockSDP.constant` build them.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import clarabel
import cvxpy as cp
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import LiftedComponent

__all__ = ["BlockSDP"]

_STATUS = {
    "Solved": cp.OPTIMAL,
    "AlmostSolved": cp.OPTIMAL_INACCURATE,
    "PrimalInfeasible": cp.INFEASIBLE,
    "AlmostPrimalInfeasible": cp.INFEASIBLE_INACCURATE,
    "DualInfeasible": cp.UNBOUNDED,
    "AlmostDualInfeasible": cp.UNBOUNDED_INACCURATE,
    "MaxIterations": cp.USER_LIMIT,
    "MaxTime": cp.USER_LIMIT,
}


class _SDPHandle:
    """What :func:`cwslib.bmi.solve_bmi` calls ``problem.sdp``: ``solve``, ``status``."""

    def __init__(self, owner: BlockSDP) -> None:
        self._owner = owner
        self.status: str | None = None
        self.constraints = [c.matrix >> 0 for c in owner.components]

    def solve(self, solver: str = "CLARABEL", **opts: Any) -> None:
        if solver.upper() != "CLARABEL":
            raise ValueError(f"BlockSDP solves with Clarabel only, got solver {solver!r}")
        self.status = self._owner.solve_relaxation(opts)


class BlockSDP:
    """Lifted SDP over blocks ``M_k`` with a parameterized right-hand side.

    Parameters
    ----------
    blocks : sequence of sequence of str
        Labels of the scalar variables of each block (block ``k`` has side
        ``len(blocks[k]) + 1``).
    num_parameters : int
        Length of the parameter vector ``theta`` entering equality right-hand sides.
    """

    def __init__(self, blocks: Sequence[Sequence[str]], num_parameters: int = 0) -> None:
        self.components: list[LiftedComponent] = []
        self._col: list[dict[tuple[int, int], int]] = []
        n = first = 0
        for k, lab in enumerate(blocks):
            m = len(lab) + 1
            self.components.append(LiftedComponent(
                k, np.arange(first, first + m - 1), tuple(lab),
                cp.Variable((m, m), symmetric=True, name=f"M_{k}"),
                cp.Parameter(m - 1, name=f"w_{k}", value=np.zeros(m - 1))))
            first += m - 1
            cols = {}
            for j in range(m):
                for i in range(j + 1):
                    if (i, j) != (m - 1, m - 1):
                        cols[(i, j)] = n
                        n += 1
            self._col.append(cols)
        self.nvar = n
        self.num_parameters = num_parameters
        self.parameter = np.zeros(num_parameters)
        self._eq: list[tuple[NDArray, NDArray]] = []
        self._ge: list[NDArray] = []
        self._solver: clarabel.DefaultSolver | None = None
        self._data: dict[str, Any] = {}
        self.sdp = _SDPHandle(self)

    # ------------------------------------------------------------------ linear forms
    def constant(self, values: ArrayLike) -> NDArray[np.float64]:
        """Rows (one per value) of constant linear forms."""
        v = np.atleast_1d(np.asarray(values, dtype=float))
        rows = np.zeros((len(v), self.nvar + 1))
        rows[:, -1] = v
        return rows

    def entry(self, k: int, i: int, j: int) -> NDArray[np.float64]:
        """The linear form ``M_k[i, j]`` (the corner ``M_k[n, n]`` is the constant 1)."""
        row = np.zeros(self.nvar + 1)
        a, b = min(i, j), max(i, j)
        col = self._col[k].get((a, b))
        if col is None:
            row[-1] = 1.0
        else:
            row[col] = 1.0
        return row

    def x(self, k: int, i: int) -> NDArray[np.float64]:
        """The linear form of the variable ``x_k[i] = M_k[i, n]``."""
        return self.entry(k, i, self.components[k].size)

    def lifted(self, k: int) -> NDArray[np.float64]:
        """``X_k`` as an ``(n, n, nvar + 1)`` array of linear forms."""
        n = self.components[k].size
        return np.array([[self.entry(k, i, j) for j in range(n)] for i in range(n)])

    # ------------------------------------------------------------------ constraints
    def add_eq(self, rows: ArrayLike, parameter_map: ArrayLike | None = None) -> None:
        """``rows . [v; 1] == parameter_map @ theta`` (zero right-hand side without a map)."""
        r = np.atleast_2d(np.asarray(rows, dtype=float))
        P = (np.zeros((len(r), self.num_parameters)) if parameter_map is None
             else np.atleast_2d(np.asarray(parameter_map, dtype=float)))
        self._eq.append((r, P))
        self._solver = None

    def add_ge(self, rows: ArrayLike) -> None:
        """``rows . [v; 1] >= 0``."""
        self._ge.append(np.atleast_2d(np.asarray(rows, dtype=float)))
        self._solver = None

    # ------------------------------------------------------------------ compiled data
    def _assemble(self) -> None:
        eq = np.vstack([r for r, _ in self._eq]) if self._eq else np.zeros((0, self.nvar + 1))
        P = (np.vstack([p for _, p in self._eq]) if self._eq
             else np.zeros((0, self.num_parameters)))
        ge = np.vstack(self._ge) if self._ge else np.zeros((0, self.nvar + 1))
        psd_rows, psd_cols, psd_vals, psd_b = [], [], [], []
        row = 0
        for c, cols in zip(self.components, self._col, strict=True):
            m = c.block_size
            for j in range(m):
                for i in range(j + 1):
                    if (i, j) == (m - 1, m - 1):
                        psd_b.append(1.0)
                    else:
                        psd_rows.append(row)
                        psd_cols.append(cols[(i, j)])
                        psd_vals.append(-(1.0 if i == j else np.sqrt(2.0)))
                        psd_b.append(0.0)
                    row += 1
        A_psd = sp.csc_matrix((psd_vals, (psd_rows, psd_cols)), shape=(row, self.nvar))
        A = sp.vstack([sp.csc_matrix(eq[:, :-1]), sp.csc_matrix(-ge[:, :-1]), A_psd]).tocsc()
        self._data = {
            "A": A, "b_eq": -eq[:, -1], "P_eq": P, "b_ge": ge[:, -1],
            "b_psd": np.asarray(psd_b), "eq": eq, "ge": ge,
            "cones": [clarabel.ZeroConeT(len(eq)), clarabel.NonnegativeConeT(len(ge))]
            + [clarabel.PSDTriangleConeT(c.block_size) for c in self.components],
        }

    def _b(self) -> NDArray[np.float64]:
        d = self._data
        return np.concatenate([d["b_eq"] + d["P_eq"] @ self.parameter, d["b_ge"], d["b_psd"]])

    def _q(self) -> NDArray[np.float64]:
        q = np.zeros(self.nvar)
        for c, cols in zip(self.components, self._col, strict=True):
            n = c.size
            for i in range(n):
                q[cols[(i, i)]] += 1.0
                q[cols[(i, n)]] -= 2.0 * c.direction.value[i]
        return q

    def canonicalize(self, solver: str = "CLARABEL", solver_opts: Mapping[str, Any] | None = None
                     ) -> float:
        """Assemble the conic data and set Clarabel up once; seconds it took (0 if done)."""
        if solver.upper() != "CLARABEL":
            raise ValueError(f"BlockSDP solves with Clarabel only, got solver {solver!r}")
        if self._solver is not None:
            return 0.0
        t0 = time.perf_counter()
        self._assemble()
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.presolve_enable = False  # data updates need both off
        settings.chordal_decomposition_enable = False
        for key, val in (solver_opts or {}).items():
            setattr(settings, key, val)
        d = self._data
        P = sp.csc_matrix((self.nvar, self.nvar))
        self._solver = clarabel.DefaultSolver(P, self._q(), d["A"], self._b(), d["cones"],
                                              settings)
        return time.perf_counter() - t0

    def solve_relaxation(self, opts: Mapping[str, Any] | None = None) -> str:
        """Solve with the current parameter and directions; the status (cvxpy's strings).

        The blocks' values are set when a solution is present (optimal or inaccurate).
        """
        if self._solver is None:
            self.canonicalize("CLARABEL", opts)
        else:
            self._solver.update(q=self._q(), b=self._b())
        sol = self._solver.solve()
        status = _STATUS.get(str(sol.status), cp.SOLVER_ERROR)
        if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            self._unpack(np.asarray(sol.x))
        return status

    def _unpack(self, v: NDArray[np.float64]) -> None:
        for c, cols in zip(self.components, self._col, strict=True):
            m = c.block_size
            M = np.zeros((m, m))
            M[m - 1, m - 1] = 1.0
            for (i, j), col in cols.items():
                M[i, j] = M[j, i] = v[col]
            c.matrix.save_value(M)

    # ------------------------------------------------------------------ iterates
    def snapshot(self) -> dict[int, Any]:
        """Copies of the blocks' values."""
        return {c.index: None if c.matrix.value is None else np.array(c.matrix.value)
                for c in self.components}

    def restore(self, snap: Mapping[int, Any]) -> None:
        """Put back the blocks of a :meth:`snapshot`."""
        for c in self.components:
            if c.index in snap:
                c.matrix.save_value(None if snap[c.index] is None else snap[c.index].copy())

    def declared_values(self) -> dict[str, Any]:
        """``x_k`` of every block, by ``"block_<k>"``."""
        return {f"block_{c.index}": None if c.matrix.value is None else c.split()[1]
                for c in self.components}

    def rank_one_vector(self) -> NDArray[np.float64]:
        """The variable vector with every block replaced by ``[x x^T, x; x^T, 1]``."""
        v = np.zeros(self.nvar)
        for c, cols in zip(self.components, self._col, strict=True):
            if c.matrix.value is None:
                continue
            x = np.append(c.split()[1], 1.0)
            for (i, j), col in cols.items():
                v[col] = x[i] * x[j]
        return v

    def rank_one_check(self) -> tuple[float, None]:
        """Largest constraint violation at the rank-one point of the current ``x_k``."""
        if not self._data:
            self._assemble()
        v1 = np.append(self.rank_one_vector(), 1.0)
        d = self._data
        viol = [0.0]
        if len(d["eq"]):
            viol.append(float(np.max(np.abs(d["eq"] @ v1 - d["P_eq"] @ self.parameter))))
        if len(d["ge"]):
            viol.append(float(np.max(-(d["ge"] @ v1))))
        return max(viol), None

    def to_cvxpy(self) -> tuple[cp.Problem, list[cp.Variable]]:
        """The same step-0 SDP (``w = 0``) through cvxpy, for cross-checks."""
        Ms = [cp.Variable((c.block_size,) * 2, symmetric=True) for c in self.components]
        parts = []
        for M, cols in zip(Ms, self._col, strict=True):
            order = sorted(cols.items(), key=lambda kv: kv[1])
            parts += [M[i, j] for (i, j), _ in order]
        v = cp.hstack(parts)
        cons = [M >> 0 for M in Ms] + [M[-1, -1] == 1 for M in Ms]
        for r, P in self._eq:
            cons.append(r[:, :-1] @ v + r[:, -1] == P @ self.parameter)
        for r in self._ge:
            cons.append(r[:, :-1] @ v + r[:, -1] >= 0)
        obj = sum(cp.trace(M[:-1, :-1]) for M in Ms)
        return cp.Problem(cp.Minimize(obj), cons), Ms
