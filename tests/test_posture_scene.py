"""The posture problem as a pybullet scene (cwslib.posture.scene): optimized postures of the
pipeline stand still, the model's contact points are where pybullet touches, and sole boxes make
TALOS's simulated foot the flat sole of the model."""

from __future__ import annotations

import pytest

pb = pytest.importorskip("pybullet")

from cwslib.posture import (  # noqa: E402
    box_collision_urdf,
    contact_report,
    optimize_posture,
    posture_scene,
)
from cwslib.sim import PybulletSession, SimRobot, add_ground, check_static_stability  # noqa: E402

G = 9.81


def _posture_case(case: str):
    """Problem, optimized result, case config of the pipeline's default case."""
    from conftest import hydra_config

    from experiments.config import validate
    from experiments.posture import build_problem

    cfg = validate(hydra_config("posture"))
    problem = build_problem(case, cfg)
    res = optimize_posture(problem, facet_relaxation=cfg.nlp.facet_relaxation)
    return problem, res, getattr(cfg, case)


@pytest.fixture(scope="module", params=["humanoid", "quadruped"])
def settled(request):
    """Optimized posture of each default case, settled and held 1 s in pybullet."""
    from experiments.posture import slabs

    problem, res, ccfg = _posture_case(request.param)
    terrain = ccfg.terrain
    normals = [n for n, c in zip(res.contact_normals, problem.contacts, strict=True)
               if c.is_facet_search]
    with PybulletSession() as sim:
        scene = posture_scene(sim, problem, ccfg.robot.sim_urdf(), res.q,
                              ground_mu=terrain.ground_mu, slabs=slabs(problem, terrain))
        stability = check_static_stability(scene.robot, res.q,
                                           [c.frame for c in problem.contacts], hold_time=1.0)
        report = contact_report(scene, problem, res.q, normals)
    return request.param, problem, scene, stability, report


def test_optimized_posture_stands_for_one_second(settled) -> None:
    """The optimized posture, joints held stiffly, keeps every contact for 1 s (no push)."""
    case, problem, scene, stability, _ = settled
    assert not scene.penetrations, scene.penetrations  # nothing digs into the terrain
    assert stability.stable, stability
    assert not stability.missing_contacts
    assert max(stability.max_slip.values()) < 5e-3
    assert max(stability.max_lift.values()) < 1e-3
    # the supports carry the weight (pybullet's normal forces, up to the hand's share of a
    # horizontal/vertical split)
    total = sum(stability.normal_forces.values())
    assert total == pytest.approx(problem.mass * G, rel=0.1)


def test_model_contact_points_are_where_pybullet_touches(settled) -> None:
    """Every model contact point (radius offsets, sole corners, fingertips) lies on the
    surface where pybullet's collision geometry touches: within 1.5 mm along the normal
    (1 mm of it is pybullet's collision margin). Along the surface the touching points are
    within 2 mm of a sole corner, within 1 cm of a round foot's point (Solo's foot mesh is a
    faceted sphere: the touching vertex is up to ~7 mm from the ideal sphere's point), and
    within the fingertips' +-7 cm spread about the hand's point."""
    case, problem, _, _, report = settled
    for spec, row in zip(problem.contacts, report, strict=True):
        assert row["n_points"] >= 1, row
        assert row["normal_offset_m"] < 1.5e-3, row
        if spec.role == "hand":
            limit = 0.07
        elif len(spec.points) > 1:
            limit = 2e-3
        else:
            limit = 0.01
        assert row["tangential_offset_m"] < limit, row


def test_box_collision_urdf_makes_a_flat_sole(tmp_path) -> None:
    """TALOS with sole boxes rests on the four corners of its soles."""
    from cwslib.robots import robot_urdf_path

    urdf = box_collision_urdf(robot_urdf_path("talos"),
                              {"leg_left_6_link": ([0.2, 0.12, 0.01], [-0.005, 0.0, -0.102])})
    with PybulletSession() as sim:
        ground = add_ground(sim)
        robot = SimRobot.from_urdf(sim, urdf)
        q = robot.configuration()
        q[:3] = [0.0, 0.0, 1.2]
        robot.reset(q)
        li = robot.resolve_link("leg_left_6_link")
        pos, R = robot.link_frame("left_sole_link")
        pts = pb.getClosestPoints(robot.body_id, ground, 5.0, linkIndexA=li,
                                  physicsClientId=sim.client)
        assert min(p[8] for p in pts) == pytest.approx(pos[2], abs=1e-4)  # box bottom = sole
        with pytest.raises(ValueError, match="not in"):
            box_collision_urdf(robot_urdf_path("talos"), {"no_such_link": ([1, 1, 1], [0, 0, 0])})


def test_scene_names_load_pybullet_on_first_use() -> None:
    """``import cwslib.posture`` leaves pybullet out; the scene names load it when used."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, cwslib.posture as P; assert 'pybullet' not in sys.modules; "
            "assert P.posture_scene.__module__ == 'cwslib.posture.scene'; "
            "assert 'pybullet' in sys.modules")
    root = str(Path(__file__).resolve().parents[1])
    subprocess.run([sys.executable, "-c", code], check=True, cwd=root,
                   env=dict(os.environ, PYTHONPATH=root))
