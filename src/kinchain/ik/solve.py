"""Numerical IK front end: target parsing, defaults, and the result object."""

from __future__ import annotations

import functools
import time
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _ckernels as C
from .. import _validate as V
from ..errors import InputError
from .result import CONVERGED, TIMEOUT, UNREACHABLE, IKResult

if TYPE_CHECKING:
    from ..robot import Robot

METHODS = ("auto", "dls", "pinv", "transpose", "decoupled", "analytic")
DLS, PINV, TRANSPOSE = 0, 1, 2  # method codes of the C kernel (src/kinchain/_c/ik.c)
NUMERIC = {"auto": DLS, "dls": DLS, "pinv": PINV, "transpose": TRANSPOSE}
DEFAULT_ITERS = {"auto": 30, "dls": 100, "pinv": 200, "transpose": 20000}
DEFAULT_RESTARTS = {"auto": 200, "dls": 0, "pinv": 0, "transpose": 0}
ALL_AXES = np.ones(6)
POSITION_ONLY = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])


def parse_targets(
    target: ArrayLike, weights: ArrayLike | None
) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    """Targets as (N, 4, 4) poses and (N, 6) weights, plus the batch shape.

    ``(..., 4, 4)`` is a full pose; ``(..., 3)`` a position only (rotation weights 0).
    ``weights`` ``(6,)`` or ``(..., 6)`` scale the residual [x y z rx ry rz]; 0 frees an axis.
    """
    arr = V.as_float_array(target, "target")
    if arr.ndim >= 2 and arr.shape[-2:] == (4, 4):
        poses = V.transforms(arr, "target")
        batch = arr.shape[:-2]
        w = ALL_AXES
    elif arr.ndim >= 1 and arr.shape[-1] == 3:
        batch = arr.shape[:-1]
        poses = np.broadcast_to(np.eye(4), batch + (4, 4)).copy()
        poses[..., :3, 3] = arr
        w = POSITION_ONLY
    else:
        raise InputError(
            f"target must be a pose (..., 4, 4) or a position (..., 3), got shape {arr.shape}"
        )
    if weights is not None:
        w = V.as_float_array(weights, "weights")
        if w.shape[-1:] != (6,) or np.any(w < 0) or not np.any(w > 0):
            raise InputError(
                f"weights must have shape (6,) or (..., 6) with entries >= 0, not all 0 "
                f"([x, y, z, rx, ry, rz]), got shape {w.shape}"
            )
    W = np.empty(batch + (6,))
    W[...] = w
    return np.ascontiguousarray(poses.reshape(-1, 4, 4)), W.reshape(-1, 6), batch


@functools.lru_cache(maxsize=64)  # robots are immutable and hash by identity
def sampling_bounds(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Restart sampling box: the limits, with infinite ones replaced by +-pi (or +-1 m)."""
    span = np.where(np.array(robot.joint_kinds) == "revolute", np.pi, 1.0)
    return np.maximum(robot.lower, -span), np.minimum(robot.upper, span)


def beyond_reach(robot: Robot, positions: np.ndarray, tol: float) -> np.ndarray:
    """Which positions (N, 3) lie farther from the first joint's origin than :func:`reach`."""
    return np.linalg.norm(positions - _first_origin(robot), axis=-1) > reach(robot) + tol


@functools.lru_cache(maxsize=64)
def _first_origin(robot: Robot) -> np.ndarray:
    """Origin of the first joint's frame in the base frame (the centre of the reach)."""
    return (robot.base @ robot.joints[0].pre)[:3, 3]


@functools.lru_cache(maxsize=64)
def reach(robot: Robot) -> float:
    """Upper bound on the distance of the end effector from the first joint's origin."""
    total = 0.0
    for i, j in enumerate(robot.joints):
        post = j.post @ robot.tool if i == robot.dof - 1 else j.post
        total += float(np.linalg.norm(post[:3, 3]))
        if i > 0:
            total += float(np.linalg.norm(j.pre[:3, 3]))
        if j.kind == "prismatic":
            total += max(abs(j.lower + j.offset), abs(j.upper + j.offset))
    return total


def solve(
    robot: Robot,
    target: ArrayLike,
    q0: ArrayLike | None = None,
    *,
    method: str = "auto",
    weights: ArrayLike | None = None,
    tol_position: float = 1e-6,
    tol_rotation: float = 1e-6,
    max_iter: int | None = None,
    restarts: int | None = None,
    seed: int = 0,
    step: float = 1.0,
    posture: ArrayLike | None = None,
    posture_gain: float = 0.5,
    timeout: float | None = None,
) -> IKResult:
    """Numerical IK by the report's clamped iteration (C kernel: ``src/kinchain/_c/ik.c``).

    The budget is ``(restarts + 1) * max_iter`` iterations per target. With ``timeout``
    (seconds of wall time for the whole call) the restarts run in rounds over chunks of
    targets, and targets still unsolved when time is up stop with "time budget exhausted"
    (the restart streams then differ from a call without ``timeout``).
    """
    if method not in NUMERIC:
        raise InputError(f"unknown numerical IK method {method!r}; choose one of {sorted(NUMERIC)}")
    for name, v in (("tol_position", tol_position), ("tol_rotation", tol_rotation), ("step", step)):
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"{name} must be a positive number, got {v!r}")
    iters = DEFAULT_ITERS[method] if max_iter is None else int(max_iter)
    nrest = DEFAULT_RESTARTS[method] if restarts is None else int(restarts)
    if iters < 1 or nrest < 0:
        raise InputError(f"need max_iter >= 1 and restarts >= 0, got {iters} and {nrest}")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    poses, W, batch = parse_targets(target, weights)
    W_user = W
    # metres and radians meet in one residual: express positions in units of the chain's
    # reach so that the step and its damping do not depend on the robot's size
    W = W.copy()
    W[:, :3] /= max(reach(robot), 1e-300)
    N, n = poses.shape[0], robot.dof
    Q0 = np.empty((N, n))
    Q0.reshape(batch + (n,))[...] = robot.home if q0 is None else V.joints(q0, n, "q0")
    use_posture = posture is not None
    pref = np.zeros(n) if posture is None else V.joints(posture, n, "posture").reshape(n)
    if timeout is not None and not (np.isfinite(timeout) and timeout > 0):
        raise InputError(f"timeout must be a positive number of seconds, got {timeout!r}")
    slo, shi = sampling_bounds(robot)
    deadline = 0.0 if timeout is None else time.monotonic() + float(timeout)  # 0: none

    def run(idx: np.ndarray | None, starts: np.ndarray, rest: int, stream: int) -> tuple:
        """The kernel on targets ``idx`` (None: all of them) from ``starts``."""
        opts = np.array(
            [NUMERIC[method], step, tol_position, tol_rotation, iters, rest, posture_gain,
             use_posture], dtype=np.float64,
        )  # fmt: skip
        T, w = (poses, W) if idx is None else (poses[idx], W[idx])
        args = (robot._params, T, w, robot.lower, robot.upper, slo, shi, starts)
        return C.ik_solve(*args, opts, stream, pref, deadline)

    if timeout is None:
        q, status, it, pe, re = run(None, Q0, nrest, int(seed))
    else:
        q, status, it, pe, re = _run_with_deadline(run, Q0, nrest, int(seed), deadline)
    if status.any():  # say "unreachable" where the position lies beyond the chain's reach
        failed = np.flatnonzero(status != CONVERGED)
        far = beyond_reach(robot, poses[failed, :3, 3], tol_position)
        far &= (W_user[failed, :3] > 0).all(axis=1)
        status[failed[far]] = UNREACHABLE
    return _result(q, status, it, pe, re, batch)


ROUND_RESTARTS, ROUND_TARGETS = 8, 512


def _run_with_deadline(run, Q0: np.ndarray, nrest: int, seed: int, deadline: float) -> tuple:
    """Restarts in rounds of ROUND_RESTARTS over chunks of ROUND_TARGETS, until the deadline
    (``time.monotonic()`` seconds; the kernel also stops at it, within 64 iterations).

    Round 0 starts at q0, later rounds at the best point so far and then at random points
    (a new restart stream per round), so that every target gets its share of the time.
    Unsolved targets keep their best point; they stop with the kernel's reason when all
    restarts were made, else with "time budget exhausted".
    """
    N = Q0.shape[0]
    q = Q0.copy()
    status = np.full(N, TIMEOUT, dtype=np.int64)
    why = np.full(N, TIMEOUT, dtype=np.int64)
    it = np.zeros(N, dtype=np.int64)
    pe = np.full(N, np.inf)
    re = np.full(N, np.inf)
    attempts, stream, expired = 0, 0, False
    while attempts <= nrest and not expired:
        rest = min(ROUND_RESTARTS, nrest - attempts)
        todo = np.flatnonzero(status != CONVERGED)
        for lo in range(0, todo.size, ROUND_TARGETS):
            if time.monotonic() >= deadline:
                expired = True
                break
            idx = todo[lo : lo + ROUND_TARGETS]
            qr, sr, ir, per, rer = run(idx, np.ascontiguousarray(q[idx]), rest, seed + stream)
            it[idx] += ir
            ok = sr == CONVERGED
            better = ok | (per + rer < pe[idx] + re[idx])
            take = idx[better]
            q[take], pe[take], re[take] = qr[better], per[better], rer[better]
            status[idx[ok]] = CONVERGED
            why[idx[~ok]] = sr[~ok]
        stream += 1
        attempts += rest + 1
    if not expired:
        status = np.where(status == CONVERGED, CONVERGED, why)
    return q, status, it, pe, re


def _result(q, status, it, pe, re, batch, solutions=None) -> IKResult:
    n = q.shape[-1]
    success = status == 0
    if batch == ():
        return IKResult(
            q[0],
            bool(success[0]),
            int(it[0]),
            float(pe[0]),
            float(re[0]),
            int(status[0]),
            None if solutions is None else solutions[0],
        )
    return IKResult(
        q.reshape(batch + (n,)),
        success.reshape(batch),
        it.reshape(batch),
        pe.reshape(batch),
        re.reshape(batch),
        status.reshape(batch),
        None if solutions is None else solutions.reshape(batch + solutions.shape[1:]),
    )
