"""The best grasp of a few contacts on a sphere, found outside the SOS machinery (Sec. 5.3.5).

Algorithm 1 should reach "the better 3-point grasp on the sphere" (Fig. 5-15). To judge it, the
optimum is computed independently: contact placements (two spherical angles per contact and,
for linearized cones, the rotation of the cone about its normal) are scored by the exact
epsilon metric (:func:`cwslib.grasp.sos_bound.exact_epsilon`: qhull for linearized cones, the
bracket's lower end for second-order cones) and maximized by Nelder-Mead from the evenly spaced
great-circle grasp and from random placements. :func:`sphere_grasp` builds the grasps, and
:func:`even_sphere_grasp` the evenly spaced one.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from cwslib.contacts import Contact
from cwslib.grasp.quadrics import Sphere
from cwslib.grasp.sos_bound import exact_epsilon

__all__ = ["BestGrasp", "sphere_grasp", "even_sphere_grasp", "best_sphere_grasp"]


@dataclass(frozen=True)
class BestGrasp:
    """The best placement found: its exact epsilon, contacts and the evaluations spent."""

    eps: float
    contacts: list[Contact]
    eps_even: float
    evaluations: int


def sphere_grasp(
    sphere: Sphere,
    angles: ArrayLike,
    mu: float,
    num_edges: int | None,
) -> list[Contact]:
    """Contacts at ``angles = [(azimuth, elevation, twist), ...]`` (radians), inward normals.

    ``twist`` rotates the linearized cone about its normal (edge 0's tangent direction).
    """
    A = np.asarray(angles, float).reshape(-1, 3)
    out = []
    for az, el, tw in A:
        u = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        e_az = np.array([-np.sin(az), np.cos(az), 0.0])
        e_el = np.cross(u, e_az)
        t = np.cos(tw) * e_az + np.sin(tw) * e_el
        p = np.asarray(sphere.centre, float) + sphere.radius * u
        out.append(Contact(p, -u, mu, num_edges, tangent=t))
    return out


def even_sphere_grasp(
    sphere: Sphere, n: int, mu: float, num_edges: int | None, twist: float = 0.0
) -> list[Contact]:
    """``n`` contacts evenly spaced on the equator."""
    az = 2.0 * np.pi * np.arange(n) / n
    return sphere_grasp(sphere, [(a, 0.0, twist) for a in az], mu, num_edges)


def _score(
    x: NDArray[np.float64], sphere: Sphere, n: int, mu: float, ne: int | None, Q: NDArray
) -> float:
    contacts = sphere_grasp(sphere, np.r_[0.0, 0.0, x].reshape(n, 3), mu, ne)
    try:
        lo, _ = exact_epsilon(contacts, Q, sphere)
    except Exception:  # noqa: BLE001  (a degenerate placement scores as no grasp)
        return 0.0
    return -max(lo, 0.0)


def best_sphere_grasp(
    sphere: Sphere,
    n: int,
    mu: float,
    num_edges: int | None,
    Q_w: ArrayLike,
    *,
    starts: int = 8,
    seed: int = 0,
    max_evaluations: int = 600,
    twists: Sequence[float] = (0.0, np.pi / 8, np.pi / 4),
) -> BestGrasp:
    """Maximize the exact epsilon over the placements of ``n`` contacts on ``sphere``.

    The first contact is fixed at azimuth and elevation 0 (the metric is rotation invariant
    for an isotropic ``Q_w`` block structure; its twist stays free). Nelder-Mead starts from the
    even equator grasp with each of ``twists`` and from ``starts`` random placements.
    """
    Q = np.asarray(Q_w, float)
    rng = np.random.default_rng(seed)
    twist_ne = num_edges is not None
    even_x = [
        np.r_[tw, [v for a in 2 * np.pi * np.arange(1, n) / n for v in (a, 0.0, tw)]]
        for tw in (twists if twist_ne else (0.0,))
    ]
    x0s = even_x + [
        rng.uniform(-np.pi, np.pi, 3 * n - 2) * [1, *([1, 0.5, 1] * (n - 1))] for _ in range(starts)
    ]
    eps_even = -min(_score(x, sphere, n, mu, num_edges, Q) for x in even_x)
    best_x, best, evals = even_x[0], -eps_even, 0
    for x0 in x0s:
        r = minimize(
            _score,
            x0,
            args=(sphere, n, mu, num_edges, Q),
            method="Nelder-Mead",
            options={"maxfev": max_evaluations, "xatol": 1e-5, "fatol": 1e-9},
        )
        evals += r.nfev
        if r.fun < best:
            best, best_x = float(r.fun), r.x
    contacts = sphere_grasp(sphere, np.r_[0.0, 0.0, best_x].reshape(n, 3), mu, num_edges)
    return BestGrasp(-best, contacts, eps_even, evals)
