"""The grasp-synthesis runs in meshcat (Sec. 5.3, Fig. 5-13 to 5-19).

Tables (``results/grasp/tables``): ``meshes.csv.gz`` (``object, triangle, x0..z2``: the object
surfaces) and ``<case>_contacts.csv`` (``iteration, contact, p, n, mu, ...``: the contacts of
every accepted iteration of one run; the case names its object). The object (translucent) and
the contacts with their friction cones (drawn outside the object) step through the iterations,
half a second each.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from experiments.scenes.common import COLORS, ContactPool, Mark, Timeline, camera, read

__all__ = ["CHOICE", "MARKER", "SECONDS_PER_ITERATION", "TITLE", "build", "cases", "choices",
           "detect", "marks", "object_of"]

TITLE = "objects with their contacts and friction cones per iteration (Fig. 5-13..5-19)"
MARKER = "meshes.csv.gz + <case>_contacts.csv"
CHOICE = "iteration"
SECONDS_PER_ITERATION = 0.5


def _objects(tables: Path) -> list[str]:
    meshes = read(tables, "meshes")
    return [] if meshes is None else list(dict.fromkeys(meshes["object"].astype(str)))


def object_of(case: str, objects: list[str]) -> str | None:
    """The object a case is about: its name without ``force_closure_`` starts with it."""
    name = case.removeprefix("force_closure_")
    return next((o for o in sorted(objects, key=len, reverse=True) if name.startswith(o)), None)


def detect(tables: Path) -> bool:
    """Whether ``tables`` holds grasp tables."""
    return bool(cases(tables))


def cases(tables: Path) -> list[str]:
    """Contact tables whose object has a mesh, sorted."""
    objects = _objects(tables)
    names = sorted((p.name[: -len("_contacts.csv")] for p in Path(tables).glob("*_contacts.csv")),
                   key=lambda n: (n.startswith("force_closure_"), n))
    return [n for n in names if object_of(n, objects) is not None]


def choices(tables: Path, case: str) -> list[str]:
    """Nothing to choose."""
    return []


def marks(contacts: pd.DataFrame, iteration: int) -> list[Mark]:
    """The contacts of ``iteration``, cones opening outside the object (``-n``)."""
    rows = contacts[contacts["iteration"] == iteration]
    return [Mark(r[["px", "py", "pz"]].to_numpy(float), -r[["nx", "ny", "nz"]].to_numpy(float),
                 float(r["mu"])) for _, r in rows.iterrows()]


def build(viewer, tables: Path, case: str, show: str | None,  # noqa: ANN001
          timeline: Timeline) -> str:
    """Object and contacts through the iterations; returns a summary line."""
    import meshcat.geometry as g

    obj = object_of(case, _objects(tables))
    meshes = read(tables, "meshes")
    tri = meshes[meshes["object"].astype(str) == obj]
    V = tri[[f"{a}{k}" for k in range(3) for a in "xyz"]].to_numpy(float).reshape(-1, 3)
    viewer[f"grasp/{case}/object"].set_object(
        g.TriangularMeshGeometry(V, np.arange(len(V)).reshape(-1, 3)),
        g.MeshLambertMaterial(color=COLORS["object"], opacity=0.6, transparent=True))
    size = float(np.max(V.max(axis=0) - V.min(axis=0))) or 1.0
    camera(viewer, V.mean(axis=0), 4.0 * size)
    contacts = read(tables, f"{case}_contacts")
    its = sorted(int(i) for i in contacts["iteration"].unique())
    pool = ContactPool(viewer, f"grasp/{case}", int(contacts.groupby("iteration").size().max()),
                       3.0 * size)
    pool.place(marks(contacts, its[-1]))
    if len(its) > 1:
        for k, it in enumerate(its):
            t = SECONDS_PER_ITERATION * k
            pool.place(marks(contacts, it), timeline,
                       (t, t + SECONDS_PER_ITERATION - 1.0 / timeline.fps))
    return (f"{case}: {obj}, iterations {its[0]}..{its[-1]} ({len(its)}, "
            f"{SECONDS_PER_ITERATION:g} s each); contacts with friction cones")
