"""The data of a static posture optimization (Sec. 5.4): :class:`PostureProblem`.

A pinocchio model with a free-flyer root, its contacts (:class:`cwslib.posture.surfaces.
PostureContact`), an initial posture and the kinematic constraints besides the contacts
(clearance, frame distances, upright frames, joint bounds); with numpy evaluations of the
contact points, normals and :class:`cwslib.contacts.Contact` objects at a configuration.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact
from cwslib.posture.surfaces import PostureContact, shortest_arc_rotation
from cwslib.robots import CasadiKinematics, frame_points, has_free_flyer, robot_mass

__all__ = ["PostureProblem"]


@dataclass
class PostureProblem:
    """Data of a static posture optimization (Sec. 5.4).

    Parameters
    ----------
    model : pinocchio.Model
        Robot (free-flyer root: ``q = [xyz, qx, qy, qz, qw, joints]``).
    contacts : list of PostureContact
        Contacts kept during the optimization.
    q0 : ndarray
        Initial posture (warm start and reference of the posture regularization).
    clearance : list of (frame, float)
        Frames that must stay above a height (no penetration of the ground), ``z >= h``.
    min_distance : list of (frame, frame, float)
        Pairs of frames with a minimum horizontal distance (e.g. the two feet).
    upright : list of (frame, float)
        Frames whose z axis stays within an angle (rad) of the vertical (e.g. the pelvis).
    lower, upper : ndarray, optional
        Extra joint bounds (size ``nq``, ``+-inf`` where free), intersected with the model's
        position limits.
    name : str
        Label for reports.
    """

    model: pin.Model
    contacts: list[PostureContact]
    q0: NDArray[np.float64]
    clearance: list[tuple[str, float]] = field(default_factory=list)
    min_distance: list[tuple[str, str, float]] = field(default_factory=list)
    upright: list[tuple[str, float]] = field(default_factory=list)
    lower: NDArray[np.float64] | None = None
    upper: NDArray[np.float64] | None = None
    name: str = ""
    _kin: CasadiKinematics | None = field(default=None, repr=False)

    @property
    def kinematics(self) -> CasadiKinematics:
        """The casadi kinematics of :attr:`model` (built once)."""
        if self._kin is None:
            self._kin = CasadiKinematics(self.model)
        return self._kin

    @property
    def mass(self) -> float:
        """Total mass (kg)."""
        return robot_mass(self.model)

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Bounds on ``q``: the model's position limits (intersected with :attr:`lower`,
        :attr:`upper`); free-flyer translation +-10 m, quaternion entries in [-1, 1]."""
        m = self.model
        lo = np.array(m.lowerPositionLimit, dtype=float)
        hi = np.array(m.upperPositionLimit, dtype=float)
        if has_free_flyer(m):
            lo[:3], hi[:3] = -10.0, 10.0
            lo[3:7], hi[3:7] = -1.0, 1.0
        lo = np.where(np.isfinite(lo) & (np.abs(lo) < 1e10), lo, -1e3)
        hi = np.where(np.isfinite(hi) & (np.abs(hi) < 1e10), hi, 1e3)
        if self.lower is not None:
            lo = np.maximum(lo, np.asarray(self.lower, dtype=float))
        if self.upper is not None:
            hi = np.minimum(hi, np.asarray(self.upper, dtype=float))
        return lo, hi

    def frame_points(self, q: ArrayLike) -> list[NDArray[np.float64]]:
        """World positions of each contact's ``points`` (sphere centres for round feet) at
        ``q`` (pinocchio), one (k, 3) array per contact."""
        m = self.model
        d = m.createData()
        pin.framesForwardKinematics(m, d, np.asarray(q, dtype=float))
        return [frame_points(m, d, c.frame, c.points) for c in self.contacts]

    def facet_planes(self, q: ArrayLike) -> NDArray[np.float64]:
        """Planes ``(c, d)`` (4 entries each, facet-search contacts in order) of the facets
        :meth:`PostureContact.facet_of` the frame points at ``q``: ``c`` the facet's outward
        normal, ``d`` minus its offset, so that ``c^T x + d = 0`` on the facet."""
        planes: list[float] = []
        for spec, P in zip(self.contacts, self.frame_points(q), strict=True):
            if spec.is_facet_search:
                poly = spec.surface
                k = spec.facet_of(P[0])
                planes += [*poly.facet_normals[k], -poly.facet_offsets[k]]
        return np.array(planes, dtype=float)

    def contact_normals(
        self, q: ArrayLike, normals: Sequence[NDArray] | None = None
    ) -> list[NDArray[np.float64]]:
        """Unit friction-cone axis per contact at ``q``: the plane's normal, or for
        facet-search contacts ``normals[k]`` (one per facet-search contact, in order) or,
        when not given, the normal of :meth:`PostureContact.facet_of` its sphere centre."""
        out = []
        k = 0
        for spec, P in zip(self.contacts, self.frame_points(q), strict=True):
            if spec.is_facet_search:
                if normals is None:
                    n = spec.surface.facet_normals[spec.facet_of(P[0])]
                else:
                    n = np.asarray(normals[k], dtype=float)
                k += 1
                out.append(n / np.linalg.norm(n))
            else:
                out.append(spec.surface.normal.copy())
        return out

    def contact_points(
        self, q: ArrayLike, normals: Sequence[NDArray] | None = None
    ) -> list[NDArray[np.float64]]:
        """World contact points of each contact at ``q`` (pinocchio), one (k, 3) each: the
        frame points moved by ``-radius n`` (see :class:`PostureContact`), where the
        robot's collision geometry touches the surface. ``normals`` as in
        :meth:`contact_normals`."""
        ns = self.contact_normals(q, normals)
        return [
            P - spec.radius * n
            for spec, P, n in zip(self.contacts, self.frame_points(q), ns, strict=True)
        ]

    def com(self, q: ArrayLike) -> NDArray[np.float64]:
        """CoM at ``q`` (pinocchio)."""
        return np.asarray(
            pin.centerOfMass(self.model, self.model.createData(), np.asarray(q, float))
        )

    def contacts_at(self, q: ArrayLike, normals: Sequence[NDArray] | None = None) -> list[Contact]:
        """:class:`cwslib.contacts.Contact` objects at ``q`` (one per point).

        Facet-search contacts take their normal from ``normals`` (one per facet-search
        contact, in order) or, when not given, from :meth:`PostureContact.facet_of`; their
        tangent is the first column of :func:`shortest_arc_rotation`.
        """
        ns = self.contact_normals(q, normals)
        pts = self.contact_points(q, normals)
        out: list[Contact] = []
        for spec, P, n in zip(self.contacts, pts, ns, strict=True):
            if spec.is_facet_search:
                t = shortest_arc_rotation(n)[:, 0]
                out.append(Contact(P[0], n, spec.mu, spec.num_edges, spec.max_force, t))
            else:
                out.extend(Contact(p, n, spec.mu, spec.num_edges, spec.max_force) for p in P)
        return out
