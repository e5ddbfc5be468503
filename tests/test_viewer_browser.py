"""The viewer in a real browser: headless Chromium renders the page (WebGL in software) and
the pictures are compared. Three viewers are served and shot at once (about 15 s): the
robot hidden (the empty scene), the robot at home, and the robot at another q.

"Drawn": in the 3-D area (left of the control panel, below the notice Chromium's software
WebGL raises), at least MIN_PIXELS pixels differ from the empty scene by more than
THRESHOLD in some channel, and the grey-level spread differs. "Changed": as many differ
between the two configurations."""

from __future__ import annotations

import os

import numpy as np
import pytest

import kinchain

pytest.importorskip("viser")
pytest.importorskip("trimesh")
Image = pytest.importorskip("PIL.Image")

from kinchain.viewer.screenshot import chromium, screenshots  # noqa: E402

pytestmark = [
    pytest.mark.skipif(chromium() is None, reason="no chromium on PATH (.ci/run installs it)"),
    pytest.mark.skipif(
        "libasan" in os.environ.get("LD_PRELOAD", ""),
        reason="under tools/asan.sh the sanitizer runtime is preloaded into Chromium too "
        "(minutes a page); the page runs none of kinchain's C",
    ),
]

AREA = (slice(160, 600), slice(0, 455))  # rows, columns of the 3-D view at 800 x 600
THRESHOLD, MIN_PIXELS = 40, 400


def pixels(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)[AREA]


def differing(a: np.ndarray, b: np.ndarray) -> int:
    return int((np.abs(a - b).max(axis=-1) > THRESHOLD).sum())


def test_the_robot_is_drawn_and_another_q_draws_another_picture(tmp_path):
    robot = kinchain.load("minibot7r")
    q = np.deg2rad([20.0, -30.0, 40.0, 60.0, -20.0, 45.0, 10.0])
    viewers = [kinchain.view(robot), kinchain.view(robot), kinchain.view(robot, q)]
    try:
        for handle in [*viewers[0].frames, viewers[0].target]:  # the empty scene
            handle.visible = False
        paths = [tmp_path / f"{name}.png" for name in ("empty", "home", "q")]
        # a limit on the wait, not a speed figure: on a busy machine Chromium takes minutes
        screenshots([v.url for v in viewers], paths, timeout=300)
    finally:
        for v in viewers:
            v.close()
    empty, home, other = (pixels(p) for p in paths)
    assert differing(home, empty) > MIN_PIXELS, "the robot at home is not drawn"
    assert differing(other, empty) > MIN_PIXELS, "the robot at q is not drawn"
    assert abs(home.std() - empty.std()) > 1.0
    assert differing(home, other) > MIN_PIXELS, "another q draws the same picture"
