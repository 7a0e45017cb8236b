"""Wall time of the chapter-6 pipeline's parts: every SDP of Algorithm 3 (per step and
solver), the falsification per mode, issue 25's checks (the seal SDP and its 1e6-point
sampler, the vacuous-mode SDPs), and the simulators per run. The whole pipeline's stages are
timed in its log (``stage ... done in``).

``python benchmarks/lyapunov.py [hydra overrides, e.g. profile=quick]``. The thesis reports
no timing for chapter 6. Target: the whole pipeline under 600 s on this 2-core machine.
Timings are printed, never asserted.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.lyapunov.alternation import run_variant
from cwslib.lyapunov.checks import mode_upper_level, seal_level, seal_sampled
from cwslib.lyapunov.falsify import FALSIFY_MODES, falsify
from cwslib.lyapunov.model import Controller
from cwslib.lyapunov.program import region_of
from cwslib.lyapunov.pybullet_model import simulate_pybullet
from cwslib.lyapunov.simulate import simulate_events, simulate_steps
from experiments.config import validate
from experiments.lyapunov import guess
from experiments.lyapunov_config import LyapunovConfig


def main() -> None:
    conf = str(Path(__file__).resolve().parents[1] / "conf" / "lyapunov")
    with initialize_config_dir(config_dir=conf, version_base="1.3"):
        dcfg = compose("config", overrides=sys.argv[1:])
    cfg: LyapunovConfig = validate(OmegaConf.to_object(dcfg))
    warnings.filterwarnings("ignore")
    params = cfg.model
    print(f"{'variant':<40}{'step':<13}{'solver':<10}{'n':>4}{'mean s':>9}{'total s':>9}")
    final = None
    for v in [cfg.thesis, *cfg.variants]:
        res = run_variant(v, guess(cfg, params, v), params, cfg.sos)
        groups: dict[tuple[str, str], list[float]] = {}
        for r in res.records:
            groups.setdefault((r.step, r.solver), []).append(r.time_s)
        for (step, solver), ts in groups.items():
            print(f"{v.name:<40}{step:<13}{solver:<10}{len(ts):>4}{np.mean(ts):>9.3f}"
                  f"{np.sum(ts):>9.2f}")
        if res.final is not None and v.region is not None and (
                final is None or v.region_shape == "impact_invariant"):
            final = (res.final, v)           # the last impact-invariant one, else the first
    if final is None:
        return
    cert, v = final
    rng = np.random.default_rng(0)
    n = cfg.verify.falsify_samples
    print(f"\nfalsification of {v.name}, {n} states per mode")
    for mode in FALSIFY_MODES:
        t0 = time.perf_counter()
        falsify(cert, params, n, rng, v.region, modes=(mode,), region=region_of(v, cert, params))
        print(f"  {mode:<14}{time.perf_counter() - t0:>8.2f} s")
    region = region_of(v, cert, params)
    for label, fn in (("seal SDP", lambda: seal_level(cert, region, params)),
                      (f"seal sampling ({n} points)",
                       lambda: seal_sampled(cert, region, params, rng, n))):
        t0 = time.perf_counter()
        fn()
        print(f"  {label:<28}{time.perf_counter() - t0:>8.2f} s")
    t0 = time.perf_counter()
    for mode in FALSIFY_MODES:
        mode_upper_level(cert, region, params, mode)
    print(f"  {'vacuous-mode SDPs (6 modes)':<28}{time.perf_counter() - t0:>8.2f} s")
    ctrl = Controller(cert.K, cert.b)
    x0 = cert.center + np.array([0.05, -0.1, 0.1, 0.0, 0.0, 0.2, 0.0, 0.0])
    for name, fn in (("event-driven", lambda: simulate_events(x0, ctrl, params, 3.0)),
                     ("time-stepping", lambda: simulate_steps(x0, ctrl, params, 3.0, 2e-4)),
                     ("pybullet", lambda: simulate_pybullet(x0, ctrl, params, 3.0))):
        t0 = time.perf_counter()
        fn()
        print(f"  one {name} run (3 s){time.perf_counter() - t0:>8.3f} s")


if __name__ == "__main__":
    main()
