"""UR5 + Allegro arm-and-hand grasp optimization (thesis Sec. 5.3.5, Fig. 5-21 to 5-23).

Algorithm 1 (Sec. 5.3.4) with the robot's maximal-coordinate kinematics (Eq. 5.23-5.26) in the
contact step (:class:`cwslib.ik.TreeKinematics`, the kinematic tree to the fingertips as
BMI constraints in a :class:`cwslib.bmi.BMIProblem`, and angle recovery). Modules:

* :mod:`cwslib.grasp_arm.model`: :class:`ArmHand`, the arm with the hand on its flange
  (pinocchio ``appendModel``), its fingertips and the placement in the object frame;
* :mod:`cwslib.grasp_arm.start`: :func:`tip_start`, the force-closure "tip" start posture;
* :mod:`cwslib.grasp_arm.verify`: fingertip contacts from forward kinematics and the checks of
  every iteration (:func:`check_grasp`);
* :mod:`cwslib.grasp_arm.alternation`: :func:`arm_grasp_alternation`, the alternation;
* :mod:`cwslib.grasp_arm.penetration`: :func:`penetration_report`, pybullet overlaps.
"""

from cwslib.grasp_arm.alternation import (
    ArmGraspIteration,
    ArmGraspResult,
    ArmGraspSettings,
    arm_grasp_alternation,
)
from cwslib.grasp_arm.model import (
    ArmHand,
    compose_arm_hand,
    place_in_object_frame,
    revolute_joint_names,
)
from cwslib.grasp_arm.penetration import PenetrationReport, penetration_report
from cwslib.grasp_arm.start import StartResult, tip_start
from cwslib.grasp_arm.verify import GraspCheck, check_grasp, fingertip_contacts, radial_normals

__all__ = [
    "ArmGraspIteration",
    "ArmGraspResult",
    "ArmGraspSettings",
    "ArmHand",
    "GraspCheck",
    "PenetrationReport",
    "StartResult",
    "arm_grasp_alternation",
    "check_grasp",
    "compose_arm_hand",
    "fingertip_contacts",
    "penetration_report",
    "place_in_object_frame",
    "radial_normals",
    "revolute_joint_names",
    "tip_start",
]
