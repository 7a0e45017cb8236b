"""Perturbed starts of the grasp optimizations (Algorithms 1 and 2, Sec. 5.3.4).

The sequential SDPs of Sec. 5.3 (Algorithm 4 inside Algorithms 1 and 2) are sensitive to the
last bits of floating point: a single run is not evidence for a claim about them. The
per-seed runs of :mod:`experiments.grasp_seeds` start each optimization from a slightly
moved copy of the pipeline's start, drawn here, and judge the claims on the distribution.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from cwslib.contact_geometry import ContactGeometry
from cwslib.contacts import Contact

__all__ = ["perturb_contacts"]


def _tangent_direction(normal: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A unit vector orthogonal to ``normal``, uniform in angle."""
    v = rng.standard_normal(3)
    v -= (v @ normal) * normal
    return v / np.linalg.norm(v)


def perturb_contacts(contacts: Sequence[Contact], geometry: ContactGeometry, distance: float,
                     rng: np.random.Generator) -> list[Contact]:
    """Move every contact by ``distance`` along a random tangent direction, back onto the
    admissible surface (``geometry.project``), with the geometry's inward normal there.

    Parameters
    ----------
    contacts : sequence of Contact
        The start (positions on ``geometry``'s admissible surface).
    geometry : ContactGeometry
        The object: its projection and inward normal define the moved contacts (Eq. 5.27d).
    distance : float
        Length of each move before the projection (metres); 0 returns copies of the start.
    rng : numpy.random.Generator
        Draws one tangent direction per contact, in order.

    Returns
    -------
    list of Contact
        Same friction, cone model and tangent (re-orthogonalized to the new normal).
    """
    if distance < 0:
        raise ValueError(f"distance must be >= 0, got {distance}")
    out = []
    for c in contacts:
        step = distance * _tangent_direction(c.normal, rng) if distance > 0 else np.zeros(3)
        p = geometry.project(c.position + step) if distance > 0 else c.position.copy()
        n = geometry.inward_normal(p) if distance > 0 else c.normal
        t = c.tangent - (c.tangent @ n) * n
        out.append(Contact(p, n, c.mu, c.num_edges, c.max_force, tangent=t))
    return out
