"""Section 5.4 pipeline: static posture optimization for the humanoid and the quadruped.

``python -m experiments.posture`` (dvc stage ``posture``) optimizes the certified support
region margin (Eq. 5.46-5.50) of TALOS (feet on the ground, left hand on a table or wall with
a 200 N force bound) and of Solo-12 on four stepping stones (facet search, Eq. 5.34-5.36),
recomputes the exact margin (Eq. 5.45), checks both postures in pybullet with a push test and
writes ``results/posture/``.
"""

from __future__ import annotations

import sys

import hydra
import numpy as np
import pandas as pd
import pinocchio as pin
from omegaconf import DictConfig

from cwslib.contact_sets import contacts_table_rows
from cwslib.margin import support_region
from cwslib.polyhedron import ConvexPolyhedron
from cwslib.posture import (
    PostureProblem,
    PostureResult,
    Slab,
    TerrainSpec,
    build_posture_problem,
    optimize_posture,
    posture_scene,
)
from cwslib.posture.hold import PlannedForces, feedforward_hold, planned_forces
from cwslib.sim import PushSettings, PybulletSession, push_test
from experiments.app import launch, run_app
from experiments.config import ConfigError
from experiments.io import ResultWriter, progress, stage
from experiments.posture_config import CaseConfig, PostureConfig, PostureRobot, PushConfig

__all__ = ["CASES", "CaseConfig", "PostureConfig", "PostureRobot", "build_problem",
           "case_tables", "joint_rows", "push_forces", "push_metrics", "run", "slabs",
           "FORCE_COLUMNS"]


#: Cases of the pipeline, in order (metric prefixes).
CASES = ("humanoid", "quadruped")

#: Columns of ``<case>_forces.csv``: the planned force on the robot (N) at every contact point
#: (``contact`` its index in ``<case>_contacts.csv``, ``label`` its robot contact).
FORCE_COLUMNS = ("posture", "contact", "label", "px", "py", "pz", "fx", "fy", "fz")


# ----------------------------------------------------------------------------- cases
def build_problem(case: str, cfg: PostureConfig) -> PostureProblem:
    """The posture problem of a case (robot and terrain from the config groups; ``cfg`` as
    :func:`experiments.config.validate` returns it)."""
    c: CaseConfig = getattr(cfg, case)
    try:
        return build_posture_problem(c.robot, c.terrain, num_edges=c.num_edges,
                                     name=f"{c.robot.name}_{c.terrain.name}")
    except (ValueError, FileNotFoundError) as exc:
        raise ConfigError(f"{case}.robot", str(exc)) from None


def _terrain(problem: PostureProblem, terrain: TerrainSpec) -> list[tuple[str, np.ndarray, float]]:
    """Convex terrain bodies besides the ground plane: (name, vertices, friction). Stones are
    the contacts' polyhedra themselves, the hand support is its slab (:meth:`PatchSpec.slab`:
    the admissible region plus a rim, the legs of a table are left out)."""
    out, seen = [], set()
    for c in problem.contacts:
        if isinstance(c.surface, ConvexPolyhedron) and id(c.surface) not in seen:
            seen.add(id(c.surface))
            out.append((f"stone_{len(out)}", np.asarray(c.surface.vertices), c.mu))
    if terrain.hand is not None:
        lo, hi = terrain.hand.slab()
        corners = np.array([[a, b, d] for a in (0, 1) for b in (0, 1) for d in (0, 1)])
        out.append(("hand_support", lo + corners * (hi - lo), terrain.hand.mu))
    return out


def slabs(problem: PostureProblem, terrain: TerrainSpec) -> list[Slab]:
    """The hand support as a pybullet slab touched only by the hands."""
    if terrain.hand is None:
        return []
    lo, hi = terrain.hand.slab()
    hands = tuple(c.frame for c in problem.contacts if c.role == "hand")
    return [Slab(tuple(lo), tuple(hi), terrain.hand.mu, hands)]  # type: ignore[arg-type]


def push_forces(problem: PostureProblem, q: np.ndarray, cfg: PushConfig,
                terrain: TerrainSpec, urdf: str,
                planned: PlannedForces | None = None) -> tuple[pd.DataFrame, dict]:
    """Push test of a posture (pybullet): failure force per direction, and a summary (hold
    stability, collisions the NLP does not model). With ``cfg.hold == "feedforward"`` the
    joints are torque-controlled with the planned contact forces ``planned`` as feed-forward
    (:func:`cwslib.posture.hold.feedforward_hold`; computed at ``q`` when not given)."""
    hold = None
    if cfg.hold == "feedforward":
        planned = planned if planned is not None else planned_forces(problem, q)
        hold = feedforward_hold(problem.model, q, planned, cfg.time_step, cfg.gains)
    with PybulletSession(time_step=cfg.time_step) as sim:
        scene = posture_scene(sim, problem, urdf, q, ground_mu=terrain.ground_mu,
                              slabs=slabs(problem, terrain))
        settings = PushSettings(n_directions=cfg.n_directions, refine=cfg.refine,
                                ramp_rate=cfg.ramp_rate)
        res = push_test(scene.robot, q, [c.frame for c in problem.contacts], settings,
                        hold=hold)
    df = pd.DataFrame({"direction_deg": np.rad2deg(res.angles), "force_n": res.forces,
                       "force_over_mg": res.normalized_forces,
                       "mode": [r.mode for r in res.results],
                       "contact": [r.contact for r in res.results]})
    info = {"hold": cfg.hold, "stable": res.stability.stable, "hold_mode": res.stability.mode,
            "hidden_collisions": ";".join(scene.hidden_collisions),
            "penetrations": ";".join(f"{k}:{v * 1e3:.1f}mm"
                                     for k, v in scene.penetrations.items()),
            "settled_normal_forces": ";".join(f"{k}:{v:.2f}N" for k, v in
                                              res.stability.normal_forces.items())}
    if hold is not None:
        info["feedforward_residual"] = hold.residual
    return df, info


def push_metrics(forces: dict[str, np.ndarray], angles: np.ndarray) -> dict[str, float]:
    """Worst-direction and every-direction metrics of the two postures' push forces (same
    directions): the margin is a worst-case radius, so ``push_worst_ratio`` (optimized over
    initial worst direction) is what it promises; ``push_directions_worse`` counts the
    directions where the optimized posture fails at a smaller push."""
    m: dict[str, float] = {}
    for posture in ("initial", "optimized"):
        f = forces[posture]
        k = int(np.argmin(f))
        m[f"push_{posture}_worst_n"] = float(f[k])
        m[f"push_{posture}_worst_direction_deg"] = float(angles[k])
    if m["push_initial_worst_n"] > 0:  # 0: the initial posture fell during the hold
        m["push_worst_ratio"] = m["push_optimized_worst_n"] / m["push_initial_worst_n"]
    m["push_directions_worse"] = int(np.sum(forces["optimized"] < forces["initial"]))
    return m


# ----------------------------------------------------------------------------- tables
def skeleton_rows(model: pin.Model, q: np.ndarray, posture: str,
                  frames: tuple[str, ...] = ()) -> list[dict]:
    """Joint positions with their parents (a stick figure), plus the given frames (the
    contact frames: feet, soles, the gripper) as leaves on their parent joints."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    rows = [{"posture": posture, "index": j, "joint": model.names[j],
             "parent": int(model.parents[j]) if j > 1 else -1,
             "x": p[0], "y": p[1], "z": p[2]}
            for j in range(1, model.njoints) for p in [data.oMi[j].translation]]
    for k, name in enumerate(dict.fromkeys(frames)):
        fid = model.getFrameId(name)
        p = data.oMf[fid].translation
        rows.append({"posture": posture, "index": model.njoints + k, "joint": name,
                     "parent": int(model.frames[fid].parentJoint), "x": p[0], "y": p[1],
                     "z": p[2]})
    return rows


def joint_rows(model: pin.Model, q: np.ndarray, posture: str) -> list[dict]:
    """The configuration ``q`` as rows ``posture, joint, index, q``: one row per coordinate of
    pinocchio's ``q`` (``index`` its position), ``joint`` the pinocchio joint name (the free
    flyer ``root_joint`` has 7 rows: x, y, z, qx, qy, qz, qw). Read back by
    :func:`experiments.plots.robot_render.configurations`."""
    return [{"posture": posture, "joint": model.names[j], "index": i, "q": float(q[i])}
            for j in range(1, model.njoints)
            for i in range(model.idx_qs[j], model.idx_qs[j] + model.nqs[j])]


def case_tables(case: str, problem: PostureProblem, res: PostureResult,
                terrain: TerrainSpec,
                planned: dict[str, PlannedForces] | None = None) -> dict[str, pd.DataFrame]:
    """The tables of one case (initial and optimized posture); ``planned``: the planned
    contact forces per posture (``<case>_forces``)."""
    skel, joints, contacts, support, com = [], [], [], [], []
    q0 = problem.q0
    for posture, q, cs, eps, margin in (
        ("initial", q0, problem.contacts_at(q0), res.initial_eps, res.initial_margin),
        ("optimized", res.q, res.contacts, res.eps, res.margin),
    ):
        skel += skeleton_rows(problem.model, q, posture, tuple(c.frame for c in problem.contacts))
        joints += joint_rows(problem.model, q, posture)
        contacts += contacts_table_rows(cs, posture=posture)
        poly = support_region(cs, problem.mass)
        support += [{"posture": posture, "vertex": i, "x": v[0], "y": v[1]}
                    for i, v in enumerate(poly)]
        r = problem.com(q)
        com.append({"posture": posture, "x": r[0], "y": r[1], "z": r[2], "margin_m": margin,
                    "certified_eps_m": eps})
    terrain = [{"body": name, "vertex": i, "x": v[0], "y": v[1], "z": v[2]}
               for name, V, _ in _terrain(problem, terrain) for i, v in enumerate(V)]
    forces = [r for p, pf in (planned or {}).items() for r in pf.rows(p)]
    return {f"{case}_skeleton": pd.DataFrame(skel), f"{case}_joints": pd.DataFrame(joints),
            f"{case}_forces": pd.DataFrame(forces, columns=list(FORCE_COLUMNS)),
            f"{case}_contacts": pd.DataFrame(contacts),
            f"{case}_support": pd.DataFrame(support), f"{case}_com": pd.DataFrame(com),
            f"{case}_terrain": pd.DataFrame(terrain, columns=["body", "vertex", "x", "y", "z"])}


def _facets_switched(problem: PostureProblem, res: PostureResult) -> int:
    """Facet-search contacts whose facet differs between the initial and optimized posture."""
    n = 0
    P0, P1 = problem.contact_points(problem.q0), problem.contact_points(res.q)
    for spec, a, b in zip(problem.contacts, P0, P1, strict=True):
        if spec.is_facet_search:
            n += int(spec.surface.facet_index(a[0]) != spec.surface.facet_index(b[0]))
    return n


# ----------------------------------------------------------------------------- run
def run(cfg: PostureConfig, writer: ResultWriter) -> dict:
    """Both cases; returns the flat metrics."""
    metrics: dict = {}
    cases = [c for c in CASES if getattr(cfg, c).enabled]
    push_rows, case_rows, sim_rows = [], [], []
    for case in progress(cases, "posture"):
        ccfg: CaseConfig = getattr(cfg, case)
        terrain = ccfg.terrain
        with stage(f"{case}/setup"):
            problem = build_problem(case, cfg)
        with stage(f"{case}/nlp"):
            res = optimize_posture(problem, max_iter=cfg.nlp.max_iter,
                                   max_cpu_time=cfg.nlp.max_cpu_time, degree=cfg.nlp.degree,
                                   facet_relaxation=cfg.nlp.facet_relaxation)
            if not res.success:
                raise RuntimeError(f"IPOPT status {res.status!r}")
            if res.eps > res.margin + 1e-6:  # reported (the claims row reads "no"), not hidden
                print(f"warning [{case}]: certified eps {res.eps:.6f} m exceeds the exact "
                      f"margin {res.margin:.6f} m", file=sys.stderr)
        planned = {"initial": planned_forces(problem, problem.q0),
                   "optimized": planned_forces(problem, res.q, res.contacts)}
        for name, table in case_tables(case, problem, res, terrain, planned).items():
            writer.table(name, table)
        m = {"margin_initial_m": res.initial_margin, "margin_optimized_m": res.margin,
             "certified_eps_m": res.eps, "certificate_excess_m": res.eps - res.margin,
             "margin_ratio": res.margin / res.initial_margin,
             "solve_time_s": res.solve_time_s, "total_time_s": res.total_time_s,
             "ipopt_iterations": res.iterations}
        if any(c.is_facet_search for c in problem.contacts):
            m["facets_switched"] = _facets_switched(problem, res)
        if cfg.push.enabled:
            urdf = ccfg.robot.sim_urdf()
            forces: dict[str, np.ndarray] = {}
            with stage(f"{case}/push"):
                for posture, q in (("initial", problem.q0), ("optimized", res.q)):
                    df, info = push_forces(problem, q, cfg.push, terrain, urdf, planned[posture])
                    sim_rows.append({"case": case, "posture": posture, **info})
                    df.insert(0, "posture", posture)
                    df.insert(0, "case", case)
                    push_rows.append(df)
                    forces[posture] = df["force_n"].to_numpy()
            m.update(push_metrics(forces, df["direction_deg"].to_numpy()))
        metrics.update({f"{case}.{k}": v for k, v in m.items()})
        case_rows.append({"case": case, "robot": ccfg.robot.name, "terrain": ccfg.terrain.name,
                          **m, "ipopt_status": res.status})
    writer.table("cases", pd.DataFrame(case_rows))
    if push_rows:
        writer.table("push", pd.concat(push_rows, ignore_index=True))
        writer.table("push_holds", pd.DataFrame(sim_rows))
    with stage("figures"):
        from experiments.plots.posture import plot_all

        plot_all(writer.tables_dir, writer.figures_dir)
    return metrics


@hydra.main(version_base="1.3", config_path="../conf/posture", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Hydra entry point."""
    run_app(dcfg, run, "posture")


if __name__ == "__main__":
    launch(main)
