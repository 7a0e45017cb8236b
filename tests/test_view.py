"""experiments/view.py: the meshcat scene of a committed posture, built without a browser.

A recording viewer (the ``viewer[path].set_object / set_transform / set_property`` interface of
``meshcat.Visualizer``) receives the scene; the test checks the objects and their poses
against pinocchio's forward kinematics of the configuration in the joints table.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pin = pytest.importorskip("pinocchio")
pytest.importorskip("meshcat")

from view_recording import URL, RecordingViewer  # noqa: E402

from experiments import view  # noqa: E402
from experiments.plots.render import configurations  # noqa: E402
from experiments.posture import joint_rows  # noqa: E402


def _configuration(model, dx: float) -> np.ndarray:  # noqa: ANN001
    q = pin.neutral(model)
    q[:3] = [dx, 0.02, 0.3]
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.05, -0.1, 0.3)).coeffs()
    q[7:] = np.linspace(-0.6, 0.6, model.nq - 7)
    return q


def write_tables(tables: Path) -> dict[str, np.ndarray]:
    """A Solo-12 case with two postures: joints, contacts, support, CoM, one stone."""
    tables.mkdir(parents=True, exist_ok=True)
    model, _, _ = view.robot_models("solo12")
    qs = {"initial": _configuration(model, 0.0), "optimized": _configuration(model, 0.05)}
    joints, contacts, support, com = [], [], [], []
    for posture, q in qs.items():
        joints += joint_rows(model, q, posture)
        for i, (x, y) in enumerate(((0.2, 0.15), (0.2, -0.15), (-0.2, 0.15), (-0.2, -0.15))):
            n = np.array([0.0, 0.6, 0.8]) if i == 0 else np.array([0.0, 0.0, 1.0])
            contacts.append({"posture": posture, "contact": i, "px": x, "py": y, "pz": 0.0,
                             "nx": n[0], "ny": n[1], "nz": n[2], "mu": 0.8, "max_force": None})
        support += [{"posture": posture, "vertex": k, "x": x, "y": y} for k, (x, y) in
                    enumerate(((-0.2, -0.15), (0.2, -0.15), (0.2, 0.15), (-0.2, 0.15)))]
        com.append({"posture": posture, "x": q[0], "y": q[1], "z": 0.25, "margin_m": 0.1,
                    "certified_eps_m": 0.1})
    stone = [{"body": "stone_0", "vertex": k, "x": x, "y": y, "z": z} for k, (x, y, z) in
             enumerate((x, y, z) for x in (0.15, 0.25) for y in (0.1, 0.2) for z in (0, 0.05))]
    for name, rows in (("joints", joints), ("contacts", contacts), ("support", support),
                       ("com", com), ("terrain", stone)):
        pd.DataFrame(rows).to_csv(tables / f"quadruped_{name}.csv", index=False)
    pd.DataFrame([{"case": "quadruped", "robot": "solo12"}]).to_csv(tables / "cases.csv",
                                                                     index=False)
    return qs


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    tables = tmp_path_factory.mktemp("view") / "tables"
    qs = write_tables(tables)
    viewer = RecordingViewer()
    case = view.load_case(tables, "quadruped")
    vizs = view.build_scene(viewer, case, "quadruped")
    return qs, viewer.log, vizs, tables


def test_joints_table_round_trip(scene):
    qs, _, _, tables = scene
    back = configurations(pd.read_csv(tables / "quadruped_joints.csv"))
    assert list(back) == ["initial", "optimized"]
    for posture, q in qs.items():
        np.testing.assert_array_equal(back[posture], q)


def test_robot_meshes_posed_by_forward_kinematics(scene):
    qs, log, vizs, _ = scene
    model, _, vmodel = view.robot_models("solo12")
    data, vdata = model.createData(), vmodel.createData()
    assert list(vizs) == ["initial", "optimized"]
    for posture, q in qs.items():
        pin.forwardKinematics(model, data, q)
        pin.updateGeometryPlacements(model, data, vmodel, vdata)
        for k, g in enumerate(vmodel.geometryObjects):
            key = f"quadruped/{posture}/robot/visuals/{g.name}"
            assert key in log["objects"], key
            T = log["transforms"][key]
            np.testing.assert_allclose(T[:3, 3], vdata.oMg[k].translation, atol=1e-9)
            R = T[:3, :3] / np.linalg.norm(T[:3, :3], axis=0)  # meshcat's transform holds the scale
            np.testing.assert_allclose(R, vdata.oMg[k].rotation, atol=1e-9)
    base = f"quadruped/optimized/robot/visuals/{vmodel.geometryObjects[0].name}"
    assert not np.allclose(log["transforms"][base],
                           log["transforms"][base.replace("optimized", "initial")])


def test_overlays_and_visibility(scene):
    qs, log, _, tables = scene
    contacts = pd.read_csv(tables / "quadruped_contacts.csv")
    for posture in qs:
        c = contacts[contacts["posture"] == posture].reset_index(drop=True)
        for i, r in c.iterrows():
            T = log["transforms"][f"quadruped/{posture}/contacts/{i}"]
            np.testing.assert_allclose(T[:3, 3], r[["px", "py", "pz"]].to_numpy(float))
            cone = log["transforms"][f"quadruped/{posture}/cones/{i}"]
            np.testing.assert_allclose(cone[:3, 1], r[["nx", "ny", "nz"]].to_numpy(float),
                                       atol=1e-12)  # the cylinder's y axis along the normal
        support, _ = log["objects"][f"quadruped/{posture}/support"]
        np.testing.assert_allclose(support.vertices[:, :2],
                                   [[-0.2, -0.15], [0.2, -0.15], [0.2, 0.15], [-0.2, 0.15]])
        np.testing.assert_allclose(log["transforms"][f"quadruped/{posture}/com"][:3, 3],
                                   [qs[posture][0], qs[posture][1], 0.25])
        assert f"quadruped/{posture}/normals" in log["objects"]
    assert "quadruped/terrain/stone_0" in log["objects"]
    assert log["properties"][("quadruped/optimized", "visible")] is True
    assert log["properties"][("quadruped/initial", "visible")] is False


def test_main_prints_the_url(scene, capsys):
    _, _, _, tables = scene
    viewers = []

    def make(zmq_url):  # noqa: ANN001, ANN202
        viewers.append(RecordingViewer())
        return viewers[-1]

    assert view.main([str(tables.parent), "--posture", "initial", "--no-wait"], make) == 0
    assert URL in capsys.readouterr().out
    log = viewers[0].log
    assert log["properties"][("quadruped/initial", "visible")] is True


def test_main_without_joints_tables(tmp_path: Path, capsys):
    (tmp_path / "tables").mkdir()
    assert view.main([str(tmp_path), "--no-wait"], lambda url: RecordingViewer()) == 2
    assert "no <case>_joints.csv" in capsys.readouterr().err


def test_main_unknown_posture_names_the_choices(scene, capsys):
    _, _, _, tables = scene
    assert view.main([str(tables.parent), "--posture", "bogus", "--no-wait"],
                     lambda url: RecordingViewer()) == 2
    err = capsys.readouterr().err
    assert "--posture 'bogus'" in err and "initial" in err
