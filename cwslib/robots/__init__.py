"""Robot models for the whole-body planner: URDF loading, nominal postures, casadi kinematics.

Modules:

* :mod:`cwslib.robots.models` -- ``load_robot`` builds pinocchio models of the
  example-robot-data robots used in the reproduction (talos, solo12, ur5, allegro hand);
  ``data_path`` resolves registry names and data-relative paths;
* :mod:`cwslib.robots.casadi_model` -- ``CasadiKinematics`` turns a pinocchio model into casadi
  functions of ``q`` for the forward kinematics (thesis Eq. 5.56), the centre of mass
  (Eq. 5.53) and the centroidal momentum matrix (Eq. 5.54);
* :mod:`cwslib.robots.spec` -- :class:`RobotSpec`, a robot description as data (model,
  nominal posture, limits, :class:`RobotContactSpec` contacts, their range checks);
* :mod:`cwslib.robots.nominal` -- ``nominal_posture`` of a robot description
  (:class:`RobotSpec`: SRDF posture, joint overrides, base height);
* :mod:`cwslib.robots.humanoid` -- walking parameters of a humanoid (mass, CoM height, soles);
* :mod:`cwslib.robots.link_spheres` -- ``fit_link_spheres``: conservative spheres holding each
  collision geometry (for link-obstacle distance constraints), ``load_collision_model``.
"""

from __future__ import annotations

from cwslib.lazy import lazy_attributes

#: Public name -> the module that defines it; imported on first access (PEP 562), so
#: importing one submodule (e.g. ``models`` from a plot) does not load casadi.
_EXPORTS: dict[str, str] = {
    "ROBOT_REGISTRY": "cwslib.robots.models",
    "SUPPORTED_JOINTS": "cwslib.robots.casadi_model",
    "CONTACT_ROLES": "cwslib.robots.spec",
    "CasadiKinematics": "cwslib.robots.casadi_model",
    "data_path": "cwslib.robots.models",
    "fit_link_spheres": "cwslib.robots.link_spheres",
    "frame_points": "cwslib.robots.nominal",
    "has_free_flyer": "cwslib.robots.models",
    "LinkSpheres": "cwslib.robots.link_spheres",
    "load_collision_model": "cwslib.robots.link_spheres",
    "load_robot": "cwslib.robots.models",
    "match_joints": "cwslib.robots.nominal",
    "nominal_posture": "cwslib.robots.nominal",
    "robot_data_dir": "cwslib.robots.models",
    "robot_mass": "cwslib.robots.models",
    "RobotContactSpec": "cwslib.robots.spec",
    "RobotSpec": "cwslib.robots.spec",
    "robot_urdf_path": "cwslib.robots.models",
    "scatter_sx": "cwslib.robots.casadi_model",
    "skew_sx": "cwslib.robots.casadi_model",
    "sparse_dm": "cwslib.robots.casadi_model",
}

__all__ = [
    "CONTACT_ROLES",
    "ROBOT_REGISTRY",
    "SUPPORTED_JOINTS",
    "CasadiKinematics",
    "data_path",
    "fit_link_spheres",
    "frame_points",
    "has_free_flyer",
    "LinkSpheres",
    "load_collision_model",
    "load_robot",
    "match_joints",
    "nominal_posture",
    "robot_data_dir",
    "robot_mass",
    "robot_urdf_path",
    "RobotContactSpec",
    "RobotSpec",
    "scatter_sx",
    "skew_sx",
    "sparse_dm",
]


__getattr__, __dir__ = lazy_attributes(__name__, _EXPORTS, globals())
