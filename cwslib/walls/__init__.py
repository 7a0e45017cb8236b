"""Whole-body trajectory between two walls maximizing the CWS margin at every knot (Sec. 5.5).

The thesis's three phases (Sec. 5.5.2) on a pinocchio robot (TALOS standing in for Atlas):
an unoptimized motion with the contact sequence, the SOS multipliers of Eq. (5.19) at its
knots by semidefinite programming, and the motion that maximizes ``sum c_eps eps[i]`` with the
certificate written with Gram factors ``M = N N^T`` (Eq. 5.21) inside the whole-body NLP
(Eq. 5.51-5.57). Modules:

* :mod:`~cwslib.walls.scene` -- walls, floor gap, contacts and their stances (settings
  :class:`WallsGeometry`, :class:`WallsContact`);
* :mod:`~cwslib.walls.robot` -- the robot's settings (:class:`WallsRobot`), nominal posture,
  per-knot casadi kinematics;
* :mod:`~cwslib.walls.integration` -- ``q (+) v dt`` as pinocchio's ``integrate`` (Eq. 5.51);
* :mod:`~cwslib.walls.certificate` -- monomials and maps of Eq. (5.19), exact reduced bases;
* :mod:`~cwslib.walls.multipliers` -- the per-knot SDP and its backed-off centring (phase 2);
* :mod:`~cwslib.walls.casadi_certificate` -- Eq. (5.19) as casadi equalities, ``M = N N^T``;
* :mod:`~cwslib.walls.nlp` -- an NLP assembled from small named casadi Functions;
* :mod:`~cwslib.walls.transcription` -- variables, dynamics, contacts, limits, costs (settings
  :class:`SolverOptions`, :class:`Weights`);
* :mod:`~cwslib.walls.phases` -- the three phases;
* :mod:`~cwslib.walls.pipeline` -- the one orchestration (:func:`plan_walls`): reach check and
  the phases end to end, with timings;
* :mod:`~cwslib.walls.trajectory` -- a solved trajectory's knot arrays;
* :mod:`~cwslib.walls.checks` -- independent checks (exact margin, pinocchio dynamics,
  contacts on surfaces, force LP at the worst disturbance, library re-certification);
* :mod:`~cwslib.walls.replay` -- pybullet kinematic replay (penetration);
* :mod:`~cwslib.walls.errors` -- infeasibility naming the knot and contact.
"""

from cwslib.walls.errors import WallsInfeasibleError
from cwslib.walls.pipeline import WallsPlan, initial_guess, plan_walls
from cwslib.walls.robot import WallsRobot, WholeBody, hand_reach
from cwslib.walls.scene import (
    ContactSpec,
    Plane,
    WallsContact,
    WallsGeometry,
    WallsScene,
    walls_surfaces,
)
from cwslib.walls.trajectory import Trajectory
from cwslib.walls.transcription import SolverOptions, Weights

__all__ = [
    "ContactSpec",
    "Plane",
    "SolverOptions",
    "Trajectory",
    "WallsContact",
    "WallsGeometry",
    "WallsInfeasibleError",
    "WallsPlan",
    "WallsRobot",
    "WallsScene",
    "Weights",
    "WholeBody",
    "hand_reach",
    "initial_guess",
    "plan_walls",
    "walls_surfaces",
]
