"""Push test in pybullet (cwslib.sim): a box on a plane slips at mu m g, a tall box tips at
m g a / h, the friction model of pybullet, and a Solo-12 smoke test."""

from __future__ import annotations

import math

import numpy as np
import pytest

pb = pytest.importorskip("pybullet")

from cwslib.sim import (  # noqa: E402
    PushSettings,
    PybulletSession,
    SimContact,
    SimRobot,
    TerrainBox,
    TerrainPolyhedron,
    add_free_box,
    add_ground,
    add_terrain,
    check_static_stability,
    push_directions,
    push_test,
    quaternion_from_rpy,
)

G = 9.81

#: Solo-12 "standing" state of solo_description/srdf/solo.srdf, pinocchio joint order
#: (FL, FR, HL, HR) x (HAA, HFE, KFE).
SOLO_STANDING = np.array(
    [0.0, 0.0, 0.235, 0.0, 0.0, 0.0, 1.0]
    + [0.1, 0.8, -1.6, -0.1, 0.8, -1.6, 0.1, -0.8, 1.6, -0.1, -0.8, 1.6]
)
SOLO_FEET = ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]


def _push_box(
    ground_mu: float,
    mass: float,
    angles: list[float],
    *,
    box_mu: float = 1.0,
    size: tuple[float, float, float] = (0.2, 0.2, 0.05),
    cone_friction: bool = True,
    **settings: object,
):
    with PybulletSession(cone_friction=cone_friction) as sim:
        add_ground(sim, friction=ground_mu)
        z = 0.5 * size[2]
        box = add_free_box(sim, size, mass, (0.0, 0.0, z), friction=box_mu)
        q = [0.0, 0.0, z, 0.0, 0.0, 0.0, 1.0]
        return push_test(box, q, ["base"], PushSettings(angles=angles, **settings))


@pytest.mark.parametrize(("mu", "mass"), [(0.5, 1.0), (0.3, 20.0), (1.0, 5.0)])
def test_box_slips_at_mu_m_g(mu: float, mass: float) -> None:
    """A flat box pushed at its CoM along x and along the diagonal slips at mu m g (5 %)."""
    res = _push_box(mu, mass, [0.0, math.pi / 4])
    assert res.stability.stable
    expected = mu * mass * G
    for r in res.results:
        assert r.mode == "slip"
        assert r.contact == "base"
        assert r.force == pytest.approx(expected, rel=0.05)
        assert r.force <= r.force_at_detection
    assert res.min_force == pytest.approx(expected, rel=0.05)


def test_friction_is_product_of_lateral_frictions() -> None:
    """pybullet combines the two bodies' lateralFriction by multiplication."""
    res = _push_box(0.6, 2.0, [0.0], box_mu=0.5)
    assert res.results[0].force == pytest.approx(0.3 * 2.0 * G, rel=0.05)


def test_pyramid_friction_without_cone() -> None:
    """enableConeFriction=0 bounds the x and y friction separately: a square pyramid."""
    res = _push_box(0.5, 1.0, [0.0, math.pi / 4], cone_friction=False)
    f0, f45 = res.forces
    assert f0 == pytest.approx(0.5 * G, rel=0.05)
    assert f45 == pytest.approx(math.sqrt(2.0) * 0.5 * G, rel=0.05)


@pytest.mark.parametrize(("angle", "arm"), [(0.0, 0.1), (math.pi / 4, 0.1 * math.sqrt(2.0))])
def test_tall_box_tips_at_half_width_over_height(angle: float, arm: float) -> None:
    """A 0.2 x 0.2 x 1 m box (mu 1) lifts at m g a / h: the lift detector works."""
    mass = 10.0
    res = _push_box(1.0, mass, [angle], size=(0.2, 0.2, 1.0))
    r = res.results[0]
    assert r.mode == "lift"
    assert r.force == pytest.approx(mass * G * arm / 0.5, rel=0.05)


def test_survives_up_to_max_force() -> None:
    res = _push_box(1.0, 1.0, [0.0], max_force=0.5, refine=False)
    assert math.isinf(res.min_force)
    assert res.results[0].mode == "none"
    assert res.results[0].contact is None


def test_box_on_terrain_blocks() -> None:
    """A box on a yawed stepping stone (a polyhedron) slips at that block's friction."""
    cube = [(x, y, z) for x in (-0.2, 0.2) for y in (-0.2, 0.2) for z in (-0.1, 0.1)]
    with PybulletSession() as sim:
        add_ground(sim, friction=0.2)
        (stone,) = add_terrain(
            sim,
            TerrainPolyhedron(
                tuple(cube),
                position=(0.0, 0.0, 0.2),
                orientation=tuple(quaternion_from_rpy(0.0, 0.0, 0.5)),
                friction=0.4,
            ),
        )
        (wall,) = add_terrain(sim, TerrainBox((0.1, 2.0, 1.0), position=(2.0, 0.0, 0.5)))
        assert sim.terrain_ids[-2:] == [stone, wall]
        box = add_free_box(sim, (0.1, 0.1, 0.04), 3.0, (0.0, 0.0, 0.32))
        res = push_test(
            box,
            [0.0, 0.0, 0.32, 0.0, 0.0, 0.0, 1.0],
            [SimContact("base", terrain=stone, label="box")],
            PushSettings(angles=[1.0], refine=False),
        )
    r = res.results[0]
    assert (r.contact, r.mode) == ("box", "slip")
    assert r.force == pytest.approx(0.4 * 3.0 * G, rel=0.05)


def test_unstable_posture_reports_zero() -> None:
    """A tall box balanced on an edge at 30 degrees falls: not statically stable."""
    tilt = quaternion_from_rpy(0.0, math.radians(30.0), 0.0)
    # lowest edge on the ground: centre at (R @ (0.1, 0, 0.5)) above it
    z = 0.5 * math.cos(math.radians(30.0)) + 0.1 * math.sin(math.radians(30.0))
    q = [0.0, 0.0, z, *tilt]
    with PybulletSession() as sim:
        add_ground(sim, friction=1.0)
        box = add_free_box(sim, (0.2, 0.2, 1.0), 10.0, (0.0, 0.0, 2.0))
        st = check_static_stability(box, q, ["base"], settle_time=0.01, hold_time=0.5)
        res = push_test(box, q, ["base"], n_directions=4, settle_time=0.01, hold_time=0.5)
    assert not st.stable
    assert st.mode in ("lift", "slip", "fall")
    assert not res.stability.stable
    assert res.min_force == 0.0
    assert np.all(res.forces == 0.0)


def test_missing_contact_is_reported() -> None:
    with PybulletSession() as sim:
        add_ground(sim, friction=1.0)
        box = add_free_box(sim, (0.2, 0.2, 0.05), 1.0)
        q = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0]  # in the air, no snapping
        st = check_static_stability(box, q, ["base"], snap=False, settle_time=0.01)
    assert not st.stable
    assert st.missing_contacts == ("base",)
    assert st.mode == "no_contact"


def test_session_disconnects() -> None:
    with PybulletSession(time_step=1.0 / 240.0) as sim:
        cid = sim.client
        assert pb.isConnected(physicsClientId=cid)
        assert pb.getPhysicsEngineParameters(physicsClientId=cid)["fixedTimeStep"] == (
            pytest.approx(1.0 / 240.0)
        )
    assert not sim.connected
    assert not pb.isConnected(physicsClientId=cid)
    with pytest.raises(RuntimeError):
        _ = sim.client


def test_push_directions() -> None:
    ang = push_directions(16)
    assert ang.shape == (16,)
    assert ang[1] - ang[0] == pytest.approx(math.pi / 8)
    np.testing.assert_array_equal(PushSettings(n_directions=16).directions(), ang)
    assert PushSettings(angles=np.array([[0.5, 1.0]])).angles == (0.5, 1.0)


def test_push_settings_are_checked() -> None:
    with pytest.raises(ValueError, match="application"):
        PushSettings(application="everywhere")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="ramp rates"):
        PushSettings(fine_rate=0.0)
    with pytest.raises(ValueError, match="direction"):
        PushSettings(n_directions=0).directions()


def test_keyword_overrides_equal_settings() -> None:
    """``push_test(..., field=value)`` is ``push_test(..., PushSettings(field=value))``."""
    kwargs = {"angles": [0.3], "refine": False, "settle_time": 0.05, "hold_time": 0.05}
    with PybulletSession() as sim:
        add_ground(sim, friction=0.5)
        box = add_free_box(sim, (0.2, 0.2, 0.05), 1.0, (0.0, 0.0, 0.025))
        q = [0.0, 0.0, 0.025, 0.0, 0.0, 0.0, 1.0]
        a = push_test(box, q, ["base"], PushSettings(**kwargs))
        b = push_test(box, q, ["base"], **kwargs)
        c = push_test(box, q, ["base"], PushSettings(angles=[0.3]), refine=False,
                      settle_time=0.05, hold_time=0.05)
    assert a.forces.tolist() == b.forces.tolist() == c.forces.tolist()
    assert a.settings == b.settings == c.settings


@pytest.mark.parametrize("rpy", [(0.0, 0.0, 0.5), (0.0, math.radians(30.0), 0.0), (0.3, -1.2, 2.5)])
def test_quaternion_from_rpy_is_pybullets(rpy: tuple[float, float, float]) -> None:
    """The roll-pitch-yaw of cwslib.contact_sets.rpy_to_rotation is pybullet's Euler
    convention."""
    q = quaternion_from_rpy(*rpy)
    expected = np.asarray(pb.getQuaternionFromEuler(rpy))
    assert q[3] >= 0.0
    np.testing.assert_allclose(q * np.sign(expected[3]), expected, atol=1e-12)


def test_talos_configuration_matches_pinocchio() -> None:
    """q in pinocchio order maps to pybullet by joint name; base inertial offset handled."""
    pin = pytest.importorskip("pinocchio")
    from cwslib.robots import load_robot

    model = load_robot("talos")
    data = model.createData()
    rng = np.random.default_rng(3)
    q = pin.randomConfiguration(model, -0.3 * np.ones(model.nq), 0.3 * np.ones(model.nq))
    q[:3] = [0.1, -0.2, 1.0]
    q[3:7] = quaternion_from_rpy(*rng.uniform(-0.3, 0.3, 3))
    with PybulletSession() as sim:
        robot = SimRobot.from_urdf(sim, "talos", model=model)
        assert robot.mass == pytest.approx(pin.computeTotalMass(model), rel=1e-9)
        robot.reset(q)
        q_back = robot.configuration()
        np.testing.assert_allclose(q_back[7:], q[7:], atol=1e-9)
        np.testing.assert_allclose(q_back[:3], q[:3], atol=1e-6)
        assert abs(abs(float(q_back[3:7] @ q[3:7])) - 1.0) < 1e-6
        np.testing.assert_allclose(robot.com(), pin.centerOfMass(model, data, q), atol=1e-5)
        pin.framesForwardKinematics(model, data, q)
        for name in ("left_sole_link", "arm_right_7_link"):
            pos, rot = robot.link_frame(name)
            oMf = data.oMf[model.getFrameId(name)]
            np.testing.assert_allclose(pos, oMf.translation, atol=1e-5)
            np.testing.assert_allclose(rot, oMf.rotation, atol=1e-5)


@pytest.fixture(scope="module")
def solo_push():
    with PybulletSession() as sim:
        add_ground(sim, friction=0.5)
        robot = SimRobot.from_urdf(sim, "solo12")
        stability = check_static_stability(robot, SOLO_STANDING, SOLO_FEET, hold_time=1.0)
        settings = PushSettings(
            n_directions=16, refine=False, ramp_rate=1.0, max_force=1.0, hold_time=0.2
        )
        res = push_test(robot, SOLO_STANDING, SOLO_FEET, settings)
        return robot.mass, stability, res


def test_solo12_statically_stable(solo_push) -> None:
    mass, stability, res = solo_push
    assert mass == pytest.approx(2.5, abs=0.01)
    assert stability.stable, stability
    assert not stability.missing_contacts
    assert max(stability.max_slip.values()) < 1e-3
    assert max(stability.max_lift.values()) < 1e-3
    assert sum(stability.normal_forces.values()) == pytest.approx(mass * G, rel=0.02)
    assert res.stability.stable


def test_solo12_push_forces_finite_positive(solo_push) -> None:
    mass, _, res = solo_push
    forces = res.forces
    assert forces.shape == (16,)
    assert np.all(np.isfinite(forces))
    assert np.all(forces > 0.0)
    # on mu = 0.5 the whole robot cannot resist more than mu m g (plus detection slack), and
    # the nominal stance tips only beyond ~0.8 m g: every direction fails by slipping
    assert np.all(res.normalized_forces < 0.5 * 1.05)
    assert np.all(res.normalized_forces > 0.3)
    assert {r.mode for r in res.results} == {"slip"}
    assert {r.contact for r in res.results} <= set(SOLO_FEET)
    assert res.weakest is not None and res.min_force == pytest.approx(res.weakest.force)
    summary = res.summary()
    assert summary["stable"] and len(summary["forces"]) == 16


def test_solo_foot_radius_is_the_pybullet_foot() -> None:
    """The configured Solo-12 foot radius (17 mm) is the support distance of pybullet's foot
    hull (plus collision margin) below the foot frame, measured against a plane."""
    with PybulletSession() as sim:
        ground = add_ground(sim)
        robot = SimRobot.from_urdf(sim, "solo12")
        pos, R = robot.link_frame("FL_FOOT")
        for tilt in (0.0, 0.3, -0.3):  # about the foot's y axis: stays on the round rim
            q = np.array(SOLO_STANDING)
            q[2] = 1.0
            q[3:7] = quaternion_from_rpy(0.0, tilt, 0.0)
            robot.reset(q)
            pos, R = robot.link_frame("FL_FOOT")
            group = robot.rigid_group("FL_FOOT")
            assert robot.resolve_link("FL_LOWER_LEG") in group
            d = min(
                p[8]
                for li in group
                for p in pb.getClosestPoints(robot.body_id, ground, 2.0, linkIndexA=li,
                                             physicsClientId=sim.client)
            )
            assert pos[2] - d == pytest.approx(0.017, abs=1e-3)
