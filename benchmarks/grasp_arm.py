"""Time of the arm + hand grasp optimization (thesis Sec. 5.3.5: about 20 min with MOSEK on an
Intel i7; target here <= 5 min for the full profile).

``python benchmarks/grasp_arm.py [--iterations 4] [--profiles quick full]`` builds the setup of
``conf/grasp_arm`` (each profile: ``quick`` hand only, ``full`` arm + hand), times one contact
step split into build (cvxpy expressions of the certificate BMI and the kinematics), compile
(lifting and canonicalization) and Algorithm 4 (SDP calls, the solver's own time), then runs
``--iterations`` alternations and prints the time per iteration and its extrapolation to the
configured ``max_iterations``. Timings are printed, never asserted.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from cwslib.grasp.certificate_bmi import build_certificate_bmi
from cwslib.grasp.sos_bound import grasp_epsilon_sos, whitening
from cwslib.grasp.synthesis import characteristic_length
from cwslib.grasp_arm.alternation import arm_grasp_alternation
from cwslib.grasp_arm.start import tip_start
from cwslib.grasp_arm.verify import fingertip_contacts
from cwslib.ik import TreeKinematics
from experiments import grasp_arm as ga
from experiments.config import validate

CONF = Path(__file__).resolve().parents[1] / "conf" / "grasp_arm"


def _config(profile: str) -> ga.ArmGraspConfig:
    with initialize_config_dir(str(CONF), version_base="1.3"):
        return validate(OmegaConf.to_object(compose("config", overrides=[f"profile={profile}"])))


def contact_step(cfg: ga.ArmGraspConfig, setup: ga.Setup, q: np.ndarray) -> dict:
    """One contact step (step 2) timed by parts."""
    o, s = cfg.object, cfg.alternation
    Q = np.diag(o.Q_w_diag)
    contacts = fingertip_contacts(setup.robot, q, setup.geometry, o.mu, o.num_edges)
    t0 = time.perf_counter()
    cert = grasp_epsilon_sos(contacts, Q, reference_point=setup.geometry, l0="auto")
    t_cert = time.perf_counter() - t0
    t0 = time.perf_counter()
    prob, cvs, eps = build_certificate_bmi(setup.geometry, contacts, whitening(Q), cert,
                                           eps_floor=cert.eps, trust_radius=s.trust_radius)
    prob.maximize(eps, weight=s.objective_weight)
    kin = TreeKinematics(prob, setup.robot, setup.free, q, joint_trust=s.joint_trust)
    L, rt = characteristic_length(setup.geometry), setup.robot.tip_radius
    prob.add_constraints([t == L * cv.p - rt * cv.axis for t, cv in zip(kin.tips, cvs,
                                                                         strict=True)])
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    prob.compile()
    t_compile = time.perf_counter() - t0
    res = prob.solve(tol=s.bmi_tol, max_iterations=s.bmi_iterations, alpha=s.alpha,
                     restarts=s.restarts, stall_iterations=s.stall_iterations, seed=0)
    return {"certificate_s": t_cert, "build_s": t_build, "compile_s": t_compile,
            "solve_s": res.solve_time_s, "sdp_calls": res.num_sdp,
            "solver_s": float(sum(res.solver_times_s)), "status": res.status,
            "psd_blocks": len(res.psd_sizes), "largest_block": max(res.psd_sizes, default=0)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--iterations", type=int, default=4)
    ap.add_argument("--profiles", nargs="+", default=["quick", "full"])
    args = ap.parse_args()
    print(f"{'profile':8s} {'free':>4s} {'cert s':>7s} {'build s':>8s} {'compile s':>9s} "
          f"{'solve s':>8s} {'SDPs':>5s} {'solver s':>8s} {'blocks':>6s} {'max':>4s} status")
    rows = []
    for prof in args.profiles:
        cfg = _config(prof)
        setup = ga.build_setup(cfg)
        st = tip_start(setup.robot, setup.reference, setup.finger_joints, setup.geometry,
                       cfg.start.angles_deg, cfg.start.heights_m,
                       target_weight=cfg.start.target_weight, starts=cfg.start.starts)
        r = contact_step(cfg, setup, st.q)
        print(f"{prof:8s} {len(setup.free):4d} {r['certificate_s']:7.2f} {r['build_s']:8.2f} "
              f"{r['compile_s']:9.2f} {r['solve_s']:8.2f} {r['sdp_calls']:5d} "
              f"{r['solver_s']:8.2f} {r['psd_blocks']:6d} {r['largest_block']:4d} "
              f"{r['status']}")
        settings = replace(cfg.alternation, max_iterations=args.iterations, time_limit_s=None,
                           rtol=0.0)
        o = cfg.object
        res = arm_grasp_alternation(setup.robot, setup.free, st.q, setup.geometry,
                                    np.diag(o.Q_w_diag), o.mu, o.num_edges, settings)
        its = res.history[1:]
        per = float(np.mean([h.time_s for h in its])) if its else float("nan")
        rows.append((prof, len(its), per, float(np.mean([h.num_sdp for h in its])),
                     per * cfg.alternation.max_iterations, res.accepted[-1].exact_eps))
    print(f"\n{'profile':8s} {'its':>4s} {'s/iteration':>11s} {'SDPs/it':>8s} "
          f"{'x max_iterations s':>18s} {'eps after':>9s}")
    for prof, n, per, sdp, ext, eps in rows:
        print(f"{prof:8s} {n:4d} {per:11.2f} {sdp:8.1f} {ext:18.1f} {eps:9.4f}")
    print("\nthesis: about 20 min (1200 s) with MOSEK on an Intel i7; target <= 300 s")


if __name__ == "__main__":
    main()
