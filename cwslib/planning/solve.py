"""Compile once, solve, time: the solver call shared by the chapter-4 planners."""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Any

import cvxpy as cp
import numpy as np

from cwslib.errors import SolverError
from cwslib.solvers import solver_options

__all__ = ["SOLVED", "Compiled", "compile_problem", "solve_compiled", "solve_stats"]

#: cvxpy statuses a planner accepts.
SOLVED = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


@dataclass(frozen=True)
class Compiled:
    """A canonicalized problem: ``get_problem_data``'s output, the solver options and the
    time canonicalization took (s)."""

    problem: cp.Problem
    solver: str
    options: dict[str, Any]
    data: dict
    chain: Any
    inverse: Any
    seconds: float

    @property
    def num_rows(self) -> int:
        """Constraint rows handed to the solver."""
        return int(self.data["A"].shape[0])


def compile_problem(problem: cp.Problem, solver: str, **overrides: Any) -> Compiled:
    """Canonicalize ``problem`` once for ``solver`` (the planners count it in their build
    time) with the options :func:`cwslib.solvers.solver_options` ``(solver, **overrides)``."""
    options = solver_options(solver, **overrides)
    t0 = time.perf_counter()
    with warnings.catch_warnings():  # cvxpy notes it canonicalizes with SciPy here
        warnings.filterwarnings("ignore", message="The problem includes expressions")
        data, chain, inverse = problem.get_problem_data(solver, solver_opts=options)
    return Compiled(problem, solver, options, data, chain, inverse, time.perf_counter() - t0)


def solve_compiled(compiled: Compiled, where: str) -> float:
    """Solve the compiled data and load the solution into the problem (cvxpy's
    ``solve_via_data`` + ``unpack_results``, no second canonicalization).

    Returns the solve time (s); raises :class:`SolverError` naming ``where`` when the solver
    fails.
    """
    c = compiled
    t0 = time.perf_counter()
    try:
        solution = c.chain.solve_via_data(c.problem, c.data, solver_opts=c.options)
        c.problem.unpack_results(solution, c.chain, c.inverse)
    except cp.error.SolverError as exc:
        raise SolverError(where, "solver error", str(exc)) from exc
    return time.perf_counter() - t0


def solve_stats(compiled: Compiled, n_vars: int, build: float, solve: float) -> dict:
    """The ``Plan.stats`` of a solved problem: status, build / solve times (s), the part of
    the build spent canonicalizing (``compile_time_s``), the solver's own time, decision
    variables and the solver's constraint rows."""
    problem = compiled.problem
    return {"status": problem.status, "build_time_s": build, "solve_time_s": solve,
            "compile_time_s": compiled.seconds, "n_vars": int(n_vars),
            "n_constraints": compiled.num_rows,
            "solver_time_s": problem.solver_stats.solve_time or np.nan}
