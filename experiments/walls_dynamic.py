"""Dynamic replay of the walls motion (:mod:`cwslib.walls.dynamic_replay`), from its tables.

The walls pipeline (:mod:`experiments.walls`) calls :func:`dynamic_stage` after its figures;
``python -m experiments.walls_dynamic`` runs the same step on the tables of an earlier run
(``out_dir``, default ``results/walls``) and adds its metrics to that run's ``metrics.json``
(``dynamic_replay.*``), its table ``tables/dynamic_replay.csv`` (``t, com_x.., com_ref_x..``)
and the figure ``figures/dynamic_replay_com.png``. The settings are the config's
``dynamic_replay`` (:class:`~cwslib.walls.dynamic_replay.DynamicReplaySettings`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import hydra
import numpy as np
import pandas as pd
from omegaconf import DictConfig

from cwslib.walls import Trajectory, WallsScene, WholeBody
from cwslib.walls.dynamic_replay import DynamicReplay, dynamic_replay
from experiments.app import launch, validated_config
from experiments.io import TABLE_FLOAT_FORMAT, atomic_write_text
from experiments.provenance import git_state
from experiments.walls_tables import knot_forces

__all__ = ["dynamic_stage", "knot_forces", "replay_metrics", "trajectory_from_tables"]


def trajectory_from_tables(robot: WholeBody, tables: Path, phase: str) -> Trajectory:
    """The knots of a phase (``joints_<phase>.csv``, ``knots_<phase>.csv``) as a
    :class:`~cwslib.walls.Trajectory` (q, v, dt, CoM; the other arrays as tabulated)."""
    J = pd.read_csv(Path(tables) / f"joints_{phase}.csv")
    K = pd.read_csv(Path(tables) / f"knots_{phase}.csv")
    q = J[[f"q_{k}" for k in range(robot.nq)]].to_numpy()
    v = J[[f"v_{k}" for k in range(robot.nv)]].to_numpy()
    xyz = ("x", "y", "z")
    r = K[[f"com_{a}" for a in xyz]].to_numpy()
    w = K[[f"w_{a}" for a in ("fx", "fy", "fz", "tx", "ty", "tz")]].to_numpy()
    h = np.hstack([robot.mass * K[[f"comd_{a}" for a in xyz]].to_numpy(),
                   K[[f"kG_{a}" for a in xyz]].to_numpy()])
    return Trajectory(phase, q, v, r, h, w, K["dt"].to_numpy(),
                      K[[f"pw_{a}" for a in xyz]].to_numpy(), K["certified_eps"].to_numpy(),
                      robot.mass)


def replay_metrics(res: DynamicReplay, duration: float) -> dict[str, Any]:
    """``dynamic_replay.*`` metrics (``time_to_failure_s`` only when it falls)."""
    m: dict[str, Any] = {
        "dynamic_replay.completed": bool(res.completed),
        "dynamic_replay.max_com_error_m": float(res.max_com_error_m),
        "dynamic_replay.max_contact_slip_m": float(res.max_contact_slip_m),
        "dynamic_replay.saturated_frac": float(res.saturated_frac),
        "dynamic_replay.duration_s": float(duration),
    }
    for name, slip in res.slip_by_contact.items():
        m[f"dynamic_replay.slip_{name}_m"] = float(slip)
    if res.time_to_failure_s is not None:
        m["dynamic_replay.time_to_failure_s"] = float(res.time_to_failure_s)
    return m


def dynamic_stage(cfg: Any, robot: WholeBody, scene: WallsScene, tables: Path,
                  figures: Path) -> tuple[dict[str, Any], pd.DataFrame]:
    """Replay the optimized motion of ``tables``; metrics and the ``dynamic_replay`` table
    (the figure is drawn by :func:`experiments.plots.walls.plot_dynamic_replay`)."""
    traj = trajectory_from_tables(robot, tables, "optimized")
    forces = knot_forces(pd.read_csv(Path(tables) / "forces_optimized.csv"), traj.num_knots)
    res = dynamic_replay(robot, scene, traj, forces, cfg.robot.urdf, cfg.dynamic_replay)
    table = pd.DataFrame(np.column_stack([res.t, res.com, res.com_ref]),
                         columns=["t", "com_x", "com_y", "com_z",
                                  "com_ref_x", "com_ref_y", "com_ref_z"])
    return replay_metrics(res, float(traj.t[-1])), table


import experiments.walls  # noqa: E402, F401 - the walls_schema of conf/walls


@hydra.main(version_base="1.3", config_path="../conf/walls", config_name="config")
def main(dcfg: DictConfig) -> None:
    """Replay the tables of ``out_dir`` and add the results to that run's folder."""
    from experiments.plots.walls import plot_dynamic_replay
    from experiments.walls import build_scene  # also registers the config schema

    cfg = validated_config(dcfg)
    root = Path(hydra.utils.get_original_cwd()) / cfg.out_dir
    robot = WholeBody.from_spec(cfg.robot)
    scene = build_scene(cfg, robot)
    metrics, table = dynamic_stage(cfg, robot, scene, root / "tables", root / "figures")
    rev, dirty = git_state()
    metrics["run.dynamic_replay_git_rev"] = rev  # this replay's code, when rerun on a run's tables
    metrics["run.dynamic_replay_git_dirty"] = dirty
    atomic_write_text(root / "tables" / "dynamic_replay.csv",
                      table.to_csv(index=False, float_format=TABLE_FLOAT_FORMAT))
    path = root / "metrics.json"
    all_m = json.loads(path.read_text())
    all_m.update(metrics)
    atomic_write_text(path, json.dumps(all_m, indent=2, sort_keys=True) + "\n")
    plot_dynamic_replay(root / "tables", root / "figures")
    print(json.dumps(metrics, indent=2))


if __name__ == "__main__":
    launch(main)
