"""Write docs/viewer.png: minibot7r in the viewer at an IK answer, shot by headless Chromium.

Run from the repository root: ``python3 tools/viewer_screenshot.py`` (needs the viewer extra,
chromium and Pillow). Chromium's notice about software WebGL covers the top left corner:
the picture is the 3-D view below it, with the control panel (from the top) on the right.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

import kinchain
from kinchain.viewer.screenshot import screenshots

OUT = Path(__file__).parents[1] / "docs" / "viewer.png"
WIDTH, HEIGHT, TOP, PANEL = 1000, 860, 184, 665  # the notice's height, the panel's left edge


def main() -> None:
    robot = kinchain.load("minibot7r")
    viewer = kinchain.view(robot)
    try:
        viewer.show_target(robot.fk(np.deg2rad([20, -30, 40, 60, -20, 45, 10])))
        screenshots([viewer.url], [OUT], size=(WIDTH, HEIGHT), budget_ms=6000)
    finally:
        viewer.close()
    shot = Image.open(OUT).convert("RGB")
    picture = shot.crop((0, TOP, WIDTH, HEIGHT))
    picture.paste(shot.crop((PANEL, 0, WIDTH, HEIGHT - TOP)), (PANEL, 0))
    picture.save(OUT, optimize=True)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
