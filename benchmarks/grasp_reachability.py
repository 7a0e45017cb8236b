"""Time per IK BMI (thesis Sec. 5.3.5: 0.25 s with MOSEK on an Intel i7; target here 0.1 s).

``python benchmarks/grasp_reachability.py [--samples 300] [--seed 0] [--thesis-formulation]
[--cvxpy 20]`` solves UR5 targets of the reachability box of
``conf/grasp_reachability/robot/ur5.yaml`` (the settings of the full profile) and prints the
mean BMI time per outcome, the time per SDP and the SDP-call histogram, the extrapolated
10,000-target shard time on 2 cores, and (``--cvxpy N``) the same BMI on ``N`` targets through
:class:`cwslib.bmi.BMIProblem` / cvxpy with the target as a Parameter, for comparison. Timings
are printed, never asserted.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

import cvxpy as cp
import numpy as np
import pinocchio as pin

from cwslib.bmi import BMIProblem, solve_bmi
from cwslib.ik import IKSettings, IKSolver, ReachNLP, half_angle_bounds, kinematic_chain
from cwslib.ik.quaternion import quaternion_from_matrix, right_matrix, rotation_forms
from cwslib.robots import robot_data_dir

URDF = "ur_description/urdf/ur5_joint_limited_robot.urdf"
CENTRE, SIZE = np.array([0.75, 0.0, 0.3]), 0.6


def cvxpy_ik(chain) -> tuple[BMIProblem, cp.Parameter]:  # noqa: ANN001 - KinematicChain
    """The same Eq. 5.23-5.26 (no axis cuts, box and chord bounds) as a cvxpy BMIProblem."""
    prob = BMIProblem()
    target = cp.Parameter(3, value=np.zeros(3))
    q: cp.Expression | np.ndarray = np.array([1.0, 0.0, 0.0, 0.0])
    p: cp.Expression | np.ndarray = np.zeros(3)
    cons = []
    for i, j in enumerate(chain.joints):
        cs = prob.variable(f"cs_{i}", 2)
        lo, hi, n, b = half_angle_bounds(j)
        cons += [cp.trace(prob.bilinear(cs, cs)) == 1, cs >= lo, cs <= hi, n @ cs >= b]
        T = rotation_forms(j.translation)
        Rz = right_matrix(quaternion_from_matrix(j.rotation))
        G = right_matrix(np.concatenate([[0.0], j.axis])) @ Rz
        if isinstance(q, np.ndarray):
            p = p + np.einsum("ajk,j,k->a", T, q, q)
            q_next = np.column_stack([Rz @ q, G @ q]) @ cs
        else:
            Q = prob.bilinear(q, q)
            cons.append(cp.trace(Q) == 1)
            p = p + cp.hstack([cp.sum(cp.multiply(T[a], Q)) for a in range(3)])
            Y = prob.bilinear(q, cs)
            q_next = Rz @ Y[:, 0] + G @ Y[:, 1]
        if i + 1 < chain.dof:
            qv = prob.variable(f"q_{i + 1}", 4)
            cons.append(qv == q_next)
            q = qv
        else:  # UR5: the flange is on the last axis
            T = rotation_forms(j.rotation @ chain.tip)
            p = p + cp.hstack([cp.sum(cp.multiply(T[a], Q)) for a in range(3)])
    cons.append(p == target)
    prob.add_constraints(cons)
    return prob, target


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--thesis-formulation", action="store_true",
                    help="without the joint-axis equalities (the thesis code's relaxation)")
    ap.add_argument("--cvxpy", type=int, default=0, help="targets through BMIProblem/cvxpy")
    args = ap.parse_args()
    chain = kinematic_chain(pin.buildModelFromUrdf(str(robot_data_dir() / URDF)), "tool0")
    t0 = time.perf_counter()
    solver = IKSolver(chain, IKSettings(axis_cuts=not args.thesis_formulation,
                                        stall_iterations=10))
    print(f"build + Clarabel setup {time.perf_counter() - t0:.4f} s, blocks "
          f"{[c.block_size for c in solver.formulation.sdp.components]}")
    rng = np.random.default_rng(args.seed)
    targets = CENTRE + rng.uniform(-SIZE / 2, SIZE / 2, (args.samples, 3))
    res = [solver.solve(t, seed=args.seed + k) for k, t in enumerate(targets)]
    times = np.array([r.time_s for r in res])
    sdp = np.concatenate([r.bmi.sdp_times_s for r in res])
    print(f"{args.samples} targets: {dict(Counter(r.status for r in res))}")
    for s in ("reachable", "unreachable", "unknown"):
        t = [r.time_s for r in res if r.status == s]
        if t:
            print(f"  {s:<12} mean BMI {np.mean(t):.4f} s  max {np.max(t):.3f} s")
    print(f"mean BMI {times.mean():.4f} s (target 0.1 s, thesis 0.25 s); "
          f"{sdp.mean() * 1e3:.2f} ms per SDP over {len(sdp)} SDPs")
    calls = np.array([r.sdp_calls for r in res if r.status == "reachable"])
    hist = Counter(int(c) for c in calls)
    print(f"SDP calls (reachable): within 5 {np.mean(calls <= 5):.3f} (thesis 0.8136), median "
          f"{np.median(calls):.0f}, max {calls.max()}; "
          + " ".join(f"{k}:{hist[k]}" for k in sorted(hist)))
    nlp = ReachNLP(chain)
    t0 = time.perf_counter()
    for k, t in enumerate(targets[:50]):
        starts = [chain.random_angles(rng) for _ in range(5)]
        if np.all(np.isfinite(res[k].angles)):
            starts.insert(0, res[k].angles)
        nlp.distance(t, starts, stop_below=1e-4)
    ipopt = (time.perf_counter() - t0) / min(50, len(targets))
    print(f"IPOPT reach check {ipopt:.4f} s per target; 10,000 targets on 2 cores "
          f"~{10000 * (times.mean() + ipopt) / 2 / 60:.1f} min (shards only)")
    if args.cvxpy:
        prob, target = cvxpy_ik(chain)
        prob.compile()
        ct, st = [], []
        for k, t in enumerate(targets[: args.cvxpy]):
            target.value = t
            r = solve_bmi(prob, seed=args.seed + k, stall_iterations=10)
            ct.append(r.solve_time_s)
            st += r.sdp_times_s
        print(f"cvxpy BMIProblem (thesis formulation), {args.cvxpy} targets: mean BMI "
              f"{np.mean(ct):.4f} s (first, with canonicalization, {ct[0]:.3f} s), "
              f"{np.mean(st) * 1e3:.2f} ms per SDP")


if __name__ == "__main__":
    main()
