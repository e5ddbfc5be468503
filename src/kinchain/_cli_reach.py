"""``kinchain reachability``: a voxel reachability map (:mod:`kinchain.reach`) written as
it goes, with progress on stderr, here or on a Dask cluster (``--scheduler``)."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from ._cli_files import input_file, output_file
from ._cli_util import _warn
from .errors import InputError, KinchainError
from .reach import RESTARTS, ReachabilityMap, reachability_map

HELP = (
    "voxel reachability map: for each voxel within the reach ball, the fraction of evenly"
    " spread orientations (a super-Fibonacci spiral) that IK reaches, verified by FK"
)


def add_options(p: argparse.ArgumentParser) -> None:
    h = "edge of a voxel [m] (default 0.05)"
    p.add_argument("--resolution", type=float, default=0.05, metavar="M", help=h)
    h = "orientations tried per voxel (default 64)"
    p.add_argument("--orientations", type=int, default=64, metavar="N", help=h)
    h = "the map, .npz (default reachability.npz); written after every chunk"
    p.add_argument("-o", "--output", default="reachability.npz", metavar="FILE", help=h)
    p.add_argument("--plot", metavar="PICTURE", help="also draw slices through the base")
    h = "run on the Dask cluster whose scheduler is ADDRESS (e.g. tcp://host:8786)"
    p.add_argument("--scheduler", metavar="ADDRESS", help=h)
    h = "continue the map in --output where an interrupted run stopped"
    p.add_argument("--resume", action="store_true", help=h)
    h = f"IK restarts per target (default {RESTARTS})"
    p.add_argument("--restarts", type=int, default=RESTARTS, help=h)
    p.add_argument("--seed", type=int, default=0, help="seed of the IK restarts (default 0)")
    h = "voxels per IK call (default 256; a chunk is the unit that is saved and resumed)"
    p.add_argument("--chunk", type=int, default=256, help=h)


class Progress:
    """``reachability: 42.0% (2,050/4,869 voxels), 310 voxels/s, about 9 s left`` on
    stderr, at most twice a second, rewritten in place on a terminal."""

    def __init__(self, out: Any, orientations: int) -> None:
        self.out, self.m, self.start, self.last = out, orientations, time.perf_counter(), 0.0
        self.tty, self.new = bool(getattr(sys.stderr, "isatty", lambda: False)()), 0
        self.done = 0  # voxels done and saved, this run's and a resumed map's

    def __call__(self, rmap: ReachabilityMap, done_now: int) -> None:
        rmap.save(self.out)
        self.new += done_now
        now = time.perf_counter()
        done, total = int(rmap.done.sum()), len(rmap.centers)
        self.done = done
        if now - self.last < 0.5 and done < total:
            return
        self.last = now
        rate = self.new / max(now - self.start, 1e-9)
        left = f", about {(total - done) / rate:.0f} s left" if rate > 0 and done < total else ""
        line = (
            f"reachability: {100 * done / total:5.1f}% ({done:,}/{total:,} voxels), "
            f"{rate:,.0f} voxels/s ({rate * self.m:,.0f} IK targets/s){left}"
        )
        end = "\n" if done == total or not self.tty else ""
        print(("\r" if self.tty else "") + line, end=end, file=sys.stderr, flush=True)


def cmd_reachability(args: argparse.Namespace, robot: Any) -> int:
    out = output_file(args.output, {"npz": "numpy archive"}, default="npz")
    picture = None
    if args.plot is not None:
        from .plot import _figure

        picture = output_file(args.plot, _figure().canvas.get_supported_filetypes(), "png")
    resume = None
    if args.resume:
        resume = ReachabilityMap.load(input_file(str(out.path), "--resume: the map so far"))
    elif out.replaces:
        _warn(f"{out.path} exists and is replaced (use --resume to continue it)")
    for flag in ("orientations", "chunk"):
        if getattr(args, flag) < 1:
            raise InputError(f"--{flag} must be a positive integer, got {getattr(args, flag)}")
    client = _client(args.scheduler)
    progress = Progress(out.path, args.orientations)
    try:
        rmap = reachability_map(
            robot,
            args.resolution,
            args.orientations,
            seed=args.seed,
            chunk=args.chunk,
            options={"restarts": args.restarts},
            resume=resume,
            client=client,
            on_chunk=progress,
        )
    except KeyboardInterrupt:
        print(file=sys.stderr)
        print(
            f"kinchain: interrupted: {progress.done:,} voxels done are in {out.path}; "
            "run again with --resume to continue",
            file=sys.stderr,
        )
        return 130
    finally:
        if client is not None:
            client.close()
    rmap.save(out.path)
    reached = rmap.reachability > 0
    print(
        f"{out.written()}: {robot.name}, {len(rmap.centers):,} voxels of {rmap.resolution:g} m "
        f"x {rmap.orientations} orientations; {int(reached.sum()):,} reachable, mean "
        f"reachability {rmap.reachability.mean():.3f}"
    )
    if picture is not None:
        from .plot import plot_reachability

        plot_reachability(rmap, picture.path)
        print(f"{picture.written()}: slices through the base")
    return 0


def _client(address: str | None) -> Any:
    if address is None:
        return None
    try:
        from distributed import Client
    except ImportError:
        raise KinchainError(
            "--scheduler needs dask.distributed: pip install 'kinchain[dask]'"
        ) from None
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise InputError(f"--scheduler {address}: cannot connect ({exc})") from None
