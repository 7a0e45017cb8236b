"""The walls trajectory of Sec. 5.5.2 end to end: the three phases and their timings."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from numpy.typing import NDArray

from cwslib.walls.certificate import GramCertificate
from cwslib.walls.phases import (
    SolverOptions,
    initial_trajectory,
    knot_multipliers,
    optimized_trajectory,
)
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import WallsScene
from cwslib.walls.trajectory import Trajectory
from cwslib.walls.transcription import Limits, Weights

__all__ = ["WallsPlan", "initial_guess", "plan_walls"]


@dataclass
class WallsPlan:
    """Both trajectories, the phase-2 certificates and the time of every phase.

    Attributes
    ----------
    initial, optimized : Trajectory
        Phase 1 (``eps`` = the best SDP bound at its knots, phase 2) and phase 3 (``eps`` =
        the NLP's certified margin).
    certificates : list of GramCertificate
        Backed-off phase-2 certificates (the phase-3 warm start).
    times : dict of str to float
        ``phase1_s``, ``phase2_s``, ``phase3_s`` (wall time, build and solve).
    """

    initial: Trajectory
    optimized: Trajectory
    certificates: list[GramCertificate] = field(repr=False)
    times: dict[str, float] = field(default_factory=dict)


def initial_guess(robot: WholeBody, num_knots: int, advance: float) -> dict[str, NDArray]:
    """The nominal posture at every knot, the base moved forward linearly by ``advance``."""
    q0 = robot.q_nominal
    out = {}
    for i in range(num_knots):
        q = q0.copy()
        q[0] += advance * i / max(num_knots - 1, 1)
        out[f"q{i}"] = q
    return out


def plan_walls(
    robot: WholeBody,
    scene: WallsScene,
    limits: Limits,
    weights: Weights,
    opts: SolverOptions,
    Q_w: NDArray | None = None,
    advance: float = 0.0,
    progress: Callable[[str], None] | None = None,
) -> WallsPlan:
    """Phase 1 (unoptimized motion), phase 2 (multipliers), phase 3 (optimized motion).

    Raises
    ------
    WallsInfeasibleError
        When phase 1 or 3 ends infeasible (the message names the knot and contact).
    """
    say = progress or (lambda _msg: None)
    times = {}
    t0 = time.perf_counter()
    say("phase 1: unoptimized trajectory")
    initial = initial_trajectory(robot, scene, limits, weights, opts,
                                 initial_guess(robot, scene.num_knots, advance))
    times["phase1_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    say("phase 2: SOS multipliers per knot")
    certs, best, _ = knot_multipliers(robot, scene, initial, opts, Q_w)
    initial.eps = best
    times["phase2_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    say("phase 3: optimized trajectory")
    optimized = optimized_trajectory(robot, scene, limits, weights, opts, initial, certs, Q_w)
    times["phase3_s"] = time.perf_counter() - t0
    return WallsPlan(initial, optimized, certs, times)

