"""Facet moves for Algorithm 2 on a polyhedron (thesis Sec. 5.3.3, Eq. 5.34-5.36, Fig. 5-19).

Eq. (5.34)-(5.36) leave the facet of each contact free: ``c_i`` must be a facet normal and
``p_i`` a point of that facet's shrunk (admissible) region. The admissible regions of two
facets are disjoint when ``shrink > 0``, so the set of feasible ``(p_i, c_i)`` has one connected
component per facet: a sequential SDP warm-started at the incumbent (Algorithm 4 linearized
about it) stays in the incumbent's component and no contact ever changes facet. The facet
search here makes the discrete move explicit: a contact is re-assigned to a facet adjacent to
its own (sharing an edge), placed at the closest point of that facet's admissible region, and
the candidate grasps are ranked by the exact metric (qhull,
:func:`cwslib.grasp.sos_bound.exact_epsilon`); :func:`cwslib.grasp.bisection.binary_search`
re-solves its BMI warm-started at the best candidates when the incumbent's BMI fails (not in the
thesis, which relies on the relaxation to pick facets).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from cwslib.contacts import Contact
from cwslib.grasp.sos_bound import exact_epsilon
from cwslib.polyhedron import ConvexPolyhedron

__all__ = ["FacetMove", "adjacent_facets", "facet_moves"]


@dataclass(frozen=True)
class FacetMove:
    """A grasp with contact ``contact`` moved from facet ``source`` to facet ``target``."""

    contacts: list[Contact]
    contact: int
    source: int
    target: int
    eps_exact: float


def adjacent_facets(poly: ConvexPolyhedron, tol: float = 1e-9) -> list[list[int]]:
    """Facets sharing an edge (two vertices) with each facet, by facet index."""
    scale = tol * max(1.0, float(np.max(np.abs(poly.vertices))))
    V = poly.facet_vertices
    out: list[list[int]] = [[] for _ in V]
    for k in range(len(V)):
        for j in range(k + 1, len(V)):
            D = np.linalg.norm(V[k][:, None, :] - V[j][None, :, :], axis=2)
            if int(np.sum(np.min(D, axis=1) <= scale)) >= 2:
                out[k].append(j)
                out[j].append(k)
    return out


def facet_moves(
    poly: ConvexPolyhedron,
    contacts: Sequence[Contact],
    Q_w: NDArray[np.float64],
    *,
    neighbours: list[list[int]] | None = None,
) -> list[FacetMove]:
    """Every single-contact move to an adjacent facet, best exact metric first.

    The moved contact goes to the closest point of the target facet's admissible region
    (``poly.project_to_facet(p, k, admissible=True)``) with that facet's inward normal and the
    cone of the original contact; grasps out of force closure (exact metric <= 0) are dropped.
    """
    adj = adjacent_facets(poly) if neighbours is None else neighbours
    moves: list[FacetMove] = []
    for i, c in enumerate(contacts):
        k = poly.facet_index(c.position)
        for j in adj[k]:
            p = poly.project_to_facet(c.position, j, admissible=True)
            moved = poly.contact(p, c.mu, c.num_edges, project=False)
            cand = list(contacts)
            cand[i] = moved
            lo, _ = exact_epsilon(cand, Q_w, poly)
            if lo > 0:
                moves.append(FacetMove(cand, i, k, j, float(lo)))
    moves.sort(key=lambda m: -m.eps_exact)
    return moves
