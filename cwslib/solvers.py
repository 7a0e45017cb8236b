"""Default settings of the conic solvers called through cvxpy.

Clarabel 0.11 factors its KKT systems with ``faer`` by default; on the small, sparse SDPs,
SOCPs and QPs of this workspace ``qdldl`` (Clarabel's original factorization) takes the same
interior-point iterations at a fraction of the time (measured here: 0.30 s against 1.35 s
per force-closure SDP on a 100-facet polyhedron, 0.09 s against 0.17 s on a 10-facet one;
``benchmarks/grasp.py``). Every ``problem.solve`` in :mod:`cwslib` takes its options from
:func:`solver_options`, so the choice is made in one place.
"""

from __future__ import annotations

from typing import Any

__all__ = ["CLARABEL_OPTIONS", "solver_options"]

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
