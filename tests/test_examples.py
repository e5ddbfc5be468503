"""Every script in examples/ runs to completion and writes its picture.

Each example runs in a fresh interpreter (``sys.executable``) with the working directory and
``KINCHAIN_OUT`` set to a temporary directory and this checkout's ``src`` first on
``PYTHONPATH``. The convention checked here: ``examples/NAME.py`` exits with code 0 and writes
at least ``NAME.png`` (a valid, non-empty PNG) into ``KINCHAIN_OUT``, and nothing else than
PNG files (and the animations listed in GIFS, written when pillow is installed). A new
example is picked up by the glob; examples that write more pictures list them in EXTRA_PNGS.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((REPO / "examples").glob("*.py"))
EXTRA_PNGS: dict[str, list[str]] = {}  # example stem -> further PNG names it must write
GIFS = {"quadruped_trot": "quadruped_trot.gif"}  # example stem -> the animation it may write
GIF_SIGNATURE = b"GIF89a"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TIMEOUT = 300  # seconds, for the slowest example on a loaded machine


def test_examples_exist():
    assert len(EXAMPLES) >= 7, [p.name for p in EXAMPLES]


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs_and_writes_its_png(script: Path, tmp_path: Path):
    env = dict(os.environ)
    env["KINCHAIN_OUT"] = str(tmp_path)
    env["MPLBACKEND"] = "Agg"
    paths = [str(REPO / "src")] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]
    env["PYTHONPATH"] = os.pathsep.join(paths)
    proc = subprocess.run(
        [sys.executable, str(script)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
    )
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stdout}\n{proc.stderr}"
    assert proc.stdout.strip(), f"{script.name} printed nothing"
    for name in [f"{script.stem}.png", *EXTRA_PNGS.get(script.stem, [])]:
        png = tmp_path / name
        assert png.is_file(), f"{script.name} did not write {name}; stdout:\n{proc.stdout}"
        assert png.read_bytes()[:8] == PNG_SIGNATURE, f"{name} is not a PNG file"
        assert png.stat().st_size > 10_000, f"{name} is suspiciously small"
    gif = tmp_path / GIFS.get(script.stem, "none.gif")
    if gif.exists():
        assert gif.read_bytes()[:6] == GIF_SIGNATURE, f"{gif.name} is not a GIF file"
    others = sorted(p.name for p in tmp_path.iterdir() if p.suffix != ".png" and p != gif)
    assert not others, f"{script.name} left files other than pictures: {others}"
