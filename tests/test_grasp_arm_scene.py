"""The grasp_arm meshcat scene's fingertip forces, sent to a recording viewer from the
committed tables: one arrow per contact, from the contact point along the planned force of
``contacts.csv`` (``fx, fy, fz``), ``FORCE_SCALE`` m per N long, in every animation frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pinocchio")
pytest.importorskip("meshcat")

from view_recording import RecordingViewer, keyframes  # noqa: E402

from experiments.scenes import grasp_arm  # noqa: E402
from experiments.scenes.common import Timeline  # noqa: E402

TABLES = Path(__file__).resolve().parents[1] / "results" / "grasp_arm" / "tables"


def _length_and_direction(T: np.ndarray) -> tuple[float, np.ndarray]:
    y = np.asarray(T)[:3, 1]  # the unit arrow's y axis, scaled by its length
    return float(np.linalg.norm(y)), y / max(np.linalg.norm(y), 1e-12)


def test_fingertip_forces_are_arrows_through_the_iterations():
    if not (TABLES / "contacts.csv").exists():
        pytest.skip("no committed grasp_arm tables")
    contacts = pd.read_csv(TABLES / "contacts.csv")
    assert {"fx", "fy", "fz"} <= set(contacts.columns)
    viewer, timeline = RecordingViewer(), Timeline()
    line = grasp_arm.build(viewer, TABLES, "grasp", None, timeline)
    timeline.send(viewer)
    assert "planned fingertip forces as arrows" in line, line
    log = viewer.log
    its = sorted(contacts["iteration"].unique())
    last = contacts[contacts["iteration"] == its[-1]].reset_index(drop=True)
    for j, r in last.iterrows():  # the static pose: the last iteration
        f = r[["fx", "fy", "fz"]].to_numpy(float)
        T = log["transforms"][f"grasp_arm/forces/{j}"]
        np.testing.assert_allclose(T[:3, 3], r[["px", "py", "pz"]].to_numpy(float), atol=1e-12)
        length, direction = _length_and_direction(T)
        assert length == pytest.approx(grasp_arm.FORCE_SCALE * np.linalg.norm(f), rel=1e-9)
        np.testing.assert_allclose(direction, f / np.linalg.norm(f), atol=1e-9)
        assert f @ r[["nx", "ny", "nz"]].to_numpy(float) > 0  # pressing into the object
    keys = keyframes(log)
    first = contacts[contacts["iteration"] == its[0]].reset_index(drop=True)
    for j, r in first.iterrows():  # animation frame 0: the first iteration's forces
        track = keys[f"grasp_arm/forces/{j}"]
        pos = dict(track["position"])[0]
        np.testing.assert_allclose(pos, r[["px", "py", "pz"]].to_numpy(float), atol=1e-9)
