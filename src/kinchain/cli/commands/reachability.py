"""``kinchain reachability``: a voxel reachability map (:mod:`kinchain.reach`), its chunks
appended as they finish to the checkpoint ``OUTPUT.partial`` (read by ``--resume``), the
``.npz`` written when it is complete; progress on stderr; here or on a Dask cluster
(``--scheduler``)."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from ...errors import InputError, KinchainError
from ...reach import RESTARTS, ReachabilityMap, reachability_map
from ..arguments import Args, Subparsers, add_command, load, picture
from ..files import input_file, output_file
from ..util import _warn

HELP = (
    "voxel reachability map: for each voxel within the reach ball, the fraction of evenly"
    " spread orientations (a super-Fibonacci spiral) that IK reaches, verified by FK"
)


def register(subparsers: Subparsers) -> None:
    p = add_command(subparsers, "reachability", run, HELP, robot=True)
    h = "edge of a voxel [m] (default 0.05)"
    p.add_argument("--resolution", type=float, default=0.05, metavar="M", help=h)
    h = "orientations tried per voxel (default 64)"
    p.add_argument("--orientations", type=int, default=64, metavar="N", help=h)
    h = "the map, .npz (default reachability.npz), written when complete; until then the"
    h += " chunks done are in FILE.partial"
    p.add_argument("-o", "--output", default="reachability.npz", metavar="FILE", help=h)
    p.add_argument("--plot", metavar="PICTURE", help="also draw slices through the base")
    h = "run on the Dask cluster whose scheduler is ADDRESS (e.g. tcp://host:8786)"
    p.add_argument("--scheduler", metavar="ADDRESS", help=h)
    h = "continue the map where an interrupted run stopped (from FILE.partial, else FILE)"
    p.add_argument("--resume", action="store_true", help=h)
    h = f"IK restarts per target (default {RESTARTS})"
    p.add_argument("--restarts", type=int, default=RESTARTS, help=h)
    p.add_argument("--seed", type=int, default=0, help="seed of the IK restarts (default 0)")
    h = "voxels per IK call (default 256; a chunk is the unit that is saved and resumed)"
    p.add_argument("--chunk", type=int, default=256, help=h)


class Progress:
    """``reachability: 42.0% (2,050/4,869 voxels), 310 voxels/s, about 9 s left`` on
    stderr, at most twice a second, rewritten in place on a terminal. ``done`` counts the
    voxels done, a resumed map's (``done`` at the start) and this run's."""

    def __init__(self, orientations: int, done: int) -> None:
        self.m, self.start, self.last = orientations, time.perf_counter(), 0.0
        self.tty, self.new = bool(getattr(sys.stderr, "isatty", lambda: False)()), 0
        self.done = done

    def __call__(self, rmap: ReachabilityMap, done_now: int) -> None:
        self.new += done_now
        self.done += done_now
        now = time.perf_counter()
        done, total = self.done, len(rmap.centers)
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


def run(args: Args) -> int:
    robot = load(args)
    out = output_file(args.output, {"npz": "numpy archive"}, default="npz")
    partial = output_file(f"{out.path}.partial", {"partial": "reachability checkpoint"})
    drawing = None if args.plot is None else picture(args.plot)
    resume = None
    if args.resume:
        resume = ReachabilityMap.load(_resumed(out.path, partial.path))
    elif partial.replaces:
        _warn(f"{partial.path} exists and is replaced (use --resume to continue it)")
    elif out.replaces:
        _warn(f"{out.path} exists and is replaced (use --resume to continue it)")
    for flag in ("orientations", "chunk"):
        if getattr(args, flag) < 1:
            raise InputError(f"--{flag} must be a positive integer, got {getattr(args, flag)}")
    client = _client(args.scheduler)
    progress = Progress(args.orientations, 0 if resume is None else int(resume.done.sum()))
    try:
        rmap = reachability_map(
            robot,
            args.resolution,
            args.orientations,
            seed=args.seed,
            chunk=args.chunk,
            options={"restarts": args.restarts},
            resume=resume,
            checkpoint=partial.path,
            client=client,
            on_chunk=progress,
        )
        rmap.save(out.path)  # a Ctrl-C while it is written: the checkpoint is still whole
        partial.path.unlink(missing_ok=True)
    except KeyboardInterrupt:
        print(file=sys.stderr)
        print(
            f"kinchain: interrupted: {_saved(progress.done, out.path, partial.path)}",
            file=sys.stderr,
        )
        return 130
    finally:
        if client is not None:
            client.close()
    reached = rmap.reachability > 0
    print(
        f"{out.written()}: {robot.name}, {len(rmap.centers):,} voxels of {rmap.resolution:g} m "
        f"x {rmap.orientations} orientations; {int(reached.sum()):,} reachable, mean "
        f"reachability {rmap.reachability.mean():.3f}"
    )
    if drawing is not None:
        from ...plot import plot_reachability

        plot_reachability(rmap, drawing.path)
        print(f"{drawing.written()}: slices through the base")
    return 0


def _resumed(out: Path, partial: Path) -> Path:
    """The map ``--resume`` continues: the checkpoint of an interrupted run, else a map
    saved whole (complete, or partial from a kinchain before checkpoints)."""
    if not partial.exists() and not out.exists():
        raise InputError(f"--resume: neither {partial} nor {out} exists; run without --resume")
    return input_file(str(partial if partial.exists() else out), "--resume: the map so far")


def _saved(done: int, out: Path, partial: Path) -> str:
    """What an interrupted run leaves, in words: where its done voxels are, or nothing."""
    where = partial if partial.exists() else out
    if done == 0 or not where.exists():
        partial.unlink(missing_ok=True)  # a checkpoint of no voxel is of no use
        return "before the first chunk was done; nothing was saved"
    return f"{done:,} voxels done are in {where}; run again with --resume to continue"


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
    except ValueError as exc:  # not an address: http://..., garbage://
        raise InputError(
            f"--scheduler {address}: not a scheduler address ({exc}); e.g. tcp://host:8786"
        ) from None
