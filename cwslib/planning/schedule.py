"""Contact schedules: knots, time steps and the active contacts at every knot."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cwslib.contacts import Contact
from cwslib.planning.footsteps import Footstep

__all__ = ["ContactSchedule", "build_schedule"]


@dataclass(frozen=True, eq=False)
class ContactSchedule:
    """Knots of a walk and what touches the ground at each.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Knot times (s).
    dt : ndarray, shape (N - 1,)
        ``t[i + 1] - t[i]`` (Eq. 4.1).
    stance : list of tuple of Footstep
        The feet in contact at each knot (one in single, two in double support).
    phase : list of str
        ``"double"`` or ``"single"`` per knot.
    """

    t: NDArray[np.float64]
    dt: NDArray[np.float64]
    stance: list[tuple[Footstep, ...]]
    phase: list[str]

    @property
    def num_knots(self) -> int:
        """Number of knots N."""
        return len(self.t)

    def contacts(self, k: int) -> list[Contact]:
        """Active contacts at knot ``k`` (four sole corners per foot)."""
        return [c for foot in self.stance[k] for c in foot.contacts()]

    def support_center(self) -> NDArray[np.float64]:
        """Mean of the active soles' centres per knot, shape (N, 3)."""
        ids, stances = self.contact_set_ids()
        centres = np.array([np.mean([f.position for f in feet], axis=0) for feet in stances])
        return centres[ids]

    def region_centers(self, com_height: float, smoothing: float = 0.0) -> NDArray[np.float64]:
        """Nominal CoM per knot: the support centre raised by ``com_height``, its height
        smoothed by a centred moving average over ``smoothing`` seconds (the mean sole
        height jumps at every touchdown on uneven ground). Shared by both planners: the CWS
        region is centred here and the ZMP plan tracks its height. Shape (N, 3)."""
        c = self.support_center()
        z = c[:, 2]
        half = int(round(0.5 * smoothing / float(np.mean(self.dt)))) if smoothing > 0 else 0
        if half > 0:
            padded = np.pad(z, half, mode="edge")
            z = np.convolve(padded, np.ones(2 * half + 1) / (2 * half + 1), mode="valid")
        return np.column_stack([c[:, :2], z + com_height])

    def disturbance_points(self) -> NDArray[np.float64]:
        """Centre of the support region per knot (mean of the active contact points),
        where chapter 4 applies the disturbance wrench."""
        points = np.empty((self.num_knots, 3))
        for knots, contacts in self.stances():
            points[knots] = np.mean([c.position for c in contacts], axis=0)
        return points

    def stances(self) -> list[tuple[NDArray[np.int64], list[Contact]]]:
        """Each distinct stance once: the knots that have it and its active contacts."""
        ids, stances = self.contact_set_ids()
        return [(np.flatnonzero(ids == u), [c for foot in feet for c in foot.contacts()])
                for u, feet in enumerate(stances)]

    def contact_set_ids(self) -> tuple[NDArray[np.int64], list[tuple[Footstep, ...]]]:
        """Index of each knot's distinct stance, and the distinct stances."""
        keys: dict[tuple[int, ...], int] = {}
        ids = []
        uniq: list[tuple[Footstep, ...]] = []
        for feet in self.stance:
            key = tuple(id(f) for f in feet)
            if key not in keys:
                keys[key] = len(uniq)
                uniq.append(feet)
            ids.append(keys[key])
        return np.array(ids), uniq


def build_schedule(
    footsteps: Sequence[Footstep],
    dt: float,
    initial_double: float,
    single: float,
    double: float,
    final_double: float,
) -> ContactSchedule:
    """Knots for a walk over ``footsteps``.

    ``footsteps[0:2]`` are the initial feet; every later entry is a step: the foot of the
    same side swings during a single-support phase of ``single`` seconds (the other foot
    stands), lands, and a double-support phase of ``double`` seconds follows. The walk
    starts with ``initial_double`` and ends with ``final_double`` extra seconds in double
    support. Knot ``k`` is at ``k dt`` and takes the stance of the phase containing it.
    """
    if len(footsteps) < 2:
        raise ValueError("a walk needs the two initial feet")
    if dt <= 0 or min(initial_double, single, double, final_double) < 0:
        raise ValueError("time steps and durations must be positive")
    feet = {footsteps[0].side: footsteps[0], footsteps[1].side: footsteps[1]}
    if set(feet) != {"left", "right"}:
        raise ValueError("the first two footsteps must be one left and one right foot")
    phases: list[tuple[float, str, tuple[Footstep, ...]]] = [
        (initial_double, "double", (feet["left"], feet["right"]))
    ]
    for step in footsteps[2:]:
        stand = feet["right" if step.side == "left" else "left"]
        phases.append((single, "single", (stand,)))
        feet[step.side] = step
        phases.append((double, "double", (feet["left"], feet["right"])))
    phases.append((final_double, "double", (feet["left"], feet["right"])))
    ends = np.cumsum([p[0] for p in phases])
    total = float(ends[-1])
    n = int(round(total / dt)) + 1
    t = np.arange(n) * dt
    idx = np.minimum(np.searchsorted(ends, t + 1e-9 * dt, side="right"), len(phases) - 1)
    return ContactSchedule(
        t=t,
        dt=np.diff(t),
        stance=[phases[i][2] for i in idx],
        phase=[phases[i][1] for i in idx],
    )
