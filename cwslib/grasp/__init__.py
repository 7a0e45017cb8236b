"""Force-closure grasps: contact geometries, force closure, the epsilon metric and its SOS bound.

Thesis Sec. 5.3. Modules:

* :mod:`cwslib.grasp.quadrics`: sphere, ellipsoid and cylinder contact surfaces (Sec. 5.3.3),
  with :mod:`cwslib.grasp.closest_point` (exact projection onto the ellipsoid); the polyhedra
  are :mod:`cwslib.polyhedron` (facet search of Eq. 5.34-5.36) and the common interface
  :mod:`cwslib.contact_geometry`; :mod:`cwslib.grasp.geometry` gathers them all;
* :mod:`cwslib.grasp.mesh`: triangle meshes of the surfaces, for drawing;
* :mod:`cwslib.grasp.force_closure`: the force-closure tests of Eq. (5.27)-(5.33) for fixed
  contacts;
* :mod:`cwslib.grasp.quality`: the exact Ferrari-Canny epsilon metric, Eq. (5.37)-(5.39);
* :mod:`cwslib.grasp.sos_bound`: its SOS lower bound, Eq. (5.39)-(5.42);
* :mod:`cwslib.grasp.synthesis`: force-closure grasp synthesis as a BMI, Eq. (5.27)-(5.36);
* :mod:`cwslib.grasp.certificate_bmi`: the BMI of Eq. (5.41a) / (5.42a) in the contacts
  (multipliers fixed, or searched jointly for Algorithm 2);
* :mod:`cwslib.grasp.best_grasp`: the best sphere grasp by a search scored by the exact
  metric (the yardstick of Algorithm 1);
* :mod:`cwslib.grasp.alternation`: Algorithm 1 (bilinear alternation);
* :mod:`cwslib.grasp.bisection`: Algorithm 2 (binary search), with
  :mod:`cwslib.grasp.facet_search` (moves of a contact to an adjacent facet);
* :mod:`cwslib.grasp.steps`: the steps Algorithms 1 and 2 share;
* :mod:`cwslib.grasp.records`: their iteration records and table rows;
* :mod:`cwslib.grasp.examples`: the thesis code's ``Q_w`` and the diamond polyhedron;
* :mod:`cwslib.grasp.optimize`: Algorithms 1 and 2 under their former import path.
"""

from cwslib.contact_geometry import ContactGeometry
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.bisection import binary_search
from cwslib.grasp.examples import diamond_polyhedron
from cwslib.grasp.force_closure import (
    ForceClosureResult,
    force_closure_conic,
    force_closure_lp,
    grasp_matrix,
    grasp_rank_margin,
    is_force_closure,
)
from cwslib.grasp.quadrics import Cylinder, Ellipsoid, Quadric, QuadricGeometry, Sphere
from cwslib.grasp.quality import (
    EdgeNormalization,
    EpsilonBracket,
    EpsilonResult,
    epsilon_from_wrenches,
    epsilon_metric,
    grasp_wrenches,
    reference_point_of,
    soc_epsilon_bracket,
)
from cwslib.grasp.records import OptimizationResult
from cwslib.grasp.sos_bound import GraspSOSCertificate, grasp_epsilon_sos
from cwslib.grasp.synthesis import SynthesisResult, synthesize_force_closure, verify_grasp
from cwslib.polyhedron import ConvexPolyhedron, SupportingPlaneResiduals

__all__ = [
    "ContactGeometry",
    "ConvexPolyhedron",
    "Cylinder",
    "EdgeNormalization",
    "Ellipsoid",
    "EpsilonBracket",
    "EpsilonResult",
    "ForceClosureResult",
    "Quadric",
    "QuadricGeometry",
    "Sphere",
    "SupportingPlaneResiduals",
    "epsilon_from_wrenches",
    "epsilon_metric",
    "force_closure_conic",
    "force_closure_lp",
    "grasp_matrix",
    "grasp_rank_margin",
    "grasp_wrenches",
    "is_force_closure",
    "reference_point_of",
    "soc_epsilon_bracket",
    "GraspSOSCertificate",
    "grasp_epsilon_sos",
    "SynthesisResult",
    "synthesize_force_closure",
    "verify_grasp",
    "OptimizationResult",
    "bilinear_alternation",
    "binary_search",
    "diamond_polyhedron",
]
