"""Physics checks in pybullet: hold a posture on a terrain and push it at the CoM until it fails.

:func:`push_test` measures the robustness of a static posture (thesis Sec. 5.4) as the smallest
horizontal CoM push, over a set of directions, at which a designated contact slips or lifts.
Importing it loads pybullet, numpy and :mod:`cwslib.contact_sets` only: no planner, no solver
(the posture problem's scene is built by :mod:`cwslib.posture.scene`). pinocchio and
:mod:`cwslib.robots` are imported by :meth:`SimRobot.from_urdf` when it needs them.

Modules
-------
client
    :class:`PybulletSession` (the ``DIRECT`` connection) and the friction model of every body.
terrain
    Ground plane, static boxes and convex polyhedra.
robot
    :class:`SimRobot` (pinocchio ``q`` on a pybullet multibody, URDF loading), free boxes.
collisions
    Contact points of a rigid group, collision filters, penetrations.
rotations
    Quaternions ``[x, y, z, w]``: from roll-pitch-yaw, products, rotation matrices.
failure
    :class:`SimContact`, settled contact anchors, the slip / lift / loss / fall detector.
settings
    :class:`PushSettings` and the push directions.
stability
    Settle and hold with no push (:func:`check_static_stability`); the torque-controlled
    hold :class:`TorqueHold`.
results
    :class:`DirectionResult`, :class:`StabilityResult`, :class:`PushTestResult`.
push
    :func:`push_test`.
"""

from cwslib.sim.client import GRAVITY_ACCELERATION, PybulletSession, set_surface
from cwslib.sim.collisions import contact_points, penetrations, restrict_collisions
from cwslib.sim.failure import (
    Anchor,
    FailureDetector,
    FailureMode,
    SimContact,
    make_anchors,
    run_stage,
)
from cwslib.sim.push import push_test
from cwslib.sim.results import DirectionResult, PushTestResult, StabilityResult
from cwslib.sim.robot import SimRobot, add_free_box, package_search_path
from cwslib.sim.rotations import (
    quaternion_conjugate,
    quaternion_from_rpy,
    quaternion_multiply,
    rotation_matrices,
    rotation_matrix,
)
from cwslib.sim.settings import PushSettings, push_directions
from cwslib.sim.stability import (
    TorqueHold,
    check_static_stability,
    normalize_contacts,
    settle_and_hold,
    step_held,
)
from cwslib.sim.terrain import TerrainBox, TerrainPolyhedron, TerrainShape, add_ground, add_terrain

__all__ = [
    "GRAVITY_ACCELERATION",
    "Anchor",
    "DirectionResult",
    "FailureDetector",
    "FailureMode",
    "PushSettings",
    "PushTestResult",
    "PybulletSession",
    "SimContact",
    "SimRobot",
    "StabilityResult",
    "TerrainBox",
    "TerrainPolyhedron",
    "TerrainShape",
    "TorqueHold",
    "add_free_box",
    "add_ground",
    "add_terrain",
    "check_static_stability",
    "contact_points",
    "make_anchors",
    "normalize_contacts",
    "package_search_path",
    "penetrations",
    "push_directions",
    "push_test",
    "quaternion_conjugate",
    "quaternion_from_rpy",
    "quaternion_multiply",
    "restrict_collisions",
    "rotation_matrices",
    "rotation_matrix",
    "run_stage",
    "set_surface",
    "settle_and_hold",
    "step_held",
]
