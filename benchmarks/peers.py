"""The workspace beside its peers, same inputs, one run, printed as tables (issue 27).

``python benchmarks/peers.py [--repeats 7] [--sets 6] [--only cws zmp sdp ipopt]``

* ``cws``: :func:`cwslib.cws_margin` (cached and uncached H-representation) against
  hpp-centroidal-dynamics' robust static equilibrium LP (``Equilibrium`` with
  ``EQUILIBRIUM_ALGORITHM_LP``: ``computeEquilibriumRobustness``; ``_PP``: ``setNewContacts``
  computes its H-representation, then ``checkRobustEquilibrium``)
  on random 5-6 contact stances (four tilted feet, one or two hands), the same 45-degree
  generators (``tests/oracles.hpp_tangent``): time per call, and whether the two agree on
  equilibrium feasibility over a grid of CoM positions.
* ``zmp``: :func:`cwslib.planning.plan_zmp` against Drake's ``pydrake.planning.ZmpPlanner`` on
  the full profile's flat walk (14 steps, 397 knots): time per plan, CoM distance at the knots.
* ``sdp``: the certificate SDPs with Clarabel and SCS (same inputs): the CWS margin SOS bound
  (Eq. 5.19), the grasp epsilon SOS bound (Eq. 5.41) and the support-region SOS bound
  (Eq. 5.46-5.50); optimal values and their relative difference.
* ``ipopt``: which linear solvers casadi's IPOPT can load here (MUMPS is the only one in the
  casadi wheel; the HSL solvers need a licensed library).

hpp and Drake come with the test extra (``pip install -e '.[test]'``); a section whose peer is
missing says so and is skipped. Times are medians of ``--repeats`` calls on whatever load the
machine has: run it on an idle machine. Nothing here is asserted.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

MASS = 90.27  # kg, TALOS (talos_reduced, floating base)


def median_time(fn: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``repeats`` calls, in seconds."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _table(title: str, header: tuple[str, ...], rows: list[tuple]) -> None:
    print(f"\n## {title}\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "|".join("---" for _ in header) + "|")
    for row in rows:
        print("| " + " | ".join(str(x) for x in row) + " |")


def _cws_row(k: int, P: np.ndarray, N: np.ndarray, mu: float, hcd, repeats: int) -> tuple:
    """One stance: timings of ours and hpp's, and the sign agreement over a CoM grid."""
    from oracles import hpp_tangent, make_contacts

    from cwslib import cws_margin
    from cwslib.geometry import gravity_wrench
    from cwslib.wrench_set import contact_wrench_set

    contacts = make_contacts(P, N, mu, tangents=hpp_tangent)
    grid = np.array([[x, y, 1.0] for x in np.linspace(-0.3, 0.3, 7)
                     for y in np.linspace(-0.3, 0.3, 7)])

    def ours(com: np.ndarray, cache: bool = True) -> float:
        if not cache:
            contact_wrench_set(contacts, cache=False)
        return float(cws_margin(contacts, -gravity_wrench(MASS, com), com))

    eq = hcd.Equilibrium(f"lp{k}", MASS, 4)
    eq.setNewContacts(P, N, float(mu), hcd.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_LP)
    eq_pp = hcd.Equilibrium(f"pp{k}", MASS, 4)

    def hpp(com: np.ndarray) -> float:
        status, robustness = eq.computeEquilibriumRobustness(com)
        return float(robustness) if status == hcd.LP_status.LP_STATUS_OPTIMAL else np.nan

    def hpp_hrep(com: np.ndarray) -> bool:
        """hpp's own H-representation (PP: double description by cdd) and its test."""
        eq_pp.setNewContacts(P, N, float(mu), hcd.EquilibriumAlgorithm.EQUILIBRIUM_ALGORITHM_PP)
        return bool(eq_pp.checkRobustEquilibrium(com)[1])

    ours(grid[0])  # fill the cache
    c = grid[len(grid) // 2]
    t_cached = median_time(lambda: ours(c), repeats)
    t_uncached = median_time(lambda: ours(c, cache=False), repeats)
    t_hpp = median_time(lambda: hpp(c), repeats)
    t_hpp_new = median_time(lambda: hpp_hrep(c), repeats)
    pairs = [(ours(g), hpp(g)) for g in grid]
    same = [np.sign(a) == np.sign(b) for a, b in pairs
            if abs(a) > 1e-6 and np.isfinite(b) and abs(b) > 1e-6]
    return (k, len(contacts), f"{1e3 * t_cached:.3f}", f"{1e3 * t_hpp:.3f}",
            f"{t_cached / t_hpp:.2f}", f"{1e3 * t_uncached:.2f}", f"{1e3 * t_hpp_new:.2f}",
            f"{t_uncached / t_hpp_new:.2f}", f"{sum(same)}/{len(same)}")


def bench_cws(repeats: int, n_sets: int) -> None:
    """cws_margin vs hpp-centroidal-dynamics on random stances."""
    from oracles import load_hpp, scene_arrays

    try:
        hcd = load_hpp()
    except ImportError as exc:
        print(f"\n## cws_margin vs hpp-centroidal-dynamics\n\nskipped: {exc}")
        return
    rng = np.random.default_rng(0)
    rows = [_cws_row(k, *scene_arrays(rng), hcd, repeats) for k in range(n_sets)]
    agree = sum(int(r[-1].split("/")[0]) for r in rows)
    total = sum(int(r[-1].split("/")[1]) for r in rows)
    _table("cws_margin vs hpp-centroidal-dynamics (robust static equilibrium), ms per call",
           ("set", "contacts", "ours cached", "hpp LP", "ratio", "ours uncached",
            "hpp PP (H-rep + test)", "ratio", "same sign"), rows)
    print(f"\nequilibrium feasibility agrees on {agree} of {total} CoMs (|value| > 1e-6)."
          "\nhpp: the LP algorithm needs no H-representation (one LP per CoM); the PP column"
          " recomputes hpp's H-representation (cdd) with setNewContacts and tests one CoM, the"
          " counterpart of ours uncached (cdd + qhull + soundness checks of every row).")


def bench_zmp(repeats: int) -> None:
    """plan_zmp vs Drake's ZmpPlanner on the flat walk of the full profile."""
    try:
        from pydrake.planning import ZmpPlanner
        from pydrake.trajectories import PiecewisePolynomial
    except ImportError as exc:
        print(f"\n## ZMP planner vs Drake\n\nskipped: {exc}")
        return
    from cwslib.planning import build_schedule, flat_footsteps, plan_zmp
    from cwslib.planning.zmp_planner import zmp_reference
    from cwslib.robots.humanoid import humanoid_parameters

    robot = humanoid_parameters("talos_data/robots/talos_reduced.urdf", "left_sole_link",
                                "right_sole_link", "talos_data/robots/talos_reduced_box.urdf",
                                "leg_left_6_link", "talos_data/srdf/talos.srdf", "half_sitting")
    steps = flat_footsteps(14, 0.25, robot.step_width, robot.sole_half_length,
                           robot.sole_half_width, 1.0, 4)
    sch = build_schedule(steps, 0.05, 1.5, 0.8, 0.4, 1.5)
    g = 9.81

    def ours():
        return plan_zmp(sch, robot.mass, robot.com_height, zmp_weight=1.0,
                        acceleration_weight=1e-3)

    def drake(x0: np.ndarray) -> np.ndarray:
        zmp_d = PiecewisePolynomial.ZeroOrderHold(sch.t, zmp_reference(sch).T)
        planner = ZmpPlanner()
        planner.Plan(zmp_d, np.r_[x0, 0.0, 0.0], robot.com_height, g, np.eye(2), 1e-3 * np.eye(2))
        com = planner.get_nominal_com()
        return np.array([com.value(t).ravel() for t in sch.t])

    plan = ours()
    gap = float(np.max(np.linalg.norm(drake(plan.r[0, :2]) - plan.r[:, :2], axis=1)))
    t_ours = median_time(ours, repeats)
    t_drake = median_time(lambda: drake(plan.r[0, :2]), repeats)
    _table("ZMP planner vs Drake's ZmpPlanner (flat walk, 14 steps)",
           ("knots", "ours (ms)", "Drake (ms)", "ratio", "max CoM gap (mm)"),
           [(sch.num_knots, f"{1e3 * t_ours:.1f}", f"{1e3 * t_drake:.1f}",
             f"{t_ours / t_drake:.1f}", f"{1e3 * gap:.1f}")])
    print("\nours: a QP with the CoM height, terminal and initial constraints (Clarabel);"
          " Drake: the analytic LQR of the linear inverted pendulum (its own sampling of the"
          " evaluation times above; the tests hold the gap under 1 cm)")


def _sdp_cases() -> list[tuple[str, Callable[[str], float]]]:
    from cwslib import Contact, sos_cws_margin_lower_bound
    from cwslib.contact_sets import rectangle_contacts, rpy_to_rotation
    from cwslib.geometry import gravity_wrench
    from cwslib.grasp.sos_bound import grasp_epsilon_sos
    from cwslib.posture.certificate import support_region_sos_sdp

    feet = rectangle_contacts([0, 0.12, 0.2], rpy_to_rotation(0, 0.26, 0), 0.1, 0.05, 0.7)
    feet += rectangle_contacts([0.35, -0.12, 0.35], rpy_to_rotation(0, -0.26, 0), 0.1, 0.05, 0.7)
    com = np.array([0.2, 0.0, 1.0])
    a = 0.05
    grasp = [Contact(p, n, 0.5, 4) for p, n in (
        ([a, 0, 0], [-1, 0, 0]), ([-a, 0, 0], [1, 0, 0]), ([0, a, 0], [0, -1, 0]),
        ([0, -a, 0], [0, 1, 0]))]
    grasp = [Contact(c.position, c.normal, c.mu, 4) for c in grasp]
    return [
        ("CWS margin SOS bound, Eq. (5.19), 8 foot contacts",
         lambda s: sos_cws_margin_lower_bound(feet, -gravity_wrench(MASS, com), com,
                                              solver=s).eps),
        ("grasp epsilon SOS bound, Eq. (5.41), 4 contacts on a square",
         lambda s: grasp_epsilon_sos(grasp, solver=s).eps),
        ("support-region SOS bound, Eq. (5.46)-(5.50), 8 foot contacts",
         lambda s: support_region_sos_sdp(feet, MASS, com[:2], solver=s).eps),
    ]


def bench_sdp(repeats: int) -> None:
    """The certificate SDPs with Clarabel and SCS."""
    import cvxpy as cp

    solvers = [s for s in ("CLARABEL", "SCS") if s in cp.installed_solvers()]
    rows = []
    for name, fn in _sdp_cases():
        vals, times = {}, {}
        for s in solvers:
            try:
                vals[s] = fn(s)
                times[s] = median_time(lambda s=s, fn=fn: fn(s), max(1, repeats // 3))
            except Exception as exc:  # noqa: BLE001 - a solver failure is a result here
                vals[s], times[s] = np.nan, np.nan
                print(f"{name}: {s} failed: {type(exc).__name__}: {exc}")
        ref = vals.get("CLARABEL", np.nan)
        rel = {s: abs(v - ref) / max(abs(ref), 1e-12) for s, v in vals.items()}
        rows.append((name, *(f"{vals[s]:.8g}" for s in solvers),
                     *(f"{times[s]:.3f}" for s in solvers),
                     *(f"{rel[s]:.1e}" for s in solvers[1:])))
    _table("Certificate SDPs: Clarabel vs SCS (same inputs)",
           ("SDP", *(f"{s} value" for s in solvers), *(f"{s} s" for s in solvers),
            *(f"{s} rel. diff" for s in solvers[1:])), rows)
    print(f"\ncvxpy solvers installed: {', '.join(cp.installed_solvers())} (SCS at its default"
          " tolerances, eps 1e-4: a relative difference near 1e-4 is SCS's accuracy; MOSEK, the"
          " thesis's solver, needs a licence)")


def bench_ipopt() -> None:
    """IPOPT linear solvers casadi can load on this machine (a tiny NLP each)."""
    import casadi as ca

    x = ca.MX.sym("x", 2)
    rows = []
    for ls in ("mumps", "ma27", "ma57", "ma86", "ma97"):
        try:
            solver = ca.nlpsol("s", "ipopt", {"x": x, "f": ca.sumsqr(x - 1), "g": x[0] + x[1]},
                               {"ipopt.linear_solver": ls, "ipopt.print_level": 0,
                                "print_time": 0, "ipopt.sb": "yes"})
            solver(x0=[0, 0], lbg=0, ubg=1)
            status = solver.stats()["return_status"]
        except RuntimeError as exc:
            status = f"error: {str(exc).splitlines()[0][:60]}"
        rows.append((ls, status))
    _table("IPOPT linear solvers available to casadi here", ("linear solver", "tiny NLP"), rows)
    print("\nOnly MUMPS loads, so the walls NLP cannot be timed with another linear solver here"
          " (the HSL solvers need a licensed libhsl).")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--sets", type=int, default=6, help="random stances in the cws section")
    ap.add_argument("--only", nargs="*", default=["cws", "zmp", "sdp", "ipopt"],
                    choices=["cws", "zmp", "sdp", "ipopt"])
    args = ap.parse_args()
    import platform

    print(f"# peers — {platform.processor() or platform.machine()}, python "
          f"{platform.python_version()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    if "cws" in args.only:
        bench_cws(args.repeats, args.sets)
    if "zmp" in args.only:
        bench_zmp(args.repeats)
    if "sdp" in args.only:
        bench_sdp(args.repeats)
    if "ipopt" in args.only:
        bench_ipopt()


if __name__ == "__main__":
    main()
