"""Pictures of running viewers taken by a headless Chromium (WebGL rendered in software).

:func:`screenshots` starts one ``chromium --headless=new --screenshot`` per page, all at
once, each with its own profile folder, and waits for them; the page gets ``budget_ms`` of
virtual time to connect to the viewer's websocket and render. Used by the browser tests and
by ``tools/viewer_screenshot.py`` (docs/viewer.png).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

from ..errors import KinchainError

FLAGS = (
    "--headless=new",
    "--no-sandbox",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
    "--hide-scrollbars",
    "--mute-audio",
)


def chromium() -> str | None:
    """The path of a Chromium (or Chrome) executable on PATH, or None."""
    names = ("chromium", "chromium-browser", "google-chrome")
    return next((p for n in names if (p := shutil.which(n)) is not None), None)


def screenshots(
    urls: Sequence[str],
    paths: Sequence[str | Path],
    *,
    size: tuple[int, int] = (800, 600),
    budget_ms: int = 5000,
    timeout: float = 60.0,
) -> None:
    """Write a PNG of each page ``urls[k]`` to ``paths[k]``, ``size`` (width, height) pixels.

    Raises :class:`KinchainError` when no Chromium is found, one does not finish within
    ``timeout`` seconds (it is killed) or writes no picture."""
    exe = chromium()
    if exe is None:
        raise KinchainError("no chromium on PATH (Debian: apt-get install chromium)")
    for path in paths:  # so that a picture left from before is not taken for a new one
        Path(path).unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="kinchain-chromium-") as tmp:
        procs = [
            subprocess.Popen(
                [
                    exe,
                    *FLAGS,
                    f"--window-size={size[0]},{size[1]}",
                    f"--virtual-time-budget={budget_ms}",
                    f"--user-data-dir={tmp}/{k}",
                    f"--screenshot={Path(path).resolve()}",
                    url,
                ],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )  # fmt: skip
            for k, (url, path) in enumerate(zip(urls, paths, strict=True))
        ]
        try:
            for p in procs:
                p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            raise KinchainError(f"chromium took more than {timeout:g} s for a screenshot") from None
        finally:
            for p in procs:
                if p.poll() is None:
                    p.kill()
                    p.wait()
    missing = [str(p) for p in paths if not Path(p).is_file()]
    if missing:
        raise KinchainError(f"chromium wrote no picture {missing}")
