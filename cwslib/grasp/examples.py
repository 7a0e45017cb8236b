"""The thesis code's grasp examples: disturbance metrics ``Q_w`` and the diamond (Sec. 5.3.5).

``Q_w = diag(10, 10, 10, q, q, q)`` weighs forces against torques about the object's centre in
the epsilon metric (Eq. 5.37-5.42); ``q`` depends on the object's size.
"""

from __future__ import annotations

import numpy as np

from cwslib.polyhedron import ConvexPolyhedron

__all__ = [
    "SPHERE_Q_W",
    "POLYHEDRON_Q_W",
    "ELLIPSOID_Q_W",
    "CYLINDER_Q_W",
    "diamond_polyhedron",
]

SPHERE_Q_W = np.diag([10.0, 10.0, 10.0, 1000.0, 1000.0, 1000.0])
"""``Q_w`` of the thesis code's sphere grasp."""
POLYHEDRON_Q_W = np.diag([10.0, 10.0, 10.0, 250.0, 250.0, 250.0])
"""``Q_w`` of the thesis code's polyhedron grasp."""
ELLIPSOID_Q_W = np.diag([10.0, 10.0, 10.0, 200.0, 200.0, 200.0])
"""``Q_w`` of the thesis code's ellipsoid grasp."""
CYLINDER_Q_W = np.diag([10.0, 10.0, 10.0, 500.0, 500.0, 500.0])
"""``Q_w`` of the thesis code's cylinder (arm) grasp."""


def diamond_polyhedron(
    half_width: float = 0.05, half_height: float = 0.07, shrink: float = 0.2
) -> ConvexPolyhedron:
    """A diamond (square bipyramid, 8 triangular facets) centred at the origin (Fig. 5-18)."""
    w, h = half_width, half_height
    V = np.array([[w, 0, 0], [-w, 0, 0], [0, w, 0], [0, -w, 0], [0, 0, h], [0, 0, -h]], float)
    return ConvexPolyhedron(V, shrink=shrink, centre=np.zeros(3))
