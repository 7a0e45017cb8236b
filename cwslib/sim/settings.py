"""Settings of :func:`~cwslib.sim.push.push_test`: push directions, ramps, failure criteria."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["PushSettings", "push_directions"]


def push_directions(n: int = 16, offset: float = 0.0) -> NDArray[np.float64]:
    """Angles ``offset + 2 pi k / n`` (rad), ``k = 0..n-1``, of horizontal push directions."""
    if n < 1:
        raise ValueError("need at least one push direction")
    return offset + 2.0 * np.pi * np.arange(n) / n


@dataclass(frozen=True)
class PushSettings:
    """How :func:`~cwslib.sim.push.push_test` pushes and when a contact has failed.

    Attributes
    ----------
    n_directions
        Number of equally spaced directions (ignored if ``angles`` is given).
    angles
        Explicit push directions (rad from world x); stored as a tuple.
    ramp_rate, fine_rate
        Ramp rates in units of ``m g`` per second (so a 2.5 kg and a 90 kg robot take the same
        simulated time per unit of normalized force).
    refine, refine_margin, refine_approach, refine_hold
        Two-stage ramp, see :func:`~cwslib.sim.push.push_test`.
    max_force
        Largest push, in units of ``m g``; directions that survive it report ``inf``.
    settle_time, hold_time
        Seconds to settle from ``q`` and then hold with no push (the static-stability check;
        if something fails then, every direction reports 0 N).
    slip_threshold, lift_threshold
        Displacement thresholds (m).
    onset_speed, onset_window
        Speed (m/s) marking the onset of motion of a contact point, measured as the
        displacement over a sliding window of ``onset_window`` seconds (which filters the
        load chatter of rigid multi-contact stances).
    loss_steps
        If set, a contact whose total normal force stays zero for this many consecutive steps
        also fails (``"loss"``). Off by default: a stiffly held robot on four rigid feet is
        statically indeterminate and often rests with two feet carrying zero force, which is
        not a failure of the posture.
    fall_threshold
        The robot also fails (``"fall"``, no contact named) when its base moved more than this
        (m) from the settled pose although no monitored contact point did, e.g. when pivoting
        about a line through point or edge contacts (the contact points on the axis stay put).
    application
        ``"base"``: one force on the base link applied at the current whole-body CoM
        (``applyExternalForce(..., WORLD_FRAME)``), i.e. exactly the disturbance wrench of a
        CoM push; the stiff joints transmit it. ``"distributed"``: ``m_i / m`` of the force at
        each link's CoM, a uniform acceleration field like a tilted gravity (same total wrench,
        no extra joint loading).
    snap, snap_clearance
        Shift the base vertically so that the closest contact link is ``snap_clearance``
        above its terrain before settling (absorbs collision-geometry offsets, e.g. the
        radius of Solo's spherical feet, or penetration of an optimized posture).
    """

    n_directions: int = 16
    angles: ArrayLike | None = None
    ramp_rate: float = 0.5
    refine: bool = True
    fine_rate: float = 0.05
    refine_margin: float = 0.15
    refine_approach: float = 0.3
    refine_hold: float = 0.1
    max_force: float = 2.0
    settle_time: float = 0.5
    hold_time: float = 0.5
    slip_threshold: float = 5e-3
    lift_threshold: float = 5e-3
    onset_speed: float = 1e-3
    onset_window: float = 0.02
    loss_steps: int | None = None
    fall_threshold: float = 0.02
    application: Literal["base", "distributed"] = "base"
    snap: bool = True
    snap_clearance: float = 0.0

    def __post_init__(self) -> None:
        if self.application not in ("base", "distributed"):
            raise ValueError("application must be 'base' or 'distributed'")
        if self.ramp_rate <= 0 or self.fine_rate <= 0:
            raise ValueError("ramp rates must be positive")
        if self.angles is not None:
            angles = tuple(float(a) for a in np.asarray(self.angles, dtype=float).ravel())
            object.__setattr__(self, "angles", angles)

    def directions(self) -> NDArray[np.float64]:
        """The push angles (rad): ``angles``, else ``n_directions`` equally spaced ones."""
        if self.angles is None:
            return push_directions(self.n_directions)
        return np.asarray(self.angles, dtype=float)

    def record(self, time_step: float, n_directions: int) -> dict[str, float | int | str | bool]:
        """The parameters kept in :attr:`PushTestResult.settings`."""
        return {
            "time_step": time_step,
            "ramp_rate": self.ramp_rate,
            "fine_rate": self.fine_rate,
            "refine": self.refine,
            "refine_margin": self.refine_margin,
            "refine_approach": self.refine_approach,
            "refine_hold": self.refine_hold,
            "max_force": self.max_force,
            "slip_threshold": self.slip_threshold,
            "lift_threshold": self.lift_threshold,
            "onset_speed": self.onset_speed,
            "onset_window": self.onset_window,
            "application": self.application,
            "n_directions": int(n_directions),
        }
