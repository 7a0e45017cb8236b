"""Physics checks in pybullet: hold a posture on a terrain and push it at the CoM until it fails.

:func:`push_test` measures the robustness of a static posture (thesis Sec. 5.4) as the smallest
horizontal CoM push, over a set of directions, at which a designated contact slips or lifts.
"""

from cwslib.sim.push import (
    DirectionResult,
    PushTestResult,
    PybulletSession,
    SimContact,
    SimRobot,
    StabilityResult,
    TerrainBox,
    TerrainPolyhedron,
    add_free_box,
    add_ground,
    add_terrain,
    check_static_stability,
    penetrations,
    push_directions,
    push_test,
    quaternion_from_rpy,
    restrict_collisions,
)
from cwslib.sim.scene import (
    PostureScene,
    Slab,
    box_collision_urdf,
    contact_report,
    posture_scene,
)

__all__ = [
    "PostureScene",
    "Slab",
    "box_collision_urdf",
    "contact_report",
    "posture_scene",
    "DirectionResult",
    "PushTestResult",
    "PybulletSession",
    "SimContact",
    "SimRobot",
    "StabilityResult",
    "TerrainBox",
    "TerrainPolyhedron",
    "add_free_box",
    "add_ground",
    "add_terrain",
    "check_static_stability",
    "push_directions",
    "penetrations",
    "push_test",
    "quaternion_from_rpy",
    "restrict_collisions",
]
