"""Millions of poses (docs/scale.md): a reachability map, Dask scaling, a streamed IK file.

    python benchmarks/scale.py                   # about 2 minutes on 2 cores
    python benchmarks/scale.py --targets 200000  # a shorter streamed-file row

1. The minibot-7R reachability map at a coarse resolution (0.1 m x 16 orientations), in
   process, with the time per IK target, extrapolated to 0.05 m x 64 orientations by the
   target count (8x the voxels, 4x the orientations).
2. kinchain.dask.ik of the same pose targets on a LocalCluster of 1 and of 2 single-threaded
   worker processes (KINCHAIN_NUM_THREADS=1 in each), against ``robot.ik`` in process.
3. ``kinchain ik --input T.npy --output res.npy`` of random reachable poses: wall time, and
   the peak of the process's anonymous memory (RssAnon, sampled every 20 ms: the heap,
   without the file pages the memory maps bring in, which the kernel can drop at will) and
   of its whole resident set.

Prints one markdown table to stdout; progress goes to stderr.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SRC = Path(__file__).resolve().parents[1] / "src"
sys.path.insert(0, str(SRC))

import kinchain  # noqa: E402
from kinchain import reach  # noqa: E402


def map_row(robot: kinchain.Robot) -> list[str]:
    t = time.perf_counter()
    m = reach.reachability_map(robot, 0.1, 16)
    dt = time.perf_counter() - t
    n = len(m.centers) * 16
    full = len(reach.voxel_centers(robot, 0.05)) * 64
    return [
        f"reachability map 0.1 m x 16 orientations ({len(m.centers):,} voxels, {n:,} targets)",
        f"{dt:.1f} s, {n / dt:,.0f} targets/s; mean reachability {m.reachability.mean():.3f}",
        f"0.05 m x 64 ({full:,} targets): about {full / (n / dt) / 60:.0f} min (extrapolated)",
    ]


def dask_rows(robot: kinchain.Robot, n: int) -> list[list[str]]:
    import dask.array as da
    from distributed import Client, LocalCluster

    import kinchain.dask as kd

    rng = np.random.default_rng(0)
    T = robot.fk(rng.uniform(robot.lower, robot.upper, (n, robot.dof)))
    t = time.perf_counter()
    ref = robot.ik(T, seed=1)
    base = time.perf_counter() - t
    rows = [[f"robot.ik, {n:,} poses, in process (2 kernel threads)", f"{n / base:,.0f}/s", ""]]
    os.environ["KINCHAIN_NUM_THREADS"] = "1"
    os.environ["PYTHONPATH"] = os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")])
    for workers in (1, 2):
        kw = dict(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1")
        with LocalCluster(dashboard_address=None, **kw) as cluster, Client(cluster):
            targets = da.from_array(T, chunks=(n // 8, 4, 4))
            kd.ik(robot, targets[: n // 8], seed=1).compute()  # warm: robot, imports
            t = time.perf_counter()
            out = kd.ik(robot, targets, seed=1).compute()
            dt = time.perf_counter() - t
        rate = f"{out.success_rate:.4f} vs {ref.success_rate:.4f} in process"
        label = f"kinchain.dask.ik, {n:,} poses in 8 chunks, {workers} worker(s)"
        rows.append([label, f"{n / dt:,.0f}/s", f"success {rate}"])
    del os.environ["KINCHAIN_NUM_THREADS"]
    return rows


def stream_row(robot: kinchain.Robot, n: int) -> list[str]:
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "T.npy", Path(tmp) / "res.npy"
        rng = np.random.default_rng(2)
        Y = np.lib.format.open_memmap(src, mode="w+", dtype=np.float64, shape=(n, 4, 4))
        for a in range(0, n, 100_000):
            b = min(n, a + 100_000)
            Y[a:b] = robot.fk(rng.uniform(robot.lower, robot.upper, (b - a, robot.dof)))
        Y.flush()
        del Y
        cmd = [sys.executable, "-m", "kinchain", "ik", "minibot7r", "--input", str(src)]
        env = {**os.environ, "PYTHONPATH": str(SRC)}
        t = time.perf_counter()
        proc = subprocess.Popen([*cmd, "--output", str(dst)], env=env, stderr=subprocess.DEVNULL)
        anon = rss = 0
        while proc.poll() is None:
            try:
                status = Path(f"/proc/{proc.pid}/status").read_text()
            except OSError:
                break
            fields = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
            anon = max(anon, int(fields.get("RssAnon", "0 kB").split()[0]))
            rss = max(rss, int(fields.get("VmRSS", "0 kB").split()[0]))
            time.sleep(0.02)
        dt = time.perf_counter() - t
        ok = np.load(dst, mmap_mode="r")["success"].mean()
    mb = src_mb = n * 128 / 1e6
    return [
        f"kinchain ik --input T.npy ({n:,} poses, {src_mb:.0f} MB) --output res.npy",
        f"{dt:.1f} s ({n / dt:,.0f}/s incl. start), success {ok:.4f}",
        f"peak RssAnon {anon / 1e3:.0f} MB, VmRSS {rss / 1e3:.0f} MB (input {mb:.0f} MB); "
        f"10 M: about {10 * dt * 1e6 / n:.0f} s, the same anonymous memory",
    ]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--targets", type=int, default=1_000_000, help="streamed IK targets (1 M)")
    p.add_argument("--dask-targets", type=int, default=200_000, help="Dask IK targets")
    args = p.parse_args()
    robot = kinchain.load("minibot7r")
    rows = []
    print("reachability map...", file=sys.stderr)
    rows.append(map_row(robot))
    print("dask...", file=sys.stderr)
    rows += dask_rows(robot, args.dask_targets)
    print("streamed file...", file=sys.stderr)
    rows.append(stream_row(robot, args.targets))
    print("| what | measured | note |\n|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print(f"\nload average before/after: {os.getloadavg()[0]:.2f} (1 min); {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
