"""Triangle meshes of the grasped objects' surfaces, for drawing (Fig. 5-8, 5-14 to 5-19)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from cwslib.contact_geometry import ContactGeometry
from cwslib.grasp.quadrics import Cylinder, Ellipsoid, Sphere
from cwslib.polyhedron import ConvexPolyhedron

__all__ = ["surface_mesh"]


def _grid_triangles(nu: int, nv: int) -> NDArray[np.int64]:
    """Triangles of an ``nu x nv`` vertex grid (row-major), two per cell."""
    idx = np.arange(nu * nv).reshape(nu, nv)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    return np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def surface_mesh(
    geometry: ContactGeometry, resolution: int = 24
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """A triangle mesh of the object's surface, for drawing (Fig. 5-8, 5-14 to 5-19).

    Sphere and ellipsoid: a latitude-longitude grid; cylinder: the whole side surface
    (``|z| <= height / 2``); polyhedron: a fan per facet polygon.

    Parameters
    ----------
    geometry : Sphere, Ellipsoid, Cylinder or ConvexPolyhedron
    resolution : int
        Grid lines per angle (quadrics).

    Returns
    -------
    (vertices (N, 3), triangles (M, 3) of vertex indices)
    """
    n = max(int(resolution), 4)
    if isinstance(geometry, ConvexPolyhedron):
        V, T = [], []
        for P in geometry.facet_vertices:
            base = sum(len(v) for v in V)
            V.append(np.asarray(P, float))
            T += [[base, base + k, base + k + 1] for k in range(1, len(P) - 1)]
        return np.vstack(V), np.asarray(T, dtype=np.int64)
    if isinstance(geometry, Sphere | Ellipsoid):
        th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, 2 * n),
                             indexing="ij")
        U = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1)
        U = U.reshape(-1, 3)
        if isinstance(geometry, Sphere):
            V = geometry.centre + geometry.radius * U
        else:
            V = geometry.centre + (U * geometry.semi_axes) @ geometry.rotation.T
        return V, _grid_triangles(n, 2 * n)
    if isinstance(geometry, Cylinder):
        z, ph = np.meshgrid(np.linspace(-geometry.height / 2, geometry.height / 2, n // 2),
                            np.linspace(0, 2 * np.pi, 2 * n), indexing="ij")
        L = np.stack([geometry.radius * np.cos(ph), geometry.radius * np.sin(ph), z], -1)
        V = geometry.centre + L.reshape(-1, 3) @ geometry.rotation.T
        return V, _grid_triangles(n // 2, 2 * n)
    raise TypeError(f"no mesh for {type(geometry).__name__}")
