"""``kinchain reachability`` on large maps: the time to the first saved chunk, and the
voxels a second while every chunk is saved, at a few map sizes (docs/scale.md).

    python benchmarks/reach_cli.py                          # 0.02, 0.0159, 0.0126 m: ~2 min
    python benchmarks/reach_cli.py --resolutions 0.01 0.0075 --seconds 20

Each size runs the command in a fresh process (minibot-7R, one orientation per voxel, the
default chunk of 256 voxels, the map in a temporary folder) and reads its progress lines on
stderr. "first chunk" is the time from the start of the process to its first progress line
(Python's start-up, the voxel lattice, the to-do list and the first chunk solved and
saved); "voxels/s" is the voxels done between the first progress line and the last one
within ``--seconds`` after it, over the time between them. The run is then stopped with
SIGINT, as a Ctrl-C would, and the size of what it left on disk is given. A size that has
printed no progress line within ``--timeout`` seconds is stopped and reported so.

Prints one markdown table to stdout.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))

import kinchain  # noqa: E402
from kinchain import reach  # noqa: E402

LINE = re.compile(r"\(([\d,]+)/([\d,]+) voxels\)")


def _sigint_default() -> None:
    """In the child: SIGINT raises KeyboardInterrupt even where this script was started in
    the background (``cmd &`` makes SIGINT ignored, and a child would inherit that)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def run(resolution: float, seconds: float, timeout: float) -> list[str]:
    """One table row: voxels, time to the first chunk, voxels/s, bytes left on disk."""
    voxels = len(reach.voxel_centers(kinchain.load("minibot7r"), resolution))
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "kinchain", "reachability", "minibot7r", "--orientations"]
        cmd += ["1", "--resolution", str(resolution), "-o", str(Path(tmp) / "map.npz")]
        env = {**os.environ, "PYTHONPATH": str(SRC)}
        start = time.perf_counter()
        proc = subprocess.Popen(
            cmd, env=env, stderr=subprocess.PIPE, text=True, preexec_fn=_sigint_default
        )
        lines: list[tuple[float, int]] = []  # (time since start, voxels done)
        assert proc.stderr is not None
        stream = proc.stderr

        def read() -> None:
            for text in stream:
                m = LINE.search(text)
                if m:
                    lines.append((time.perf_counter() - start, int(m[1].replace(",", ""))))

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        while proc.poll() is None:
            now = time.perf_counter() - start
            if (lines and now > lines[0][0] + seconds) or (not lines and now > timeout):
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        proc.wait()
        reader.join(5)
        left = sum(f.stat().st_size for f in Path(tmp).iterdir())
    if not lines:
        return [f"{resolution:g} m", f"{voxels:,}", f"none within {timeout:.0f} s", "", ""]
    (t0, v0), (t1, v1) = lines[0], lines[-1]
    rate = f"{(v1 - v0) / (t1 - t0):,.0f}" if t1 > t0 else "one line only"
    return [f"{resolution:g} m", f"{voxels:,}", f"{t0:.1f} s", rate, f"{left / 1e6:.0f} MB"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--resolutions", type=float, nargs="+", default=[0.02, 0.0159, 0.0126])
    p.add_argument("--seconds", type=float, default=15.0, help="of chunks timed per size (15)")
    p.add_argument("--timeout", type=float, default=600.0, help="for the first chunk (600)")
    args = p.parse_args()
    rows = []
    for res in args.resolutions:
        print(f"resolution {res:g} m...", file=sys.stderr)
        rows.append(run(res, args.seconds, args.timeout))
    print("| resolution | voxels | first chunk | voxels/s | on disk at the stop |")
    print("|---|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print(f"\nload average after: {os.getloadavg()[0]:.2f} (1 min); {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
