"""Build and solve time of the six chapter-4 cases (median of repeats), beside the thesis.

``python benchmarks/walking.py [--repeats 5]``. The thesis numbers are from an Intel i7 with
MOSEK (Sec. 4.3); ours from this machine with Clarabel. Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.planning import build_schedule, evaluate_plan
from cwslib.robots.humanoid import humanoid_parameters
from experiments.walking import PLANNERS, WalkingConfig, footsteps_for, plan_case

THESIS = {  # (solve time s, knots, decision variables)
    ("flat", "cws_polytope"): (9.0, 397, 7543), ("flat", "cws_ellipsoid"): (6.2, 397, 7543),
    ("terrain", "cws_polytope"): (9.0, 272, 5168), ("terrain", "cws_ellipsoid"): (5.6, 272, 5168),
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. profile=quick")
    args = ap.parse_args()
    from pathlib import Path

    conf = str(Path(__file__).resolve().parents[1] / "conf" / "walking")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        cfg: WalkingConfig = OmegaConf.to_object(compose("config", overrides=args.overrides))
    r = cfg.robot
    robot = humanoid_parameters(r.urdf, r.left_sole_frame, r.right_sole_frame,
                                r.foot_geometry_urdf, r.foot_link, r.srdf, r.reference_posture)
    head = (f"{'case':<24}{'knots':>6}{'vars':>7}{'build s':>9}{'solve s':>9}{'eval s':>8}"
            f"{'total s':>9}   thesis (solve s, knots, vars)")
    print(head)
    print("-" * len(head))
    warnings.filterwarnings("ignore")
    for ground in cfg.grounds:
        steps, _ = footsteps_for(ground, cfg, robot)
        s = getattr(cfg, ground).schedule
        schedule = build_schedule(steps, s.dt, s.initial_double, s.single, s.double,
                                  s.final_double)
        for planner in PLANNERS:
            build, solve, ev, total = [], [], [], []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                plan = plan_case(ground, planner, schedule, cfg, robot)
                t1 = time.perf_counter()
                evaluate_plan(plan, schedule, robot.com_height)
                t2 = time.perf_counter()
                build.append(plan.stats["build_time_s"])
                solve.append(plan.stats["solve_time_s"])
                ev.append(t2 - t1)
                total.append(t1 - t0)
            ref = THESIS.get((ground, planner))
            ref_s = f"{ref[0]:.1f} s, {ref[1]}, {ref[2]}" if ref else "-"
            print(f"{ground + '/' + planner:<24}{schedule.num_knots:>6}"
                  f"{plan.stats['n_vars']:>7}{np.median(build):>9.3f}{np.median(solve):>9.3f}"
                  f"{np.median(ev):>8.3f}{np.median(total):>9.3f}   {ref_s}")
    print("\nbuild: cvxpy problem construction and canonicalization (H-reps cached after the "
          "first case);\nsolve: Clarabel; eval: the evaluator (margins + friction SOCP); "
          "total: plan only.")


if __name__ == "__main__":
    main()
