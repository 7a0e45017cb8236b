"""Wall time of the Sec.-5.5 walls trajectory, split per phase, beside the thesis.

``python benchmarks/walls.py [--repeats 1] [hydra overrides, e.g. profile=quick]`` times the
pipeline's own orchestration (:func:`cwslib.walls.plan_walls`, via
:func:`experiments.walls.plan`): the static reach check, then the three phases. Phase 1 is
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

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.walls import WallsPlan, WholeBody
from experiments.config import validate
from experiments.walls import WallsConfig, build_scene, plan

TARGET = {"full": 600.0, "quick": 60.0}


def _row(name: str, build: float, solve: float, iters: int | str, size: str) -> str:
    return f"{name:<28}{build:>9.1f}{solve:>9.1f}{build + solve:>9.1f}{iters!s:>7}   {size}"


def _report(result: WallsPlan, num_knots: int, profile: str) -> None:
    """One row per step of the plan, then the total of the three phases."""
    print(_row("0 static reach check", 0.0, result.times.get("reach_s", 0.0), "-",
               "one-knot elastic NLP"))
    s = result.initial.stats
    print(_row("1 unoptimized NLP", s["build_time_s"], s["solve_time_s"], s["iterations"],
               f"{s['n_vars']} vars, {s['n_constraints']} constraints"))
    t_sdp = result.sdp_time_s
    print(_row("2 multiplier SDPs", 0.0, t_sdp, "-",
               f"{2 * num_knots} SDPs, {t_sdp / num_knots:.2f} s per knot"))
    s = result.optimized.stats
    print(_row("3 optimized NLP", s["build_time_s"], s["solve_time_s"], s["iterations"],
               f"{s['n_vars']} vars, {s['n_constraints']} constraints "
               f"(thesis: 13,000 vars)"))
    total = sum(result.times[f"phase{k}_s"] for k in (1, 2, 3))
    print(f"{'all phases':<28}{'':>9}{'':>9}{total:>9.1f}   target {TARGET[profile]:.0f} s; "
          f"min certified eps {result.optimized.eps.min():.1f} N (initial SDP "
          f"{result.initial.eps.min():.1f} N)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=1, help="plans to time (default 1)")
    ap.add_argument("overrides", nargs="*", help="Hydra overrides, e.g. profile=quick")
    args = ap.parse_args()
    conf = str(Path(__file__).resolve().parents[1] / "conf" / "walls")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        dcfg = compose("config", overrides=args.overrides)
    cfg: WallsConfig = validate(OmegaConf.to_object(dcfg))
    profile = "quick" if cfg.nlp.fixed_multipliers else "full"
    warnings.filterwarnings("ignore")
    t0 = time.perf_counter()
    robot = WholeBody.from_spec(cfg.robot)
    scene = build_scene(cfg, robot)
    setup = time.perf_counter() - t0
    print(f"robot {cfg.robot.name} (nq {robot.nq}, {robot.mass:.1f} kg), {scene.num_knots} "
          f"knots, fixed multipliers: {cfg.nlp.fixed_multipliers}, IPOPT linear solver: "
          f"{cfg.nlp.linear_solver}; setup {setup:.1f} s")
    head = f"{'step':<28}{'build s':>9}{'solve s':>9}{'total s':>9}{'iters':>7}   size"
    print(head)
    print("-" * len(head))
    for _ in range(args.repeats):
        _report(plan(cfg, robot, scene), scene.num_knots, profile)


if __name__ == "__main__":
    main()
