"""Records of the grasp optimizations, Algorithms 1 and 2 (thesis Sec. 5.3.4-5.3.5).

Every iteration of :func:`cwslib.grasp.alternation.bilinear_alternation` and
:func:`cwslib.grasp.bisection.binary_search` is an :class:`IterationRecord` (the incumbent
contacts, its SOS bound and exact metric); :class:`OptimizationResult` holds the history and
gives the table rows ``iteration, contact, px, py, pz, nx, ny, nz, tx, ty, tz, mu, num_edges,
sos_eps, exact_eps`` (:data:`TABLE_COLUMNS`). :func:`pairwise_angles` and :func:`facets_of`
describe a grasp in the reports.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.polyhedron import ConvexPolyhedron

__all__ = [
    "TABLE_COLUMNS",
    "SDPTimings",
    "IterationRecord",
    "OptimizationResult",
    "pairwise_angles",
    "facets_of",
]

TABLE_COLUMNS = (
    "iteration",
    "contact",
    "px",
    "py",
    "pz",
    "nx",
    "ny",
    "nz",
    "tx",
    "ty",
    "tz",
    "mu",
    "num_edges",
    "sos_eps",
    "exact_eps",
)
"""Columns of :meth:`OptimizationResult.table_rows`."""


def pairwise_angles(contacts: Sequence[Contact], centre: ArrayLike) -> NDArray[np.float64]:
    """Angles (degrees) between the contacts' directions from ``centre``, pairs ``i < j``."""
    c = np.asarray(centre, float)
    U = np.array([(k.position - c) / np.linalg.norm(k.position - c) for k in contacts])
    out = []
    for i in range(len(U)):
        for j in range(i + 1, len(U)):
            out.append(math.degrees(math.acos(float(np.clip(U[i] @ U[j], -1.0, 1.0)))))
    return np.array(out)


@dataclass
class IterationRecord:
    """One iteration of Algorithm 1 or 2.

    Attributes
    ----------
    iteration : int
        0 for the initial grasp.
    contacts : list of Contact
        The incumbent grasp after the iteration.
    eps_sos : float
        Certified SOS lower bound of the incumbent (Eq. 5.41 / 5.42).
    eps_exact : float
        Exact metric (linearized) or the lower end of the second-order bracket.
    eps_exact_upper : float
        Equal to ``eps_exact`` (linearized) or the bracket's upper end.
    accepted : bool
        Whether the iteration changed the incumbent.
    trial_eps : float or None
        Binary search: the ``eps`` tested; alternation: the BMI's ``eps``.
    bmi_status : str
        Status of the iteration's BMI (``""`` for iteration 0).
    num_sdp : int
        SDPs solved in the iteration (BMI and certificates).
    time_s : float
        Wall time of the iteration.
    note : str
    """

    iteration: int
    contacts: list[Contact]
    eps_sos: float
    eps_exact: float
    eps_exact_upper: float
    accepted: bool
    trial_eps: float | None = None
    bmi_status: str = ""
    num_sdp: int = 0
    time_s: float = 0.0
    note: str = ""


@dataclass
class SDPTimings:
    """Where the time of a grasp optimization goes, summed over its SDPs.

    Attributes
    ----------
    build_s : float
        Building the problems in Python (cvxpy expressions of the BMIs and SOS programs).
    canonicalize_s : float
        cvxpy canonicalization (once per BMI: its re-solves only update Parameters).
    solve_s : float
        Wall time of the solves (parameter update, solver, unpacking).
    solver_s : float
        The solver's own time (Clarabel's ``solve_time``), part of ``solve_s``.
    num_sdp : int
        SDPs solved.
    max_psd_bmi : int
        Side of the largest PSD constraint of the BMIs' SDPs (0 without a BMI).
    """

    build_s: float = 0.0
    canonicalize_s: float = 0.0
    solve_s: float = 0.0
    solver_s: float = 0.0
    num_sdp: int = 0
    max_psd_bmi: int = 0

    def add_bmi(self, res: Any, build_s: float) -> None:
        """Account a :class:`cwslib.bmi.BMIResult` and the time its problem took to build."""
        self.build_s += build_s
        self.canonicalize_s += res.compile_time_s
        self.solve_s += float(np.sum(res.sdp_times_s))
        self.solver_s += float(np.nansum(res.solver_times_s))
        self.num_sdp += len(res.sdp_times_s)
        self.max_psd_bmi = max([self.max_psd_bmi, *res.psd_sizes])

    def add_certificate(self, cert: Any) -> None:
        """Account a :class:`cwslib.grasp.sos_bound.GraspSOSCertificate`."""
        self.build_s += cert.build_time_s
        self.canonicalize_s += cert.canonicalize_time_s
        self.solve_s += cert.solve_time_s - cert.canonicalize_time_s
        self.solver_s += cert.solver_time_s
        self.num_sdp += cert.num_sdp

    def per_sdp(self) -> dict[str, float]:
        """The split per SDP (``nan`` without SDPs)."""
        n = self.num_sdp if self.num_sdp else float("nan")
        total = self.build_s + self.canonicalize_s + self.solve_s
        return {
            "time_per_sdp_s": total / n,
            "build_time_per_sdp_s": self.build_s / n,
            "canonicalize_time_per_sdp_s": self.canonicalize_s / n,
            "solve_time_per_sdp_s": self.solve_s / n,
            "solver_time_per_sdp_s": self.solver_s / n,
        }


@dataclass
class OptimizationResult:
    """History of :func:`bilinear_alternation` or :func:`binary_search`.

    Attributes
    ----------
    method : str
        ``"bilinear_alternation"`` or ``"binary_search"``.
    history : list of IterationRecord
        Iteration 0 is the initial grasp.
    solve_time_s : float
    bracket : tuple of float or None
        Final ``(lower, upper)`` of the binary search.
    timings : SDPTimings
        Build / canonicalize / solve split over every SDP of the run.
    levels_tried, levels_converged : int
        Binary search: levels whose BMI was solved, and those where it converged.
    facet_moves : int
        Binary search: levels passed through a facet move
        (:mod:`cwslib.grasp.facet_search`).
    variant : str
        Binary search: ``"joint"`` (Algorithm 2) or ``"reduced"``.
    """

    method: str
    history: list[IterationRecord] = field(default_factory=list)
    solve_time_s: float = 0.0
    bracket: tuple[float, float] | None = None
    timings: SDPTimings = field(default_factory=SDPTimings)
    levels_tried: int = 0
    levels_converged: int = 0
    facet_moves: int = 0
    variant: str = ""

    @property
    def contacts(self) -> list[Contact]:
        """The final (best) grasp."""
        return self.history[-1].contacts

    @property
    def eps_sos(self) -> list[float]:
        """SOS bound of the incumbent after each iteration."""
        return [h.eps_sos for h in self.history]

    @property
    def eps_exact(self) -> list[float]:
        """Exact metric of the incumbent after each iteration."""
        return [h.eps_exact for h in self.history]

    @property
    def num_sdp(self) -> int:
        """SDPs solved in total."""
        return sum(h.num_sdp for h in self.history)

    def table_rows(self, accepted_only: bool = False) -> list[dict[str, Any]]:
        """One row per iteration and contact, keys :data:`TABLE_COLUMNS`.

        ``num_edges`` is None (an empty CSV cell) for a second-order cone; ``exact_eps`` is the
        bracket's lower end.
        """
        rows = []
        for h in self.history:
            if accepted_only and h.iteration > 0 and not h.accepted:
                continue
            for k, c in enumerate(h.contacts):
                rows.append(
                    {
                        "iteration": h.iteration,
                        "contact": k,
                        "px": float(c.position[0]),
                        "py": float(c.position[1]),
                        "pz": float(c.position[2]),
                        "nx": float(c.normal[0]),
                        "ny": float(c.normal[1]),
                        "nz": float(c.normal[2]),
                        "tx": float(c.tangent[0]),
                        "ty": float(c.tangent[1]),
                        "tz": float(c.tangent[2]),
                        "mu": float(c.mu),
                        "num_edges": None if c.num_edges is None else int(c.num_edges),
                        "sos_eps": h.eps_sos,
                        "exact_eps": h.eps_exact,
                    }
                )
        return rows


def facets_of(geometry: ConvexPolyhedron, contacts: Sequence[Contact]) -> list[int]:
    """Facet index of each contact (:meth:`ConvexPolyhedron.facet_index`)."""
    return [geometry.facet_index(c.position) for c in contacts]
