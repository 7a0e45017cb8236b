"""A nonlinear program assembled from small named casadi Functions, for IPOPT.

Variables are named blocks of SX symbols. Constraints and costs are either small SX
expressions of those symbols (gathered into one Function per group, e.g. per knot) or calls of
shared Functions (the knot kinematics, the certificate of one contact mode) on variable blocks.
The Jacobian of the constraints and the Hessian of the Lagrangian are assembled from each
Function's own SX derivatives, built once per Function and evaluated at every call: the
expensive kinematics are differentiated once instead of once per knot. Measured on the
12-knot phase-1 NLP of TALOS: casadi's derivatives of the whole expanded graph took 26 s to
build (Hessian 70 ms per evaluation), of the unexpanded graph 8 s (270 ms); assembled here,
1.5 s (66 ms).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

__all__ = ["BlockNLP", "IterationLog", "NLPSolution"]

log = logging.getLogger(__name__)


class IterationLog(ca.Callback):
    """IPOPT ``iteration_callback`` that logs every ``every``-th iteration of solve ``name``
    (objective, largest constraint violation, elapsed time) at INFO level."""

    def __init__(self, name: str, n: int, m: int, lbg: NDArray, ubg: NDArray,
                 every: int = 25) -> None:
        ca.Callback.__init__(self)
        self.label, self.n, self.m, self.every = name, n, m, max(int(every), 1)
        self.lbg, self.ubg = np.asarray(lbg, float), np.asarray(ubg, float)
        self.iteration, self.t0 = 0, time.perf_counter()
        self.construct(f"{name}_iterations", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        if name == "f":
            return ca.Sparsity.scalar()
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.n)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.m)
        return ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        self.iteration += 1
        if self.iteration % self.every == 0:
            names = [ca.nlpsol_out(i) for i in range(ca.nlpsol_n_out())]
            f = float(arg[names.index("f")])
            g = np.asarray(arg[names.index("g")], float).reshape(-1)
            viol = float(np.maximum(self.lbg - g, g - self.ubg).max(initial=0.0))
            log.info("%s: iteration %d, objective %.6g, constraint violation %.2e, %.0f s",
                     self.label, self.iteration, f, viol, time.perf_counter() - self.t0)
        return [0]


@dataclass
class _Entry:
    """One call ``F(x[idx])`` filling constraint rows ``rows`` (or a cost term)."""

    F: ca.Function
    idx: NDArray[np.int64]
    rows: slice


@dataclass
class NLPSolution:
    """IPOPT's result: primal values, constraint values and violations, solver stats."""

    x: NDArray[np.float64]
    g: NDArray[np.float64]
    violation: NDArray[np.float64]
    lam_g: NDArray[np.float64]
    stats: dict[str, Any] = field(default_factory=dict)


def _derivatives(F: ca.Function) -> tuple[ca.Function, ca.Function, ca.Function]:
    """``(F_cat, jac, hess)`` of a Function with one vector output, on its concatenated
    inputs: the Jacobian and the upper triangle of the Hessian of ``lam^T F``."""
    xs = [ca.SX.sym(f"x{k}", F.sparsity_in(k).numel()) for k in range(F.n_in())]
    xc = ca.vertcat(*xs)
    out = F(*[ca.reshape(x, F.sparsity_in(k).shape) for k, x in enumerate(xs)])
    y = ca.vec(out[0] if isinstance(out, list | tuple) else out)
    lam = ca.SX.sym("lam", y.numel())
    name = F.name()
    fcat = ca.Function(f"{name}_cat", [xc], [y])
    jac = ca.Function(f"{name}_jac", [xc], [ca.jacobian(y, xc)])
    H = ca.triu(ca.hessian(ca.dot(lam, y), xc)[0])
    hess = ca.Function(f"{name}_hess", [xc, lam], [H])
    return fcat, jac, hess


class BlockNLP:
    """Variable blocks, grouped small constraints and calls of shared Functions."""

    def __init__(self) -> None:
        self._blocks: list[tuple[str, ca.SX, NDArray, NDArray, NDArray]] = []
        self._index: dict[str, int] = {}
        self._n = 0
        self._groups: dict[str, list[tuple[ca.SX, NDArray, NDArray, Any]]] = {}
        self._calls: list[tuple[ca.Function, list[ca.SX], NDArray, NDArray, Any]] = []
        self._cost_exprs: list[ca.SX] = []
        self._cost_calls: list[tuple[ca.Function, list[ca.SX]]] = []
        self._derivs: dict[str, tuple[ca.Function, ca.Function, ca.Function]] = {}
        #: per constraint block, its tag and rows in ``g`` (filled by :meth:`build`)
        self.blocks_meta: list[tuple[Any, slice]] = []
        #: IPOPT iterations between progress lines (:class:`IterationLog`)
        self.log_every = 25

    # ------------------------------------------------------------------ declaration
    def variable(self, name: str, n: int, lb: Any, ub: Any, x0: Any) -> ca.SX:
        """A block of ``n`` variables with bounds and initial value (broadcast)."""
        if name in {b[0] for b in self._blocks}:
            raise ValueError(f"duplicate variable block {name!r}")
        x = ca.SX.sym(name, n)
        for k in range(n):
            self._index[x[k].name()] = self._n + k
        self._n += n
        full = [np.broadcast_to(np.asarray(a, float), (n,)).copy() for a in (lb, ub, x0)]
        self._blocks.append((name, x, *full))
        return x

    def set_initial(self, name: str, value: Any) -> None:
        """Initial value of a block."""
        for k, b in enumerate(self._blocks):
            if b[0] == name:
                v = np.broadcast_to(np.asarray(value, float), (b[1].numel(),)).copy()
                self._blocks[k] = (*b[:4], v)
                return
        raise KeyError(name)

    def constrain(self, expr: ca.SX, lb: Any, ub: Any, tag: Any, group: str) -> None:
        """``lb <= expr <= ub`` for a small SX expression of the variables; ``group``
        gathers expressions into one Function (e.g. all small constraints of a knot)."""
        e = ca.vec(expr)
        n = e.numel()
        lbv = np.broadcast_to(np.asarray(lb, float), (n,)).copy()
        ubv = np.broadcast_to(np.asarray(ub, float), (n,)).copy()
        self._groups.setdefault(group, []).append((e, lbv, ubv, tag))

    def constrain_call(
        self, F: ca.Function, args: Sequence[ca.SX], lb: Any, ub: Any, tag: Any
    ) -> None:
        """``lb <= F(*args) <= ub`` with every argument a vector of variable symbols."""
        n = F.sparsity_out(0).numel()
        lbv = np.broadcast_to(np.asarray(lb, float), (n,)).copy()
        ubv = np.broadcast_to(np.asarray(ub, float), (n,)).copy()
        self._calls.append((F, list(args), lbv, ubv, tag))

    def minimize(self, expr: ca.SX) -> None:
        """Add a small scalar SX cost term."""
        self._cost_exprs.append(expr)

    # ------------------------------------------------------------------ access
    @property
    def num_variables(self) -> int:
        """Size of ``x``."""
        return self._n

    def slices(self) -> dict[str, slice]:
        """Position of every variable block in ``x``."""
        out, k = {}, 0
        for name, x, *_ in self._blocks:
            out[name] = slice(k, k + x.numel())
            k += x.numel()
        return out

    def indices(self, args: Sequence[ca.SX]) -> NDArray[np.int64]:
        """Global indices of the entries of symbol vectors."""
        out = []
        for a in args:
            for k in range(a.numel()):
                el = a[k]
                if not el.is_symbolic():
                    raise ValueError("call arguments must be variable symbols")
                out.append(self._index[el.name()])
        return np.array(out, dtype=np.int64)

    # ------------------------------------------------------------------ assembly
    def _entry(self, F: ca.Function, idx: NDArray, rows: slice) -> _Entry:
        if F.name() not in self._derivs:
            self._derivs[F.name()] = _derivatives(F)
        return _Entry(F, idx, rows)

    def _assemble(self) -> tuple[list[_Entry], list[_Entry], NDArray, NDArray]:
        entries, lbg, ubg, row = [], [], [], 0
        self.blocks_meta = []
        for gname, items in self._groups.items():
            g = ca.vertcat(*[e for e, *_ in items])
            syms = ca.symvar(g)
            xg = ca.vertcat(*syms) if syms else ca.SX(0, 1)
            F = ca.Function(f"g_{gname}", [xg], [g])
            idx = np.array([self._index[s.name()] for s in syms], dtype=np.int64)
            entries.append(self._entry(F, idx, slice(row, row + g.numel())))
            for e, lb, ub, tag in items:
                self.blocks_meta.append((tag, slice(row, row + e.numel())))
                row += e.numel()
                lbg.append(lb)
                ubg.append(ub)
        for F, args, lb, ub, tag in self._calls:
            n = len(lb)
            entries.append(self._entry(F, self.indices(args), slice(row, row + n)))
            self.blocks_meta.append((tag, slice(row, row + n)))
            row += n
            lbg.append(lb)
            ubg.append(ub)
        cost = []
        if self._cost_exprs:
            c = ca.sum1(ca.vertcat(*self._cost_exprs))
            syms = ca.symvar(c)
            F = ca.Function("cost", [ca.vertcat(*syms)], [c])
            idx = np.array([self._index[s.name()] for s in syms], dtype=np.int64)
            cost.append(self._entry(F, idx, slice(0, 1)))
        empty = np.zeros(0)
        return (entries, cost, np.concatenate(lbg) if lbg else empty,
                np.concatenate(ubg) if ubg else empty)

    def build(self, ipopt: dict[str, Any], name: str = "nlp") -> tuple[ca.Function, dict]:
        """The IPOPT solver (``casadi.nlpsol`` with assembled ``jac_g``, ``grad_f`` and
        ``hess_lag``) and its ``{x0, lbx, ubx, lbg, ubg}``."""
        entries, cost, lbg, ubg = self._assemble()
        n, m = self._n, len(lbg)
        x = ca.MX.sym("x", n)
        p = ca.MX.sym("p", 0)
        lam_f = ca.MX.sym("lam_f")
        lam_g = ca.MX.sym("lam_g", m)

        def call(e: _Entry, which: int, *extra: ca.MX) -> ca.MX:
            fn = self._derivs[e.F.name()][which]
            return fn(x[e.idx.tolist()] if len(e.idx) else ca.MX(0, 1), *extra)

        g = ca.vertcat(*[call(e, 0) for e in entries]) if entries else ca.MX(0, 1)
        f = ca.sum1(ca.vertcat(*[call(e, 0) for e in cost])) if cost else ca.MX(0)
        # Jacobian of g: each entry's nonzeros are a distinct set of global (row, col)
        jr, jc, jvals = [], [], []
        for e in entries:
            spj = self._derivs[e.F.name()][1].sparsity_out(0)
            r, c = spj.get_triplet()
            jr.append(np.asarray(r) + e.rows.start)
            jc.append(e.idx[np.asarray(c, dtype=np.int64)])
            jvals.append(call(e, 1).nz[:])
        J = self._sparse(m, n, jr, jc, jvals, symmetric=False)
        # gradient of f (IPOPT reads it dense)
        grad = ca.MX(n, 1)
        for e in cost:
            Jf = call(e, 1)
            grad = grad + ca.mtimes(self._selector(e.idx, n).T, ca.densify(Jf.T))
        # Hessian of the Lagrangian (upper triangle)
        hr, hc, hvals = [], [], []
        for e in entries:
            hf = self._derivs[e.F.name()][2]
            r, c = hf.sparsity_out(0).get_triplet()
            hr.append(e.idx[np.asarray(r, dtype=np.int64)])
            hc.append(e.idx[np.asarray(c, dtype=np.int64)])
            hvals.append(call(e, 2, lam_g[e.rows]).nz[:])
        for e in cost:
            hf = self._derivs[e.F.name()][2]
            r, c = hf.sparsity_out(0).get_triplet()
            hr.append(e.idx[np.asarray(r, dtype=np.int64)])
            hc.append(e.idx[np.asarray(c, dtype=np.int64)])
            hvals.append(call(e, 2, lam_f).nz[:])
        H = self._sparse(n, n, hr, hc, hvals, symmetric=True)
        nlp = {"x": x, "f": f, "g": g}
        opts = {
            "print_time": bool(ipopt.pop("print_time", False)) if "print_time" in ipopt
            else False,
            "ipopt": ipopt,
            "jac_g": ca.Function("nlp_jac_g", [x, p], [g, J], ["x", "p"], ["g", "jac_g_x"]),
            "grad_f": ca.Function("nlp_grad_f", [x, p], [f, ca.densify(grad)], ["x", "p"],
                                  ["f", "grad_f_x"]),
            "hess_lag": ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [H],
                                    ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]),
        }
        self._iteration_log = IterationLog(name, n, m, lbg, ubg, self.log_every)
        opts["iteration_callback"] = self._iteration_log
        solver = ca.nlpsol(name, "ipopt", nlp, opts)
        bounds = {
            "x0": np.concatenate([b[4] for b in self._blocks]),
            "lbx": np.concatenate([b[2] for b in self._blocks]),
            "ubx": np.concatenate([b[3] for b in self._blocks]),
            "lbg": lbg,
            "ubg": ubg,
        }
        return solver, bounds

    @staticmethod
    def _selector(idx: NDArray, n: int) -> ca.DM:
        """``len(idx) x n`` 0/1 matrix picking ``x[idx]``."""
        S = sp.csc_matrix((np.ones(len(idx)), (np.arange(len(idx)), idx)), shape=(len(idx), n))
        return ca.DM(S)

    @staticmethod
    def _sparse(nr: int, nc: int, rows: list, cols: list, vals: list,
                symmetric: bool) -> ca.MX:
        """Sum of entries ``vals[k][j]`` at ``(rows[k][j], cols[k][j])`` as one sparse MX
        (upper triangle when ``symmetric``)."""
        if not vals:
            return ca.MX(nr, nc)
        r = np.concatenate(rows).astype(np.int64)
        c = np.concatenate(cols).astype(np.int64)
        if symmetric:
            r, c = np.minimum(r, c), np.maximum(r, c)
        v = ca.vertcat(*[ca.vec(x) for x in vals])
        keys = c * nr + r
        uniq, inv = np.unique(keys, return_inverse=True)
        ur, uc = uniq % nr, uniq // nr  # sorted by (col, row): casadi's nonzero order
        colind = np.searchsorted(uc, np.arange(nc + 1))
        spar = ca.Sparsity(nr, nc, colind.tolist(), ur.tolist())
        S = sp.csc_matrix((np.ones(len(inv)), (inv, np.arange(len(inv)))),
                          shape=(len(uniq), len(inv)))
        return ca.MX(spar, ca.mtimes(ca.DM(S), v))

    def solve(self, ipopt: dict[str, Any], name: str = "nlp") -> NLPSolution:
        """Build and solve; violations are ``max(lbg - g, g - ubg, 0)``."""
        t0 = time.perf_counter()
        solver, bounds = self.build(ipopt, name)
        t1 = time.perf_counter()
        sol = solver(**bounds)
        t2 = time.perf_counter()
        st = solver.stats()
        x = np.asarray(sol["x"], dtype=float).reshape(-1)
        g = np.asarray(sol["g"], dtype=float).reshape(-1)
        viol = np.maximum(bounds["lbg"] - g, g - bounds["ubg"]).clip(0.0)
        stats = {
            "status": str(st.get("return_status", "")),
            "success": bool(st.get("success", False)),
            "iterations": int(st.get("iter_count", 0)),
            "build_time_s": t1 - t0,
            "solve_time_s": t2 - t1,
            "n_vars": self._n,
            "n_constraints": len(g),
        }
        lam = np.asarray(sol["lam_g"], dtype=float).reshape(-1)
        return NLPSolution(x, g, viol, lam, stats)
