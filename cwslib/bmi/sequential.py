"""Algorithm 4 of the thesis (appendix A.3): a BMI solved as a sequence of SDPs.

On the lifted problem of :class:`cwslib.bmi.BMIProblem`:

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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from cwslib.bmi.result import CERTIFIED_INFEASIBLE, CONVERGED, NOT_CONVERGED, BMIResult
from cwslib.errors import SolverError
from cwslib.solvers import solve_accepting_inaccurate
from cwslib.solvers import solver_options as default_solver_options

__all__ = ["LiftedProblem", "solve_bmi", "sample_direction"]


class LiftedProblem(Protocol):
    """What Algorithm 4 needs of a lifted BMI: :class:`cwslib.bmi.BMIProblem` (cvxpy) and
    :class:`cwslib.ik.BlockSDP` (Clarabel directly) both provide it.

    ``sdp`` solves the relaxation (``solve(solver=..., **opts)``, ``status``);
    ``components`` are its :class:`cwslib.bmi.LiftedComponent` blocks whose directions
    ``w_k`` Algorithm 4 sets; ``component_points`` is needed only for a warm start
    (``initial``).
    """

    @property
    def sdp(self) -> Any: ...

    @property
    def components(self) -> Sequence[Any]: ...

    def canonicalize(self, solver: str, solver_opts: Mapping[str, Any]) -> float: ...

    def component_points(self, values: Mapping[str, Any]) -> list[NDArray[np.float64]]: ...

    def snapshot(self) -> Any: ...

    def restore(self, snap: Any) -> None: ...

    def declared_values(self) -> dict[str, Any]: ...

    def rank_one_check(self) -> tuple[float, float | None]: ...

_USABLE = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)

Block = tuple[NDArray[np.float64], NDArray[np.float64]]  # (X_k, x_k) of one component


@dataclass(frozen=True)
class _Settings:
    """The iteration settings of :func:`solve_bmi` (see there)."""

    tol: float
    max_iterations: int
    restarts: int
    alpha: float
    restart_alpha: float
    randomize: bool
    seed: int | None
    stall_iterations: int | None
    stop_on: str

    def __post_init__(self) -> None:
        if self.tol <= 0 or self.max_iterations < 0 or self.restarts < 0:
            raise ValueError("need tol > 0, max_iterations >= 0 and restarts >= 0")
        if self.stop_on not in ("gap", "t"):
            raise ValueError("stop_on must be 'gap' or 't'")

    def criterion(self, t: float, gap: float) -> float:
        """The quantity compared with ``tol``."""
        return gap if self.stop_on == "gap" else t


@dataclass
class _Iterate:
    gap: float
    snapshot: dict[int, Any]
    status: str


class _Run:
    """One call of :func:`solve_bmi`: the compiled SDP, its blocks and the per-SDP records."""

    def __init__(
        self,
        problem: LiftedProblem,
        solver: str,
        opts: Mapping[str, Any],
        compile_time: float,
        start: float,
    ) -> None:
        self.problem = problem
        self.sdp = problem.sdp
        self.components = problem.components
        self.solver = solver
        self.opts = opts
        self.compile_time = compile_time
        self.start = start
        self.t_hist: list[float] = []
        self.gap_hist: list[float] = []
        self.sdp_times: list[float] = []
        self.solver_times: list[float] = []
        self.iterations: list[int] = []
        self.notes: list[str] = []

    def solve(self, ws: Sequence[NDArray[np.float64]]) -> str:
        """Set the directions ``w_k`` and re-solve the SDP; the solver status."""
        for c, w in zip(self.components, ws, strict=True):
            c.direction.value = w
        out = solve_accepting_inaccurate(self.sdp, self.solver, self.opts)
        self.sdp_times.append(out.wall_time_s)
        self.solver_times.append(out.solver_time_s)
        return out.status

    def measure(self, ws: Sequence[NDArray[np.float64]]) -> tuple[float, float]:
        """``t_k`` of Lemma 3 and the rank gap at the current solution; both recorded."""
        t = gap = 0.0
        for c, w in zip(self.components, ws, strict=True):
            X, x = c.split()
            tr = float(np.trace(X))
            t += tr - 2.0 * float(w @ x) + float(w @ w)
            gap += tr - float(x @ x)
        self.t_hist.append(t)
        self.gap_hist.append(gap)
        return t, gap

    def record_failure(self) -> None:
        """An SDP without a usable solution: ``nan`` in both histories."""
        self.t_hist.append(float("nan"))
        self.gap_hist.append(float("nan"))

    def blocks(self) -> list[Block]:
        """``(X_k, x_k)`` of every component at the current solution."""
        return [c.split() for c in self.components]

    def iterate(self, gap: float, status: str) -> _Iterate:
        """The current solution, kept as a candidate to return."""
        return _Iterate(gap, self.problem.snapshot(), status)

    def finish(self, status: str, best: _Iterate | None, message: str) -> BMIResult:
        """The result, with ``best`` (if any) restored into the problem's variables."""
        res = BMIResult(
            status=status,
            x={},
            t_history=self.t_hist,
            gap_history=self.gap_hist,
            num_sdp=len(self.sdp_times),
            solve_time_s=0.0,
            solver=self.solver,
            iterations=self.iterations,
            sdp_times_s=self.sdp_times,
            compile_time_s=self.compile_time,
            message=message,
            solver_times_s=self.solver_times,
            psd_sizes=[
                int(c.args[0].shape[0])
                for c in self.sdp.constraints
                if isinstance(c, cp.constraints.PSD)
            ],
        )
        if best is not None:
            self.problem.restore(best.snapshot)
            res.x = self.problem.declared_values()
            res.gap = best.gap
            res.residual, res.objective = self.problem.rank_one_check()
        res.solve_time_s = time.perf_counter() - self.start
        return res


def sample_direction(
    rng: np.random.Generator, X: NDArray[np.float64], x: NDArray[np.float64], alpha: float
) -> NDArray[np.float64]:
    """Random direction ``w ~ N(x, alpha (X - x x^T + max(|1.1 lambda_min|, 1e-4) I))``."""
    cov = X - np.outer(x, x)
    cov = 0.5 * (cov + cov.T)
    lam, vec = np.linalg.eigh(cov)
    shift = max(abs(1.1 * lam[0]), 1e-4)
    std = np.sqrt(np.maximum(alpha * (lam + shift), 0.0))
    return x + vec @ (std * rng.standard_normal(len(x)))


def _trace_heuristic(
    run: _Run, s: _Settings, initial: Sequence[NDArray[np.float64]] | None = None
) -> BMIResult | tuple[_Iterate, list[Block]]:
    """Step 0: ``w = 0`` (or the warm start ``initial``). A finished result, or the
    incumbent and the step-0 blocks."""
    zeros = [np.zeros(c.size) for c in run.components] if initial is None else list(initial)
    status = run.solve(zeros)
    if status == cp.INFEASIBLE:
        run.record_failure()
        return run.finish(
            CERTIFIED_INFEASIBLE, None, "step-0 relaxation infeasible: the BMI is infeasible"
        )
    if status not in _USABLE:
        if status in (cp.UNBOUNDED, cp.UNBOUNDED_INACCURATE):
            raise SolverError("bmi step 0", status, "relaxation unbounded (objective?)")
        run.record_failure()
        return run.finish(NOT_CONVERGED, None, f"step-0 relaxation: solver status {status!r}")
    t0, gap0 = run.measure(zeros)
    best = run.iterate(gap0, status)
    if s.criterion(t0, gap0) < s.tol and status == cp.OPTIMAL:
        return run.finish(CONVERGED, best, "step-0 solution has rank one")
    return best, run.blocks()


def _directions(
    rng: np.random.Generator, state: Sequence[Block], alpha: float, randomize: bool
) -> list[NDArray[np.float64]]:
    """``w_k`` of the next SDP: samples around the blocks (or the previous ``x_k``)."""
    if randomize:
        return [sample_direction(rng, X, x, alpha) for X, x in state]
    return [x for _, x in state]


def _restart(
    run: _Run,
    s: _Settings,
    r: int,
    stream: np.random.SeedSequence,
    step0: list[Block],
    best: _Iterate,
) -> tuple[_Iterate, BMIResult | None]:
    """Linearized iterations of restart ``r`` from the step-0 blocks.

    Returns the incumbent (smallest gap so far) and the result if this restart converged.
    """
    rng = np.random.default_rng(stream)
    state = step0
    run_best = np.inf
    since = 0
    k = 0
    for k in range(1, s.max_iterations + 1):
        a = s.restart_alpha if (r > 0 and k == 1) else s.alpha
        ws = _directions(rng, state, a, s.randomize)
        status = run.solve(ws)
        if status not in _USABLE:
            run.record_failure()
            run.notes.append(f"restart {r} iteration {k}: solver status {status!r}")
            break
        t_k, gap_k = run.measure(ws)
        if gap_k < best.gap:
            best = run.iterate(gap_k, status)
        crit = s.criterion(t_k, gap_k)
        if crit < s.tol and status == cp.OPTIMAL:
            run.iterations.append(k)
            best = run.iterate(gap_k, status)
            message = f"{s.stop_on} {crit:.2e} < {s.tol:g} (restart {r}, iteration {k})"
            return best, run.finish(CONVERGED, best, message)
        state = run.blocks()
        if gap_k < 0.99 * run_best:
            run_best, since = gap_k, 0
        else:
            since += 1
        if s.stall_iterations is not None and since >= s.stall_iterations:
            run.notes.append(f"restart {r} stalled at gap {run_best:.3g}")
            break
    run.iterations.append(k)
    return best, None


def solve_bmi(
    problem: LiftedProblem,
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
    initial: Mapping[str, Any] | None = None,
) -> BMIResult:
    """Run Algorithm 4 (trace heuristic, then linearized iterations with randomization).

    Also available as :meth:`BMIProblem.solve` (``problem.solve(...)``).

    Parameters
    ----------
    problem : LiftedProblem
        The lifted problem (a :class:`cwslib.bmi.BMIProblem` or another
        :class:`LiftedProblem`); its variables hold the returned iterate afterwards.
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
    initial : mapping, optional
        A warm start: values of declared variables (name -> value, missing ones zero), e.g. a
        known solution of a nearby BMI. Step 0 then minimizes ``trace(X_k) - 2 w_k^T x_k``
        with ``w_k`` this point (a proximal term around it) instead of the plain trace
        heuristic; its infeasibility still certifies the BMI infeasible (not in the thesis).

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
    s = _Settings(
        tol=tol,
        max_iterations=max_iterations,
        restarts=restarts,
        alpha=alpha,
        restart_alpha=restart_alpha,
        randomize=randomize,
        seed=seed,
        stall_iterations=stall_iterations,
        stop_on=stop_on,
    )
    start = time.perf_counter()
    solver = solver.upper()
    opts = default_solver_options(solver, **(solver_options or {}))
    compile_time = problem.canonicalize(solver, opts)
    run = _Run(problem, solver, opts, compile_time, start)
    w0 = None if initial is None else problem.component_points(initial)
    step0 = _trace_heuristic(run, s, w0)
    if isinstance(step0, BMIResult):
        return step0
    best, blocks0 = step0
    streams = np.random.SeedSequence(s.seed).spawn(s.restarts + 1)
    for r in range(s.restarts + 1 if s.randomize else 1):
        best, done = _restart(run, s, r, streams[r], blocks0, best)
        if done is not None:
            return done
    msg = f"best gap {best.gap:.3g} >= tol {s.tol:g} after {len(run.sdp_times)} SDPs"
    return run.finish(NOT_CONVERGED, best, "; ".join([msg, *run.notes]))
