"""The static pages of ``python -m experiments.view ... --html`` in a real browser.

Headless Chromium (Debian's ``chromium``, software WebGL) opens the self-contained pages of the
walls, grasp_arm and posture scenes offline and takes screenshots at two animation times
(virtual time budgets); the robot must be drawn (pixels that differ from an empty meshcat
scene's screenshot above a threshold) and the two frames must differ (the animation plays).
Skipped when no chromium binary is found.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("meshcat")
pytest.importorskip("pinocchio")
Image = pytest.importorskip("PIL.Image")

from experiments import view  # noqa: E402
from experiments.scenes.common import OfflineWindow  # noqa: E402

CHROMIUM = next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(b)), None)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no chromium binary (apt install "
                                "chromium)")
SIZE = (640, 480)
TIMES_MS = (600, 2400)  # two animation times (the animation starts when the page has loaded)


def screenshot(page: Path, out: Path, budget_ms: int) -> np.ndarray:
    """RGB screenshot (h, w, 3) of ``page`` after ``budget_ms`` of virtual time."""
    subprocess.run([CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu",
                    "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
                    f"--window-size={SIZE[0]},{SIZE[1]}", f"--virtual-time-budget={budget_ms}",
                    f"--screenshot={out}", page.resolve().as_uri()],
                   check=True, capture_output=True, timeout=600)
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


def changed(a: np.ndarray, b: np.ndarray, tol: int = 40) -> float:
    """Fraction of pixels whose colours differ by more than ``tol`` (sum over channels)."""
    return float(np.mean(np.abs(a - b).sum(axis=-1) > tol))


@pytest.fixture(scope="module")
def empty(tmp_path_factory) -> np.ndarray:
    import meshcat

    folder = tmp_path_factory.mktemp("empty")
    page = folder / "empty.html"
    page.write_text(meshcat.Visualizer(window=OfflineWindow()).static_html())
    return screenshot(page, folder / "empty.png", TIMES_MS[0])


# The meshes decode in real time, not virtual time: on a loaded machine fewer of them are drawn
# by the screenshot (posture measured 0.028 of the pixels at load 5, 0.03+ idle), so the
# thresholds say "a robot is there", well above an empty scene's 0.
@pytest.mark.parametrize("argv, drawn", [
    (["walls", "--case", "optimized"], 0.08),
    (["posture", "--case", "humanoid"], 0.015),
    (["grasp_arm", "--case", "grasp"], 0.015),
])
def test_static_page_draws_and_animates(argv, drawn, empty, tmp_path, capsys):
    page = tmp_path / f"{argv[0]}.html"
    assert view.main([*argv, "--html", str(page)]) == 0
    assert "animation" in capsys.readouterr().out
    first, second = (screenshot(page, tmp_path / f"{argv[0]}_{t}.png", t) for t in TIMES_MS)
    for shot in (first, second):
        assert changed(shot, empty) > drawn  # robot (and scene) pixels over the empty scene
    assert changed(first, second) > 0.003  # the robot moved between the two times
