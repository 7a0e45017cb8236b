"""Wall time of the grasp optimizations (thesis Sec. 5.3.5) beside the thesis times.

``python benchmarks/grasp.py [--alternation-iterations 20] [--binary-search-steps 8]
[--repeats 1] [--skip-binary-search]`` times, from the same force-closure starting grasps as
``python -m experiments.grasp``:

* the 3-contact sphere bilinear alternation (Algorithm 1, linearized cones; thesis 172 s with
  MOSEK on an Intel i7; target here 10 s, issue 11);
* the 3-contact sphere alternation with second-order cones from the pipeline's synthesized
  start, its first ``--soc-iterations`` iterations with the step-2 settings of
  ``conf/grasp/config.yaml`` (target 20 s, issue 11);
* the 4-contact diamond binary search (Algorithm 2, ``--variant joint`` or ``reduced``; thesis
  about an hour; target 6 min);
* one SOS certificate SDP (Eq. 5.41) with Clarabel's ``faer`` and ``qdldl`` factorizations
  (:func:`cwslib.grasp.sos_bound.certificate_solver_options` picks ``faer``) and one
  force-closure synthesis per geometry (polyhedron target 2 s).

For every optimization the time per SDP is split into build (cvxpy expressions), canonicalize
(cvxpy, with unpacking), solve (wall of the solves) and Clarabel's own solve time
(:class:`cwslib.grasp.records.SDPTimings`).

Clarabel with ``qdldl`` (:mod:`cwslib.solvers`) on this machine. Timings are printed, never
asserted.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path
from unittest import mock

import numpy as np
from omegaconf import OmegaConf

from cwslib.grasp import sos_bound
from cwslib.grasp.alternation import bilinear_alternation
from cwslib.grasp.bisection import binary_search
from cwslib.grasp.examples import POLYHEDRON_Q_W, SPHERE_Q_W
from cwslib.grasp.sos_bound import grasp_epsilon_sos
from cwslib.grasp.synthesis import synthesize_force_closure
from cwslib.solvers import solver_options
from experiments.grasp import geometries, sphere_fc_start

ROOT = Path(__file__).resolve().parents[1]
THESIS = {"sphere alternation": "172 s (MOSEK, i7)", "diamond binary search": "~1 h (MOSEK, i7)"}
TARGET = {"sphere alternation": "10 s", "sphere alternation, SOC": "20 s",
          "diamond binary search": "360 s", "synthesis polyhedron": "2 s"}


def _row(name: str, times: list[float], detail: str) -> None:
    print(f"{name:<28}{np.median(times):>10.2f}{TARGET.get(name, '-'):>9}   "
          f"{THESIS.get(name, '-'):<20}{detail}")


def _split(res: object) -> None:
    per = res.timings.per_sdp()
    print(f"{'':<28}per SDP: total {per['time_per_sdp_s']:.3f} s = build "
          f"{per['build_time_per_sdp_s']:.3f} + canonicalize "
          f"{per['canonicalize_time_per_sdp_s']:.3f}"
          f" + solve {per['solve_time_per_sdp_s']:.3f} (Clarabel's own "
          f"{per['solver_time_per_sdp_s']:.3f}) over {res.timings.num_sdp} SDPs; "
          f"Clarabel alone {per['solver_time_per_sdp_s'] * res.timings.num_sdp:.1f} s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--alternation-iterations", type=int, default=20)
    ap.add_argument("--soc-iterations", type=int, default=4)
    ap.add_argument("--binary-search-steps", type=int, default=12)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--skip-binary-search", action="store_true")
    ap.add_argument("--variant", choices=("joint", "reduced"), default="joint")
    args = ap.parse_args()
    warnings.filterwarnings("ignore")
    geo = geometries()
    head = f"{'case':<28}{'wall s':>10}{'target':>9}   {'thesis':<20}detail"
    print(head)
    print("-" * (len(head) + 30))
    starts = {}
    for name, (g, mu, _) in geo.items():
        times = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            res = synthesize_force_closure(g, 4 if name == "polyhedron" else 3, mu, 4)
            times.append(time.perf_counter() - t0)
        starts[name] = res.contacts
        _row(f"synthesis {name}", times, f"{res.num_sdp} SDPs, found {res.success}")
    sphere = geo["sphere"][0]
    fc = sphere_fc_start(sphere, 1.0, 4)
    for method in ("faer", "qdldl"):  # the certificate's 35 x 35 Gram block: dense KKT part
        times = []
        opts = solver_options("CLARABEL", direct_solve_method=method)
        with mock.patch.object(sos_bound, "certificate_solver_options", lambda _s, o=opts: o):
            for _ in range(args.repeats):
                cert = grasp_epsilon_sos(fc, SPHERE_Q_W, reference_point=sphere, l0="one")
                times.append(cert.solve_time_s)
        _row(f"SOS certificate, {method}", times,
             f"one SDP, eps {cert.eps:.4f}, Clarabel's own {cert.solver_time_s:.3f} s")
    times = []
    for _ in range(args.repeats):
        alt = bilinear_alternation(sphere, fc, SPHERE_Q_W,
                                   max_iterations=args.alternation_iterations)
        times.append(alt.solve_time_s)
    refreshed = sum("l0 refreshed" in (h.note or "") for h in alt.history)
    _row("sphere alternation", times,
         f"{len(alt.history) - 1} iterations ({refreshed} l0 refreshes), {alt.num_sdp} SDPs, "
         f"eps {alt.eps_exact[0]:.4f} -> {alt.eps_exact[-1]:.4f}")
    _split(alt)
    soc_start = synthesize_force_closure(sphere, 3, 1.0, None, Q_w=SPHERE_Q_W,
                                         seeds=(0, 1, 2)).contacts  # as the pipeline
    opt = OmegaConf.load(ROOT / "conf" / "grasp" / "config.yaml").optimization
    times = []
    for _ in range(args.repeats):
        soc = bilinear_alternation(
            sphere, soc_start, SPHERE_Q_W, max_iterations=args.soc_iterations,
            trust_radius=opt.soc_trust_radius, objective_weight=opt.soc_objective_weight,
            stall_iterations=opt.soc_stall_iterations, rtol=opt.soc_rtol,
            l0_refreshes=opt.soc_l0_refreshes, recertify=opt.soc_recertify)
        times.append(soc.solve_time_s)
    _row("sphere alternation, SOC", times,
         f"{len(soc.history) - 1} iterations, {soc.num_sdp} SDPs, eps "
         f"{soc.eps_exact[0]:.4f} -> {soc.eps_exact[-1]:.4f} (conf/grasp settings)")
    _split(soc)
    if not args.skip_binary_search:
        diamond = geo["polyhedron"][0]
        times = []
        for _ in range(args.repeats):
            bs = binary_search(diamond, starts["polyhedron"], POLYHEDRON_Q_W,  # as conf/grasp
                               max_steps=args.binary_search_steps, variant=args.variant,
                               warm_start=True, upper_factor=1.3, regrow_upper=True, rtol=0.002)
            times.append(bs.solve_time_s)
        _row("diamond binary search", times,
             f"{len(bs.history) - 1} steps, {bs.num_sdp} SDPs, eps "
             f"{bs.eps_exact[0]:.4f} -> {bs.eps_exact[-1]:.4f}")
        _split(bs)
    print("\nwall s: median over repeats; the sphere alternation starts from the pipeline's "
          "fc grasp, the diamond search from the synthesized grasp, as the pipeline does.")


if __name__ == "__main__":
    t = time.perf_counter()
    main()
    print(f"benchmark wall time {time.perf_counter() - t:.0f} s")
