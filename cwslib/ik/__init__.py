"""Inverse kinematics as BMIs with infeasibility certificates (thesis Sec. 5.2.2, 5.3.5, A.3).

The kinematics of a revolute chain in maximal coordinates (a unit quaternion and a position
per link, a half-angle cosine/sine pair per joint) is bilinear (Eq. 5.23-5.26); lifted per
joint into small PSD blocks (Eq. A.21) and solved by Algorithm 4, a target is reachable (the
sequential SDP converges), unreachable (the relaxation is infeasible: a certificate) or
unknown.

Modules:

* :mod:`cwslib.ik.quaternion`: Hamilton product matrices (Eq. 5.25), ``R(z)`` (Eq. 5.24) and
  its quadratic forms;
* :mod:`cwslib.ik.chain`: :func:`kinematic_chain`, the revolute chain from a pinocchio model to
  an end-effector point; :class:`KinematicsError` for an unknown frame or a joint that is not
  revolute;
* :mod:`cwslib.ik.models`: :func:`place_base` (URDF models on a placed base) and
  :func:`serial_model` (a chain from published joint offsets, e.g. the IRB140);
* :mod:`cwslib.ik.lifted`: :class:`BlockSDP`, a lifted SDP over its blocks only, solved by
  Clarabel directly and re-solved with a new right-hand side (the target) and cost (the
  directions); it follows the problem protocol of :func:`cwslib.bmi.solve_bmi`;
* :mod:`cwslib.ik.kinematics`: :class:`KinematicTree`, the one writing of Eq. 5.23-5.26 over
  the joints of a tree (:func:`half_angle_bounds`, :func:`child_quaternion_maps`) through a
  :class:`KinematicsBackend`; :class:`TreeKinematics`, its cvxpy form in a
  :class:`cwslib.bmi.BMIProblem` (the arm grasp's contact step);
* :mod:`cwslib.ik.formulation`: :class:`IKFormulation`, the same walk on a :class:`BlockSDP`
  (one block per joint), with the optional joint-axis equalities;
* :mod:`cwslib.ik.solve`: :class:`IKSolver`, the three outcomes and angle recovery
  (:class:`IKResult`);
* :mod:`cwslib.ik.nlp`: :class:`ReachNLP`, multi-start IPOPT IK (reach check, boundary rays);
* :mod:`cwslib.ik.boundary`: the reach boundary over a box of targets and signed distances.
"""

from cwslib.ik.boundary import ReachBoundary, boundary_distance, reach_boundary
from cwslib.ik.chain import KinematicChain, KinematicsError, RevoluteJoint, kinematic_chain
from cwslib.ik.formulation import IKFormulation
from cwslib.ik.kinematics import (
    KinematicsBackend,
    KinematicTree,
    TreeKinematics,
    child_quaternion_maps,
    half_angle_bounds,
)
from cwslib.ik.lifted import BlockSDP
from cwslib.ik.models import JointSpec, place_base, serial_model
from cwslib.ik.nlp import NLPOutcome, ReachNLP
from cwslib.ik.solve import REACHABLE, UNKNOWN, UNREACHABLE, IKResult, IKSettings, IKSolver

__all__ = [
    "REACHABLE",
    "UNKNOWN",
    "UNREACHABLE",
    "BlockSDP",
    "IKFormulation",
    "IKResult",
    "IKSettings",
    "IKSolver",
    "JointSpec",
    "KinematicChain",
    "KinematicTree",
    "KinematicsBackend",
    "KinematicsError",
    "NLPOutcome",
    "ReachBoundary",
    "ReachNLP",
    "RevoluteJoint",
    "TreeKinematics",
    "boundary_distance",
    "child_quaternion_maps",
    "half_angle_bounds",
    "kinematic_chain",
    "place_base",
    "reach_boundary",
    "serial_model",
]
