"""NLP wall time of the Sec.-5.4 posture optimization per case (median of repeats), beside the
thesis.

``python benchmarks/posture.py [--repeats 3] [hydra overrides, e.g. robot@quadruped.robot=go1]``.
The thesis times are SNOPT on the 2016 MATLAB code (humanoid 35 s, quadruped about 3 min,
Sec. 5.4.2); ours are IPOPT (casadi) on this machine, all stages of :func:`optimize_posture`
(exact, elastic facet stage, exact again). Targets: under 10 s (humanoid) and 30 s
(quadruped). Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.posture import optimize_posture
from experiments.config import validate
from experiments.posture import CASES, PostureConfig, build_problem

#: Thesis wall time (s), margin before and after (cm), Sec. 5.4.2.
THESIS = {"humanoid": (35.0, 8.29, 27.26), "quadruped": (180.0, 4.2, 8.07)}
TARGET = {"humanoid": 10.0, "quadruped": 30.0}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("overrides", nargs="*", help="Hydra overrides")
    args = ap.parse_args()
    conf = str(Path(__file__).resolve().parents[1] / "conf" / "posture")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        cfg: PostureConfig = validate(OmegaConf.to_object(compose("config",
                                                                  overrides=args.overrides)))
    head = (f"{'case':<26}{'nq':>4}{'setup s':>9}{'NLP s':>8}{'iters':>7}{'margin cm':>16}"
            f"{'target s':>10}   thesis (SNOPT s, margin cm)")
    print(head)
    print("-" * len(head))
    warnings.filterwarnings("ignore")
    for case in CASES:
        c = getattr(cfg, case)
        if not c.enabled:
            continue
        t0 = time.perf_counter()
        problem = build_problem(case, cfg)
        build = time.perf_counter() - t0
        solve, setup, iters = [], [], []
        for _ in range(args.repeats):
            res = optimize_posture(problem, max_iter=cfg.nlp.max_iter,
                                   max_cpu_time=cfg.nlp.max_cpu_time, degree=cfg.nlp.degree,
                                   facet_relaxation=cfg.nlp.facet_relaxation)
            solve.append(res.solve_time_s)
            setup.append(res.setup_time_s)
            iters.append(res.iterations)
        ref = THESIS[case]
        label = f"{case}/{c.robot.name}+{c.terrain.name}"
        margins = f"{100 * res.initial_margin:.1f} -> {100 * res.margin:.1f}"
        print(f"{label:<26}{problem.model.nq:>4}{np.median(setup):>9.2f}{np.median(solve):>8.2f}"
              f"{int(np.median(iters)):>7}{margins:>16}{TARGET[case]:>10.0f}   "
              f"{ref[0]:.0f} s, {ref[1]} -> {ref[2]}")
        print(f"{'':<26}(problem and initial stance built in {build:.2f} s)")
    print("\nNLP s: IPOPT wall time of all stages; setup: NLP construction and the warm-start "
          "SDP.")


if __name__ == "__main__":
    main()
