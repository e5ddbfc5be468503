"""The one validated IK request: built once at the public boundary, trusted below it.

:func:`make` turns ``(target, q0, options)`` of :meth:`kinchain.Robot.ik` into an
:class:`IKRequest` whose arrays are C-contiguous float64, finite and of the problem's sizes,
with the method's options checked into its own options type. Solvers take it as given.
"""

from __future__ import annotations

import functools
import time
from typing import Any, NamedTuple, Protocol

import numpy as np

from .. import _backend, _validate
from ..chain import Chain
from ..errors import InputError
from .options import Options
from .result import named

MAX_MAGNITUDE = 1e100  # target coordinates (m) and weights: r.r / 2 stays far from overflow


class Method(Protocol):
    """What a request reads of its IK method (a :class:`kinchain.ik.registry.Solver`):
    its name, its options type, and whether it takes weights and position-only targets."""

    @property
    def name(self) -> str: ...
    @property
    def options(self) -> type[Options]: ...
    @property
    def weights(self) -> bool: ...
    @property
    def positions(self) -> bool: ...
    def __hash__(self) -> int: ...  # the defaults are cached per method


def _constant(rows: list[float]) -> np.ndarray:
    arr = np.array([rows], dtype=np.float64)
    arr.setflags(write=False)
    return arr


def chain_of(robot: Any, where: str) -> Chain:
    """The chain of ``robot`` (a :class:`kinchain.Robot`: the ik package never imports
    robot.py), or an InputError naming ``where`` and what it got."""
    chain = getattr(robot, "chain", None)
    if not isinstance(chain, Chain):
        raise InputError(
            f"{where}: robot must be a kinchain.Robot (kinchain.load(...)), got "
            f"{_validate._describe(robot)}"
        )
    return chain


ALL_AXES = _constant([1.0] * 6)  # (1, 6) weights of a pose target
POSITION_AXES = _constant([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])  # of a position target


class IKRequest(NamedTuple):
    """A checked IK problem of ``N`` targets (``N = prod(batch)``, 1 for one target).

    ``poses`` ``(N, 4, 4)`` rigid with last row exactly [0, 0, 0, 1] (a position target has
    the identity rotation); ``weights`` ``(N, 6)`` >= 0, the caller's, [x, y, z, rx, ry, rz];
    ``q0`` ``(N, n)`` finite starts (not clamped); ``deadline`` in ``time.monotonic()``
    seconds, 0 for none. Arrays are C-contiguous float64 and may be read-only.
    """

    poses: np.ndarray
    weights: np.ndarray
    q0: np.ndarray
    batch: tuple[int, ...]
    position_only: bool
    options: Options
    deadline: float = 0.0


def make(chain: Chain, solver: Method, target: Any, q0: Any, given: dict[str, Any]) -> IKRequest:
    """Check ``target``, ``q0`` and the options ``given`` for ``solver`` on ``chain``."""
    if given:
        weights = given.pop("weights", None) if solver.weights else None
        options = solver.options.parse(given, chain.dof, ("weights",) if solver.weights else ())
        timeout = getattr(options, "timeout", None)
        deadline = 0.0 if timeout is None else time.monotonic() + timeout
    else:  # the defaults (no timeout): a control loop's common call
        weights, options, deadline = None, _defaults(solver), 0.0
    good = _backend.ik_targets(
        target, _validate.RIGID_TOL, MAX_MAGNITUDE
    )  # None: not simply good poses
    if good is not None:
        (poses, batch), position_only = good, False
    else:
        poses, batch, position_only = _targets(target)
    if position_only and not solver.positions:
        raise InputError(
            f"method {solver.name!r} needs full poses (..., 4, 4) as targets, got positions "
            f"of shape {batch + (3,)}"
        )
    N, n = len(poses), chain.dof
    if weights is None:
        W = POSITION_AXES if position_only else ALL_AXES
        if N != 1:
            W = np.ascontiguousarray(np.broadcast_to(W, (N, 6)))
    else:
        W = _weights(weights, batch, position_only).reshape(N, 6)
    if q0 is None:
        Q0 = _home_row(chain) if N == 1 else np.tile(chain.home, (N, 1))
    else:
        Q0 = starts(_validate.joints(q0, n, "q0"), batch, n)
    return named(IKRequest, (poses, W, Q0, batch, position_only, options, deadline))


def subset(req: IKRequest, rows: np.ndarray) -> IKRequest:
    """The request of the targets ``rows`` (indices or a mask ``(N,)``), a flat batch."""
    idx = np.flatnonzero(rows) if rows.dtype == bool else rows
    return req._replace(
        poses=req.poses[idx], weights=req.weights[idx], q0=req.q0[idx], batch=(len(idx),)
    )


def _targets(target: Any) -> tuple[np.ndarray, tuple[int, ...], bool]:
    """(poses (N, 4, 4), batch shape, position only) of a pose or position target, checked:
    finite, rigid, positions within +-MAX_MAGNITUDE."""
    arr = _validate.as_float_array(target, "target")
    if arr.ndim >= 2 and arr.shape[-2:] == (4, 4):
        positions = arr[..., :3, 3]
        batch, position_only = arr.shape[:-2], False
    elif arr.ndim >= 1 and arr.shape[-1] == 3:
        positions = arr
        batch, position_only = arr.shape[:-1], True
    else:
        raise InputError(
            f"target must be a pose (..., 4, 4) or a position (..., 3), got shape {arr.shape}"
        )
    if positions.size and np.abs(positions).max() > MAX_MAGNITUDE:
        i = tuple(int(k) for k in np.argwhere(np.abs(positions) > MAX_MAGNITUDE)[0])
        raise InputError(
            f"target positions must be within +-{MAX_MAGNITUDE:g} m (the squared residual "
            f"must not overflow float64), got {positions[i]:g} at index {i}"
        )
    if not position_only:
        return (
            _validate.transforms(arr, "target", _validate.RIGID_TOL).reshape(-1, 4, 4),
            batch,
            False,
        )
    poses = np.zeros(batch + (4, 4))
    poses[..., 0, 0] = poses[..., 1, 1] = poses[..., 2, 2] = poses[..., 3, 3] = 1.0
    poses[..., :3, 3] = arr
    return poses.reshape(-1, 4, 4), batch, True


@functools.cache
def _defaults(solver: Method) -> Options:
    """The solver's options when the caller gives none (checked by ``parse`` once)."""
    return solver.options.parse({}, 0)


@functools.lru_cache(maxsize=256)
def _home_row(chain: Chain) -> np.ndarray:
    return chain.home.reshape(1, chain.dof)


def _broadcasts(shape: tuple[int, ...], to: tuple[int, ...]) -> bool:
    try:
        return np.broadcast_shapes(shape, to) == to
    except ValueError:
        return False


def starts(q: np.ndarray, batch: tuple[int, ...], n: int) -> np.ndarray:
    """The one broadcast of q0: checked joint values ``q`` (``_validate.joints``), ``(n,)``
    or broadcastable to the targets' ``batch + (n,)``, as ``(N, n)`` C-contiguous float64
    (``N = prod(batch)``, 1 for one target); an InputError naming both shapes otherwise.
    (The serial solvers' :func:`make` and the tree's IK use it.)"""
    if q.shape != (n,) and not _broadcasts(q.shape, batch + (n,)):
        raise InputError(
            f"q0 must have shape ({n},) or the targets' batch shape + ({n},) = "
            f"{batch + (n,)}, got shape {q.shape}"
        )
    return np.ascontiguousarray(np.broadcast_to(q, batch + (n,))).reshape(-1, n)


def _weights(v: Any, batch: tuple[int, ...], position_only: bool) -> np.ndarray:
    w = _validate.as_float_array(v, "weights")
    rule = (
        "weights must have shape (6,) or the targets' batch shape + (6,) "
        f"= {batch + (6,)}, entries [x, y, z, rx, ry, rz] >= 0 and not all 0"
    )
    if w.ndim == 0 or not _broadcasts(w.shape, batch + (6,)):
        raise InputError(f"{rule}; got shape {w.shape}")
    if np.any(w < 0):
        raise InputError(f"{rule}; got a negative weight {float(w[w < 0][0])}")
    if np.any(w > MAX_MAGNITUDE):
        raise InputError(
            f"{rule}, at most {MAX_MAGNITUDE:g} (the squared residual must not overflow "
            f"float64); got {float(w.max()):g}"
        )
    if not np.all(np.any(w > 0, axis=-1)):
        i = tuple(int(k) for k in np.argwhere(~np.any(w > 0, axis=-1))[0])
        raise InputError(f"{rule}; got all 0" + (f" at index {i}" if i else ""))
    if position_only and np.any(w[..., 3:] > 0):
        raise InputError(
            "a position target (..., 3) fixes no orientation: the rotation weights rx, ry, rz "
            "must be 0 (pass 4x4 poses to constrain the rotation), got "
            f"{np.unique(w[..., 3:].reshape(-1, 3), axis=0)[-1].tolist()}"
        )
    return np.ascontiguousarray(np.broadcast_to(w, batch + (6,)))
