"""Kinematics over dask arrays: fk, jacobian and ik of batches split into chunks along the
batch axis, run on one machine or on a Dask cluster (optional: ``pip install
'kinchain[dask]'``).

Each function builds one ``map_blocks`` over the batched API of :class:`~kinchain.Robot`:
a chunk of ``N_i`` configurations (or targets) is one call of ``robot.fk`` (``robot.ik``)
on a worker. The robot is shipped to each worker once, not once per chunk: scattered to
every worker (``client.scatter(robot, broadcast=True)``) when a ``dask.distributed`` client
is active, else one task of the graph that every chunk depends on. Nothing is computed
until ``.compute()``; shapes and dtypes are known without computing.

``fk`` and ``jacobian`` equal the in-process batch bit for bit. ``ik`` solves each chunk as
one ``robot.ik`` call: its restarts are seeded by (seed, the target's index *within its
chunk*), so with restarts the answers equal ``robot.ik`` chunk by chunk, bit for bit, and
are verified to the same tolerances as one in-process call, but a target that needed a
restart may land on another of its solutions than in one call over the whole batch. A
``timeout`` applies to each chunk.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import InputError, KinchainError
from .ik.result import IKResult, as_records, record_dtype
from .robot import Robot

if TYPE_CHECKING:
    import dask.array as da

__all__ = ["DaskIKResult", "fk", "ik", "jacobian"]

EXTRA = "kinchain.dask needs dask.distributed: pip install 'kinchain[dask]'"


def _da() -> Any:
    """``dask.array``, or a KinchainError naming the extra that installs it."""
    try:
        import dask.array as da_module
    except ImportError:
        raise KinchainError(EXTRA) from None
    return da_module


def _shipped(robot: Robot) -> Any:
    """The robot as every chunk's task receives it: a future scattered to all workers of
    the distributed client that is the active scheduler (``dask.config`` ``scheduler``, else
    the default client), or else one delayed task of the graph."""
    import dask
    from dask.base import get_scheduler

    client: Any = getattr(get_scheduler(), "__self__", None)  # Client.get when one is active
    if type(client).__name__ != "Client" or not hasattr(client, "scatter"):
        return dask.delayed(robot, pure=True)  # the local schedulers: one task of the graph
    return dask.delayed(client.scatter(robot, broadcast=True, hash=False))


def _check(robot: Any) -> None:
    if not isinstance(robot, Robot):
        raise InputError(f"robot must be a kinchain Robot, got {type(robot).__name__}")


def _batch(x: Any, what: str, tail: tuple[int, ...]) -> da.Array:
    """``x`` as a float64 dask array ``(N, *tail)`` chunked along axis 0 only (the other
    axes joined into one chunk where they were split)."""
    da_module = _da()
    arr = x if isinstance(x, da_module.Array) else da_module.asarray(x)
    if arr.ndim != 1 + len(tail) or tuple(arr.shape[1:]) != tail:
        want = ", ".join(["N", *map(str, tail)])
        raise InputError(f"{what} must have shape ({want}), got shape {arr.shape}")
    if any(len(c) != 1 for c in arr.chunks[1:]):  # one chunk per row: split along N only
        arr = arr.rechunk({axis: -1 for axis in range(1, arr.ndim)})
    return arr.astype(np.float64)


def fk(robot: Robot, q: Any) -> da.Array:
    """End-effector poses ``T_base_ee`` ``(N, 4, 4)`` of ``q`` ``(N, dof)``, a dask array
    (or array-like) chunked along N; each chunk is one ``robot.fk`` call."""
    return _per_configuration(robot, q, _fk_block, (4, 4))


def jacobian(robot: Robot, q: Any) -> da.Array:
    """Geometric Jacobians ``(N, 6, dof)`` (rows [v; omega], base frame, of the end
    effector) of ``q`` ``(N, dof)``; each chunk is one ``robot.jacobian`` call."""
    return _per_configuration(robot, q, _jacobian_block, (6, robot.dof))


def _per_configuration(robot: Robot, q: Any, block: Any, tail: tuple[int, int]) -> da.Array:
    """``block(chunk, robot)`` ``(N_i, dof) -> (N_i, *tail)`` over the chunks of ``q``."""
    _check(robot)
    Q = _batch(q, "q", (robot.dof,))
    return _da().map_blocks(
        block,
        Q,
        _shipped(robot),
        dtype=np.float64,
        drop_axis=1,
        new_axis=[1, 2],
        chunks=(Q.chunks[0], *((n,) for n in tail)),
        meta=np.empty((0, *tail)),
    )


def _fk_block(q: np.ndarray, robot: Robot) -> np.ndarray:
    return robot.fk(q)


def _jacobian_block(q: np.ndarray, robot: Robot) -> np.ndarray:
    return robot.jacobian(q)


@dataclass(frozen=True)
class DaskIKResult:
    """The fields of :class:`~kinchain.ik.result.IKResult` as dask arrays over the targets'
    batch axis N: ``q`` ``(N, dof)``, the others ``(N,)``. All come from one solve per chunk;
    :meth:`compute` evaluates them together into an ``IKResult``."""

    q: da.Array
    success: da.Array
    position_error: da.Array
    rotation_error: da.Array
    iterations: da.Array
    status: da.Array

    def compute(self, **kwargs: Any) -> IKResult:
        """The result in memory (keyword arguments go to ``dask.compute``)."""
        import dask

        q, ok, pe, re_, it, st = dask.compute(
            self.q,
            self.success,
            self.position_error,
            self.rotation_error,
            self.iterations,
            self.status,
            **kwargs,
        )
        return IKResult(q, ok, it, pe, re_, st)


def ik(robot: Robot, targets: Any, q0: Any = None, **options: Any) -> DaskIKResult:
    """IK of ``targets`` — poses ``(N, 4, 4)`` or positions ``(N, 3)`` chunked along N —
    each chunk one ``robot.ik(chunk, q0, **options)`` call (``method=``, ``seed=``,
    tolerances...: as :meth:`Robot.ik`). ``q0`` is ``None`` or one start ``(dof,)``. The
    options are checked at once, on one target; see the module docstring for seeds."""
    _check(robot)
    da_module = _da()
    arr = targets if isinstance(targets, da_module.Array) else da_module.asarray(targets)
    tail = (3,) if arr.shape[1:] == (3,) else (4, 4)
    T = _batch(arr, "targets", tail)
    if q0 is not None and np.shape(q0) != (robot.dof,):
        raise InputError(f"q0 must be None or one start ({robot.dof},), got {np.shape(q0)}")
    probe = robot.fk(robot.home) if tail == (4, 4) else robot.fk(robot.home)[:3, 3]
    robot.ik(probe, q0, **options)  # raises on a bad method, option or q0, before any work
    drop = [1] if tail == (3,) else [1, 2]
    blocks = da_module.map_blocks(
        _ik_block,
        T,
        _shipped(robot),
        q0,
        options,
        dtype=record_dtype(robot.dof),
        drop_axis=drop,
        chunks=(T.chunks[0],),
        meta=np.empty((0,), record_dtype(robot.dof)),
    )
    return DaskIKResult(*(blocks[name] for name in record_dtype(robot.dof).names or ()))


def _ik_block(targets: np.ndarray, robot: Robot, q0: Any, options: dict[str, Any]) -> np.ndarray:
    if not len(targets):
        return np.empty(0, record_dtype(robot.dof))
    return as_records(robot.ik(targets, q0, **options))
