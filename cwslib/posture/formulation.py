"""Symbolic kinematic and contact constraints of the posture NLP (Sec. 5.4, Eq. 5.34-5.36).

:func:`formulate` writes, as casadi ``SX`` expressions of the configuration ``q`` and of the
planes ``cd = (c, d)`` of the facet-search contacts, every constraint of the posture NLP but
the certificate: unit quaternion, contacts on their surfaces (aligned soles, regions, the
supporting-hyperplane facet search), round feet and limbs, clearance, upright frames and frame
distances. :func:`wrench_data` turns the formulated contacts into the wrench rays, Minkowski
vertices and CoM of the certificate (:class:`cwslib.posture.gram.CasadiSupportCertificate`).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from numpy.typing import NDArray

from cwslib.contacts import friction_cone_edges
from cwslib.geometry import GRAVITY
from cwslib.polyhedron import ConvexPolyhedron
from cwslib.posture.problem import PostureProblem
from cwslib.posture.surfaces import PlanarSurface, PostureContact, shortest_arc_rotation
from cwslib.robots import CasadiKinematics, has_free_flyer

__all__ = ["Formulation", "cone_edges_sx", "formulate", "stack", "wrench_data"]


@dataclass
class Formulation:
    """Symbolic pieces of the posture NLP (all SX expressions of ``q``, ``cd`` and ``slack``).

    Attributes
    ----------
    q : SX
        Configuration.
    cd : SX
        Planes ``(c, d)`` of the facet-search contacts, 4 entries each, in contact order.
    g_eq, g_le : list of SX
        Constraints ``g = 0`` and ``g <= 0``.
    points : list of SX
        Per contact: its contact points (3 x k).
    edges : list of DM or SX
        Per contact: the unit edges of its linearized cone (num_edges x 3, Eq. 3.2).
    com : SX
        CoM.
    cd0 : ndarray
        Initial planes: the facet of each facet-search contact at ``problem.q0``.
    slack : SX
        Elastic slacks of Eq. (5.36), one per facet-search contact (empty when exact).
    """

    q: ca.SX
    cd: ca.SX
    g_eq: list[ca.SX] = field(default_factory=list)
    g_le: list[ca.SX] = field(default_factory=list)  # g <= 0
    points: list[ca.SX] = field(default_factory=list)  # per contact: 3 x k
    edges: list[Any] = field(default_factory=list)  # per contact: (num_edges x 3) DM or SX
    com: ca.SX | None = None
    cd0: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    slack: ca.SX = field(default_factory=lambda: ca.SX.sym("s", 0))


def stack(xs: Sequence[ca.SX]) -> ca.SX:
    """Entries of every expression of ``xs`` in one column (an empty column if none)."""
    xs = [ca.vec(x) for x in xs]
    return ca.vertcat(*xs) if xs else ca.SX(0, 1)


def cone_edges_sx(c: ca.SX, mu: float, num_edges: int) -> ca.SX:
    """Unit edges (rows) of the linearized cone about a decision normal ``c`` (Eq. 3.2)."""
    R = shortest_arc_rotation(c)
    t1, t2 = R[:, 0], R[:, 1]
    rows = []
    for k in range(num_edges):
        th = 2.0 * np.pi * k / num_edges
        rows.append(((c + mu * (np.cos(th) * t1 + np.sin(th) * t2)) / np.sqrt(1 + mu * mu)).T)
    return ca.vertcat(*rows)


def _touch_points(
    spec: PostureContact, R: ca.SX, p: ca.SX, normal: Any
) -> ca.SX:
    """Contact points (3 x k): the frame points moved by ``-radius n`` (round feet: where
    the collision sphere touches the surface)."""
    centres = ca.horzcat(*[p + ca.mtimes(R, ca.DM(off)) for off in spec.points])
    return centres - spec.radius * ca.repmat(normal, 1, centres.shape[1])


def _add_limb_constraints(
    form: Formulation,
    spec: PostureContact,
    R: ca.SX,
    p: ca.SX,
    normal: Any,
    height: Callable[[ca.SX], ca.SX],
) -> None:
    """Rim cone of a foot round about one axis and the limb points kept off the contact
    plane (``height(w)``: signed height of a world point above that plane)."""
    if spec.side_axis is not None:
        side = ca.dot(ca.mtimes(R, ca.DM(spec.side_axis)), normal)
        form.g_le.append(side * side - spec.max_side_cos**2)
    for x, y, z, h in spec.keep_out:
        form.g_le.append(h - height(p + ca.mtimes(R, ca.DM([x, y, z]))))


def _add_planar_contact(form: Formulation, kin: CasadiKinematics, spec: PostureContact) -> None:
    """Contact points on a fixed plane (aligned sole or up to 3 points), in its region."""
    surf = spec.surface
    assert isinstance(surf, PlanarSurface)
    R, p = kin.frame_placement_expr(spec.frame)
    normal = ca.DM(surf.normal)
    pts = _touch_points(spec, R, p, normal)
    form.points.append(pts)
    _add_limb_constraints(form, spec, R, p, normal,
                          lambda w: ca.dot(normal, w - ca.DM(surf.point)))
    n = surf.normal
    if spec.align:
        if np.ptp(spec.points[:, 2]) > 1e-12:
            raise ValueError("aligned contact points must share their frame z offset")
        t1, t2 = surf.tangents()
        form.g_eq.append(ca.dot(ca.DM(n), pts[:, 0] - ca.DM(surf.point)))
        form.g_eq += [ca.dot(R[:, 2], ca.DM(t1)), ca.dot(R[:, 2], ca.DM(t2))]
        form.g_le.append(0.5 - ca.dot(R[:, 2], ca.DM(n)))
    else:
        if len(spec.points) > 3:
            raise ValueError("more than 3 unaligned points on a plane: use align=True")
        for j in range(pts.shape[1]):
            form.g_eq.append(ca.dot(ca.DM(n), pts[:, j] - ca.DM(surf.point)))
    if surf.A is not None:
        for j in range(pts.shape[1]):
            form.g_le.append(ca.mtimes(ca.DM(surf.A), pts[:, j]) - ca.DM(surf.b))
    form.edges.append(ca.DM(friction_cone_edges(n, spec.mu, spec.num_edges)))


def _add_facet_contact(
    form: Formulation,
    kin: CasadiKinematics,
    spec: PostureContact,
    c: ca.SX,
    d: ca.SX,
    slack: ca.SX | None,
) -> None:
    """Supporting-hyperplane facet search, Eq. (5.34)-(5.36), with the plane ``c^T x + d = 0``;
    with a ``slack``, Eq. (5.36) is relaxed to ``A_s p <= b_s + slack``, ``slack >= 0``."""
    poly = spec.surface
    assert isinstance(poly, ConvexPolyhedron)
    R, p = kin.frame_placement_expr(spec.frame)
    pts = _touch_points(spec, R, p, c)
    form.points.append(pts)
    _add_limb_constraints(form, spec, R, p, c, lambda w: ca.dot(c, w) + d)
    x = pts[:, 0]
    form.g_eq.append(ca.dot(c, x) + d)  # Eq. (5.34)
    form.g_eq.append(ca.sumsqr(c) - 1.0)  # unit normal
    form.g_le.append(ca.mtimes(ca.DM(poly.vertices), c) + d)  # Eq. (5.35)
    shrunk = ca.mtimes(ca.DM(poly.A_s), x) - ca.DM(poly.b_s)  # Eq. (5.36)
    if slack is not None:
        shrunk = shrunk - slack
        form.g_le.append(-slack)
    form.g_le.append(shrunk)
    form.g_le.append(spec.min_normal_z - c[2])
    form.edges.append(cone_edges_sx(c, spec.mu, spec.num_edges))


def _add_frame_constraints(form: Formulation, problem: PostureProblem) -> None:
    """Clearance above the ground, upright frames and minimum horizontal frame distances."""
    kin = problem.kinematics
    for frame, h in problem.clearance:
        form.g_le.append(h - kin.frame_placement_expr(frame)[1][2])
    for frame, tilt in problem.upright:
        form.g_le.append(np.cos(tilt) - kin.frame_placement_expr(frame)[0][2, 2])
    for fa, fb, dist in problem.min_distance:
        dxy = kin.frame_placement_expr(fa)[1][:2] - kin.frame_placement_expr(fb)[1][:2]
        form.g_le.append(dist * dist - ca.sumsqr(dxy))


def formulate(problem: PostureProblem, elastic: bool = False) -> Formulation:
    """Kinematic and contact constraints of the posture NLP (Eq. 5.34-5.36 for polyhedra).

    Parameters
    ----------
    problem : PostureProblem
        The facet of each facet-search contact at ``problem.q0`` gives :attr:`Formulation.cd0`.
    elastic : bool
        Relax Eq. (5.36) of facet-search contact ``k`` to ``A_s p <= b_s + s_k`` with a slack
        ``s_k >= 0`` (:attr:`Formulation.slack`).

    Returns
    -------
    Formulation
    """
    kin = problem.kinematics
    nfs = sum(c.is_facet_search for c in problem.contacts)
    cd = ca.SX.sym("cd", 4 * nfs)
    form = Formulation(q=kin.q, cd=cd)
    form.slack = ca.SX.sym("s", nfs if elastic else 0)
    if has_free_flyer(problem.model):
        form.g_eq.append(ca.sumsqr(kin.q[3:7]) - 1.0)  # unit quaternion
    k = 0
    for spec in problem.contacts:
        if not spec.is_facet_search:
            _add_planar_contact(form, kin, spec)
            continue
        slack = form.slack[k] if elastic else None
        _add_facet_contact(form, kin, spec, cd[4 * k : 4 * k + 3], cd[4 * k + 3], slack)
        k += 1
    _add_frame_constraints(form, problem)
    form.com = kin.com()(kin.q)
    form.cd0 = problem.facet_planes(problem.q0)  # the facets of the sphere centres at q0
    return form


def wrench_data(
    problem: PostureProblem, form: Formulation, origin: NDArray, scale: float
) -> tuple[ca.SX, ca.SX | None, ca.SX]:
    """Rays, Minkowski vertices (forces / m g) and CoM of the certificate, normalized frame,
    as expressions; the order matches the SDP's rays and vertices
    (:func:`cwslib.posture.certificate.support_region_sos_sdp`) of
    :meth:`PostureProblem.contacts_at`."""
    mg = problem.mass * float(-GRAVITY[2])
    o = ca.DM(origin)
    rays, per_bounded = [], []
    for spec, pts, E in zip(problem.contacts, form.points, form.edges, strict=True):
        for j in range(pts.shape[1]):
            pn = (pts[:, j] - o) / scale
            vs = [ca.vertcat(E[k, :].T, ca.cross(pn, E[k, :].T)).T for k in range(E.shape[0])]
            if spec.max_force is None:
                rays += vs
            else:
                per_bounded.append([None] + [v * (spec.max_force / mg) for v in vs])
    verts = []
    for combo in list(itertools.product(*per_bounded))[1:] if per_bounded else []:
        terms = [v for v in combo if v is not None]
        verts.append(sum(terms[1:], terms[0]))
    r = (form.com[:2] - o[:2]) / scale
    return (
        ca.vertcat(*rays) if rays else ca.SX(0, 6),
        ca.vertcat(*verts) if verts else None,
        r,
    )
