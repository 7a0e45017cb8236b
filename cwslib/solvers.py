"""Default settings of the conic solvers called through cvxpy.

Clarabel 0.11 factors its KKT systems with ``faer`` by default; on the small, sparse SDPs,
SOCPs and QPs of this workspace ``qdldl`` (Clarabel's original factorization) takes the same
interior-point iterations at a fraction of the time (measured here: 0.30 s against 1.35 s
per force-closure SDP on a 100-facet polyhedron, 0.09 s against 0.17 s on a 10-facet one;
``benchmarks/grasp.py``). Every ``problem.solve`` in :mod:`cwslib` takes its options from
:func:`solver_options`, so the choice is made in one place, and the SDPs whose inaccurate
solutions are judged from the status (not warned about) are solved by
:func:`solve_accepting_inaccurate`. cvxpy is imported on the first solve only.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Mapping
from typing import Any, NamedTuple

__all__ = ["CLARABEL_OPTIONS", "SolveOutcome", "solve_accepting_inaccurate", "solve_sdp",
           "solver_options"]

CLARABEL_OPTIONS: dict[str, Any] = {"direct_solve_method": "qdldl"}
"""Options passed to Clarabel unless the caller overrides them."""


def solver_options(solver: str, **overrides: Any) -> dict[str, Any]:
    """Keyword options for ``cvxpy.Problem.solve(solver=solver, **options)``.

    Parameters
    ----------
    solver : str
        cvxpy solver name (case-insensitive).
    **overrides
        Options that replace the defaults.

    Returns
    -------
    dict
        Clarabel's defaults (:data:`CLARABEL_OPTIONS`) merged with ``overrides``; only the
        overrides for any other solver.
    """
    base = dict(CLARABEL_OPTIONS) if solver.upper() == "CLARABEL" else {}
    base.update(overrides)
    return base


class SolveOutcome(NamedTuple):
    """What :func:`solve_accepting_inaccurate` reports."""

    status: str
    """cvxpy's status, or ``"solver error: <message>"`` when the solver failed."""
    wall_time_s: float
    """Wall time of ``problem.solve``."""
    solver_time_s: float
    """The solver's own time (``problem.solver_stats.solve_time``), NaN when not reported."""


def solve_accepting_inaccurate(problem: Any, solver: str = "CLARABEL",
                               options: Mapping[str, Any] | None = None) -> SolveOutcome:
    """Solve a cvxpy problem, reporting failures and inaccurate solutions through the status.

    cvxpy's "Solution may be inaccurate" warning is silenced (the caller judges
    ``optimal_inaccurate`` from the status) and a ``cvxpy.error.SolverError`` becomes the
    status ``"solver error: <message>"``: nothing is raised or warned about.

    Parameters
    ----------
    problem : cvxpy.Problem
        Or any object with ``solve(solver=..., **options)`` and ``status`` (and optionally
        ``solver_stats``).
    solver : str
        cvxpy solver name.
    options : mapping, optional
        Solver options; default :func:`solver_options` of ``solver``.

    Returns
    -------
    SolveOutcome
    """
    import cvxpy as cp

    opts = solver_options(solver) if options is None else dict(options)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=solver, **opts)
        status = str(problem.status)
    except cp.error.SolverError as exc:
        status = f"solver error: {exc}"
    wall = time.perf_counter() - t0
    stats = getattr(problem, "solver_stats", None)
    own = getattr(stats, "solve_time", None) if stats is not None else None
    return SolveOutcome(status=status, wall_time_s=wall,
                        solver_time_s=float("nan") if own is None else float(own))


def solve_sdp(problem: Any, solver: str = "CLARABEL") -> tuple[str, float]:
    """:func:`solve_accepting_inaccurate` with the default options: ``(status, wall time)``."""
    out = solve_accepting_inaccurate(problem, solver)
    return out.status, out.wall_time_s
