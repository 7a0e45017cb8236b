"""Force-closure grasps: contact geometries, force closure, the epsilon metric and its SOS bound.

Thesis Sec. 5.3. Modules:

* :mod:`cwslib.grasp.quadrics`: sphere, ellipsoid and cylinder contact surfaces (Sec. 5.3.3),
  with :mod:`cwslib.grasp.closest_point` (exact projection onto the ellipsoid); the polyhedra
  are :mod:`cwslib.polyhedron` (facet search of Eq. 5.34-5.36) and the common interface
  :mod:`cwslib.contact_geometry`;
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
* :mod:`cwslib.grasp.examples`: the thesis code's ``Q_w`` and the diamond polyhedron.
"""

from __future__ import annotations

from cwslib.lazy import lazy_attributes

#: Public name -> the module that defines it; imported on first access (PEP 562), so
#: importing one submodule (e.g. from a plot) does not load the others' solver stack.
_EXPORTS: dict[str, str] = {
    "ContactGeometry": "cwslib.contact_geometry",
    "ConvexPolyhedron": "cwslib.polyhedron",
    "Cylinder": "cwslib.grasp.quadrics",
    "EdgeNormalization": "cwslib.grasp.quality",
    "Ellipsoid": "cwslib.grasp.quadrics",
    "EpsilonBracket": "cwslib.grasp.quality",
    "EpsilonResult": "cwslib.grasp.quality",
    "ForceClosureResult": "cwslib.grasp.force_closure",
    "Quadric": "cwslib.grasp.quadrics",
    "QuadricGeometry": "cwslib.grasp.quadrics",
    "Sphere": "cwslib.grasp.quadrics",
    "SupportingPlaneResiduals": "cwslib.polyhedron",
    "epsilon_from_wrenches": "cwslib.grasp.quality",
    "epsilon_metric": "cwslib.grasp.quality",
    "force_closure_conic": "cwslib.grasp.force_closure",
    "force_closure_lp": "cwslib.grasp.force_closure",
    "grasp_matrix": "cwslib.grasp.force_closure",
    "grasp_rank_margin": "cwslib.grasp.force_closure",
    "grasp_wrenches": "cwslib.grasp.quality",
    "is_force_closure": "cwslib.grasp.force_closure",
    "reference_point_of": "cwslib.grasp.quality",
    "soc_epsilon_bracket": "cwslib.grasp.quality",
    "SOCEpsilon": "cwslib.grasp.quality",
    "soc_epsilon_exact": "cwslib.grasp.quality",
    "soc_support": "cwslib.grasp.quality",
    "GraspSOSCertificate": "cwslib.grasp.sos_bound",
    "grasp_epsilon_sos": "cwslib.grasp.sos_bound",
    "SynthesisResult": "cwslib.grasp.synthesis",
    "synthesize_force_closure": "cwslib.grasp.synthesis",
    "verify_grasp": "cwslib.grasp.synthesis",
    "OptimizationResult": "cwslib.grasp.records",
    "bilinear_alternation": "cwslib.grasp.alternation",
    "binary_search": "cwslib.grasp.bisection",
    "diamond_polyhedron": "cwslib.grasp.examples",
}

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
    "SOCEpsilon",
    "soc_epsilon_exact",
    "soc_support",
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


__getattr__, __dir__ = lazy_attributes(__name__, _EXPORTS, globals())
