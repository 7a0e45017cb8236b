"""Force-closure grasps: contact geometries, force-closure tests and the epsilon metric.

Thesis Sec. 5.3: contact regions of Sec. 5.3.3 (:mod:`cwslib.grasp.geometry`), the exact
Ferrari-Canny epsilon metric of Eq. (5.37)-(5.39) (:mod:`cwslib.grasp.quality`) and the
force-closure tests of Eq. (5.27)-(5.33) for fixed contacts
(:mod:`cwslib.grasp.force_closure`).
"""

from cwslib.grasp.force_closure import (
    ForceClosureResult,
    force_closure_conic,
    force_closure_lp,
    grasp_matrix,
    grasp_rank_margin,
    is_force_closure,
)
from cwslib.grasp.geometry import (
    ContactGeometry,
    ConvexPolyhedron,
    Cylinder,
    Ellipsoid,
    Quadric,
    QuadricGeometry,
    Sphere,
    SupportingPlaneResiduals,
)
from cwslib.grasp.optimize import (
    OptimizationResult,
    bilinear_alternation,
    binary_search,
    diamond_polyhedron,
)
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
from cwslib.grasp.sos_bound import GraspSOSCertificate, grasp_epsilon_sos
from cwslib.grasp.synthesis import SynthesisResult, synthesize_force_closure, verify_grasp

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
