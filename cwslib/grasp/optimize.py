"""Grasp optimization: bilinear alternation (Algorithm 1) and binary search (Algorithm 2).

Both maximize the SOS lower bound of the epsilon metric, Eq. (5.41) / (5.42), over the contact
points and cone axes (thesis Sec. 5.3.4-5.3.5, Fig. 5-14 to 5-20). The names live in the
modules named for them; this module gathers them under their former import path:

* :func:`bilinear_alternation` (Algorithm 1): :mod:`cwslib.grasp.alternation`;
* :func:`binary_search` (Algorithm 2): :mod:`cwslib.grasp.bisection`;
* :func:`build_certificate_bmi`, the BMI of Eq. (5.41a) / (5.42a) in the contacts:
  :mod:`cwslib.grasp.certificate_bmi`;
* :class:`IterationRecord`, :class:`OptimizationResult`, :data:`TABLE_COLUMNS`,
  :func:`pairwise_angles`, :func:`facets_of`: :mod:`cwslib.grasp.records`;
* the thesis code's ``Q_w`` (:data:`SPHERE_Q_W`, ...) and :func:`diamond_polyhedron`:
  :mod:`cwslib.grasp.examples`.
"""

from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.bisection import binary_search
from cwslib.grasp.certificate_bmi import build_certificate_bmi
from cwslib.grasp.examples import (
    CYLINDER_Q_W,
    ELLIPSOID_Q_W,
    POLYHEDRON_Q_W,
    SPHERE_Q_W,
    diamond_polyhedron,
)
from cwslib.grasp.records import (
    TABLE_COLUMNS,
    IterationRecord,
    OptimizationResult,
    facets_of,
    pairwise_angles,
)

__all__ = [
    "SPHERE_Q_W",
    "POLYHEDRON_Q_W",
    "ELLIPSOID_Q_W",
    "CYLINDER_Q_W",
    "IterationRecord",
    "OptimizationResult",
    "TABLE_COLUMNS",
    "diamond_polyhedron",
    "build_certificate_bmi",
    "bilinear_alternation",
    "binary_search",
    "pairwise_angles",
    "facets_of",
]
