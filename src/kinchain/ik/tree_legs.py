"""The closed-form IK of a tree whose tips are all 3-joint legs (a quadruped), in one C call.

When every tip's chain has the "3-joint leg" geometry (:mod:`kinchain.ik.geometry`: a hip
joint, then two parallel pitch axes, any offsets) and no two chains share a joint,
``tree.ik(positions, method="analytic")`` solves every leg of every stance in one call of
the ``tree_legs`` kernel (``_c/leg.c``): per leg the four branches (2 hip x 2 knee), fitted
into the limits nearest ``q0``, checked by the chain's FK against ``tol_position`` and the
in-limit one nearest ``q0`` chosen, as ``method="analytic"`` does for one chain
(:mod:`kinchain.ik.analytic`; the tests hold the two equal). Large batches run on all cores.
"""

from __future__ import annotations

import functools

import numpy as np

from .. import _backend
from ..errors import InputError
from .analytic import AnalyticOptions
from .geometry import closed_form
from .result import CONVERGED, IKResult, TreeIKResult, make_result
from .tree_model import TreeModel


@functools.lru_cache(maxsize=64)
def packed_legs(tree: TreeModel) -> np.ndarray | None:
    """The tips' leg constants ``(K, LEG_NC)`` (read-only) when every tip's chain is a
    3-joint leg, else None."""
    packs = []
    for robot in tree.robots:
        try:
            form = closed_form(robot.chain)
        except InputError:
            return None
        if form.leg is None:
            return None
        packs.append(form.leg)
    out = np.stack(packs)
    out.setflags(write=False)
    return out


def solve(
    tree: TreeModel,
    legs: np.ndarray,
    targets: np.ndarray,
    batch: tuple[int, ...],
    q0: np.ndarray,
    o: AnalyticOptions,
) -> TreeIKResult:
    """The IK of foot positions ``targets`` ``batch + (K, 3)`` (finite, base frame) from
    the starts ``q0`` ``(1, dof)`` or ``(N, dof)`` (C-contiguous, finite)."""
    K = len(tree.tips)
    T = np.ascontiguousarray(targets, dtype=np.float64).reshape(-1, K, 3)
    q, sols, status, pe = _backend.tree_legs(
        tree._params, legs, T, q0, tree.lower, tree.upper, o.tol_position
    )
    N = T.shape[0]
    zeros = np.zeros((N, K))
    its = np.zeros(N, dtype=np.int64)
    per_tip: list[IKResult] = []
    for k, cols in enumerate(tree._gathers):
        per_tip.append(
            make_result(q[:, cols], status[:, k], its, pe[:, k], zeros[:, k], batch, sols[:, k])
        )
    tip_success = (status == CONVERGED).reshape(batch + (K,))
    success = np.all(tip_success, axis=-1)
    return TreeIKResult(
        q.reshape(batch + (tree.dof,)),
        bool(success) if success.ndim == 0 else success,
        tip_success,
        pe.reshape(batch + (K,)),
        zeros.reshape(batch + (K,)),
        status.reshape(batch + (K,)),
        tree.tips,
        tuple(per_tip),
    )
