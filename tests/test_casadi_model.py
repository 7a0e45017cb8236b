"""casadi kinematics (cwslib.robots.CasadiKinematics) against pinocchio, to 1e-9.

Every robot used in the reproduction is checked on random configurations (fixed seeds):
talos_reduced and solo12 with a free-flyer base, ur5 and the allegro right hand with a fixed
base; plus synthetic models covering every supported joint type.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from cwslib.robots import (
    ROBOT_REGISTRY,
    SUPPORTED_JOINTS,
    CasadiKinematics,
    data_path,
    has_free_flyer,
    load_robot,
    match_joints,
    robot_data_dir,
    robot_mass,
    robot_urdf_path,
)

TOL = 1e-9
N_CONFIGS = 8

ROBOTS: dict[str, bool] = {"talos": True, "solo12": True, "ur5": False, "allegro": False}
#: Contact / end-effector frames checked one by one with ``frame_placement``.
END_FRAMES: dict[str, list[str]] = {
    "talos": ["left_sole_link", "right_sole_link", "gripper_left_base_link", "base_link"],
    "solo12": ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"],
    "ur5": ["tool0", "ee_link", "wrist_3_joint"],
    "allegro": ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"],
}


@dataclass
class RobotCase:
    name: str
    model: pin.Model
    data: pin.Data
    kin: CasadiKinematics
    fk_all: ca.Function
    com: ca.Function
    ag: ca.Function
    configs: list[np.ndarray]
    velocities: list[np.ndarray]


def _make_case(name: str, model: pin.Model, seed: int) -> RobotCase:
    kin = CasadiKinematics(model)
    configs = [kin.neutral()] + [kin.random_configuration(seed + k) for k in range(N_CONFIGS)]
    velocities = [kin.random_velocity(seed + 1000 + k) for k in range(len(configs))]
    return RobotCase(
        name=name,
        model=model,
        data=model.createData(),
        kin=kin,
        fk_all=kin.frame_placements(),
        com=kin.com(),
        ag=kin.centroidal_momentum_matrix(),
        configs=configs,
        velocities=velocities,
    )


@pytest.fixture(scope="module", params=list(ROBOTS))
def case(request: pytest.FixtureRequest) -> RobotCase:
    name = request.param
    return _make_case(name, load_robot(name, floating_base=ROBOTS[name]), seed=17)


def _pin_ag(model: pin.Model, data: pin.Data, q: np.ndarray) -> np.ndarray:
    # eigenpy returns a 1-D array when nv == 1: reshape to 6 x nv.
    return np.asarray(pin.computeCentroidalMap(model, data, q)).reshape(6, model.nv)


def _check_all(c: RobotCase) -> dict[str, float]:
    """Max abs errors of frame placements, CoM and A(q) (and A v) over the configurations."""
    err = {"frames": 0.0, "com": 0.0, "ag": 0.0, "ag_v": 0.0}
    model, data = c.model, c.data
    for q, v in zip(c.configs, c.velocities, strict=True):
        pin.framesForwardKinematics(model, data, q)
        r_all, p_all = (np.asarray(x) for x in c.fk_all(q))
        for i in range(model.nframes):
            ref = data.oMf[i]
            err["frames"] = max(
                err["frames"],
                np.abs(r_all[:, 3 * i : 3 * i + 3] - ref.rotation).max(),
                np.abs(p_all[:, i] - ref.translation).max(),
            )
        com_ref = pin.centerOfMass(model, data, q)
        err["com"] = max(err["com"], np.abs(np.asarray(c.com(q)).ravel() - com_ref).max())
        ag_ref = _pin_ag(model, data, q)
        ag = np.asarray(c.ag(q))
        err["ag"] = max(err["ag"], np.abs(ag - ag_ref).max())
        err["ag_v"] = max(err["ag_v"], np.abs(ag @ v - ag_ref @ v).max())
    return err


# ---------------------------------------------------------------------------- loading


def test_robot_data_dir_and_registry() -> None:
    root = robot_data_dir()
    assert root.is_dir()
    assert root.parts[-4:] == ("cmeel.prefix", "share", "example-robot-data", "robots")
    for name, rel in ROBOT_REGISTRY.items():
        assert robot_urdf_path(name) == root / rel
        assert (root / rel).is_file()


def test_load_robot_by_path_and_errors(tmp_path: Path) -> None:
    path = robot_urdf_path("ur5")
    model = load_robot(path, floating_base=False)
    assert model.nq == model.nv == 6
    assert load_robot(str(path)).nq == 13  # free-flyer by default
    with pytest.raises(FileNotFoundError):
        load_robot("not_a_robot")
    with pytest.raises(FileNotFoundError):
        load_robot(tmp_path / "missing.urdf")


def test_data_path_resolves_names_files_and_data_relative_paths(tmp_path: Path) -> None:
    root = robot_data_dir()
    assert data_path("solo12") == str(root / ROBOT_REGISTRY["solo12"])
    srdf = "solo_description/srdf/solo.srdf"
    assert data_path(srdf) == str(root / srdf)
    f = tmp_path / "robot.urdf"
    f.write_text("<robot/>")
    assert data_path(str(f)) == str(f)
    with pytest.raises(FileNotFoundError, match="no file"):
        data_path("solo_description/no_such.srdf")


def test_free_flyer_and_joint_patterns() -> None:
    model = load_robot("solo12")
    assert has_free_flyer(model) and not has_free_flyer(load_robot("solo12", False))
    idx = match_joints(model, "F._KFE")  # front knees: q indices after the 7 base entries
    assert idx == [int(model.joints[model.getJointId(n)].idx_q) for n in ("FL_KFE", "FR_KFE")]
    assert min(idx) >= 7
    with pytest.raises(ValueError, match="no joint matches"):
        match_joints(model, "KFE")  # full match only


@pytest.mark.parametrize(
    ("name", "floating", "mass"),
    [
        ("talos", True, 90.27),
        ("talos", False, 76.73),
        ("solo12", True, 2.50),
        ("solo12", False, 1.34),
    ],
)
def test_robot_mass(name: str, floating: bool, mass: float) -> None:
    model = load_robot(name, floating_base=floating)
    assert robot_mass(model) == pytest.approx(pin.computeTotalMass(model), abs=1e-12)
    assert robot_mass(model) == pytest.approx(mass, abs=0.01)


# ---------------------------------------------------------------------------- robots


def test_robot_joint_types_supported(case: RobotCase) -> None:
    types = {case.model.joints[i].shortname() for i in range(1, case.model.njoints)}
    assert types <= set(SUPPORTED_JOINTS)
    assert ("JointModelFreeFlyer" in types) == ROBOTS[case.name]
    assert case.kin.nq == case.model.nq and case.kin.nv == case.model.nv


def test_robot_against_pinocchio(case: RobotCase) -> None:
    err = _check_all(case)
    assert err["frames"] < TOL, err
    assert err["com"] < TOL, err
    assert err["ag"] < TOL, err
    assert err["ag_v"] < TOL, err


def test_end_frames(case: RobotCase) -> None:
    model, data = case.model, case.data
    for name in END_FRAMES[case.name]:
        fid = model.getFrameId(name)
        placement = case.kin.frame_placement(name)
        position = case.kin.frame_position(name)
        assert case.kin.frame_placement(fid) is placement  # cached, by name or index
        for q in case.configs[:4]:
            pin.framesForwardKinematics(model, data, q)
            rot, pos = (np.asarray(x) for x in placement(q))
            np.testing.assert_allclose(rot, data.oMf[fid].rotation, rtol=0, atol=TOL)
            np.testing.assert_allclose(pos.ravel(), data.oMf[fid].translation, rtol=0, atol=TOL)
            np.testing.assert_allclose(
                np.asarray(position(q)).ravel(), data.oMf[fid].translation, rtol=0, atol=TOL
            )


def test_centroidal_momentum(case: RobotCase) -> None:
    """h_G(q, v) = A(q) v against pinocchio's computeCentroidalMomentum (Eq. 5.54)."""
    h_fun = case.kin.centroidal_momentum()
    model, data = case.model, case.data
    mass = robot_mass(model)
    for q, v in zip(case.configs[:4], case.velocities[:4], strict=True):
        hg = pin.computeCentroidalMomentum(model, data, q, v)
        h = np.asarray(h_fun(q, v)).ravel()
        np.testing.assert_allclose(h, hg.vector, rtol=0, atol=TOL)
        # Linear part is m * CoM velocity.
        pin.centerOfMass(model, data, q, v)
        np.testing.assert_allclose(h[:3], mass * data.vcom[0], rtol=0, atol=TOL)


def test_symbolic_call(case: RobotCase) -> None:
    """The functions accept MX arguments (as inside a casadi Opti problem)."""
    q = ca.MX.sym("q", case.model.nq)
    expr = case.ag(q)
    assert expr.shape == (6, case.model.nv)
    f = ca.Function("f", [q], [expr, case.com(q)])
    q0 = case.configs[1]
    np.testing.assert_allclose(
        np.asarray(f(q0)[0]), _pin_ag(case.model, case.data, q0), rtol=0, atol=TOL
    )


def test_random_configuration(case: RobotCase) -> None:
    kin, model = case.kin, case.model
    q1, q2 = kin.random_configuration(3), kin.random_configuration(3)
    np.testing.assert_array_equal(q1, q2)
    assert q1.shape == (model.nq,)
    if ROBOTS[case.name]:
        assert np.linalg.norm(q1[3:7]) == pytest.approx(1.0, abs=1e-12)
        bounded = slice(7, None)
    else:
        bounded = slice(0, None)
    assert np.all(q1[bounded] >= model.lowerPositionLimit[bounded])
    assert np.all(q1[bounded] <= model.upperPositionLimit[bounded])
    np.testing.assert_array_equal(kin.neutral(), pin.neutral(model))


def test_unknown_frame(case: RobotCase) -> None:
    with pytest.raises(KeyError):
        case.kin.frame_placement("no_such_frame")
    with pytest.raises(KeyError):
        case.kin.frame_position(case.model.nframes)


# ---------------------------------------------------------------------------- joint types


def _all_joints_model() -> pin.Model:
    """A random tree with one joint of every supported type (random placements, inertias)."""
    rng = np.random.default_rng(5)
    pin.seed(5)
    joints = [
        pin.JointModelFreeFlyer(),
        pin.JointModelSpherical(),
        pin.JointModelTranslation(),
        pin.JointModelRX(),
        pin.JointModelRY(),
        pin.JointModelRZ(),
        pin.JointModelRevoluteUnaligned(0.6, 0.0, 0.8),
        pin.JointModelRUBX(),
        pin.JointModelRUBY(),
        pin.JointModelRUBZ(),
        pin.JointModelRevoluteUnboundedUnaligned(),
        pin.JointModelPX(),
        pin.JointModelPY(),
        pin.JointModelPZ(),
        pin.JointModelPrismaticUnaligned(np.array([0.48, 0.6, 0.64])),
    ]
    model = pin.Model()
    for i, jm in enumerate(joints):
        parent = int(rng.integers(0, i + 1)) if i else 0
        jid = model.addJoint(parent, jm, pin.SE3.Random(), f"j{i}")
        model.appendBodyToJoint(jid, pin.Inertia.Random(), pin.SE3.Identity())
        model.addJointFrame(jid, -1)
        model.addFrame(pin.Frame(f"tip{i}", jid, pin.SE3.Random(), pin.FrameType.OP_FRAME))
    return model


_URDF = """<robot name="unaligned">
  <link name="base"><inertial><mass value="1"/><origin xyz="0 0 0"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="l1"><inertial><mass value="2"/><origin xyz="0.1 0.2 0.3" rpy="0.1 0.2 0.3"/>
    <inertia ixx="0.1" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
  <link name="l2"><inertial><mass value="0.5"/><origin xyz="0 0.1 -0.2" rpy="0 0.5 0"/>
    <inertia ixx="0.05" ixy="0" ixz="0.002" iyy="0.04" iyz="0" izz="0.03"/></inertial></link>
  <link name="l3"><inertial><mass value="0.7"/><origin xyz="0.05 0 0"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="l4"><inertial><mass value="0.3"/><origin xyz="0 0 0.1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="c1" type="continuous"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0.2" rpy="0.3 0.1 -0.2"/><axis xyz="0 0.6 0.8"/></joint>
  <joint name="r2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0.3 0" rpy="0 0 0.4"/><axis xyz="0.6 -0.8 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="p3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0 0" rpy="0.2 0 0"/><axis xyz="0.36 0.48 0.8"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="c4" type="continuous"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>
</robot>"""


@pytest.mark.parametrize("kind", ["programmatic", "urdf_free_flyer", "urdf_fixed"])
def test_every_joint_type(kind: str) -> None:
    if kind == "programmatic":
        model = _all_joints_model()
    elif kind == "urdf_free_flyer":
        model = pin.buildModelFromXML(_URDF, pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromXML(_URDF)
    types = {model.joints[i].shortname() for i in range(1, model.njoints)}
    if kind == "programmatic":
        assert types == set(SUPPORTED_JOINTS)
    else:
        assert {"JointModelRevoluteUnboundedUnaligned", "JointModelRUBZ"} <= types
    err = _check_all(_make_case(kind, model, seed=3))
    assert max(err.values()) < TOL, err


def test_unsupported_joint() -> None:
    model = pin.Model()
    model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "planar")
    with pytest.raises(NotImplementedError, match="JointModelPlanar"):
        CasadiKinematics(model)
