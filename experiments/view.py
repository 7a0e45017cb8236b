"""An interactive look at committed results in meshcat, from the tables alone.

``python -m experiments.view <pipeline> [--case CASE] [--posture NAME] [--play SECONDS]``
replays the robot configurations a pipeline wrote (``results/<pipeline>/tables/
<case>_joints.csv``: ``posture, joint, index, q``; today the posture pipeline, Sec. 5.4) with
the robot's URDF meshes (:class:`pinocchio.visualize.MeshcatVisualizer`), and draws the
terrain bodies, contacts with their friction cones and normals, the static support region and
the CoM of each posture from the other ``<case>_*.csv`` tables. meshcat serves its viewer page
locally (the URL is printed, ``http://127.0.0.1:7000/static/`` by default); every posture is a
node of the scene tree (``/<case>/<posture>``), the one shown is ``--posture`` (default: the
last one, ``optimized``), the others are hidden and can be switched on in the viewer's
controls. ``--play`` moves the robot through the postures in table order (interpolated on the
configuration manifold), ``--no-wait`` returns instead of serving until Ctrl-C.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from experiments.plots.render import configurations, hull_triangles, robot_urdf

__all__ = ["CaseTables", "build_scene", "load_case", "main", "play", "robot_models",
           "viewable_cases"]

_COLORS = {"contact": 0x2CA02C, "hand": 0xFF7F0E, "normal": 0xD62728, "support": 0x1F77B4,
           "com": 0xD62728, "terrain": 0xD1B385}


@dataclass
class CaseTables:
    """The tables of one case: ``configs`` (posture -> q) and the per-posture ``contacts``,
    ``support``, ``com`` tables (``posture`` column), ``terrain`` (or None), the ``robot``
    name from ``cases.csv``."""

    robot: str
    configs: dict[str, np.ndarray]
    contacts: pd.DataFrame | None
    support: pd.DataFrame | None
    com: pd.DataFrame | None
    terrain: pd.DataFrame | None


def _table(tables: Path, name: str) -> pd.DataFrame | None:
    path = tables / f"{name}.csv"
    return pd.read_csv(path) if path.exists() else None


def viewable_cases(tables: Path) -> list[str]:
    """Cases with a joints table in ``tables``, sorted."""
    return sorted(p.name[: -len("_joints.csv")] for p in Path(tables).glob("*_joints.csv"))


def load_case(tables: Path, case: str) -> CaseTables:
    """The tables of ``case``; the robot comes from ``cases.csv`` (column ``robot``)."""
    tables = Path(tables)
    cases = _table(tables, "cases")
    row = None if cases is None else cases[cases["case"].astype(str) == case]
    if row is None or row.empty or "robot" not in row:
        raise ValueError(f"no robot for case {case!r} in {tables / 'cases.csv'}")
    return CaseTables(str(row["robot"].iloc[0]), configurations(_table(tables, f"{case}_joints")),
                      *(_table(tables, f"{case}_{n}") for n in ("contacts", "support", "com",
                                                                "terrain")))


def robot_models(robot: str) -> tuple[Any, Any, Any]:
    """Pinocchio model (free-flyer root), collision and visual models of a robot name."""
    import pinocchio as pin

    from cwslib.robots.models import robot_data_dir

    urdf = robot_urdf(robot)
    if urdf is None:
        raise ValueError(f"unknown robot {robot!r}")
    share = robot_data_dir().parent.parent  # package://example-robot-data/... lives here
    return pin.buildModelsFromUrdf(str(urdf), package_dirs=[str(share)],
                                   root_joint=pin.JointModelFreeFlyer())


# ----------------------------------------------------------------------------- scene
def _translation(p: np.ndarray, R: np.ndarray | None = None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    return T


def _y_to(n: np.ndarray) -> np.ndarray:
    """A rotation taking the y axis (meshcat's cylinder axis) to the unit vector ``n``."""
    y = np.array([0.0, 1.0, 0.0])
    v, c = np.cross(y, n), float(y @ n)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def _of(df: pd.DataFrame | None, posture: str) -> pd.DataFrame:
    if df is None:
        return pd.DataFrame()
    return df[df["posture"].astype(str) == posture].reset_index(drop=True)


def _terrain(viewer, case: str, terrain: pd.DataFrame | None) -> None:  # noqa: ANN001
    import meshcat.geometry as g

    if terrain is None or terrain.empty:
        return
    for name, body in terrain.groupby("body", sort=False):
        V = body[["x", "y", "z"]].to_numpy(float)
        tri = hull_triangles(V)
        if tri is not None:
            viewer[f"{case}/terrain/{name}"].set_object(
                g.TriangularMeshGeometry(V, tri), g.MeshLambertMaterial(color=_COLORS["terrain"]))


def _overlays(viewer, path: str, tables: CaseTables, posture: str,  # noqa: ANN001
              size: float) -> None:
    """Contacts (spheres), friction cones, normals, support region, CoM of one posture."""
    import meshcat.geometry as g

    contacts = _of(tables.contacts, posture)
    if not contacts.empty:
        C = contacts[["px", "py", "pz"]].to_numpy(float)
        N = contacts[["nx", "ny", "nz"]].to_numpy(float)
        N = N / np.linalg.norm(N, axis=1, keepdims=True)
        bounded = (pd.to_numeric(contacts["max_force"], errors="coerce").notna().to_numpy()
                   if "max_force" in contacts else np.zeros(len(C), bool))
        h = 0.07 * size
        for i, (p, n, mu, b) in enumerate(zip(C, N, contacts["mu"].to_numpy(float), bounded,
                                              strict=True)):
            color = _COLORS["hand" if b else "contact"]
            viewer[f"{path}/contacts/{i}"].set_object(
                g.Sphere(0.012 * size), g.MeshLambertMaterial(color=color))
            viewer[f"{path}/contacts/{i}"].set_transform(_translation(p))
            viewer[f"{path}/cones/{i}"].set_object(
                g.Cylinder(h, radiusTop=mu * h, radiusBottom=0.0),
                g.MeshLambertMaterial(color=color, opacity=0.35, transparent=True))
            viewer[f"{path}/cones/{i}"].set_transform(_translation(p + 0.5 * h * n, _y_to(n)))
        seg = np.stack([C, C + 0.12 * size * N], axis=1).reshape(-1, 3)
        viewer[f"{path}/normals"].set_object(g.LineSegments(
            g.PointsGeometry(seg.T), g.LineBasicMaterial(color=_COLORS["normal"])))
    support = _of(tables.support, posture)
    if len(support) >= 3:
        V = np.c_[support[["x", "y"]].to_numpy(float), np.full(len(support), 1e-3)]
        fan = np.array([[0, k, k + 1] for k in range(1, len(V) - 1)])
        viewer[f"{path}/support"].set_object(
            g.TriangularMeshGeometry(V, fan),
            g.MeshLambertMaterial(color=_COLORS["support"], opacity=0.5, transparent=True))
    com = _of(tables.com, posture)
    if not com.empty:
        c = com[["x", "y", "z"]].to_numpy(float)[0]
        material = g.MeshLambertMaterial(color=_COLORS["com"])
        viewer[f"{path}/com"].set_object(g.Sphere(0.02 * size), material)
        viewer[f"{path}/com"].set_transform(_translation(c))
        viewer[f"{path}/com_ground"].set_object(g.Sphere(0.012 * size), material)
        viewer[f"{path}/com_ground"].set_transform(_translation([c[0], c[1], 0.0]))


def _scene_size(tables: CaseTables) -> float:
    pts = [np.zeros((1, 3))]
    for df, cols in ((tables.contacts, ["px", "py", "pz"]), (tables.com, ["x", "y", "z"]),
                     (tables.terrain, ["x", "y", "z"])):
        if df is not None and not df.empty:
            pts.append(df[cols].to_numpy(float))
    P = np.vstack(pts)
    return float(np.max(P.max(axis=0) - P.min(axis=0))) or 1.0


def build_scene(viewer, tables: CaseTables, case: str,  # noqa: ANN001 - meshcat.Visualizer
                show: str | None = None) -> dict[str, Any]:
    """Load every posture of ``case`` into ``viewer`` (a ``meshcat.Visualizer`` or anything
    with its ``viewer[path].set_object / set_transform / set_property`` interface).

    Returns ``posture -> MeshcatVisualizer`` (robot root node ``/<case>/<posture>/robot``,
    displayed at the posture's ``q``). The posture ``show`` (default: the last one) is visible,
    the others are hidden.
    """
    from pinocchio.visualize import MeshcatVisualizer

    model, cmodel, vmodel = robot_models(tables.robot)
    postures = list(tables.configs)
    show = postures[-1] if show is None else show
    if show not in tables.configs:
        raise ValueError(f"no posture {show!r} for {case} (have {', '.join(postures)})")
    size = _scene_size(tables)
    _terrain(viewer, case, tables.terrain)
    out = {}
    for posture, q in tables.configs.items():
        if len(q) != model.nq:
            raise ValueError(f"{case}/{posture}: q has {len(q)} entries, {tables.robot} "
                             f"needs {model.nq}")
        viz = MeshcatVisualizer(model, cmodel, vmodel)
        viz.initViewer(viewer=viewer)
        viz.loadViewerModel(rootNodeName=f"{case}/{posture}/robot")
        viz.display(q)
        _overlays(viewer, f"{case}/{posture}", tables, posture, size)
        viewer[f"{case}/{posture}"].set_property("visible", posture == show)
        out[posture] = viz
    return out


def play(viz: Any, configs: Sequence[np.ndarray], seconds: float, fps: float = 30.0) -> None:
    """Move ``viz``'s robot through ``configs`` in ``seconds`` (``pinocchio.interpolate``
    between consecutive configurations)."""
    import pinocchio as pin

    steps = max(int(seconds * fps / max(len(configs) - 1, 1)), 1)
    for a, b in zip(configs[:-1], configs[1:], strict=True):
        for s in np.linspace(0.0, 1.0, steps + 1):
            viz.display(pin.interpolate(viz.model, a, b, float(s)))
            time.sleep(1.0 / fps)


# ----------------------------------------------------------------------------- CLI
def main(argv: Sequence[str] | None = None,
         make_viewer: Callable[[str | None], Any] | None = None) -> int:
    """Command line; ``make_viewer(zmq_url)`` builds the viewer (default
    ``meshcat.Visualizer``, which starts a local meshcat server)."""
    ap = argparse.ArgumentParser(prog="python -m experiments.view", description=__doc__.split(
        "\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pipeline", help="results/<pipeline> (or a results folder path)")
    ap.add_argument("--case", help="case to show (default: the first with a joints table)")
    ap.add_argument("--posture", help="posture shown first (default: the last one)")
    ap.add_argument("--play", type=float, default=0.0, metavar="SECONDS",
                    help="move through the postures in table order")
    ap.add_argument("--zmq-url", help="an already running meshcat-server (tcp://...)")
    ap.add_argument("--no-wait", action="store_true", help="return after loading the scene")
    args = ap.parse_args(argv)
    root = Path(args.pipeline)
    root = root if (root / "tables").is_dir() else Path("results") / args.pipeline
    cases = viewable_cases(root / "tables")
    if not cases:
        print(f"nothing to view in {root / 'tables'}: no <case>_joints.csv (robot "
              "configurations are written by the posture pipeline)", file=sys.stderr)
        return 2
    case = args.case or cases[0]
    if case not in cases:
        print(f"no {case}_joints.csv in {root / 'tables'} (have {', '.join(cases)})",
              file=sys.stderr)
        return 2
    tables = load_case(root / "tables", case)
    if args.posture is not None and args.posture not in tables.configs:
        print(f"--posture {args.posture!r}: no such posture in {case} (have "
              f"{', '.join(tables.configs)})", file=sys.stderr)
        return 2
    if make_viewer is None:
        import meshcat

        make_viewer = meshcat.Visualizer
    viewer = make_viewer(args.zmq_url)
    vizs = build_scene(viewer, tables, case, args.posture)
    print(f"meshcat: {viewer.url()}  ({case}: {tables.robot}, postures "
          f"{', '.join(vizs)}; scene tree /{case}/<posture>)", flush=True)
    if args.play > 0 and len(vizs) > 1:
        shown = args.posture or list(vizs)[-1]
        for p in vizs:
            viewer[f"{case}/{p}"].set_property("visible", p == shown)
        play(vizs[shown], list(tables.configs.values()), args.play)
        vizs[shown].display(tables.configs[shown])
    if not args.no_wait:
        # SIGTERM exits normally, so that meshcat's atexit hook stops the server it started
        signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
