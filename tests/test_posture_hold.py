"""Planned contact forces and the torque-controlled hold (cwslib.posture.hold, issue 24).

A small two-contact case, pybullet the oracle: a body whose two prismatic legs press round
feet against two vertical walls (friction 0.5, a 26.6 deg cone about a horizontal normal: the
steepest facets, where only squeezing holds) stands only when the legs squeeze. Held with the
planned forces as feed-forward (``tau = g - J^T f + PD``) it stays; with the same PD and no
feed-forward it slides down the walls.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pb = pytest.importorskip("pybullet")
pin = pytest.importorskip("pinocchio")

from cwslib.contacts import Contact  # noqa: E402
from cwslib.posture.hold import (  # noqa: E402
    HoldGains,
    PlannedForces,
    equilibrium_forces,
    feedforward_hold,
)
from cwslib.sim import (  # noqa: E402
    PybulletSession,
    SimContact,
    SimRobot,
    TerrainBox,
    add_terrain,
    check_static_stability,
    quaternion_from_rpy,
)

G = 9.81
MU = 0.5
WALL_DEG = 90.0  # wall inclination from the horizontal
HALF = 0.15  # foot centre's distance from the body's centre line (m)
RADIUS = 0.02  # foot radius (m)
BODY_MASS, FOOT_MASS = 1.0, 0.05


def _squeeze_urdf(path: Path) -> Path:
    """A box body with two prismatic legs along x (axes -x and +x), sphere feet."""
    def inertia(m: float, r: float) -> str:
        i = 0.4 * m * r * r
        return f'<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/>'

    legs = ""
    for name, sign in (("left", -1), ("right", 1)):
        legs += f"""
  <link name="{name}_foot">
    <inertial><mass value="{FOOT_MASS}"/>{inertia(FOOT_MASS, RADIUS)}</inertial>
    <collision><geometry><sphere radius="{RADIUS}"/></geometry></collision>
  </link>
  <joint name="{name}_leg" type="prismatic">
    <parent link="body"/><child link="{name}_foot"/>
    <origin xyz="{sign * HALF} 0 0"/><axis xyz="{sign} 0 0"/>
    <limit lower="-0.05" upper="0.05" effort="1000" velocity="10"/>
  </joint>"""
    path.write_text(f"""<?xml version="1.0"?>
<robot name="squeezer">
  <link name="body">
    <inertial><mass value="{BODY_MASS}"/>
      <inertia ixx="0.002" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><box size="0.1 0.06 0.06"/></geometry></collision>
  </link>{legs}
</robot>
""")
    return path


def _walls(sim: PybulletSession, z0: float) -> None:
    """Two walls inclined at WALL_DEG (a V opening upwards), touching the feet at height z0."""
    t = 0.02  # wall thickness
    a = math.radians(WALL_DEG)
    for sign in (-1, 1):
        # outward unit normal of the wall face, towards the robot: (-sign sin a, 0, cos a)
        n = np.array([-sign * math.sin(a), 0.0, math.cos(a)])
        touch = np.array([sign * (HALF + RADIUS * math.sin(a)), 0.0, z0 - RADIUS * math.cos(a)])
        centre = touch - 0.5 * t * n
        quat = quaternion_from_rpy(0.0, sign * (math.pi / 2 - a), 0.0)  # box x axis on -+n
        add_terrain(sim, TerrainBox((t, 0.2, 0.4), tuple(centre), tuple(quat), friction=MU))


def _contacts(z0: float) -> list[Contact]:
    a = math.radians(WALL_DEG)
    out = []
    for sign in (-1, 1):
        n = np.array([-sign * math.sin(a), 0.0, math.cos(a)])
        p = np.array([sign * HALF, 0.0, z0]) - RADIUS * n
        out.append(Contact(p, n, MU, 8))
    return out


@pytest.fixture(scope="module")
def squeezer(tmp_path_factory) -> tuple[Path, pin.Model, np.ndarray, list[Contact]]:
    urdf = _squeeze_urdf(tmp_path_factory.mktemp("squeeze") / "squeezer.urdf")
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    z0 = 0.5
    q = np.array([0.0, 0.0, z0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    return urdf, model, q, _contacts(z0)


def _hold(urdf: Path, model: pin.Model, q: np.ndarray, hold) -> object:  # noqa: ANN001
    with PybulletSession(time_step=1e-3) as sim:
        _walls(sim, float(q[2]))
        robot = SimRobot.from_urdf(sim, urdf, model=model)
        return check_static_stability(
            robot, q, [SimContact("left_foot"), SimContact("right_foot")], settle_time=0.3,
            hold_time=1.0, snap=False, hold=hold)


def test_planned_forces_balance_gravity_inside_the_cones(squeezer):
    _, model, q, contacts = squeezer
    mass = float(sum(i.mass for i in model.inertias))
    com = pin.centerOfMass(model, model.createData(), q)
    f = equilibrium_forces(contacts, mass, com)
    np.testing.assert_allclose(f.sum(axis=0), [0.0, 0.0, mass * G], atol=1e-6)
    moment = sum(np.cross(c.position - com, fi) for c, fi in zip(contacts, f, strict=True))
    np.testing.assert_allclose(moment, 0.0, atol=1e-6)
    for c, fi in zip(contacts, f, strict=True):
        fn = fi @ c.normal
        ft = np.linalg.norm(fi - fn * c.normal)
        assert fn > 0 and ft <= MU * fn + 1e-9
    # no wall alone can carry any weight: the legs squeeze (opposite horizontal forces) by
    # more than the friction cone's upper edge needs, (m g / 2) tan(90 - 26.6 deg) = m g
    need = 0.5 * mass * G * math.tan(math.radians(WALL_DEG) - math.atan(MU))
    assert f[0, 0] > need > 0 and f[1, 0] < -need


def test_feedforward_torques_are_the_leg_forces(squeezer):
    """Horizontal prismatic legs, no gravity load: the joint force is minus the foot force
    along the joint axis (closed form of J^T f)."""
    _, model, q, contacts = squeezer
    mass = float(sum(i.mass for i in model.inertias))
    f = equilibrium_forces(contacts, mass, pin.centerOfMass(model, model.createData(), q))
    planned = PlannedForces(("left", "right"), ("left_foot", "right_foot"),
                            np.array([c.position for c in contacts]), f)
    hold = feedforward_hold(model, q, planned, 1e-3)
    np.testing.assert_allclose(hold.feedforward, [f[0, 0], -f[1, 0]], rtol=1e-9)
    assert hold.residual < 1e-9  # the free-flyer rows balance


def test_feedforward_holds_a_squeezing_stance_pure_pd_does_not(squeezer):
    urdf, model, q, contacts = squeezer
    mass = float(sum(i.mass for i in model.inertias))
    f = equilibrium_forces(contacts, mass, pin.centerOfMass(model, model.createData(), q))
    planned = PlannedForces(("left", "right"), ("left_foot", "right_foot"),
                            np.array([c.position for c in contacts]), f)
    gains = HoldGains()
    held = _hold(urdf, model, q, feedforward_hold(model, q, planned, 1e-3, gains))
    assert held.stable, (held.mode, held.failed_contact, held.max_slip)
    assert max(held.max_slip.values()) < 1e-3
    pd_only = _hold(urdf, model, q, feedforward_hold(model, q, None, 1e-3, gains))
    assert not pd_only.stable
    assert pd_only.mode in ("slip", "no_contact", "fall")


def test_gains_keep_the_explicit_pd_stable():
    """The stiffest mode of ``M^-1 Kp`` is ``stiffness / dt`` at most and the damping mode
    ``2 zeta w dt rho <= 1``, on a random SPD inertia."""
    rng = np.random.default_rng(0)
    A = rng.normal(size=(9, 9))
    M = A @ A.T + 9 * np.eye(9)
    g = HoldGains(stiffness=0.6, damping=0.5)
    dt = 1e-3
    kp, kd = g.gains(M, dt)
    Minv = np.linalg.inv(M)[6:, 6:]
    w_max = math.sqrt(np.max(np.linalg.eigvals(Minv @ np.diag(kp)).real))
    assert w_max * dt <= 0.6 + 1e-9
    assert np.max(np.linalg.eigvals(Minv @ np.diag(kd)).real) * dt <= 1.0 + 1e-9


@pytest.mark.parametrize("bad", [{"stiffness": 0.0}, {"stiffness": 2.5}, {"damping": -1.0}])
def test_hold_gains_are_checked(bad):
    from cwslib.settings import SettingError

    with pytest.raises(SettingError):
        HoldGains(**bad)


def test_push_metrics_judge_the_worst_direction():
    """The worst-direction row compares the minima (here 4 -> 6 N, x1.5) although two
    directions got worse; the every-direction count reports those."""
    from experiments.posture import push_metrics

    angles = np.array([0.0, 90.0, 180.0, 270.0])
    m = push_metrics({"initial": np.array([10.0, 4.0, 9.0, 8.0]),
                      "optimized": np.array([6.0, 12.0, 7.0, 20.0])}, angles)
    assert m["push_initial_worst_n"] == 4.0 and m["push_initial_worst_direction_deg"] == 90.0
    assert m["push_optimized_worst_n"] == 6.0 and m["push_optimized_worst_direction_deg"] == 0.0
    assert m["push_worst_ratio"] == pytest.approx(1.5)
    assert m["push_directions_worse"] == 2
    fell = push_metrics({"initial": np.zeros(4), "optimized": np.ones(4)}, angles)
    assert "push_worst_ratio" not in fell
