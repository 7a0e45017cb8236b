"""experiments/scenes: the meshcat scene of every pipeline, from the committed tables, sent to a
recording viewer (objects, poses and animation keyframes), and the command line around them.
"""

from __future__ import annotations

import json
import socket
import urllib.request
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("meshcat")

from view_recording import RecordingViewer, keyframes  # noqa: E402

from experiments import view  # noqa: E402
from experiments.scenes import PIPELINES, scene_module  # noqa: E402
from experiments.scenes.common import Timeline, start_server  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _tables(pipeline: str) -> Path:
    tables = RESULTS / pipeline / "tables"
    if not tables.is_dir():
        pytest.skip(f"no committed tables for {pipeline}")
    return tables


def _build(pipeline: str, case: str, show: str | None = None) -> tuple[dict, dict, Timeline]:
    viewer, timeline = RecordingViewer(), Timeline()
    scene_module(pipeline).build(viewer, _tables(pipeline), case, show, timeline)
    timeline.send(viewer)
    return viewer.log, (keyframes(viewer.log) if viewer.log["animations"] else {}), timeline


def _at(track: list, frame: int) -> list[float]:
    return dict(track)[frame]


def _fk_check(keys: dict, root: str, model, vmodel, q: np.ndarray, frame: int) -> None:  # noqa: ANN001
    data, vdata = model.createData(), vmodel.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, vmodel, vdata)
    for k, g in enumerate(vmodel.geometryObjects):
        track = keys[f"{root}/visuals/{g.name}"]
        np.testing.assert_allclose(_at(track["position"], frame), vdata.oMg[k].translation,
                                   atol=1e-9)


# ----------------------------------------------------------------------------- scenes
def test_walls_robot_contacts_forces_through_the_knots():
    from experiments.plots.render import robot_urdf
    from experiments.scenes import walls
    from experiments.scenes.common import robot_models

    log, keys, timeline = _build("walls", "optimized")
    tables = _tables("walls")
    model, _, vmodel = robot_models(robot_urdf("talos"))
    Q = walls.configs(pd.read_csv(tables / "joints_optimized.csv"))
    t = pd.read_csv(tables / "knots_optimized.csv")["t"].to_numpy(float)
    for k in (0, len(t) // 2, len(t) - 1):
        _fk_check(keys, "walls/optimized/robot", model, vmodel, Q[k], round(t[k] * timeline.fps))
    assert {"walls/scene/left_wall", "walls/scene/right_wall"} <= set(log["objects"])
    contacts = pd.read_csv(tables / "contacts_optimized.csv")
    c0 = contacts[contacts["knot"] == 0].reset_index(drop=True)
    for j, r in c0.iterrows():
        p = log["transforms"][f"walls/optimized/contacts/{j}"][:3, 3]
        np.testing.assert_allclose(p, r[["px", "py", "pz"]].to_numpy(float))
        assert f"walls/optimized/forces/{j}/shaft" in log["objects"]
    forces = pd.read_csv(tables / "forces_optimized.csv")
    f0 = forces[forces["knot"] == 0].iloc[0][["fx", "fy", "fz"]].to_numpy(float)
    scale = _at(keys["walls/optimized/forces/0"]["scale"], 0)
    w = pd.read_csv(tables / "knots_optimized.csv")["w_fz"].iloc[0]
    assert scale[1] == pytest.approx(0.5 * np.linalg.norm(f0) / w)
    assert timeline.duration == pytest.approx(t[-1], abs=1 / timeline.fps)
    assert log["properties"][("walls/optimized", "visible")] is True


def test_walls_both_phases_switchable():
    from experiments.scenes import walls

    assert walls.cases(_tables("walls"))[0] == "both"
    log, keys, _ = _build("walls", "both")
    assert log["properties"][("walls/optimized", "visible")] is True
    assert log["properties"][("walls/initial", "visible")] is False
    assert any(k.startswith("walls/initial/robot/") for k in keys)


def test_grasp_arm_robot_cylinder_contacts():
    from experiments.scenes import grasp_arm

    log, keys, timeline = _build("grasp_arm", "grasp")
    tables = _tables("grasp_arm")
    models = grasp_arm.arm_hand_models(json.loads((tables / "robot.json").read_text()))
    qs = grasp_arm.configurations(models[0], pd.read_csv(tables / "joints.csv"))
    its = list(qs)
    for k in (0, len(its) - 1):
        _fk_check(keys, "grasp_arm/robot", models[0], models[2], qs[its[k]],
                  round(k * grasp_arm.SECONDS_PER_ITERATION * timeline.fps))
    assert "grasp_arm/object" in log["objects"]
    contacts = pd.read_csv(tables / "contacts.csv")
    last = contacts[contacts["iteration"] == its[-1]].reset_index(drop=True)
    for j, r in last.iterrows():
        np.testing.assert_allclose(log["transforms"][f"grasp_arm/contacts/{j}"][:3, 3],
                                   r[["px", "py", "pz"]].to_numpy(float))
        cone = log["transforms"][f"grasp_arm/cones/{j}"]
        np.testing.assert_allclose(cone[:3, 1], -r[["nx", "ny", "nz"]].to_numpy(float),
                                   atol=1e-9)  # opening outside the object
    # the fingertip contacts sit on the tips of the posed hand (forward kinematics)
    tips = json.loads((tables / "robot.json").read_text())["tips"]
    data = models[0].createData()
    pin.framesForwardKinematics(models[0], data, qs[its[-1]])
    P = np.array([data.oMf[models[0].getFrameId(t)].translation for t in tips])
    assert np.min(np.linalg.norm(P[:, None] - last[["px", "py", "pz"]].to_numpy()[None],
                                 axis=2), axis=1).max() < 0.02


def test_posture_animation_from_initial_to_shown(tmp_path):
    from test_view import write_tables

    from experiments.scenes import posture

    tables = tmp_path / "tables"
    qs = write_tables(tables)
    viewer, timeline = RecordingViewer(), Timeline()
    posture.build(viewer, tables, "quadruped", None, timeline)
    timeline.send(viewer)
    keys = keyframes(viewer.log)
    model, _, vmodel = posture.robot_models("solo12")
    end = round(posture.SECONDS_PER_POSTURE * timeline.fps)
    _fk_check(keys, "quadruped/optimized/robot", model, vmodel, qs["initial"], 0)
    _fk_check(keys, "quadruped/optimized/robot", model, vmodel, qs["optimized"], end)


def _force_rows(posture: str, shift: float) -> list[dict]:
    feet = ((0.2, 0.15), (0.2, -0.15), (-0.2, 0.15), (-0.2, -0.15))
    return [{"posture": posture, "contact": i, "label": f"foot{i}", "px": x, "py": y,
             "pz": 0.01 * i, "fx": shift + i, "fy": -2.0 * i, "fz": 6.0 + i}
            for i, (x, y) in enumerate(feet)]


def test_posture_planned_forces_are_arrows_at_their_points(tmp_path):
    """Every row of <case>_forces.csv is an arrow from its point along its force, all with the
    same length per newton (0.3 scene sizes per body weight)."""
    from test_view import write_tables

    from experiments.scenes import posture

    tables = tmp_path / "tables"
    write_tables(tables)
    forces = pd.DataFrame(_force_rows("initial", 0.0) + _force_rows("optimized", 3.0))
    forces.to_csv(tables / "quadruped_forces.csv", index=False)
    viewer, timeline = RecordingViewer(), Timeline()
    line = posture.build(viewer, tables, "quadruped", None, timeline)
    assert "planned forces" in line
    log = viewer.log
    per_newton = []
    for posture_name, rows in forces.groupby("posture"):
        for _, r in rows.iterrows():
            node = f"quadruped/{posture_name}/forces/{int(r['contact'])}"
            assert {f"{node}/shaft", f"{node}/head"} <= set(log["objects"])
            T = log["transforms"][node]
            np.testing.assert_allclose(T[:3, 3], r[["px", "py", "pz"]].to_numpy(float))
            f = r[["fx", "fy", "fz"]].to_numpy(float)
            np.testing.assert_allclose(np.cross(T[:3, 1], f), 0.0, atol=1e-9)
            assert T[:3, 1] @ f > 0
            per_newton.append(np.linalg.norm(T[:3, 1]) / np.linalg.norm(f))
    assert np.allclose(per_newton, per_newton[0])
    model, _, _ = posture.robot_models("solo12")
    weight = 9.81 * sum(i.mass for i in model.inertias)
    size = posture._scene_size(posture.load_case(tables, "quadruped"))
    assert per_newton[0] == pytest.approx(0.3 * size / weight)


def test_posture_committed_forces_are_drawn():
    """The committed quadruped scene draws one arrow per planned force of each posture."""
    tables = _tables("posture")
    if not (tables / "quadruped_forces.csv").is_file():
        pytest.skip("no committed forces table")
    log, _, _ = _build("posture", "quadruped")
    forces = pd.read_csv(tables / "quadruped_forces.csv")
    for _, r in forces.iterrows():
        node = f"quadruped/{r['posture']}/forces/{int(r['contact'])}"
        np.testing.assert_allclose(log["transforms"][node][:3, 3],
                                   r[["px", "py", "pz"]].to_numpy(float))


def test_grasp_object_and_contacts_per_iteration():
    from experiments.scenes import grasp

    tables = _tables("grasp")
    case = grasp.cases(tables)[0]
    assert not case.startswith("force_closure_")
    log, keys, timeline = _build("grasp", case)
    obj, _ = log["objects"][f"grasp/{case}/object"]
    meshes = pd.read_csv(tables / "meshes.csv.gz")
    assert len(obj.vertices) == 3 * int((meshes["object"] == grasp.object_of(case, list(
        meshes["object"].unique()))).sum())
    contacts = pd.read_csv(tables / f"{case}_contacts.csv")
    its = sorted(contacts["iteration"].unique())
    for k in (0, len(its) - 1):
        r = contacts[contacts["iteration"] == its[k]].iloc[0]
        frame = round(k * grasp.SECONDS_PER_ITERATION * timeline.fps)
        np.testing.assert_allclose(_at(keys[f"grasp/{case}/contacts/0"]["position"], frame),
                                   r[["px", "py", "pz"]].to_numpy(float))


def test_walking_soles_plans_and_net_force():
    from experiments.scenes import walking

    tables = _tables("walking")
    log, keys, timeline = _build("walking", "flat", "zmp")
    steps = pd.read_csv(tables / "flat_footsteps.csv")
    assert sum(k.startswith("walking/flat/soles/") for k in log["objects"]) == len(steps)
    assert log["properties"][("walking/flat/zmp", "visible")] is True
    assert log["properties"][("walking/flat/cws_polytope", "visible")] is False
    plan = pd.read_csv(tables / "flat_zmp.csv")
    k = len(plan) // 2
    frame = round(plan["t"].iloc[k] * timeline.fps)
    np.testing.assert_allclose(_at(keys["walking/flat/zmp/com"]["position"], frame),
                               plan.loc[k, ["com_x", "com_y", "com_z"]].to_numpy(float))
    f = walking.net_force(plan)[k]
    assert _at(keys["walking/flat/zmp/force"]["scale"], frame)[1] == pytest.approx(
        0.5 * np.linalg.norm(f) / 9.81)


def test_reachability_cloud_and_robot_at_target():
    from experiments.scenes import grasp_reachability as gr

    tables = _tables("grasp_reachability")
    case = gr.cases(tables)[0]
    log, _, _ = _build("grasp_reachability", case)
    cloud, _ = log["objects"]["grasp_reachability/targets"]
    targets = pd.read_csv(tables / "targets.csv")
    assert cloud.position.shape == (3, len(targets))
    row = targets[targets["target"] == int(case)].iloc[0]
    assert row["status"] == "reachable"
    robot = json.loads((tables / "robot.json").read_text())
    model, _, vmodel = gr._models(robot)
    q = row[[f"q_{k}" for k in range(6)]].to_numpy(float)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    ee = data.oMf[model.getFrameId(robot["ee_frame"])].translation
    np.testing.assert_allclose(ee, row[["x", "y", "z"]].to_numpy(float), atol=1e-4)
    meshes = [k for k in log["transforms"] if k.startswith("grasp_reachability/robot/visuals/")]
    assert len(meshes) == len(vmodel.geometryObjects) and log["sent"]  # DAE meshes: sent


def test_lyapunov_block_and_pushers_along_a_run():
    tables = _tables("lyapunov")
    log, keys, timeline = _build("lyapunov", "events:0")
    traj = pd.read_csv(tables / "trajectories.csv.gz")
    d = traj[(traj["simulator"] == "events") & (traj["run"] == 0)].sort_values("t")
    k = len(d) // 2
    frame = round(d["t"].iloc[k] * timeline.fps)
    assert _at(keys["lyapunov/block"]["position"], frame)[0] == pytest.approx(d["x0"].iloc[k])
    assert _at(keys["lyapunov/pusher_1"]["position"], frame)[0] < d["x1"].iloc[k]
    assert _at(keys["lyapunov/pusher_2"]["position"], frame)[0] > d["x2"].iloc[k]


# ----------------------------------------------------------------------------- CLI
def test_list_names_every_pipeline(capsys):
    assert view.main(["--list"]) == 0
    out = capsys.readouterr().out
    for p in PIPELINES:
        assert f"{p}: " in out
    assert "--case: both, optimized, initial" in out


@pytest.mark.parametrize("argv, expected", [
    (["postur"], "viewable: walls, grasp_arm, posture"),
    (["walls", "--case", "bogus"], "have both, optimized, initial"),
    (["walking", "--show", "bogus"], "have cws_polytope, cws_ellipsoid, zmp"),
    (["walls", "--posture", "initial"], "--posture is for the posture pipeline"),
    (["walls", "--frobnicate"], "unrecognized arguments: --frobnicate"),
    (["lyapunov", "--case", "events:99999"], "events:0"),
])
def test_bad_command_lines_are_one_line_errors(argv, expected, capsys):
    assert view.main(argv + ["--no-wait"], lambda url: RecordingViewer()) == 2
    err = capsys.readouterr().err
    assert expected in err and err.count("\n") == 1, err


def test_html_page_is_self_contained(tmp_path, capsys):
    out = tmp_path / "lyapunov.html"
    assert view.main(["lyapunov", "--case", "events:1", "--html", str(out)]) == 0
    page = out.read_text()
    assert "new MeshCat.Viewer" in page and "http" not in page.split("<script>")[0]
    assert page.count("data:application/octet-binary;base64,") > 5
    assert "animation" in capsys.readouterr().out


def test_server_listens_on_the_given_host_only():
    proc, zmq_url, web_url = start_server("127.0.0.1")
    try:
        assert zmq_url.startswith("tcp://127.0.0.1:") and web_url.startswith("http://127.0.0.1:")
        port = int(web_url.split(":")[2].split("/")[0])
        with urllib.request.urlopen(web_url, timeout=10) as r:
            assert r.status == 200
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as u:
            u.connect(("10.255.255.255", 1))  # no packet sent: picks the outward interface
            other = u.getsockname()[0]
        if other.startswith("127.") or other == "0.0.0.0":
            pytest.skip("no address other than loopback to probe")
        with socket.socket() as s, pytest.raises(OSError):
            s.settimeout(2)
            s.connect((other, port))
    finally:
        proc.kill()
        proc.wait()
