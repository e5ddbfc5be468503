"""The stacked IK of a tree whose chains share joints (two arms on one torso).

All tips' tasks are solved at once over the tree's joints: damped least squares on the
stacked residual ``r = [w_1 e_1; ...; w_K e_K]`` with the stacked Jacobian ``J = [w_1 J_1;
...; w_K J_K]`` (``tree.jacobian``, base frame), ``e_k = [p_t - p; rotvec(R_t R^T)]`` (m and
rad, full angle; the report's eq. (5) error, stacked):

    dq = J^T (J J^T + lambda I)^-1 r,   lambda = s (E + 1e-12),   E = r.r / 2
    q <- clamp(q + dq, lower, upper)

a step that raises ``E`` is rejected and retried with ``s`` ten times larger; an accepted one
divides ``s`` by ten, down to 0.1, and joints on a limit that a step pushes further out are
frozen for that step (the per-chain solver's damping and freezing, docs/ik.md). It runs
in numpy, vectorised over the configurations (a loop over iterations only); targets still
unsolved restart from random joint values within the limits (seeded by ``seed``).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..rotations import rotvec_from_matrix
from . import options
from .result import BUDGET, CONVERGED, IKResult, make_result
from .tree_model import TreeModel


@dataclasses.dataclass(frozen=True)
class StackedOptions(options.Tolerances):
    method = "stacked"
    max_iter: int = options.option(100, options.count("max_iter", 1), "iterations per attempt")
    restarts: int = options.option(
        20, options.count("restarts", 0), "random restarts of unsolved targets"
    )
    seed: int = options.option(0, options.seed, "seed of the restart points")


STACKED_METHODS = ("auto", "dls")  # the methods a stacked solve stands in for


def solve(
    tree: TreeModel, poses: np.ndarray, axes: np.ndarray, q0: np.ndarray, o: StackedOptions
) -> tuple[np.ndarray, tuple[IKResult, ...]]:
    """(q (N, dof), each tip's IKResult) for targets ``poses`` (N, K, 4, 4) in the base frame,
    ``axes`` (6,) the constrained axes (1 or 0: a position target frees the rotation), starts
    ``q0`` (N, dof)."""
    N, K = poses.shape[:2]
    lo, hi = tree.lower, tree.upper
    q = np.clip(q0, lo, hi)
    best_E, pe, re = _errors(tree, q, poses, axes)
    its = np.zeros(N, dtype=np.int64)
    done = _solved(pe, re, o)
    rng = np.random.default_rng(o.seed)
    for attempt in range(o.restarts + 1):
        todo = np.flatnonzero(~done)
        if todo.size == 0:
            break
        start = q[todo] if attempt == 0 else _random(rng, lo, hi, todo.size)
        qa, n = _dls(tree, start, poses[todo], axes, o)
        its[todo] += n
        E, pe_a, re_a = _errors(tree, qa, poses[todo], axes)
        better = E < best_E[todo]
        keep = todo[better]
        q[keep], best_E[keep], pe[keep], re[keep] = (
            qa[better],
            E[better],
            pe_a[better],
            re_a[better],
        )
        done = _solved(pe, re, o)
    per_tip = []
    for k, cols in enumerate(tree.columns):
        ok = (pe[:, k] <= o.tol_position) & (re[:, k] <= o.tol_rotation)
        status = np.where(ok, CONVERGED, BUDGET).astype(np.int64)
        per_tip.append(make_result(q[:, cols], status, its, pe[:, k], re[:, k], (N,)))
    return q, tuple(per_tip)


def _dls(
    tree: TreeModel, q: np.ndarray, poses: np.ndarray, axes: np.ndarray, o: StackedOptions
) -> tuple[np.ndarray, np.ndarray]:
    """One attempt of the damped iteration from ``q`` (n, dof): (q, iterations (n,))."""
    n, K = poses.shape[:2]
    rows = np.tile(axes > 0, K)  # the constrained rows of the stacked residual
    s = np.ones(n)
    its = np.zeros(n, dtype=np.int64)
    r, pe, re = _residual(tree, q, poses, axes)
    for _ in range(o.max_iter):
        active = ~_solved(pe, re, o)
        if not active.any():
            break
        a = np.flatnonzero(active)
        J = tree.jacobian(q[a]).reshape(a.size, K * 6, tree.dof)[:, rows]
        ra = r[a][:, rows]
        E = 0.5 * np.einsum("ij,ij->i", ra, ra)
        lam = s[a] * (E + 1e-12)
        dq = _step(J, ra, lam)
        qa = q[a]  # joints on a limit that the step pushes further out: frozen, solved again
        blocked = ((qa <= tree.lower) & (dq < 0)) | ((qa >= tree.upper) & (dq > 0))
        if blocked.any():
            dq = np.where(blocked, 0.0, _step(J * ~blocked[:, None, :], ra, lam))
        trial = np.clip(qa + dq, tree.lower, tree.upper)
        rt, pet, ret = _residual(tree, trial, poses[a], axes)
        Et = 0.5 * np.einsum("ij,ij->i", rt[:, rows], rt[:, rows])
        ok = Et < E
        take = a[ok]
        q[take], r[take], pe[take], re[take] = trial[ok], rt[ok], pet[ok], ret[ok]
        s[a] = np.where(ok, np.maximum(s[a] / 10.0, 0.1), s[a] * 10.0)
        its[a] += 1
    return q, its


def _step(J: np.ndarray, r: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """``J^T (J J^T + lam I)^-1 r`` of each configuration: (n, dof)."""
    A = J @ np.swapaxes(J, -1, -2) + lam[:, None, None] * np.eye(J.shape[1])
    return np.einsum("nji,nj->ni", J, np.linalg.solve(A, r[..., None])[..., 0])


def _residual(
    tree: TreeModel, q: np.ndarray, poses: np.ndarray, axes: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(stacked residual (n, 6K), position errors (n, K), rotation errors (n, K)) at ``q``."""
    T = tree.fk(q)
    dp = poses[..., :3, 3] - T[..., :3, 3]
    if axes[3:].any():
        w = rotvec_from_matrix(poses[..., :3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2))
    else:
        w = np.zeros_like(dp)
    e = np.concatenate([dp, w], axis=-1) * axes
    return (
        e.reshape(q.shape[0], -1),
        np.linalg.norm(e[..., :3], axis=-1),
        np.linalg.norm(e[..., 3:], axis=-1),
    )


def _errors(
    tree: TreeModel, q: np.ndarray, poses: np.ndarray, axes: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(E (n,), position errors (n, K), rotation errors (n, K)) at ``q``."""
    r, pe, re = _residual(tree, q, poses, axes)
    return 0.5 * np.einsum("ij,ij->i", r, r), pe, re


def _solved(pe: np.ndarray, re: np.ndarray, o: StackedOptions) -> np.ndarray:
    return np.all((pe <= o.tol_position) & (re <= o.tol_rotation), axis=-1)


def _random(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """Joint values uniform within the limits (unlimited joints in +-pi)."""
    a = np.where(np.isfinite(lo), lo, -np.pi)
    b = np.where(np.isfinite(hi), hi, np.pi)
    return rng.uniform(a, b, (n, lo.size))
