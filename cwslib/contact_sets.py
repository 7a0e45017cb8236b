"""Builders of contact sets (rectangular feet on tilted surfaces, random non-coplanar sets)
and the rows of the public per-contact table every pipeline writes."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cwslib.contacts import Contact

__all__ = [
    "CONTACT_COLUMNS",
    "rpy_to_rotation",
    "rectangle_contacts",
    "random_contact_set",
    "contacts_table_rows",
]


def rpy_to_rotation(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """Rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (URDF convention)."""
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def rectangle_contacts(
    center: ArrayLike,
    rotation: ArrayLike,
    half_length: float,
    half_width: float,
    mu: float,
    num_edges: int | None = 4,
    max_force: float | None = None,
) -> list[Contact]:
    """The four corner contacts of a rectangular sole (e.g. a foot on a tilted block).

    The rectangle spans ``+-half_length`` along the surface frame's x axis and
    ``+-half_width`` along its y axis; the normal is the frame's z axis and edge 0's tangent
    its x axis.
    """
    R = np.asarray(rotation, dtype=float)
    c = np.asarray(center, dtype=float)
    corners = [(sx * half_length, sy * half_width) for sx in (1, -1) for sy in (1, -1)]
    return [
        Contact(c + R @ np.array([x, y, 0.0]), R[:, 2], mu, num_edges, max_force, R[:, 0])
        for x, y in corners
    ]


def random_contact_set(
    rng: np.random.Generator,
    num_contacts: int,
    mu_range: tuple[float, float] = (0.5, 1.0),
    max_tilt_deg: float = 35.0,
    extent: Sequence[float] = (0.3, 0.3, 0.15),
    num_edges: int | None = 4,
) -> list[Contact]:
    """Random non-coplanar contacts: positions in a box, normals tilted from +z."""
    out = []
    for _ in range(num_contacts):
        p = rng.uniform(-1.0, 1.0, 3) * np.asarray(extent)
        p[2] = abs(p[2])
        tilt = np.deg2rad(rng.uniform(0.0, max_tilt_deg))
        az = rng.uniform(0.0, 2 * np.pi)
        n = np.array([np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)])
        out.append(Contact(p, n, rng.uniform(*mu_range), num_edges))
    return out


CONTACT_COLUMNS = ("contact", "px", "py", "pz", "nx", "ny", "nz", "tx", "ty", "tz", "mu",
                   "num_edges", "max_force")
"""Columns of every per-contact table (:func:`contacts_table_rows`), after its key columns."""


def contacts_table_rows(
    contacts: Sequence[Contact],
    *,
    extra: Mapping[str, object] | None = None,
    **keys: object,
) -> list[dict]:
    """Rows of the public per-contact table, one per contact (no file I/O).

    Columns: ``keys`` first (e.g. ``set``, ``iteration``, ``knot, t``: the same value in every
    row), then :data:`CONTACT_COLUMNS` (``contact`` the index in ``contacts``; ``n`` the unit
    normal, ``t`` the tangent of edge 0, so the linearized cone of Eq. (3.2) is rebuilt exactly
    by ``Contact(p, n, mu, num_edges, max_force, t)``; ``num_edges`` None, an empty CSV cell,
    for a second-order cone, Eq. (3.1); ``max_force`` None for an unbounded cone, Eq. (3.3)),
    then the ``extra`` columns: a scalar is repeated, a sequence gives one value per contact.
    """
    columns: dict[str, list] = {}
    for name, value in (extra or {}).items():
        values = [value] * len(contacts) if np.ndim(value) == 0 else list(value)  # type: ignore
        if len(values) != len(contacts):
            raise ValueError(f"extra column {name!r}: {len(values)} values for "
                             f"{len(contacts)} contacts")
        columns[name] = values
    rows = []
    for i, c in enumerate(contacts):
        row = dict(keys)
        row["contact"] = i
        row.update(zip(("px", "py", "pz"), c.position.tolist(), strict=True))
        row.update(zip(("nx", "ny", "nz"), c.normal.tolist(), strict=True))
        row.update(zip(("tx", "ty", "tz"), c.tangent.tolist(), strict=True))
        row["mu"] = c.mu
        row["num_edges"] = c.num_edges
        row["max_force"] = c.max_force
        row.update({name: values[i] for name, values in columns.items()})
        rows.append(row)
    return rows
