"""IK targets solved as BMIs (Algorithm 4), with the three outcomes of Sec. 5.3.5.

* **reachable**: the sequential SDP converges (rank gap below ``tol``, so ``t_opt = 0`` of
  Lemma 3); the joint angles are recovered from the half-angle pairs and checked with
  pinocchio's forward kinematics (:attr:`IKResult.fk_error_m`);
* **unreachable**: the rank-relaxed SDP (step 0 of Algorithm 4) is infeasible, a certificate
  that no joint angles within the limits reach the target;
* **unknown**: the relaxation is feasible but the iterations did not converge (Lemma 3 allows
  no inference).

:class:`IKSolver` assembles the lifted problem of :class:`cwslib.ik.formulation.IKFormulation`
once and re-solves it per target with :func:`cwslib.bmi.solve_bmi`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.bmi import CERTIFIED_INFEASIBLE, CONVERGED, BMIResult, solve_bmi
from cwslib.ik.chain import KinematicChain
from cwslib.ik.formulation import IKFormulation
from cwslib.settings import at_least, nonnegative, positive, require

__all__ = ["REACHABLE", "UNKNOWN", "UNREACHABLE", "IKResult", "IKSettings", "IKSolver"]

REACHABLE = "reachable"
"""Outcome: the sequential SDP converged; the recovered angles reach the target."""
UNREACHABLE = "unreachable"
"""Outcome: the relaxation is infeasible, a certificate that the target is out of reach."""
UNKNOWN = "unknown"
"""Outcome: the relaxation is feasible but the sequential SDP did not converge."""


@dataclass(frozen=True)
class IKSettings:
    """Settings of Algorithm 4 for IK (defaults: the thesis code's ``BMIspotless``).

    ``tol`` 1e-3 on the rank gap, ``alpha`` 0.01, 200 iterations per restart and 3 restarts;
    ``stall_iterations`` (not in the thesis code, which stopped a restart at iteration 100 when
    its residual was still above 10) abandons a restart whose gap stopped improving.
    ``axis_cuts`` adds the valid joint-axis equalities of
    :class:`~cwslib.ik.formulation.IKFormulation` (not in the thesis code).
    """

    tol: float = 1e-3
    alpha: float = 0.01
    max_iterations: int = 200
    restarts: int = 3
    stall_iterations: int | None = None
    axis_cuts: bool = False
    box: bool = True
    chord: bool = True
    solver_options: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        require(positive(self, "tol", "alpha"), at_least(self, 1, "max_iterations"),
                nonnegative(self, "restarts"),
                [("stall_iterations",
                  self.stall_iterations is None or self.stall_iterations >= 1,
                  f"must be >= 1 or null, got {self.stall_iterations}")])


@dataclass
class IKResult:
    """Outcome of one target.

    Attributes
    ----------
    status : str
        ``"reachable"``, ``"unreachable"`` or ``"unknown"``.
    target : ndarray
    angles : ndarray
        Recovered joint angles (from the converged iterate; from the iterate of smallest rank
        gap when unknown; ``nan`` when unreachable).
    fk_error_m : float
        ``|FK(angles) - target|`` by pinocchio (``nan`` when unreachable).
    sdp_calls : int
        SDPs solved (step 0 included).
    time_s : float
        Wall time of the BMI solve.
    gap : float
        Rank gap of the returned iterate.
    bmi : BMIResult
    """

    status: str
    target: NDArray[np.float64]
    angles: NDArray[np.float64]
    fk_error_m: float
    sdp_calls: int
    time_s: float
    gap: float
    bmi: BMIResult


class IKSolver:
    """Position IK of a chain's end-effector point as a BMI, assembled once.

    Parameters
    ----------
    chain : KinematicChain
    settings : IKSettings, optional
    """

    def __init__(self, chain: KinematicChain, settings: IKSettings | None = None) -> None:
        self.chain = chain
        self.settings = s = settings or IKSettings()
        self.formulation = IKFormulation(chain, box=s.box, chord=s.chord, axis_cuts=s.axis_cuts)
        self.formulation.sdp.canonicalize("CLARABEL", s.solver_options)

    def relaxation_feasible(self, target: ArrayLike) -> bool:
        """Whether step 0 (the rank relaxation) is feasible: ``False`` is a certificate."""
        self.formulation.set_target(target)
        for c in self.formulation.sdp.components:
            c.direction.value = np.zeros(c.size)
        return self.formulation.sdp.solve_relaxation() != "infeasible"

    def solve(self, target: ArrayLike, seed: int | None = 0) -> IKResult:
        """Solve the IK BMI for one target (Algorithm 4 with the settings' parameters)."""
        s = self.settings
        tgt = np.asarray(target, dtype=float).reshape(3)
        self.formulation.set_target(tgt)
        res = solve_bmi(self.formulation.sdp, solver="CLARABEL", tol=s.tol,
                        max_iterations=s.max_iterations, restarts=s.restarts, alpha=s.alpha,
                        seed=seed, stall_iterations=s.stall_iterations,
                        solver_options=s.solver_options)
        if res.status == CERTIFIED_INFEASIBLE:
            status = UNREACHABLE
        elif res.status == CONVERGED:
            status = REACHABLE
        else:
            status = UNKNOWN
        if res.x:
            angles = self.formulation.angles()
            err = float(np.linalg.norm(self.chain.point_position(angles) - tgt))
        else:
            angles = np.full(self.chain.dof, np.nan)
            err = float("nan")
        return IKResult(status, tgt, angles, err, res.num_sdp, res.solve_time_s, res.gap, res)
