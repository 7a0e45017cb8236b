"""Steps shared by Algorithms 1 and 2 of the grasp optimization (thesis Sec. 5.3.4-5.3.5).

The SOS certificate of a grasp (:func:`certify`, an SDP), the solve settings of the
certificate BMI (:class:`BMISettings`), the contacts read back from a solved BMI
(:func:`read_contacts`) and the records of an iteration (:func:`initial_record`,
:func:`unchanged_record`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from numpy.typing import NDArray

from cwslib.bmi import BMIProblem, BMIResult
from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact
from cwslib.grasp.records import IterationRecord
from cwslib.grasp.sos_bound import GraspSOSCertificate, exact_epsilon, grasp_epsilon_sos
from cwslib.grasp.synthesis import ContactVariables, contacts_from_solution

__all__ = [
    "BMISettings",
    "certify",
    "read_contacts",
    "initial_record",
    "unchanged_record",
]


@dataclass(frozen=True)
class BMISettings:
    """Settings of :meth:`cwslib.bmi.BMIProblem.solve` for the certificate BMI.

    Attributes
    ----------
    tol, iterations, restarts, stall_iterations, solver, solver_options
        ``tol``, ``max_iterations``, ``restarts``, ``stall_iterations``, ``solver`` and
        ``solver_options`` of :func:`cwslib.bmi.sequential.solve_bmi`.
    """

    tol: float
    iterations: int
    restarts: int
    stall_iterations: int | None
    solver: str
    solver_options: Mapping[str, Any] | None = None

    def solve(self, prob: BMIProblem, seed: int, initial: Any = None) -> BMIResult:
        """Algorithm 4 on ``prob`` with these settings and ``seed`` (warm start ``initial``:
        declared name -> value, :func:`cwslib.grasp.certificate_bmi.incumbent_point`)."""
        return prob.solve(
            initial=initial,
            solver=self.solver,
            tol=self.tol,
            max_iterations=self.iterations,
            restarts=self.restarts,
            seed=seed,
            stall_iterations=self.stall_iterations,
            solver_options=self.solver_options,
        )


def certify(
    contacts: Sequence[Contact],
    Q_w: NDArray,
    geometry: ContactGeometry,
    l0: Any,
    solver: str,
) -> GraspSOSCertificate:
    """The SOS lower bound of the grasp (Eq. 5.41 / 5.42), torques about the object's centre."""
    return grasp_epsilon_sos(contacts, Q_w, reference_point=geometry, l0=l0, solver=solver)


def read_contacts(
    geometry: ContactGeometry, variables: Sequence[ContactVariables], like: Sequence[Contact]
) -> list[Contact]:
    """The solved BMI's contacts, projected onto the surface, with the cones of ``like``."""
    contacts, _ = contacts_from_solution(geometry, variables, like[0].mu, like[0].num_edges)
    return contacts


def initial_record(
    contacts: list[Contact],
    cert: GraspSOSCertificate,
    Q_w: NDArray,
    geometry: ContactGeometry,
    t_start: float,
) -> IterationRecord:
    """Iteration 0: the initial grasp, its certificate and exact metric."""
    lo, hi = exact_epsilon(contacts, Q_w, geometry)
    rec = IterationRecord(0, contacts, cert.eps, lo, hi, accepted=True, num_sdp=cert.num_sdp)
    rec.time_s = time.perf_counter() - t_start
    return rec


def unchanged_record(
    iteration: int,
    best: IterationRecord,
    trial: float | None,
    status: str,
    num_sdp: int,
    note: str,
) -> IterationRecord:
    """A rejected iteration: the incumbent ``best`` carried over."""
    return IterationRecord(
        iteration,
        best.contacts,
        best.eps_sos,
        best.eps_exact,
        best.eps_exact_upper,
        False,
        trial,
        status,
        num_sdp,
        0.0,
        note,
    )
