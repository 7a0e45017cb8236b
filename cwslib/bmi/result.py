"""Statuses and result of the sequential SDP of Algorithm 4 (thesis appendix A.3, Lemma 3)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "CONVERGED",
    "CERTIFIED_INFEASIBLE",
    "NOT_CONVERGED",
    "BMIResult",
]

CONVERGED = "converged"
"""Status: the rank gap fell below ``tol``; ``x`` satisfies the BMI up to that gap."""
CERTIFIED_INFEASIBLE = "certified_infeasible"
"""Status: the convex relaxation (step 0 of Algorithm 4) is infeasible, hence so is the BMI."""
NOT_CONVERGED = "not_converged"
"""Status: no iterate reached the gap tolerance; nothing can be inferred (Lemma 3)."""


@dataclass
class BMIResult:
    """Outcome of :func:`cwslib.bmi.sequential.solve_bmi` (:meth:`BMIProblem.solve`).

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
    solver_times_s : list of float
        The solver's own time of each SDP (``solver_stats.solve_time``; ``nan`` when the solver
        does not report it), aligned with ``sdp_times_s``: the rest of ``sdp_times_s`` is
        cvxpy's parameter update and unpacking.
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
    solver_times_s: list[float] = field(default_factory=list)

    @property
    def converged(self) -> bool:
        """Whether ``status == "converged"``."""
        return self.status == CONVERGED
