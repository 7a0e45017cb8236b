"""Build and solve time of the six chapter-4 cases (median of repeats), beside the thesis.

``python benchmarks/walking.py [--repeats 5] [overrides]``. The thesis numbers are from an
Intel i7 with MOSEK (Sec. 4.3); ours from this machine with Clarabel. Timings are printed,
never asserted. ``cpu`` is the process time of the plan (``time.process_time``), steadier
than the wall time when other jobs share the cores.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.planning import build_schedule, evaluate_plan
from cwslib.robots.humanoid import humanoid_parameters
from cwslib.wrench_set import contact_wrench_set
from experiments.walking import PLANNERS, WalkingConfig, footsteps_for, plan_case

THESIS = {  # (solve time s, knots, decision variables)
    ("flat", "cws_polytope"): (9.0, 397, 7543), ("flat", "cws_ellipsoid"): (6.2, 397, 7543),
    ("terrain", "cws_polytope"): (9.0, 272, 5168), ("terrain", "cws_ellipsoid"): (5.6, 272, 5168),
}
COLUMNS = (("build", "build_time_s"), ("canon", "compile_time_s"), ("solve", "solve_time_s"),
           ("clarabel", "solver_time_s"))


def _config(overrides: list[str]) -> WalkingConfig:
    conf = str(Path(__file__).resolve().parents[1] / "conf" / "walking")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        return OmegaConf.to_object(compose("config", overrides=overrides))


def _hrep_seconds(schedule) -> float:
    """Double description + qhull of every distinct stance, uncached (done once per
    stance in a run: the pipeline's first evaluation fills the cache)."""
    t0 = time.process_time()
    for _, contacts in schedule.stances():
        contact_wrench_set(contacts, cache=False)
    return time.process_time() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. profile=quick")
    args = ap.parse_args()
    cfg = _config(args.overrides)
    r = cfg.robot
    robot = humanoid_parameters(r.urdf, r.left_sole_frame, r.right_sole_frame,
                                r.foot_geometry_urdf, r.foot_link, r.srdf, r.reference_posture)
    head = (f"{'case':<22}{'knots':>6}{'vars':>6}{'rows':>7}"
            + "".join(f"{name:>9}" for name, _ in COLUMNS)
            + f"{'eval':>7}{'total':>7}{'cpu':>7}   thesis (solve s, knots, vars)")
    print(f"median of {args.repeats} (s)\n{head}\n" + "-" * len(head))
    warnings.filterwarnings("ignore")
    hrep = {}
    for ground in cfg.grounds:
        steps, _ = footsteps_for(ground, cfg, robot)
        s = getattr(cfg, ground).schedule
        schedule = build_schedule(steps, s.dt, s.initial_double, s.single, s.double,
                                  s.final_double)
        hrep[ground] = (len(schedule.stances()), _hrep_seconds(schedule))
        for planner in PLANNERS:
            rows = []
            for _ in range(args.repeats):
                t0, c0 = time.perf_counter(), time.process_time()
                plan = plan_case(ground, planner, schedule, cfg, robot)
                t1, c1 = time.perf_counter(), time.process_time()
                evaluate_plan(plan, schedule, robot.com_height)
                t2 = time.perf_counter()
                stats = [plan.stats.get(key, np.nan) for _, key in COLUMNS]
                rows.append(stats + [t2 - t1, t1 - t0, c1 - c0])
            med = np.median(np.array(rows, dtype=float), axis=0)
            ref = THESIS.get((ground, planner))
            ref_s = f"{ref[0]:.1f} s, {ref[1]}, {ref[2]}" if ref else "-"
            print(f"{ground + '/' + planner:<22}{schedule.num_knots:>6}{plan.stats['n_vars']:>6}"
                  f"{plan.stats['n_constraints']:>7}"
                  + "".join(f"{v:>9.3f}" for v in med[:len(COLUMNS)])
                  + "".join(f"{v:>7.3f}" for v in med[len(COLUMNS):]) + f"   {ref_s}")
    print("\nbuild: region centres, margin rows, cvxpy problem and its canonicalization (canon);"
          "\nsolve: Clarabel (clarabel: its own setup + iterations) and cvxpy's unpacking;"
          "\neval: the evaluator (margins + friction SOCP); total: plan only (wall), cpu its "
          "process time.\nH-representations (cached after the first case; not in the table): "
          + ", ".join(f"{g} {n} stances {t:.2f} s" for g, (n, t) in hrep.items()))


if __name__ == "__main__":
    main()
