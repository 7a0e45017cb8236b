"""Robot models for the whole-body planner: URDF loading, nominal postures, casadi kinematics.

Modules:

* :mod:`cwslib.robots.models` -- ``load_robot`` builds pinocchio models of the
  example-robot-data robots used in the reproduction (talos, solo12, ur5, allegro hand);
  ``data_path`` resolves registry names and data-relative paths;
* :mod:`cwslib.robots.casadi_model` -- ``CasadiKinematics`` turns a pinocchio model into casadi
  functions of ``q`` for the forward kinematics (thesis Eq. 5.56), the centre of mass
  (Eq. 5.53) and the centroidal momentum matrix (Eq. 5.54);
* :mod:`cwslib.robots.nominal` -- ``nominal_posture`` of a robot description
  (:class:`cwslib.posture.RobotSpec`: SRDF posture, joint overrides, base height);
* :mod:`cwslib.robots.humanoid` -- walking parameters of a humanoid (mass, CoM height, soles).
"""

from cwslib.robots.casadi_model import SUPPORTED_JOINTS, CasadiKinematics, skew_sx, sparse_dm
from cwslib.robots.models import (
    ROBOT_REGISTRY,
    data_path,
    has_free_flyer,
    load_robot,
    robot_data_dir,
    robot_mass,
    robot_urdf_path,
)
from cwslib.robots.nominal import frame_points, match_joints, nominal_posture

__all__ = [
    "ROBOT_REGISTRY",
    "SUPPORTED_JOINTS",
    "CasadiKinematics",
    "data_path",
    "frame_points",
    "has_free_flyer",
    "load_robot",
    "match_joints",
    "nominal_posture",
    "robot_data_dir",
    "robot_mass",
    "robot_urdf_path",
    "skew_sx",
    "sparse_dm",
]
