"""Static posture optimization with an SOS certificate of the support-region margin (Sec. 5.4).

The support region margin (Eq. 5.45) is the radius of the largest horizontal disc about the
CoM projection inside the static support region (Eq. 5.43). With linearized friction cones it
is at least ``eps`` iff (Eq. 5.46)

    a^T v_ij >= 0,  b >= 0,  a^T vbar_j + b >= 0,  a_4^2 + a_5^2 = 1
        =>  (a_3 + a_4 r_y - a_5 r_x) m g + b >= eps m g,

with ``v_ij = [e_ij; p_i x e_ij]`` the wrench rays of the unbounded contacts (Eq. 5.11) and
``vbar_j`` the vertices of the Minkowski sum of the bounded contacts' polytopes (Eq. 5.12).
Without bounded contacts the indeterminate ``b`` disappears (Eq. 5.47). A sufficient condition
is the SOS certificate of Eq. (5.48)-(5.50) with ``l0 = 1``:

    (a_3 + a_4 r_y - a_5 r_x) + b - eps - l1 (a_4^2 + a_5^2 - 1) - sum l2_ij (a^T v_ij)
        - l3 b - sum l4_j (a^T vbar_j + b)   is SOS,                    (Eq. 5.48)

``l2, l3, l4`` SOS (Eq. 5.50) and ``l1`` free, quadratic as in the thesis. Only the part of
those quadratic bases that can be nonzero is kept (multipliers in ``(a_4, a_5)`` only, see
:class:`SupportCertificateLayout`): 3 x 3 multiplier Grams and a 6 x 6 main Gram, with the
same bound as the full bases. Everything is written in a normalized frame: origin ``o`` (near the
contacts), lengths divided by ``L`` and forces by ``m g``, so ``r -> (r - o) / L`` and the
certified radius is ``L eps``.

Three layers:

* :func:`support_region_sos_sdp` -- the certificate at fixed contacts as one SDP
  (cvxpy + Clarabel), returning ``eps`` and every Gram matrix;
* :class:`CasadiSupportCertificate` -- the same polynomial identity with the contact
  positions, contact normals and CoM as casadi expressions, every Gram matrix written
  ``M = N N^T`` with ``N`` a (lower-triangular) decision matrix (Eq. 5.21), so the
  certificate becomes smooth equality constraints of a nonlinear program;
* :func:`optimize_posture` -- the posture NLP (casadi ``Opti`` + IPOPT): configuration ``q``
  (unit quaternion, joint limits), contacts from the forward kinematics on their surfaces
  (fixed planes, or convex polyhedra whose facet is searched with the supporting-hyperplane
  constraints Eq. 5.34-5.36), clearance of other frames above the ground, the certificate,
  and ``max eps``; warm-started from the SDP certificate of the initial posture. The exact
  margin is recomputed afterwards with :func:`cwslib.margin.support_region_margin`.

Two numerical devices, both documented at :func:`optimize_posture`: the main Gram factor keeps
a diagonal ``>= sqrt(min_eig)`` (with a singular factor the Jacobian of ``N N^T`` loses rank
and IPOPT stalls), and facet-search contacts get an elastic first stage (Eq. 5.36 relaxed with
penalized slacks) so that feet can move across stone edges to other facets.

:func:`build_posture_problem` builds the scenarios of Sec. 5.4.2 from a :class:`RobotSpec` and
a :class:`TerrainSpec` (Solo-12 stands in for Little Dog, TALOS for Atlas; the configurations
are in ``conf/posture``).

Modules:

* :mod:`~cwslib.posture.layout` -- monomial bookkeeping of Eq. (5.48)-(5.50)
  (:class:`SupportCertificateLayout`);
* :mod:`~cwslib.posture.certificate` -- the SDP at fixed contacts (:func:`support_region_sos_sdp`);
* :mod:`~cwslib.posture.gram` -- Gram factors ``N N^T`` (Eq. 5.21) and the casadi certificate;
* :mod:`~cwslib.posture.surfaces` -- planar surfaces, stepping stones, :class:`PostureContact`;
* :mod:`~cwslib.posture.problem` -- :class:`PostureProblem`;
* :mod:`~cwslib.posture.formulation` -- kinematic and contact constraints (Eq. 5.34-5.36) as
  casadi expressions;
* :mod:`~cwslib.posture.nlp` -- one stage of the NLP: build and IPOPT solve;
* :mod:`~cwslib.posture.stance` -- initial stances (:func:`solve_stance`);
* :mod:`~cwslib.posture.optimize` -- :func:`optimize_posture` (warm start, stages, selection);
* :mod:`~cwslib.posture.result` -- :class:`PostureResult` and the exact margins;
* :mod:`~cwslib.posture.hold` -- planned contact forces of a posture (the static equilibrium
  deepest in the cones, :func:`~cwslib.posture.hold.equilibrium_forces`) and the
  torque-controlled pybullet hold with them as feed-forward
  (:func:`~cwslib.posture.hold.feedforward_hold`);
* :mod:`~cwslib.posture.scenarios` -- terrain specs, :func:`build_posture_problem`;
* :mod:`~cwslib.posture.scene` -- the problem as a pybullet scene (:func:`posture_scene`,
  :func:`contact_report`); loaded on first use, so that ``import cwslib.posture`` does not
  import pybullet.

``RobotSpec``, ``RobotContactSpec`` (a robot description, :mod:`cwslib.robots.spec`),
``data_path`` and ``nominal_posture`` live in :mod:`cwslib.robots` and are re-exported here.
"""

from __future__ import annotations

import importlib
from typing import Any

from cwslib.posture.certificate import SupportRegionCertificate, support_region_sos_sdp
from cwslib.posture.gram import CasadiSupportCertificate, gram_factor
from cwslib.posture.layout import SupportCertificateLayout
from cwslib.posture.optimize import optimize_posture
from cwslib.posture.problem import PostureProblem
from cwslib.posture.result import PostureResult
from cwslib.posture.scenarios import PatchSpec, StonesSpec, TerrainSpec, build_posture_problem
from cwslib.posture.stance import solve_stance
from cwslib.posture.surfaces import (
    PlanarSurface,
    PostureContact,
    Surface,
    shortest_arc_rotation,
    stepping_stone,
)
from cwslib.robots import RobotContactSpec, RobotSpec, data_path, nominal_posture

#: Names of :mod:`cwslib.posture.scene`, imported on first access (pybullet).
_SCENE = ("PostureScene", "Slab", "box_collision_urdf", "contact_report", "posture_scene")

__all__ = [
    "SupportRegionCertificate",
    "support_region_sos_sdp",
    "SupportCertificateLayout",
    "CasadiSupportCertificate",
    "gram_factor",
    "PlanarSurface",
    "PostureContact",
    "PostureProblem",
    "PostureResult",
    "Surface",
    "optimize_posture",
    "solve_stance",
    "shortest_arc_rotation",
    "stepping_stone",
    "RobotContactSpec",
    "RobotSpec",
    "StonesSpec",
    "PatchSpec",
    "TerrainSpec",
    "data_path",
    "nominal_posture",
    "build_posture_problem",
    "PostureScene",
    "Slab",
    "box_collision_urdf",
    "contact_report",
    "posture_scene",
]


def __getattr__(name: str) -> Any:
    """The pybullet scene names (:mod:`cwslib.posture.scene`), imported on first access."""
    if name in _SCENE:
        return getattr(importlib.import_module("cwslib.posture.scene"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SCENE))
