"""Numerical IK: the report's clamped iteration (eq. 5) in the C kernel, methods dls, pinv
and transpose, and the fallback of auto (:mod:`kinchain.ik.auto`).

The kernel (``src/kinchain/_c/ik.c``, reached through :mod:`kinchain._backend`) makes every
attempt of every target; this module gives it the chain's sampling box and reach, runs it
where Ctrl-C can stop it, and splits a ``timeout`` call into a first round (attempt 0 of
every target) and the restarts, so that each target gets a first try before any restarts.
"""

from __future__ import annotations

import dataclasses
import functools
import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _backend
from ..chain import Chain
from . import options, request
from .kernel_results import Attempts
from .registry import Solver, register
from .request import IKRequest
from .result import CONVERGED, NOT_ATTEMPTED, TIMEOUT, UNREACHABLE, IKResult, make_result, named

PATIENCE = 200  # attempts in a row not lowering the best residual: "no progress" (at most
# 1 reachable panda target in 4,000 needs more than 100 of them; the default auto has 200)
INTERRUPTIBLE_S = 0.2  # calls whose worst case exceeds this run where Ctrl-C can stop them
POLL_S = 0.05  # how often the waiting thread wakes to take a KeyboardInterrupt
ITERATION_S = 1.5e-7  # an over-estimate of one iteration's time per joint, one core (s)


@dataclasses.dataclass(frozen=True)
class NumericOptions(options.Tolerances):
    max_iter: int = options.option(100, options.count("max_iter", 1), "iterations per attempt")
    restarts: int = options.option(
        0, options.count("restarts", 0), "random restarts within the limits"
    )
    seed: int = options.option(0, options.seed, "seed of the restart stream")
    posture: np.ndarray | None = options.option(
        None, options.configuration("posture"), "preferred joints, reached in the null space"
    )
    posture_gain: float = options.option(
        0.5, options.positive("posture_gain"), "null-space step gain"
    )
    timeout: float | None = options.option(
        None, options.optional_positive("timeout"), "wall-time budget of the call (s)"
    )

    code = _backend.IK_DLS
    eta = 1.0

    @functools.cached_property
    def worst_attempt(self) -> float:
        """An over-estimate of one attempt's time per joint (s)."""
        return self.max_iter * ITERATION_S

    @functools.cached_property
    def kernel_opts(self) -> np.ndarray:
        """The kernel's option vector (see :mod:`kinchain._backend`)."""
        use = self.posture is not None
        return np.array(
            [self.code, self.eta, self.tol_position, self.tol_rotation, self.max_iter,
             self.posture_gain, float(use), PATIENCE if self.restarts > PATIENCE else 0],
            dtype=np.float64,
        )  # fmt: skip


@dataclasses.dataclass(frozen=True)
class DLSOptions(NumericOptions):
    method = "dls"


@dataclasses.dataclass(frozen=True)
class PinvOptions(NumericOptions):
    method = "pinv"
    code = _backend.IK_PINV
    max_iter: int = options.option(200, options.count("max_iter", 1), "iterations per attempt")
    step: float = options.option(
        1.0, options.positive("step"), "the lecture's eta: step = eta J^+ e"
    )

    @property
    def eta(self) -> float:  # type: ignore[override]
        return self.step


@dataclasses.dataclass(frozen=True)
class TransposeOptions(NumericOptions):
    method = "transpose"
    code = _backend.IK_TRANSPOSE
    max_iter: int = options.option(20000, options.count("max_iter", 1), "iterations per attempt")


# ----------------------------------------------------------------------- chain constants
@functools.lru_cache(maxsize=256)  # chains are immutable and hash by identity
def kernel_bounds(chain: Chain) -> tuple[np.ndarray, np.ndarray]:
    """(box (4, n) = [lower, upper, sampling low, sampling high], reach (5,) = [position
    scale, centre (3), radius]) of a chain, for the kernel."""
    center, radius = reach(chain)
    finite = chain.link_length()
    length = radius if np.isfinite(radius) and radius > 0 else finite
    slo, shi = sampling_box(chain.lower, chain.upper, chain.revolute, max(finite, 1e-3))
    box = np.ascontiguousarray(np.stack([chain.lower, chain.upper, slo, shi]))
    scale = 1.0 / length if np.isfinite(length) and length > 1e-300 else 1.0
    out = np.array([scale, *center, radius])
    box.setflags(write=False)
    out.setflags(write=False)
    return box, out


def sampling_box(
    lower: np.ndarray, upper: np.ndarray, revolute: np.ndarray, length: float
) -> tuple[np.ndarray, np.ndarray]:
    """Where restarts start: inside the limits, one turn of a revolute joint at most.

    A window wider than 2 pi is sampled over the turn centred in it; a one-sided infinite
    window over the turn (revolute) or ``2 length`` (prismatic) next to its finite end; an
    unlimited joint over [-pi, pi] or [-length, length].
    """
    with np.errstate(invalid="ignore"):  # inf - inf of unlimited joints, replaced below
        return _sampling_box(lower, upper, revolute, length)


def _sampling_box(
    lower: np.ndarray, upper: np.ndarray, revolute: np.ndarray, length: float
) -> tuple[np.ndarray, np.ndarray]:
    span = np.where(revolute, 2 * np.pi, 2 * length)
    lo, hi = lower.copy(), upper.copy()
    both = np.isfinite(lo) & np.isfinite(hi)
    wide = both & (hi - lo > span)
    mid = 0.5 * (lo + hi)
    lo = np.where(wide, mid - span / 2, lo)
    hi = np.where(wide, mid + span / 2, hi)
    lo_only, hi_only = np.isfinite(lo) & ~np.isfinite(hi), ~np.isfinite(lo) & np.isfinite(hi)
    hi = np.where(lo_only, lo + span, hi)
    lo = np.where(hi_only, hi - span, lo)
    none = ~np.isfinite(lo) & ~np.isfinite(hi)
    return np.where(none, -span / 2, lo), np.where(none, span / 2, hi)


def reach(chain: Chain) -> tuple[np.ndarray, float]:
    """(centre, radius): a ball around the first joint's origin holding every position the
    end effector can take (the sum of the link offsets and prismatic travels; inf for an
    unlimited prismatic joint)."""
    total = 0.0
    for i, j in enumerate(chain.joints):
        post = j.post @ chain.tool if i == chain.dof - 1 else j.post
        total += float(np.linalg.norm(post[:3, 3])) + (
            float(np.linalg.norm(j.pre[:3, 3])) if i else 0.0
        )
        if j.kind == "prismatic":
            total += max(abs(j.lower + j.offset), abs(j.upper + j.offset))
    return (chain.base @ chain.joints[0].pre)[:3, 3], total


# ------------------------------------------------------------------------------- solving
_NEVER = np.zeros(1, dtype=np.int64)  # the cancel flag of calls short enough not to need one


@functools.lru_cache(maxsize=64)
def _no_posture(n: int) -> np.ndarray:
    return np.zeros(n)


def run(chain: Chain, req: IKRequest) -> Attempts:
    """The kernel on every target of ``req``, all its attempts (an
    :class:`~kinchain.ik.kernel_results.Attempts`)."""
    o: Any = req.options
    if req.deadline == 0.0 or o.restarts == 0:
        return _attempts(chain, req, 0, o.restarts)
    # a timeout: attempt 0 of every target first, then the restarts of those unsolved
    out = named(Attempts, [np.array(a) for a in _attempts(chain, req, 0, 0)])
    todo = np.flatnonzero(~np.isin(out.status, (CONVERGED, NOT_ATTEMPTED, UNREACHABLE)))
    if todo.size:  # their restarts seeded by their rows in the whole batch, as without timeout
        sub = request.subset(req, todo)
        later = _attempts(chain, sub, 1, o.restarts, streams=todo.astype(np.int64))
        take = (later.status == CONVERGED) | (later.residual < out.residual[todo])
        iterations = out.iterations[todo] + later.iterations
        for a, b in zip(out, later):
            a[todo[take]] = b[take]
        out.iterations[todo] = iterations
        untried = todo[later.status == NOT_ATTEMPTED]  # restarts never began: out of time
        status = out.status
        status[untried] = np.where(status[untried] == CONVERGED, CONVERGED, TIMEOUT)
    return out


def _attempts(
    chain: Chain, req: IKRequest, first: int, last: int, streams: np.ndarray | None = None
) -> Attempts:
    """One kernel call: attempts ``first..last`` of every target of ``req``, the restarts of
    target k seeded by ``streams[k]`` (None: k); where Ctrl-C can stop it when its worst
    case exceeds INTERRUPTIBLE_S."""
    o: Any = req.options
    box, rch = kernel_bounds(chain)
    posture = _no_posture(chain.dof) if o.posture is None else o.posture
    targets = (req.poses, req.weights, req.q0)
    args = (chain.params, box, rch, *targets, o.kernel_opts, posture, o.seed, first, last)
    worst = len(req.poses) * (last + 1 - first) * o.worst_attempt * chain.dof
    if worst <= INTERRUPTIBLE_S:
        return named(Attempts, _backend.ik_solve(*args, req.deadline, _NEVER, streams))
    cancel = np.zeros(1, dtype=np.int64)
    job = functools.partial(_backend.ik_solve, *args, req.deadline, cancel, streams)
    return named(Attempts, _interruptible(job, cancel))


def _interruptible(job: Callable[[], tuple], cancel: np.ndarray) -> tuple:
    """``job()`` on a worker thread while this one waits, so that a KeyboardInterrupt
    reaches Python at once: it raises the kernel's cancel flag, waits for the kernel to stop
    (within 64 iterations), and propagates."""
    box: list[Any] = []
    worker = threading.Thread(target=lambda: box.append(_capture(job)), daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(POLL_S)
    except BaseException:
        cancel[0] = 1
        worker.join()
        raise
    kind, value = box[0]
    if kind == "error":
        raise value
    return value


def _capture(job: Callable[[], tuple]) -> tuple[str, Any]:
    try:
        return "ok", job()
    except BaseException as exc:  # re-raised in the calling thread
        return "error", exc


def solve(chain: Chain, req: IKRequest) -> IKResult:
    """Numerical IK of a checked request (see :meth:`kinchain.Robot.ik`)."""
    q, status, it, pe, re, _ = run(chain, req)
    return make_result(q, status, it, pe, re, req.batch)


_DLS = "damped least squares (Levenberg-Marquardt), one start"
register(Solver("dls", _DLS, DLSOptions, solve, rank=10))
_PINV = "the lecture's pseudo-inverse step eta J^+ e, one start"
register(Solver("pinv", _PINV, PinvOptions, solve, rank=20))
_TRANSPOSE = "Jacobian transpose with Buss's step (slow, robust)"
register(Solver("transpose", _TRANSPOSE, TransposeOptions, solve, rank=30))
