"""Contact geometries of the grasped object (thesis Sec. 5.3.3, Eq. 5.27d and 5.34-5.36).

The names live in the modules named for them; this module gathers them under their former
import path:

* :class:`ContactGeometry`, the admissible contact region ``S_i`` of Eq. (5.27d):
  :mod:`cwslib.contact_geometry`;
* the quadric surfaces :class:`Sphere`, :class:`Ellipsoid`, :class:`Cylinder` and their
  equation :class:`Quadric`: :mod:`cwslib.grasp.quadrics` (closest points on the ellipsoid:
  :mod:`cwslib.grasp.closest_point`);
* :class:`ConvexPolyhedron`, the facet search of Eq. (5.34)-(5.36)
  (:class:`SupportingPlaneResiduals`) and :func:`random_polyhedron`: :mod:`cwslib.polyhedron`;
* :func:`surface_mesh`: :mod:`cwslib.grasp.mesh`.
"""

from cwslib.contact_geometry import ContactGeometry
from cwslib.grasp.mesh import surface_mesh
from cwslib.grasp.quadrics import Cylinder, Ellipsoid, Quadric, QuadricGeometry, Sphere
from cwslib.polyhedron import ConvexPolyhedron, SupportingPlaneResiduals, random_polyhedron

__all__ = [
    "ContactGeometry",
    "Quadric",
    "QuadricGeometry",
    "Sphere",
    "Ellipsoid",
    "Cylinder",
    "ConvexPolyhedron",
    "SupportingPlaneResiduals",
    "random_polyhedron",
    "surface_mesh",
]
