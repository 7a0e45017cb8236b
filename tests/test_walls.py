"""Pieces of the walls trajectory (cwslib.walls): certificate, integration, kinematics, NLP."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from cwslib import Contact, cws_margin, sos_cws_margin_lower_bound
from cwslib.geometry import gravity_wrench
from cwslib.robots import load_robot
from cwslib.walls.casadi_certificate import CasadiCertificate
from cwslib.walls.certificate import CertificateLayout, KnotWrenchData, NormalizedFrame
from cwslib.walls.errors import diagnose
from cwslib.walls.integration import configuration_integrator
from cwslib.walls.multipliers import backed_off_certificate, certificate_sdp
from cwslib.walls.nlp import BlockNLP
from cwslib.walls.robot import WholeBody

MASS = 90.27
MG = MASS * 9.81


def _stance(hands: int, feet: int = 2, acc=(0.3, 0.1, 0.0)):
    """Feet at (0, +-0.1, 0) (mu 2, 4 edges), hands on walls at y = +-0.6 (mu 1, 3 edges,
    400 N), a CoM at (0.05, 0, 0.85) accelerating by ``acc``."""
    feet_p = [(0.0, 0.1, 0.0), (0.0, -0.1, 0.0)][:feet]
    hands_p = [((0.2, 0.6, 1.0), (0, -1, 0)), ((0.2, -0.6, 1.0), (0, 1, 0))][:hands]
    cs = [Contact(p, [0, 0, 1], 2.0, 4) for p in feet_p]
    cs += [Contact(p, n, 1.0, 3, 400.0) for p, n in hands_p]
    com = np.array([0.05, 0.0, 0.85])
    a = np.asarray(acc, dtype=float)
    w = np.concatenate([MASS * a, np.cross(com, MASS * a)]) - gravity_wrench(MASS, com)
    return cs, w, com


def _data(cs, w, p_w) -> KnotWrenchData:
    fr = NormalizedFrame(p_w, MG)
    rays = np.vstack([fr.rays(c.position, c.edges) for c in cs if not c.is_bounded])
    hands = [fr.rays(c.position, c.edges) * c.max_force / MG for c in cs if c.is_bounded]
    return KnotWrenchData(fr.wrench(w), rays, hands, fr.metric())


@pytest.mark.parametrize("hands", [0, 1, 2])
def test_reduced_certificate_is_a_lower_bound_as_tight_as_the_library(hands):
    cs, w, com = _stance(hands)
    if hands == 0:  # two point feet have no interior: use four points
        cs = [Contact(p, [0, 0, 1], 2.0, 4) for p in
              [(0.1, 0.1, 0), (-0.1, 0.1, 0), (0.1, -0.1, 0), (-0.1, -0.1, 0)]]
    exact = cws_margin(cs, w, com)
    d = _data(cs, w, com)
    eps = certificate_sdp(CertificateLayout(bool(d.hand_rays)), d).eps * MG
    lib = sos_cws_margin_lower_bound(cs, w, com).eps
    assert eps <= exact + 1e-6 * MG
    assert eps == pytest.approx(lib, rel=5e-3)  # the library's full bases: same bound


def test_backed_off_certificate_packs_into_a_zero_residual():
    cs, w, com = _stance(2)
    d = _data(cs, w, com)
    lay = CertificateLayout(True)
    cert, best = backed_off_certificate(lay, d, 0.9)
    assert cert.eps == pytest.approx(0.9 * best)
    assert min(np.linalg.eigvalsh(M).min() for M in cert.grams.values()) > 0  # centred
    for fixed in (False, True):
        C = CasadiCertificate(len(d.rays), [len(h) for h in d.hand_rays], d.S, fixed)
        z, fx = C.pack(cert)
        hr = np.hstack([h.T for h in d.hand_rays])
        res = np.asarray(C.function()(d.wrench, d.rays.T, hr, z, fx)).ravel()
        assert np.abs(res).max() < 1e-7


def test_integrator_matches_pinocchio():
    model = load_robot("talos")
    f = configuration_integrator(model)
    rng = np.random.default_rng(0)
    model.lowerPositionLimit[:3], model.upperPositionLimit[:3] = -1, 1
    for s in (0.0, 1e-5, 0.3, 1.0):
        q = pin.randomConfiguration(model)
        dv = s * rng.standard_normal(model.nv)
        out = np.asarray(f(q, dv)).ravel()
        assert np.abs(out - pin.integrate(model, q, dv)).max() < 1e-12


def test_knot_kinematics_match_pinocchio():
    robot = WholeBody.from_urdf("talos", ["left_sole_link", "gripper_right_base_link"],
                                "talos_data/srdf/talos.srdf", "half_sitting")
    kf = robot.knot_function()
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = pin.randomConfiguration(robot.model, -np.ones(robot.nq), np.ones(robot.nq))
        v = rng.standard_normal(robot.nv)
        r, h, R, p = (np.asarray(x) for x in kf(q, v))
        assert np.abs(r.ravel() - robot.com(q)).max() < 1e-10
        assert np.abs(h.ravel() - robot.momentum(q, v)).max() < 1e-9
        pl = robot.placements(q)
        for k, fname in enumerate(robot.frames):
            assert np.abs(p[:, k] - pl[fname].translation).max() < 1e-10
            assert np.abs(R[:, 3 * k : 3 * k + 3] - pl[fname].rotation).max() < 1e-10


def test_block_nlp_derivatives_and_solve():
    """A small NLP with a shared Function called twice: assembled derivatives = casadi's."""
    nlp = BlockNLP()
    x = nlp.variable("x", 2, -5, 5, [1.0, 1.0])
    y = nlp.variable("y", 2, -5, 5, [0.5, 0.0])
    a, b = ca.SX.sym("a", 2), ca.SX.sym("b", 2)
    F = ca.Function("F", [a, b], [ca.vertcat(a[0] * b[1] - 1, ca.sin(a[1]) + b[0] ** 2 - 1)])
    nlp.constrain_call(F, [x, y], 0, 0, ("F", "", 0))
    nlp.constrain(x[0] + y[1], -ca.inf, 3.0, ("sum", "", 0), "g0")
    nlp.minimize(ca.sumsqr(x) + (y[0] - 2) ** 2)
    solver, bounds = nlp.build({"print_level": 0, "sb": "yes"})
    xx = np.array([0.3, -0.7, 1.1, 0.4])
    lam = np.array([0.5, -1.2, 0.3])
    J = np.asarray(ca.DM(solver.get_function("nlp_jac_g")(xx, [])[1]).full())
    H = np.asarray(ca.DM(solver.get_function("nlp_hess_l")(xx, [], 1.0, lam)).full())
    X = ca.SX.sym("X", 4)
    g = ca.vertcat(X[0] + X[3], F(X[:2], X[2:]))  # grouped expressions come first
    f = ca.sumsqr(X[:2]) + (X[2] - 2) ** 2
    Jr = ca.Function("j", [X], [ca.jacobian(g, X)])(xx)
    L = f + ca.dot(ca.DM(lam), g)
    Hr = ca.Function("h", [X], [ca.triu(ca.hessian(L, X)[0])])(xx)
    assert np.allclose(J, np.asarray(Jr))
    assert np.allclose(H, np.asarray(Hr))
    sol = solver(**bounds)
    assert solver.stats()["success"]
    gval = np.asarray(sol["g"]).ravel()
    assert np.abs(gval[1:]).max() < 1e-8


def test_diagnose_names_worst_block():
    class Fake:
        meta = [("euler", "", 1), ("on", "left_hand", 0), ("wall", "arm_left_4_link", 2)]

        def constraint_slices(self):
            return [slice(0, 2), slice(2, 3), slice(3, 4)]

    viol = np.array([1e-9, 0.0, 0.42, 0.1])
    msg = diagnose(Fake(), viol)
    assert "contact left_hand" in msg and "knot 0" in msg and "reach" in msg
    assert "frame arm_left_4_link" in diagnose(Fake(), np.array([0, 0, 0.1, 0.2]))


def test_ipopt_iterations_are_logged(caplog):
    """IPOPT's iteration callback logs every ``log_every``-th iteration with the objective and
    the largest constraint violation of that iterate."""
    import logging

    nlp = BlockNLP()
    nlp.log_every = 5
    x = nlp.variable("x", 2, -5, 5, [-1.9, 2.0])
    nlp.constrain(x[0] ** 2 + x[1] ** 2, -ca.inf, 10.0, ("disc", "", 0), "g0")
    nlp.minimize(100 * (x[1] - x[0] ** 2) ** 2 + (1 - x[0]) ** 2)
    with caplog.at_level(logging.INFO, logger="cwslib.walls.nlp"):
        sol = nlp.solve({"print_level": 0, "sb": "yes", "max_iter": 200}, "rosenbrock")
    assert sol.stats["iterations"] >= 10
    lines = [r.getMessage() for r in caplog.records if r.name == "cwslib.walls.nlp"]
    assert len(lines) == sol.stats["iterations"] // 5
    assert lines[0].startswith("rosenbrock: iteration 5, objective ")
    assert "constraint violation 0.00e+00" in lines[0]
    assert np.allclose(sol.x, [1.0, 1.0], atol=1e-5)
