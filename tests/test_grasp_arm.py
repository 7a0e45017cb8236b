"""The Sec. 5.3.5 arm + hand grasp: the composed UR5 + Allegro model against pinocchio on each
URDF, the maximal-coordinate tree kinematics against pinocchio's FK, config errors before any
solve, and the quick profile end to end with its tables re-checked independently."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
from conftest import hydra_config, hydra_config_error

from cwslib.bmi import BMIProblem
from cwslib.contacts import Contact
from cwslib.grasp.quality import epsilon_metric
from cwslib.grasp_arm.alternation import ArmGraspSettings
from cwslib.ik import TreeKinematics
from cwslib.ik.models import placement
from cwslib.robots.models import data_path
from experiments import grasp_arm as ga
from experiments.config import ConfigError, validate

ARM = "ur_description/urdf/ur5_joint_limited_robot.urdf"
HAND = "allegro_hand_description/urdf/allegro_right_hand.urdf"
Q_W = np.diag([10.0, 10.0, 10.0, 500.0, 500.0, 500.0])


def config(*overrides: str) -> ga.ArmGraspConfig:
    """The quick-profile config with ``overrides``, validated (its dataclasses, the alternation
    an :class:`~cwslib.grasp_arm.alternation.ArmGraspSettings`)."""
    return validate(hydra_config("grasp_arm", "profile=quick", *overrides))


def config_error(*overrides: str) -> ConfigError:
    """The error ``validate`` raises on the quick-profile config with ``overrides``."""
    return hydra_config_error("grasp_arm", "profile=quick", *overrides)


# ----------------------------------------------------------------------------- model
def test_composed_fk_equals_each_urdf():
    """FK of the composed model = UR5 FK (flange) * mount * Allegro FK, each by pinocchio."""
    cfg = config()
    robot = ga.compose(cfg.robot)
    arm = pin.buildModelFromUrdf(data_path(ARM))
    hand = pin.buildModelFromUrdf(data_path(HAND))
    mount = placement(cfg.robot.mount_xyz, cfg.robot.mount_rpy)
    rng = np.random.default_rng(3)
    da, dh, dc = arm.createData(), hand.createData(), robot.model.createData()
    for _ in range(5):
        qa = rng.uniform(arm.lowerPositionLimit, arm.upperPositionLimit)
        qh = rng.uniform(hand.lowerPositionLimit, hand.upperPositionLimit)
        q = robot.configuration({**{arm.names[j]: qa[arm.joints[j].idx_q]
                                    for j in range(1, arm.njoints)},
                                 **{hand.names[j]: qh[hand.joints[j].idx_q]
                                    for j in range(1, hand.njoints)}})
        pin.framesForwardKinematics(arm, da, qa)
        pin.framesForwardKinematics(hand, dh, qh)
        pin.framesForwardKinematics(robot.model, dc, q)
        flange = da.oMf[arm.getFrameId(cfg.robot.flange)]
        for f in [*cfg.robot.tips, "link_11.0_tip", cfg.robot.palm]:
            want = flange * mount * dh.oMf[hand.getFrameId(f)]
            got = dc.oMf[robot.model.getFrameId(f)]
            assert np.allclose(got.homogeneous, want.homogeneous, atol=1e-9), f


@pytest.mark.parametrize("move_arm", [False, True])
def test_tree_kinematics_reaches_fk_targets(move_arm):
    """Fingertip targets from pinocchio FK of random angles: the kinematic BMI (Eq. 5.23-5.26)
    converges and its recovered angles put the fingertips there (pinocchio FK, 1e-4 m)."""
    setup = ga.build_setup(config(f"move_arm={str(move_arm).lower()}"))
    robot = setup.robot
    rng = np.random.default_rng(7)
    q_t = setup.reference.copy()
    for n in setup.free:
        i = robot.idx_q(n)
        lo, hi = robot.model.lowerPositionLimit[i], robot.model.upperPositionLimit[i]
        q_t[i] = rng.uniform(max(lo, -1.0), min(hi, 1.0))
    target = robot.fingertip_centres(q_t)
    prob = BMIProblem()
    kin = TreeKinematics(prob, robot, setup.free, setup.reference)
    prob.add_constraints([t == p for t, p in zip(kin.tips, target, strict=True)])
    res = prob.solve(tol=1e-4, max_iterations=100, seed=0)
    assert res.converged
    q = kin.configuration()
    assert np.max(np.abs(robot.fingertip_centres(q) - target)) < 1e-4
    assert robot.within_limits(q) == 0.0


# ----------------------------------------------------------------------------- config
def test_profiles_validate():
    for prof in ("quick", "full"):
        cfg = validate(hydra_config("grasp_arm", f"profile={prof}"))
        assert isinstance(cfg.alternation, ArmGraspSettings)
        # the committed full run's guard (the library default is no limit)
        assert cfg.alternation.time_limit_s == (900.0 if prof == "full" else None)


def test_bad_alternation_settings_are_named():
    """The checks live in ArmGraspSettings; the config names the dotted key."""
    assert config_error("alternation.bmi_tol=0").key == "alternation.bmi_tol"
    assert config_error("alternation.min_trust_radius=0.5").key == "alternation.trust_radius"
    assert config_error("alternation.max_iterations=0").key == "alternation.max_iterations"


def test_unknown_tip_frame_is_named():
    err = config_error("robot.tips=[link_15.0_tip,link_3.0_tip,fingertip_x]")
    assert err.key == "robot.tips" and "fingertip_x" in str(err)


def test_unknown_flange_is_named():
    err = config_error("robot.flange=wrist_9")
    assert err.key == "robot.flange" and "wrist_9" in str(err)


PRISMATIC_URDF = """<robot name="slider">
  <link name="base_link"/>
  <link name="carriage"/>
  <link name="tool0"/>
  <joint name="slide" type="prismatic">
    <parent link="base_link"/><child link="carriage"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="carriage"/><child link="tool0"/>
  </joint>
</robot>
"""


def test_prismatic_joint_is_named(tmp_path):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(PRISMATIC_URDF)
    err = config_error(f"robot.arm_urdf={urdf}", "robot.arm_posture=[0.0]")
    assert err.key == "robot.arm_urdf" and "slide" in str(err) and "prismatic" in str(err)


def test_bad_object_and_posture_are_named():
    assert config_error("object.band=0.2").key == "object.band"
    assert config_error("robot.arm_posture=[0.0,0.0]").key == "robot.arm_posture"
    assert config_error("start.angles_deg=[0.0,1.0]", "start.heights_m=[0.0,0.0]").key == (
        "start.angles_deg")


# ----------------------------------------------------------------------------- pipeline
@pytest.mark.slow
def test_quick_pipeline_end_to_end(quick_pipeline):
    out = quick_pipeline("grasp_arm")
    m = json.loads((out / "metrics.json").read_text())
    for k in ("eps_initial", "eps_final", "contact_height_initial_m", "contact_height_final_m",
              "iterations", "wall_time_s", "fk_contact_error_max_m", "normal_error_max_deg",
              "sos_excess_rel_max"):
        assert k in m, k
    contacts = pd.read_csv(out / "tables" / "contacts.csv")
    joints = pd.read_csv(out / "tables" / "joints.csv")
    assert {"iteration", "sos_eps", "exact_eps", "px", "py", "pz", "nx", "ny", "nz"} <= set(
        contacts.columns)
    assert list(joints.columns) == ["iteration", "joint", "q"]
    # re-check every posture independently: pinocchio FK of joints.csv puts the fingertip
    # spheres on the cylinder at the tabled contacts; eps by qhull from the tabled contacts
    cfg = config()
    setup = ga.build_setup(cfg)
    robot, r = setup.robot, cfg.object.radius
    for it, grp in joints.groupby("iteration"):
        q = robot.configuration(dict(zip(grp["joint"], grp["q"], strict=True)))
        centres = robot.fingertip_centres(q)
        assert np.allclose(np.hypot(centres[:, 0], centres[:, 1]), r + robot.tip_radius,
                           atol=1e-3)
        rows = contacts[contacts["iteration"] == it].sort_values("contact")
        P = rows[["px", "py", "pz"]].to_numpy()
        assert np.allclose(np.hypot(P[:, 0], P[:, 1]), r, atol=1e-9)
        assert np.allclose(P[:, 2], centres[:, 2], atol=1e-3)
        cs = [Contact(p, [-p[0] / r, -p[1] / r, 0.0], 2.0, 4) for p in P]
        eps = epsilon_metric(cs, Q_W, reference_point=np.zeros(3)).epsilon
        assert eps == pytest.approx(rows["exact_eps"].iloc[0], rel=1e-6)
        assert rows["sos_eps"].iloc[0] <= eps * (1 + 1e-6)
        lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)
    assert m["eps_final"] >= m["eps_initial"]
    assert m["contact_height_initial_m"] == pytest.approx(
        np.mean(np.abs(contacts[contacts["iteration"] == 0]["pz"])))
    for name in ("fig5_21", "fig5_22", "fig5_23"):
        assert (out / "figures" / f"{name}.png").exists()
