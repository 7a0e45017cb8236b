"""The chapter-6 certificate machinery: the falsifier against closed forms and a wrong V, the
superposition identity (Eq. 6.18-6.21), the containment tests, config errors, the pipeline."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import hydra_config_error

from cwslib.lyapunov.alternation import AlternationSettings, Variant
from cwslib.lyapunov.checks import (
    containment_eig,
    containment_sampled,
    level_in_ball,
    physical_level,
    sublevel_radius,
)
from cwslib.lyapunov.falsify import falsify, sample_states, superposition_residual, value
from cwslib.lyapunov.initial import initial_certificate
from cwslib.lyapunov.model import PusherBlock
from cwslib.lyapunov.program import Options, solve_step
from cwslib.settings import SettingError
from cwslib.sos import Polynomial
from experiments.io import ResultWriter

RESULTS = Path(__file__).resolve().parents[1] / "results" / "lyapunov"
TRAJECTORY_COLUMNS = ["simulator", "run", "t", *[f"x{j}" for j in range(8)], "V", "mode"]
PARAMS = PusherBlock()
SCALE = np.array([0.1, 0.1, 0.1, 4.0, 4.0, 1.0, 1.0, 1.0])


def _guess():
    return initial_certificate(PARAMS, 1.0e4, 1.0, 1.0, 0.5, SCALE)


def test_block_kinetic_energy_decreases_while_sliding_and_a_wrong_V_is_caught():
    rng = np.random.default_rng(1)
    z5 = Polynomial.linear(np.eye(8)[5])
    ke = _guess().copy(V=z5 * z5, rho=1e-3)     # V = pd0^2: dV = -2 mu g |pd0| while sliding
    res = {f.mode: f for f in falsify(ke, PARAMS, 5000, rng, 2.0,
                                      modes=("free-slide+", "free-slide-"))}
    assert all(f.count == 0 and f.samples == 5000 for f in res.values())
    v = ke.copy(V=(-1.0) * (z5 * z5), rho=-10.0)   # sign flipped: increases while sliding
    res = falsify(v, PARAMS, 5000, rng, 2.0, modes=("free-slide+",))
    assert res[0].count > 0 and res[0].max_dV > 0


def test_falsifier_finds_what_the_sos_program_rejects():
    guess = _guess().copy(rho=1.0)
    status = solve_step("feasibility", guess, PARAMS, Options(conditions=("impact1",))).status
    assert status != "optimal"
    res = falsify(guess, PARAMS, 20000, np.random.default_rng(2), 2.0, modes=("impact1",))
    assert res[0].count > 0


def test_halving_rho_of_a_certificate_breaks_it():
    opts = Options(products=True, region=2.0, strict=0.01, impact="jump")
    cert = solve_step("v_init", _guess(), PARAMS, opts).certificate
    rng = np.random.default_rng(3)
    ok = falsify(cert, PARAMS, 20000, rng, 2.0, fractions=(1.0,))
    assert sum(f.count for f in ok) == 0
    low = cert.copy(rho=cert.rho / 20)
    bad = falsify(low, PARAMS, 20000, rng, 2.0, fractions=(1.0,))
    # below its level the certificate claims nothing: a strict decrease fails near the grasp
    assert sum(f.count for f in bad) > 0


def _ball_V(weights=None):
    """``V = sum_j w_j (z_j - z*_j)^2`` of the guess's centre."""
    cert = _guess()
    zc = cert.center / cert.scale
    w = np.ones(8) if weights is None else np.asarray(weights, float)
    V = Polynomial.constant(8, 0.0)
    for j in range(8):
        lin = Polynomial.linear(np.eye(8)[j], -zc[j])
        V = V + (lin * lin) * w[j]
    return cert.copy(V=V, rho=0.5)


def test_physical_level_of_a_round_V_is_the_squared_radius():
    # V = |z - z*|^2 equals R^2 on the whole sphere: the SOS lower bound is exact
    assert physical_level(_ball_V(), 2.0, PARAMS) == pytest.approx(4.0, rel=1e-5)
    # an ellipsoid: the lowest V on the sphere is R^2 times the smallest weight, and the
    # physical states reach that direction (the block velocity, free of the guards)
    w = [1.0, 1.0, 1.0, 1.0, 1.0, 0.25, 1.0, 1.0]
    assert physical_level(_ball_V(w), 2.0, PARAMS) == pytest.approx(1.0, rel=1e-4)


def test_sublevel_sampling_stays_in_the_shell():
    cert = _ball_V([1.0, 1.0, 1.0, 2.0, 2.0, 0.5, 1.0, 1.0])
    level = 2.0
    R = sublevel_radius(cert, level)
    assert R == pytest.approx(np.sqrt(level / 0.5))    # longest semi-axis, centred minimum
    rng = np.random.default_rng(3)
    for kind in ("free-slide+", "impact1"):
        X = sample_states(rng, 2000, cert, PARAMS, R, kind, level=level)
        V = value(cert, X)
        assert len(X) > 1000
        assert V.min() >= cert.rho - 1e-12 and V.max() <= level + 1e-12
        assert V.max() > 0.9 * level          # the samples reach the outer level


def test_superposition_identity():
    assert superposition_residual(_guess().copy(rho=1.0), PARAMS,
                                  np.random.default_rng(4)) < 1e-12


def test_containment_tests_agree_on_a_ball():
    cert = _guess()
    zq = Polynomial.constant(8, 0.0)
    for j in range(8):
        zj = Polynomial.linear(np.eye(8)[j] / SCALE[j] * SCALE[j])
        zq = zq + zj * zj
    ball = cert.copy(V=zq, rho=1.0, scale=np.ones(8), center=np.zeros(8))
    inside = ball.copy(G=np.eye(8) * 0.9)
    outside = ball.copy(G=np.diag([1.1] + [0.5] * 7))
    rng = np.random.default_rng(5)
    assert containment_eig(inside) >= 0 and containment_sampled(inside, rng, 2000) <= 1
    assert containment_eig(outside) < 0 and containment_sampled(outside, rng, 2000) > 1
    assert level_in_ball(ball, 2.0) == pytest.approx(4.0, rel=1e-6)


def test_bad_config_names_the_key(run_pipeline):
    proc = run_pipeline("lyapunov", "controller.gamma=1.5")
    assert proc.returncode == 2 and "controller.gamma" in proc.stderr


@pytest.mark.parametrize(("override", "key"), [
    ("model.mu=0", "model.mu"), ("thesis.degree=3", "thesis.degree"),
    ("thesis.ball_level=2.0", "thesis.ball_level"), ("variants.0.init=lqr2", "variants.0.init"),
    ("variants.0.conditions=[slide+,slip]", "variants.0.conditions"),
    ("sos.rho_bounds=[1.0,0.5]", "sos.rho_bounds"), ("sos.iterations=0", "sos.iterations")])
def test_library_checks_name_the_config_key(override, key):
    """The checks live in PusherBlock, Options/Variant and AlternationSettings; the config
    reports the dotted key."""
    assert hydra_config_error("lyapunov", "profile=quick", override).key == key


def test_settings_checks_in_the_library():
    for make, key in ((lambda: PusherBlock(k=-1.0), "k"),
                      (lambda: Options(inner_radius=0.2), "inner_radius"),
                      (lambda: Options(conditions=()), "conditions"),
                      (lambda: Variant(init="guess"), "init"),
                      (lambda: AlternationSettings(rel_tol=0.0), "rel_tol")):
        with pytest.raises(SettingError) as exc:
            make()
        assert exc.value.key == key
    assert Variant().conditions == Options().conditions and Variant().name == "thesis"


def test_compressed_table_round_trip(tmp_path):
    """``compress=True``: the same text as the plain table, gzip without a time stamp."""
    frame = pd.DataFrame({"simulator": ["events", "pybullet"], "run": [0, 1],
                          "t": [0.0, 0.02], "V": [1.0 / 3.0, 2.5e-12]})
    writer = ResultWriter(tmp_path / "lyapunov")
    plain = writer.table("plain", frame)
    packed = writer.table("packed", frame, compress=True)
    assert packed.name == "packed.csv.gz" and packed.read_bytes()[4:8] == b"\0\0\0\0"
    assert gzip.decompress(packed.read_bytes()) == plain.read_bytes()
    pd.testing.assert_frame_equal(pd.read_csv(packed), pd.read_csv(plain))
    writer.discard()


@pytest.mark.skipif(not (RESULTS / "tables" / "trajectories.csv.gz").exists(),
                    reason="no committed lyapunov tables")
def test_committed_trajectories_read_directly():
    """The committed runs (200 event-driven, 200 pybullet) read by ``pandas.read_csv``."""
    traj = pd.read_csv(RESULTS / "tables" / "trajectories.csv.gz")
    assert list(traj.columns) == TRAJECTORY_COLUMNS
    m = json.loads((RESULTS / "metrics.json").read_text())
    runs = traj.groupby("simulator")["run"].nunique()
    assert runs["events"] == m["sim.runs"] and runs["pybullet"] == m["pybullet.runs"]


@pytest.mark.slow
def test_quick_profile_end_to_end(quick_pipeline):
    out = quick_pipeline("lyapunov")
    m = json.loads((out / "metrics.json").read_text())
    for key in ("initial.rho", "initial.trace_G", "final.trace_G", "final.certified",
                "final.variant", "thesis_formulation.status", "falsification.samples",
                "falsification.max_dV", "falsification.counterexamples", "sim.runs",
                "sim.converged_frac", "pybullet.runs", "pybullet.converged_frac",
                "superposition_residual", "initial_rho_feasible", "steps_failed",
                # issue 25's contract
                "final.region_sealed", "final.level_sealed", "final.G_min_eig",
                "final.logdet_G", "sim.started_outside_frac", "pybullet.started_outside_frac",
                "falsification.samples_min_nonempty_mode", "falsification.vacuous_modes"):
        assert key in m
    assert isinstance(m["falsification.vacuous_modes"], list)
    assert m["final.certified"] is False           # the quick profile has too few samples
    tables = out / "tables"
    for name in ("V.csv", "certificate.json", "alternation.csv", "trajectories.csv.gz",
                 "variants.csv", "falsification.csv", "verified.csv"):
        assert (tables / name).exists()
    cert = json.loads((tables / "certificate.json").read_text())
    assert np.asarray(cert["G_O"]).shape == (8, 8) and np.asarray(cert["K"]).shape == (2, 6)
    assert np.asarray(cert["region"]["Q"]).shape == (8, 8)
    assert cert["level_sealed"] == pytest.approx(m["final.level_sealed"])
    header = (tables / "alternation.csv").read_text().splitlines()[0]
    assert header == "variant,iteration,step,solver,status,rho,trace_G,time_s"
    traj = pd.read_csv(tables / "trajectories.csv.gz")
    assert list(traj.columns) == TRAJECTORY_COLUMNS
    assert traj.groupby("simulator")["run"].nunique().to_dict() == {
        "events": m["sim.runs"], "pybullet": m["pybullet.runs"]}
