"""Inverse kinematics of a :class:`kinchain.tree.Tree`: every tip by its own chain's IK.

The targets are checked here once for their shape (one per tip) and moved from the world
into the base frame when a floating base is given. Tips whose chains share no joint are
independent problems: each tip's :meth:`kinchain.Robot.ik` checks and solves its slice,
batched over all configurations. Chains that share joints (a torso under two arms) are
solved together, by the stacked damped least squares of :mod:`kinchain.ik.tree_stacked`.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from .. import _validate
from .. import transforms as tf
from ..errors import InputError
from . import registry, request, tree_legs
from . import tree_stacked as stacked
from .analytic import AnalyticOptions
from .result import IKResult, TreeIKResult, make_result
from .tree_model import TreeModel
from .tree_stacked import STACKED_METHODS, StackedOptions


@functools.lru_cache(maxsize=64)
def shared_joints(tree: TreeModel) -> tuple[str, str, list[str]] | None:
    """The first two tips whose chains share joints, and those joints; None if none do."""
    for a in range(len(tree.tips)):
        for b in range(a + 1, len(tree.tips)):
            common = np.intersect1d(tree.columns[a], tree.columns[b])
            if common.size:
                return tree.tips[a], tree.tips[b], [tree.joint_names[i] for i in common]
    return None


def solve(
    tree: TreeModel, targets: Any, q0: Any, method: str, base: Any, options: dict[str, Any]
) -> TreeIKResult:
    """:meth:`kinchain.tree.Tree.ik`."""
    shared = shared_joints(tree)
    if shared is not None and method not in STACKED_METHODS:
        a, b, names = shared
        raise InputError(
            f"tips {a!r} and {b!r} of tree {tree.name!r} share the joints {names}: their IK "
            f"is one stacked damped least squares, method 'auto' or 'dls', not {method!r}"
        )
    n = len(tree.tips)
    arr = _validate.as_float_array(targets, "targets")
    if arr.ndim >= 3 and arr.shape[-3:] == (n, 4, 4):
        batch, poses = arr.shape[:-3], True
    elif arr.ndim >= 2 and arr.shape[-2:] == (n, 3):
        batch, poses = arr.shape[:-2], False
    else:
        raise InputError(
            f"targets must be poses (..., {n}, 4, 4) or positions (..., {n}, 3), one per tip "
            f"{list(tree.tips)}, got shape {arr.shape}"
        )
    if base is not None:
        B, batch = _validate.base_pose(base, batch)
        Binv = tf.inverse(B)[..., None, :, :]  # T_base_world
        if poses:
            arr = np.matmul(Binv, arr)
        else:
            arr = np.einsum("...ij,...j->...i", Binv[..., :3, :3], arr) + Binv[..., :3, 3]
            arr = np.broadcast_to(arr, batch + (n, 3))
    Q0 = None if q0 is None else _validate.joints(q0, tree.dof, "q0")
    if shared is not None:
        q, results = _stacked(tree, arr, poses, batch, Q0, method, options)
    else:
        fast = _legs_at_once(tree, arr, poses, batch, Q0, method, options)
        if fast is not None:
            return fast
        q, results = _per_tip(tree, arr, poses, Q0, method, options)
    tip_success = np.stack([np.asarray(r.success) for r in results], axis=-1)
    success = np.all(tip_success, axis=-1)
    return TreeIKResult(
        q,
        bool(success) if success.ndim == 0 else success,
        tip_success,
        np.stack([np.asarray(r.position_error, dtype=float) for r in results], axis=-1),
        np.stack([np.asarray(r.rotation_error, dtype=float) for r in results], axis=-1),
        np.stack([np.asarray(r.status) for r in results], axis=-1),
        tree.tips,
        tuple(results),
    )


def _legs_at_once(
    tree: TreeModel,
    arr: np.ndarray,
    poses: bool,
    batch: tuple[int, ...],
    Q0: np.ndarray | None,
    method: str,
    options: dict[str, Any],
) -> TreeIKResult | None:
    """The solve of :mod:`kinchain.ik.tree_legs` (every tip a 3-joint leg, position targets,
    ``method="analytic"``), or None where it does not apply: then each tip's own solve
    runs, and explains bad input."""
    if method != "analytic" or poses or "weights" in options or not arr.size:
        return None
    legs = tree_legs.packed_legs(tree)
    big = request.MAX_MAGNITUDE
    if legs is None or not (arr.max() <= big and arr.min() >= -big):  # NaN: False
        return None
    if Q0 is None:
        start = tree.home.reshape(1, tree.dof)
    elif Q0.shape == (tree.dof,):  # one row: the kernel shares it among the targets
        start = Q0.reshape(1, tree.dof)
    else:
        try:
            start = request.starts(Q0, batch, tree.dof)
        except InputError:  # each tip's own solve explains
            return None
    o = AnalyticOptions.parse(dict(options), 3)
    return tree_legs.solve(tree, legs, arr, batch, start, o)


def _per_tip(
    tree: TreeModel,
    arr: np.ndarray,
    poses: bool,
    Q0: np.ndarray | None,
    method: str,
    options: dict[str, Any],
) -> tuple[np.ndarray, list[IKResult]]:
    """Each tip by its chain's solver, one batched call each: (q batch + (dof,), per tip).
    A ``timeout`` is one deadline for the whole call, set before the first tip."""
    solver = registry.get(method)
    results: list[IKResult] = []
    deadline = None
    for k, (robot, cols) in enumerate(zip(tree.robots, tree.columns)):
        t = np.ascontiguousarray(arr[..., k, :, :] if poses else arr[..., k, :])
        start = None if Q0 is None else np.take(Q0, cols, axis=-1)
        req = request.make(robot.chain, solver, t, start, dict(options))
        if deadline is None:
            deadline = req.deadline
        results.append(solver.solve(robot.chain, req._replace(deadline=deadline)))
    q = np.empty(np.shape(results[0].q)[:-1] + (tree.dof,))
    for r, cols in zip(results, tree.columns):
        q[..., cols] = r.q
    return q, results


def _stacked(
    tree: TreeModel,
    arr: np.ndarray,
    poses: bool,
    batch: tuple[int, ...],
    Q0: np.ndarray | None,
    method: str,
    options: dict[str, Any],
) -> tuple[np.ndarray, list[IKResult]]:
    """The stacked solve of :mod:`kinchain.ik.tree_stacked`: (q batch + (dof,), per tip)."""
    given = dict(options)
    if method == "dls":  # one start, as the per-chain "dls"
        given.setdefault("restarts", 0)
    o = StackedOptions.parse(given, tree.dof)
    n = len(tree.tips)
    if poses:
        T = _validate.transforms(arr, "targets").reshape(-1, n, 4, 4)
        axes = np.ones(6)
    else:
        T = np.tile(np.eye(4), (int(np.prod(batch)), n, 1, 1))
        T[..., :3, 3] = arr.reshape(-1, n, 3)
        axes = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
    start = request.starts(tree.home if Q0 is None else Q0, batch, tree.dof)
    q, per_tip = stacked.solve(tree, T, axes, start, o)
    results = [_reshaped(r, batch) for r in per_tip]
    return q.reshape(batch + (tree.dof,)), results


def _reshaped(r: IKResult, batch: tuple[int, ...]) -> IKResult:
    """An IKResult of N = prod(batch) solves in the batch shape (scalars for one)."""
    q = np.asarray(r.q).reshape(-1, np.shape(r.q)[-1])
    return make_result(
        q,
        np.asarray(r.status).reshape(-1),
        np.asarray(r.iterations).reshape(-1),
        np.asarray(r.position_error).reshape(-1),
        np.asarray(r.rotation_error).reshape(-1),
        batch,
    )
