"""Robot models for the whole-body planner: URDF loading and casadi kinematics.

``load_robot`` builds pinocchio models of the example-robot-data robots used in the
reproduction (talos, solo12, ur5, allegro hand); ``CasadiKinematics`` turns a pinocchio model
into casadi functions of ``q`` for the forward kinematics (thesis Eq. 5.56), the centre of mass
(Eq. 5.53) and the centroidal momentum matrix (Eq. 5.54).
"""

from cwslib.robots.casadi_model import SUPPORTED_JOINTS, CasadiKinematics
from cwslib.robots.models import (
    ROBOT_REGISTRY,
    load_robot,
    robot_data_dir,
    robot_mass,
    robot_urdf_path,
)

__all__ = [
    "ROBOT_REGISTRY",
    "SUPPORTED_JOINTS",
    "CasadiKinematics",
    "load_robot",
    "robot_data_dir",
    "robot_mass",
    "robot_urdf_path",
]
