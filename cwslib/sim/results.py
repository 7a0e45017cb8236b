"""Outcomes of a hold (:class:`StabilityResult`) and of a push test (:class:`PushTestResult`,
one :class:`DirectionResult` per push direction)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from cwslib.sim.client import GRAVITY_ACCELERATION
from cwslib.sim.failure import FailureMode

__all__ = ["DirectionResult", "PushTestResult", "StabilityResult"]


@dataclass(frozen=True)
class DirectionResult:
    """Outcome of the push along one direction.

    Attributes
    ----------
    angle
        Direction angle (rad) from the world x axis.
    force
        Failure force (N): the push when the failing contact started to move (its speed
        last crossed ``onset_speed`` before the threshold was exceeded); ``inf`` if nothing
        failed up to ``max_force``.
    force_at_detection
        Push when the displacement threshold was exceeded (>= ``force``).
    contact
        Label of the failing contact (``None`` if none failed).
    mode
        ``"slip"``, ``"lift"``, ``"loss"`` (zero normal force for ``loss_steps``), ``"fall"``
        (base moved by ``fall_threshold`` although the contacts did not; ``contact`` is then
        ``None``) or ``"none"``.
    sim_time
        Simulated seconds spent on this direction (all stages).
    wall_time
        Wall-clock seconds spent on this direction.
    coarse_force
        Failure force of the fast first ramp (equal to ``force`` without refinement).
    """

    angle: float
    force: float
    force_at_detection: float
    contact: str | None
    mode: FailureMode
    sim_time: float
    wall_time: float
    coarse_force: float

    @property
    def direction(self) -> NDArray[np.float64]:
        """Unit push direction ``(cos a, sin a, 0)``."""
        return np.array([math.cos(self.angle), math.sin(self.angle), 0.0])


@dataclass(frozen=True)
class StabilityResult:
    """Outcome of holding a posture with no push (:func:`check_static_stability`).

    Attributes
    ----------
    stable
        No contact slipped or lifted and every designated contact touched.
    missing_contacts
        Designated contacts without contact points after settling.
    failed_contact, mode
        First failing contact and how (``None`` / ``"none"`` if stable).
    max_slip, max_lift
        Largest tangential / normal displacement (m) of each contact during the hold.
    normal_forces
        Settled normal force (N) of each touching contact.
    com
        Settled whole-body CoM.
    base_offset
        Vertical shift (m) applied to the base by ``snap``.
    """

    stable: bool
    missing_contacts: tuple[str, ...]
    failed_contact: str | None
    mode: FailureMode
    max_slip: dict[str, float]
    max_lift: dict[str, float]
    normal_forces: dict[str, float]
    com: NDArray[np.float64]
    base_offset: float


@dataclass(frozen=True)
class PushTestResult:
    """Push-test outcome over all directions.

    Attributes
    ----------
    results
        One :class:`DirectionResult` per direction.
    mass
        Total robot mass (kg).
    stability
        The no-push hold that precedes the pushes.
    settings
        Parameters used (ramp rates, thresholds...), for the record.
    """

    results: tuple[DirectionResult, ...]
    mass: float
    stability: StabilityResult
    settings: dict[str, float | int | str | bool] = field(default_factory=dict)

    @property
    def angles(self) -> NDArray[np.float64]:
        """Direction angles (rad)."""
        return np.array([r.angle for r in self.results])

    @property
    def forces(self) -> NDArray[np.float64]:
        """Failure force per direction (N)."""
        return np.array([r.force for r in self.results])

    @property
    def weight(self) -> float:
        """``m g`` (N)."""
        return self.mass * GRAVITY_ACCELERATION

    @property
    def normalized_forces(self) -> NDArray[np.float64]:
        """Failure forces divided by ``m g``."""
        return self.forces / self.weight

    @property
    def min_force(self) -> float:
        """The measured robustness: the smallest failure force (N); 0 if statically unstable."""
        if not self.results:
            return 0.0
        return float(np.min(self.forces))

    @property
    def weakest(self) -> DirectionResult | None:
        """The direction of :attr:`min_force`."""
        if not self.results:
            return None
        return self.results[int(np.argmin(self.forces))]

    def summary(self) -> dict[str, object]:
        """Plain-data summary (JSON-friendly apart from ``inf``)."""
        w = self.weakest
        return {
            "mass": self.mass,
            "stable": self.stability.stable,
            "min_force": self.min_force,
            "min_force_over_mg": self.min_force / self.weight,
            "weakest_angle_deg": None if w is None else math.degrees(w.angle),
            "weakest_contact": None if w is None else w.contact,
            "weakest_mode": None if w is None else w.mode,
            "forces": self.forces.tolist(),
            "modes": [r.mode for r in self.results],
            "contacts": [r.contact for r in self.results],
        }
