"""The walls trajectory of Sec. 5.5.2 end to end: reach check, the three phases, their timings.

:func:`plan_walls` is the one orchestration: the pipeline (``experiments.walls``) and the
benchmark (``benchmarks/walls.py``) both call it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TypeVar

from numpy.typing import NDArray

from cwslib.walls.certificate import GramCertificate
from cwslib.walls.collision import SceneCollisions
from cwslib.walls.phases import (
    initial_trajectory,
    knot_multipliers,
    optimized_trajectory,
    reach_check,
)
from cwslib.walls.robot import WallsRobot, WholeBody
from cwslib.walls.scene import WallsScene
from cwslib.walls.trajectory import Trajectory
from cwslib.walls.transcription import SolverOptions, Weights

__all__ = ["STEPS", "WallsPlan", "initial_guess", "plan_walls"]

T = TypeVar("T")


#: The steps of :func:`plan_walls`, in order (the names its ``progress`` receives).
STEPS = ("reach", "phase1", "phase2", "phase3")


@dataclass
class WallsPlan:
    """Both trajectories, the phase-2 certificates and the time of every step.

    Attributes
    ----------
    initial, optimized : Trajectory
        Phase 1 (``eps`` = the best SDP bound at its knots, phase 2) and phase 3 (``eps`` =
        the NLP's certified margin). Their ``stats`` hold each NLP's ``build_time_s``,
        ``solve_time_s``, ``iterations``, ``n_vars`` and ``n_constraints``.
    certificates : list of GramCertificate
        Backed-off phase-2 certificates (the phase-3 warm start).
    sdp_time_s : float
        The phase-2 SDP solvers' time, summed over the knots (2 SDPs a knot).
    times : dict of str to float
        Wall time of every step of :data:`STEPS` that ran, ``<step>_s`` (build and solve).
    """

    initial: Trajectory
    optimized: Trajectory
    certificates: list[GramCertificate] = field(repr=False)
    sdp_time_s: float = 0.0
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
    body: WallsRobot,
    opts: SolverOptions,
    weights: Weights,
    Q_w: NDArray | None = None,
    advance: float = 0.0,
    reach_knots: tuple[int, ...] = (0,),
    progress: Callable[[str], None] | None = None,
    collisions: SceneCollisions | None = None,
) -> WallsPlan:
    """The walls trajectory of Sec. 5.5.2: a static reach check at ``reach_knots``
    (:func:`~cwslib.walls.phases.reach_check`; ``()`` skips it), phase 1 (unoptimized motion
    from :func:`initial_guess` with ``advance``), phase 2 (multipliers, Eq. 5.19), phase 3
    (optimized motion, Eq. 5.51-5.57).

    Parameters
    ----------
    robot : WholeBody
        The robot (:meth:`WholeBody.from_spec` of ``body``).
    scene : WallsScene
    body : WallsRobot
        The robot's own bounds (knees, wall clearances, feet apart, upright frames).
    opts : SolverOptions
    weights : Weights
    Q_w : ndarray, shape (6, 6), optional
        Disturbance metric (thesis: identity).
    advance : float
        The initial guess's forward motion of the base (m).
    reach_knots : tuple of int
    progress : callable, optional
        Called with the name of each step of :data:`STEPS` as it starts.
    collisions : SceneCollisions, optional
        Keep every link off the walls and the floor in phase 3 (and in phase 1 when its
        settings say ``initial``); beyond the thesis (:mod:`cwslib.walls.collision`).

    Raises
    ------
    WallsInfeasibleError
        When a contact cannot reach its surface, or phase 1 or 3 ends infeasible (the message
        names the knot and contact).
    """
    say = progress or (lambda _step: None)
    times: dict[str, float] = {}

    def timed(step: str, fn: Callable[[], T]) -> T:
        say(step)
        t0 = time.perf_counter()
        out = fn()
        times[f"{step}_s"] = time.perf_counter() - t0
        return out

    if reach_knots:
        timed("reach", lambda: reach_check(robot, scene, body, weights, opts, reach_knots))
    guess = initial_guess(robot, scene.num_knots, advance)
    col1 = collisions if collisions is not None and collisions.settings.initial else None
    initial = timed("phase1", lambda: initial_trajectory(robot, scene, body, weights, opts,
                                                         guess, col1))
    certs, best, t_sdp = timed("phase2", lambda: knot_multipliers(robot, scene, initial, opts,
                                                                  Q_w))
    initial.eps = best
    optimized = timed("phase3", lambda: optimized_trajectory(robot, scene, body, weights, opts,
                                                             initial, certs, Q_w, collisions))
    return WallsPlan(initial=initial, optimized=optimized, certificates=certs,
                     sdp_time_s=t_sdp, times=times)
