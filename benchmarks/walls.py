"""Wall time of the Sec.-5.5 walls trajectory, split per phase, beside the thesis.

``python benchmarks/walls.py [--repeats 1] [hydra overrides, e.g. profile=quick]``. Phase 1 is
the unoptimized whole-body NLP (IPOPT, contact forces), phase 2 the per-knot SOS SDPs of
Eq. (5.19) (best eps and the backed-off centring, Clarabel), phase 3 the NLP with the
certificate (Gram factors, Eq. 5.21). The thesis reports an NLP of 13,000 variables on the
36-DOF Atlas (SNOPT, no time given). Targets: full profile under 600 s, quick under 60 s on this
2-core machine (IPOPT with MUMPS). Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.walls.phases import initial_trajectory, knot_multipliers, optimized_trajectory
from cwslib.walls.pipeline import initial_guess
from cwslib.walls.transcription import Weights
from experiments.walls import (
    WallsConfig,
    build_limits,
    build_robot,
    build_scene,
    solver_options,
)

TARGET = {"full": 600.0, "quick": 60.0}


def _row(name: str, build: float, solve: float, iters: int | str, size: str) -> str:
    return f"{name:<28}{build:>9.1f}{solve:>9.1f}{build + solve:>9.1f}{iters!s:>7}   {size}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides")
    args = ap.parse_args()
    conf = str(Path(__file__).resolve().parents[1] / "conf" / "walls")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        dcfg = compose("config", overrides=args.overrides)
    cfg: WallsConfig = OmegaConf.to_object(dcfg)
    profile = "quick" if cfg.nlp.fixed_multipliers else "full"
    warnings.filterwarnings("ignore")
    t0 = time.perf_counter()
    robot = build_robot(cfg)
    scene = build_scene(cfg, robot)
    limits, opts = build_limits(cfg), solver_options(cfg)
    weights = Weights(**vars(cfg.weights))
    Q_w = np.diag(cfg.Q_w)
    setup = time.perf_counter() - t0
    print(f"robot {cfg.robot.name} (nq {robot.nq}, {robot.mass:.1f} kg), {scene.num_knots} "
          f"knots, fixed multipliers: {cfg.nlp.fixed_multipliers}, IPOPT linear solver: "
          f"{cfg.nlp.linear_solver}; setup {setup:.1f} s")
    head = f"{'phase':<28}{'build s':>9}{'solve s':>9}{'total s':>9}{'iters':>7}   size"
    print(head)
    print("-" * len(head))
    for _ in range(args.repeats):
        t = time.perf_counter()
        guess = initial_guess(robot, scene.num_knots, cfg.sequence.advance)
        tr1 = initial_trajectory(robot, scene, limits, weights, opts, guess)
        s = tr1.stats
        print(_row("1 unoptimized NLP", s["build_time_s"], s["solve_time_s"], s["iterations"],
                   f"{s['n_vars']} vars, {s['n_constraints']} constraints"))
        certs, best, t_sdp = knot_multipliers(robot, scene, tr1, opts, Q_w)
        tr1.eps = best
        print(_row("2 multiplier SDPs", 0.0, t_sdp, "-",
                   f"{2 * scene.num_knots} SDPs, {t_sdp / scene.num_knots:.2f} s per knot"))
        tr3 = optimized_trajectory(robot, scene, limits, weights, opts, tr1, certs, Q_w)
        s = tr3.stats
        print(_row("3 optimized NLP", s["build_time_s"], s["solve_time_s"], s["iterations"],
                   f"{s['n_vars']} vars, {s['n_constraints']} constraints "
                   f"(thesis: 13,000 vars)"))
        total = time.perf_counter() - t
        print(f"{'all phases':<28}{'':>9}{'':>9}{total:>9.1f}   target {TARGET[profile]:.0f} s; "
              f"min certified eps {tr3.eps.min():.1f} N (initial SDP {best.min():.1f} N)")


if __name__ == "__main__":
    main()
