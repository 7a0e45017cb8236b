"""Bilinear matrix inequalities solved as a sequence of SDPs (thesis appendix A.3, sec. 5.2.2).

A BMI (Eq. A.16) is a matrix inequality ``F0 + sum_i x_i F_i + sum_ij x_i x_j F_ij >= 0``.
Every product ``x_i x_j`` is replaced by the entry ``X_ij`` of a lifted matrix and the
rank-constrained LMI of Eq. (A.17)-(A.20) is relaxed to ``M = [[X, x], [x^T, 1]] >= 0``.
Variables that never multiply each other need no common block: the graph whose vertices are
the scalar variables and whose edges are the products splits into connected components, and
each component ``I_k`` gets its own block ``M_k`` (Eq. A.21).

The problem data are apart from the algorithm:

* :mod:`cwslib.bmi.problem`: :class:`BMIProblem`, the variables, the bilinear products
  (returned as cvxpy expressions in the lifted entries), the user's constraints and objective,
  and the compiled SDP;
* :mod:`cwslib.bmi.components`: the product graph, its connected components and their PSD
  blocks (Eq. A.21), :class:`LiftedComponent`;
* :mod:`cwslib.bmi.affine`: product operands as sparse affine maps of the scalar variables;
* :mod:`cwslib.bmi.sequential`: Algorithm 4 (trace heuristic, linearized iterations with
  randomization, Lemma 3), :func:`solve_bmi`, also :meth:`BMIProblem.solve`;
* :mod:`cwslib.bmi.result`: the statuses and :class:`BMIResult`.

An example is in the docstring of :class:`BMIProblem`.
"""

from cwslib.bmi.components import LiftedComponent
from cwslib.bmi.problem import BMIProblem
from cwslib.bmi.result import CERTIFIED_INFEASIBLE, CONVERGED, NOT_CONVERGED, BMIResult
from cwslib.bmi.sequential import solve_bmi

__all__ = [
    "CONVERGED",
    "CERTIFIED_INFEASIBLE",
    "NOT_CONVERGED",
    "BMIProblem",
    "BMIResult",
    "LiftedComponent",
    "solve_bmi",
]
