"""Batch files of ``kinchain fk|jacobian|ik --input FILE [--output FILE]``, streamed.

An ``.npy`` input is memory-mapped (``np.load(mmap_mode="r")``) and an ``.npy`` output is
written through ``np.lib.format.open_memmap``; rows go through in chunks of CHUNK, so the
memory a run needs is a few chunks whatever the file size (files larger than memory work).
A ``.csv`` input is read whole (csv files are the small ones); a ``.csv`` output, or stdout,
is written a chunk at a time. More than one chunk shows progress on stderr. Each chunk is
one batched call, so ``ik``'s restarts are seeded by (seed, the target's index within its
chunk) (docs/scale.md).
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import ExitStack
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import as_float_array
from ..errors import InputError
from ..ik.result import as_records, record_dtype
from ..robot import Robot
from .files import Output, input_file, output_file
from .util import _scale, _warn

CHUNK = 65_536  # rows: about 8 MB of poses, tens of milliseconds of FK or IK on 2 cores
MAX_LINE = 65_536  # bytes of one .csv line: a row of 16 numbers at full precision is ~400
FORMATS = {"csv": "one row per line", "npy": "numpy array"}


def read(path_arg: str, what: str, shapes: dict[int, tuple[int, ...]]) -> np.ndarray:
    """The rows of ``path_arg``, ``(N, *shape)``: memory-mapped for ``.npy``; a ``.csv``
    line of ``k`` numbers is a row of shape ``shapes[k]``. Only the dtype, shape and size
    are checked here; the values are checked chunk by chunk (:func:`rows`)."""
    path = input_file(path_arg, f"--input: {what}, .csv or .npy")
    try:
        with warnings.catch_warnings():  # an empty file is reported below, not warned about
            warnings.simplefilter("ignore", UserWarning)
            if path.suffix == ".npy":
                try:
                    X = np.load(path, mmap_mode="r")
                except ValueError:  # an object array cannot be mapped: as_float_array says why
                    X = np.load(path)
            else:
                _check_lines(path)
                X = np.loadtxt(path, delimiter=",", ndmin=2)
                if X.size and X.shape[1] in shapes:
                    X = X.reshape(len(X), *shapes[X.shape[1]])
    except (ValueError, UnicodeDecodeError, EOFError) as exc:
        raise InputError(f"{path}: cannot read {what} ({exc})") from None
    need = " or ".join(f"{'x'.join(map(str, s))}" for s in shapes.values())
    if X.size == 0:
        raise InputError(f"{path}: contains no {what}; need {need} per line")
    if X.ndim < 2 or X.shape[1:] not in shapes.values():
        raise InputError(f"{path}: need {need} values per row, got shape {X.shape}")
    as_float_array(np.asarray(X[:1]), f"{path}: {what}", finite=False)  # the dtype
    return X


def _check_lines(path: Path) -> None:
    """Refuse a ``.csv`` file with a line over MAX_LINE bytes, naming the line, before
    parsing it (the parser holds several copies of a line: 10x a 1 GiB line in memory)."""
    line, length = 1, 0
    with open(path, "rb") as f:
        while block := f.read(1 << 20):
            start = 0
            for end in _newlines(block):
                if length + end - start > MAX_LINE:
                    break
                line, length, start = line + 1, 0, end + 1
            else:
                length += len(block) - start
                if length <= MAX_LINE:
                    continue
            raise InputError(
                f"{path}: line {line} is longer than {MAX_LINE:,} bytes; a row of a .csv "
                "batch file is one configuration or target, a few hundred bytes"
            )


def _newlines(block: bytes) -> Iterator[int]:
    """The offsets of the newlines of ``block``, in order."""
    at = block.find(b"\n")
    while at >= 0:
        yield at
        at = block.find(b"\n", at + 1)


def stream(
    X: np.ndarray,
    what: str,
    path: str,
    compute: Callable[[np.ndarray], np.ndarray],
    out: Output | None,
    header: str,
    label: str,
) -> int:
    """``compute`` on each chunk of ``X`` (checked finite, float64), into ``out`` (``.npy``
    through a memory map, ``.csv`` or stdout line by line); returns the row count. The file
    is staged (:meth:`Output.staged`): an error or a Ctrl-C (exit code 130) leaves ``out``
    as it was, and ``out`` may be the input file."""
    n = len(X)
    first = compute(np.asarray(X[:0], dtype=np.float64))  # the result's dtype and row shape
    npy = out is not None and out.path.suffix.lower() == ".npy"
    progress = Progress(label, n) if n > CHUNK else None
    done = 0
    try:
        with ExitStack() as stack:
            staged = None if out is None else stack.enter_context(out.staged())
            if npy:
                assert staged is not None
                shape = (n, *first.shape[1:])
                Y = np.lib.format.open_memmap(staged, mode="w+", dtype=first.dtype, shape=shape)
                stack.callback(Y.flush)
            else:
                dest = sys.stdout if staged is None else stack.enter_context(open(staged, "w"))
                dest.write(f"# {header}\n")
            for a in range(0, n, CHUNK):
                chunk = as_float_array(
                    np.asarray(X[a : a + CHUNK]), f"{path}: {what}", finite=False
                )
                if not np.isfinite(chunk).all():
                    i = np.argwhere(~np.isfinite(chunk))[0]
                    raise InputError(
                        f"{path}: {what} must be finite, got {chunk[tuple(i)]} at row {a + i[0]}"
                    )
                result = compute(chunk)
                if npy:
                    Y[a : a + len(result)] = result
                else:
                    np.savetxt(dest, flat(result), delimiter=",", fmt="%.17g")
                done = a + len(result)
                if progress is not None:
                    progress(done)
    except KeyboardInterrupt:
        kept = ""
        if out is not None:
            kept = f"; {out.path} left as it was" if out.replaces else f"; {out.path} not written"
        print(f"\nkinchain: interrupted after {done:,} of {n:,} rows{kept}", file=sys.stderr)
        raise SystemExit(130) from None
    return n


def flat(result: np.ndarray) -> np.ndarray:
    """Rows ``(n, ...)`` (or an IK record array) as a 2-D float array, one line a row."""
    if result.dtype.names is None:
        return result.reshape(len(result), -1)
    return np.column_stack([result[k].reshape(len(result), -1) for k in result.dtype.names])


class Progress:
    """``fk: 42% (420,000/1,000,000), 1,650,000/s`` on stderr, at most twice a second."""

    def __init__(self, label: str, total: int) -> None:
        self.label, self.total, self.start, self.last = label, total, time.perf_counter(), 0.0

    def __call__(self, done: int) -> None:
        now = time.perf_counter()
        if now - self.last < 0.5 and done < self.total:
            return
        self.last = now
        rate = done / max(now - self.start, 1e-9)
        end = "\n" if done == self.total else "\r"
        line = f"{self.label}: {100 * done / self.total:3.0f}% ({done:,}/{self.total:,}), "
        print(f"{line}{rate:,.0f}/s", end=end, file=sys.stderr, flush=True)


def _output(args: argparse.Namespace) -> Output | None:
    return None if args.output is None else output_file(args.output, FORMATS)


def _done(out: Output | None, n: int, what: str) -> None:
    if out is not None:
        print(f"{out.written()}: {n} {what}")


def fk(robot: Robot, args: argparse.Namespace) -> int:
    if args.q or args.json or args.frames:
        raise InputError("--input takes no Q values, --json or --frames")
    X = read(args.input, "joint values", {robot.dof: (robot.dof,)})
    out, scale, outside = _output(args), _scale(robot, args.deg), [0]

    def compute(q: np.ndarray) -> np.ndarray:
        q = q * scale
        outside[0] += int((~robot.within_limits(q)).sum())
        return robot.fk(q)

    head = f"kinchain fk {robot.name}: T_base_ee of {len(X)} configurations, row-major"
    head += " r11,r12,r13,x,r21,r22,r23,y,r31,r32,r33,z,0,0,0,1"
    n = stream(X, "joint values", args.input, compute, out, head, "fk")
    if outside[0]:
        _warn(f"{outside[0]} of {n} configurations are outside the joint limits")
    _done(out, n, f"poses ({n}, 4, 4)")
    return 0


def jacobian(robot: Robot, args: argparse.Namespace) -> int:
    if args.q or args.json:
        raise InputError("--input takes no Q values or --json")
    X = read(args.input, "joint values", {robot.dof: (robot.dof,)})
    out, scale = _output(args), _scale(robot, args.deg)
    head = f"kinchain jacobian {robot.name}: J (6 x {robot.dof}, rows [v; omega], "
    head += f"{args.frame} frame) of {len(X)} configurations, row-major"

    def compute(q: np.ndarray) -> np.ndarray:
        return robot.jacobian(q * scale, frame=args.frame)

    n = stream(X, "joint values", args.input, compute, out, head, "jacobian")
    _done(out, n, f"Jacobians ({n}, 6, {robot.dof})")
    return 0


def ik(robot: Robot, args: argparse.Namespace, q0: Any, options: dict[str, Any]) -> int:
    """IK of every target of the file: an ``.npy`` of records (``q`` in the user's units,
    success, errors, iterations, status), or ``.csv`` lines of the same columns."""
    X = read(args.input, "targets", {16: (4, 4), 3: (3,)})
    out, scale, failed = _output(args), _scale(robot, args.deg), [0]
    probe = robot.fk(robot.home) if X.shape[1:] == (4, 4) else robot.fk(robot.home)[:3, 3]
    robot.ik(probe, q0, method=args.method, **options)  # a bad option fails before any work

    def compute(targets: np.ndarray) -> np.ndarray:
        if not len(targets):
            return np.empty(0, record_dtype(robot.dof))
        rec = as_records(robot.ik(targets, q0, method=args.method, **options))
        rec["q"] /= scale
        failed[0] += int((~rec["success"]).sum())
        return rec

    cols = ",".join([*robot.joint_names, "success,position_error,rotation_error"])
    head = f"kinchain ik {robot.name}, method {args.method}: {cols},iterations,status"
    n = stream(X, "targets", args.input, compute, out, head, "ik")
    _done(out, n, f"IK results ({n} targets, {n - failed[0]} reached)")
    if failed[0]:
        print(f"kinchain: IK did not reach {failed[0]} of {n} targets", file=sys.stderr)
    return 1 if failed[0] else 0
