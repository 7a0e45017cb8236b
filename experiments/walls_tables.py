"""Tables of a walls trajectory (the results contract of ``results/walls/tables``).

* :func:`knots_table`: ``knot, t, dt, com_*, comd_*, comdd_*, kG_*, kGd_*, w_*`` (the
  contact wrench about the world origin, the ``wrench`` argument of :func:`cwslib.cws_margin`),
  ``pw_*`` (disturbance point), ``margin`` (exact, Eq. 4.8) and ``certified_eps``;
* :func:`contacts_table`: ``knot`` plus the common contact columns
  (:func:`cwslib.contact_sets.contacts_table_rows`), one row per active contact point;
* :func:`joints_table`: ``knot, q_0..q_{nq-1}, v_0..v_{nv-1}`` (pinocchio, free-flyer first);
* :func:`skeleton_table`, :func:`forces_table`, :func:`scene_table`: what the figures draw
  (joint positions, a contact force distribution, the walls and the floor);
* :func:`clearance_table`: ``knot, s, link, body, distance_m`` of
  :func:`cwslib.walls.clearance.clearance_rows`, and :func:`worst_clearance` of it.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np
import pandas as pd
import pinocchio as pin
from numpy.typing import NDArray

from cwslib.contact_sets import contacts_table_rows
from cwslib.geometry import force_to_wrench
from cwslib.sos import solve_sdp
from cwslib.walls.checks import knot_contacts
from cwslib.walls.clearance import CLEARANCE_COLUMNS, ClearanceSettings, clearance_rows
from cwslib.walls.replay import floor_boxes
from cwslib.walls.robot import WholeBody
from cwslib.walls.scene import WallsScene
from cwslib.walls.trajectory import Trajectory

__all__ = [
    "KNOT_COLUMNS",
    "knot_forces",
    "clearance_table",
    "worst_clearance",
    "knots_table",
    "contacts_table",
    "joints_table",
    "skeleton_table",
    "forces_table",
    "scene_table",
]

_XYZ = ("x", "y", "z")
#: Columns of ``knots_<phase>.csv``.
KNOT_COLUMNS = (
    ["knot", "t", "dt"]
    + [f"{p}_{a}" for p in ("com", "comd", "comdd", "kG", "kGd") for a in _XYZ]
    + [f"w_{a}" for a in ("fx", "fy", "fz", "tx", "ty", "tz")]
    + [f"pw_{a}" for a in _XYZ]
    + ["margin", "certified_eps"]
)


def knots_table(traj: Trajectory, margin: NDArray[np.float64]) -> pd.DataFrame:
    """One row per knot (see the module docstring)."""
    cols = [np.arange(traj.num_knots), traj.t, traj.dt, traj.r, traj.comd, traj.comdd, traj.kG,
            traj.kGd, traj.w, traj.p_w, margin, traj.eps]
    data = np.column_stack([np.asarray(c, dtype=float).reshape(traj.num_knots, -1) for c in cols])
    df = pd.DataFrame(data, columns=KNOT_COLUMNS)
    df["knot"] = df["knot"].astype(int)
    return df


def contacts_table(robot: WholeBody, scene: WallsScene, traj: Trajectory) -> pd.DataFrame:
    """Active contacts of every knot from pinocchio's kinematics (unbounded first)."""
    rows = []
    for i in range(traj.num_knots):
        contacts, _ = knot_contacts(robot, scene, traj.q[i], i)
        rows += contacts_table_rows(contacts, knot=i)
    return pd.DataFrame(rows)


def joints_table(traj: Trajectory) -> pd.DataFrame:
    """Configuration and velocity of every knot."""
    nq, nv = traj.q.shape[1], traj.v.shape[1]
    df = pd.DataFrame(np.hstack([traj.q, traj.v]),
                      columns=[f"q_{k}" for k in range(nq)] + [f"v_{k}" for k in range(nv)])
    df.insert(0, "knot", np.arange(traj.num_knots))
    return df


def skeleton_table(
    robot: WholeBody, traj: Trajectory, frames: tuple[str, ...] = ()
) -> pd.DataFrame:
    """World position of every joint (and of ``frames``, as leaves) per knot:
    ``knot, index, joint, parent, x, y, z``."""
    model = robot.model
    data = model.createData()
    rows = []
    for i, q in enumerate(traj.q):
        pin.framesForwardKinematics(model, data, q)
        for j in range(1, model.njoints):
            p = data.oMi[j].translation
            rows.append({"knot": i, "index": j, "joint": model.names[j],
                         "parent": int(model.parents[j]) if j > 1 else -1,
                         "x": p[0], "y": p[1], "z": p[2]})
        for k, f in enumerate(frames):
            fid = model.getFrameId(f)
            p = data.oMf[fid].translation
            rows.append({"knot": i, "index": model.njoints + k, "joint": f,
                         "parent": int(model.frames[fid].parentJoint),
                         "x": p[0], "y": p[1], "z": p[2]})
    return pd.DataFrame(rows)


def forces_table(robot: WholeBody, scene: WallsScene, traj: Trajectory) -> pd.DataFrame:
    """A contact force per active contact point producing the knot's wrench: the distribution
    of least squared force (a QP over the cone weights, Clarabel), ``knot, contact, px..pz,
    fx..fz`` (``nan`` where none exists)."""
    mg = traj.mass * 9.81
    rows = []
    for i in range(traj.num_knots):
        contacts, _ = knot_contacts(robot, scene, traj.q[i], i)
        lams = [cp.Variable(c.num_edges, nonneg=True) for c in contacts]
        F = [c.edges.T @ lam * ((c.max_force if c.is_bounded else mg) / mg)
             for c, lam in zip(contacts, lams, strict=True)]
        wrench = sum(force_to_wrench(c.position) @ f for c, f in zip(contacts, F, strict=True))
        cons = [wrench == traj.w[i] / mg]
        cons += [cp.sum(lam) <= 1 for c, lam in zip(contacts, lams, strict=True) if c.is_bounded]
        prob = cp.Problem(cp.Minimize(sum(cp.sum_squares(f) for f in F)), cons)
        status, _ = solve_sdp(prob)
        ok = status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
        for j, (c, f) in enumerate(zip(contacts, F, strict=True)):
            fv = np.asarray(f.value) * mg if ok else np.full(3, np.nan)
            rows.append({"knot": i, "contact": j, "px": c.position[0], "py": c.position[1],
                         "pz": c.position[2], "fx": fv[0], "fy": fv[1], "fz": fv[2]})
    return pd.DataFrame(rows)


def knot_forces(forces: pd.DataFrame, num_knots: int) -> list[np.ndarray]:
    """Per knot the force (N) of every active contact point, rows in the table's order."""
    return [forces[forces["knot"] == i].sort_values("contact")[["fx", "fy", "fz"]].to_numpy()
            for i in range(num_knots)]


def scene_table(scene: WallsScene) -> pd.DataFrame:
    """Boxes of the walls and the floor: ``body, xmin, ymin, zmin, xmax, ymax, zmax``."""
    boxes = list(scene.geometry.boxes().items())
    boxes += [(f"floor_{k}", b) for k, b in enumerate(floor_boxes(scene.geometry))]
    return pd.DataFrame([
        {"body": name, **{f"{a}min": lo[k] for k, a in enumerate(_XYZ)},
         **{f"{a}max": hi[k] for k, a in enumerate(_XYZ)}}
        for name, (lo, hi) in boxes
    ])


def clearance_table(robot: WholeBody, scene: WallsScene, traj: Trajectory,
                    geom: pin.GeometryModel, settings: ClearanceSettings) -> pd.DataFrame:
    """``clearance_<phase>.csv``: :func:`cwslib.walls.clearance.clearance_rows` as a table."""
    return pd.DataFrame(clearance_rows(robot, scene, traj, geom, settings),
                        columns=list(CLEARANCE_COLUMNS))


def worst_clearance(table: pd.DataFrame) -> tuple[float, str]:
    """The smallest distance of a :func:`clearance_table` and ``"<link>@knot <k+s> (<body>)"``."""
    r = table.loc[table["distance_m"].idxmin()]
    return float(r.distance_m), f"{r.link}@knot {r.knot + r.s:.2f} ({r.body})"
