"""General 6R arms: every branch found by a many-start search, refined and clustered.

A 6R arm that has none of the closed-form geometries of :mod:`.six_joint` still has finitely
many answers for a pose, up to 16 (Raghavan & Roth), but no subproblem decomposition gives
them in closed form. IK-Geo searches two joint angles on a grid for the zeros of an
alignment error; its answers need polishing, and a grid misses roots that come in close
pairs. Here the damped least-squares kernel (``ik.c``) starts from ``STARTS`` fixed joint
vectors spread over [-pi, pi]^6 (one seeded uniform sample, the same for every call, so a
batch gives the results of single calls), without joint limits, and iterates each to
``ROOT_TOL`` (m and rad): a Newton-type iteration converges quadratically to the root whose
basin holds its start. The converged ends are wrapped into (-pi, pi] and clustered (two
within ``CLUSTER_TOL`` rad on every joint are one branch); each cluster's first member is
the branch. The count is how many were found: a root whose basin holds none of the starts
is missed. Measured on 100 poses of 4 random general arms against a 2,048-start search:
96 starts found 336 of its 336 branches, 64 found 335, 32 found 327 (tests/test_ik_search.py
checks it on 12 poses): complete in practice, not by proof.

Branches are ``(N, MAX_BRANCHES, 6)``, NaN-padded, in the order they were found.
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from .. import _backend
from ..chain import Chain
from ..rotations import wrap_angle
from . import numeric

STARTS = 96  # starts per pose
MAX_BRANCHES = 16  # a general 6R has at most 16 answers of a pose
ROOT_TOL = 1e-12  # m and rad: where an iteration counts as converged
CLUSTER_TOL = 1e-7  # rad: two converged ends this close on every joint are one branch
MAX_ITER = 40
SEED = 20240611
CLUSTER_BYTES = 1 << 25  # memory of the pairwise differences of the poses clustered at once
GEOMETRY = f"general 6R: every branch found by a {STARTS}-start search (not a closed form)"


@functools.lru_cache(maxsize=8)
def _starts(n: int) -> np.ndarray:
    return np.random.default_rng(SEED).uniform(-np.pi, np.pi, (STARTS, n))


@functools.lru_cache(maxsize=64)
def _kernel_inputs(chain: Chain) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(box without limits (4, n), reach (5,), options (IK_N_OPTS,), posture (n,))."""
    n = chain.dof
    box = np.ascontiguousarray([[-np.inf] * n, [np.inf] * n, [-np.pi] * n, [np.pi] * n])
    dls = numeric.DLSOptions(tol_position=ROOT_TOL, tol_rotation=ROOT_TOL, max_iter=MAX_ITER)
    return box, numeric.kernel_bounds(chain)[1], dls.kernel_opts, np.zeros(n)


def branches(chain: Chain, poses: np.ndarray) -> np.ndarray:
    """Every branch found for ``poses`` ``(N, 4, 4)``: ``(N, MAX_BRANCHES, 6)``, NaN-padded."""
    N, n = len(poses), chain.dof
    starts = _starts(n)
    box, reach, opts, posture = _kernel_inputs(chain)
    targets = np.ascontiguousarray(np.repeat(poses, STARTS, axis=0))
    weights = np.ones((N * STARTS, 6))
    q0 = np.ascontiguousarray(np.tile(starts, (N, 1)))
    cancel = np.zeros(1, dtype=np.int64)
    job = functools.partial(
        _backend.ik_solve, chain.params, box, reach, targets, weights, q0, opts, posture, 0, 0, 0,
        0.0, cancel, None,
    )  # fmt: skip
    worst = N * STARTS * MAX_ITER * numeric.ITERATION_S * n
    q, status, *_ = (
        job() if worst <= numeric.INTERRUPTIBLE_S else numeric._interruptible(job, cancel)
    )
    q = wrap_angle(q)
    ok = (status == _backend.IK_CONVERGED).reshape(N, STARTS)
    q = q.reshape(N, STARTS, n)
    return _clustered_chunks(q, ok)


def completed(
    first: Callable[[np.ndarray], np.ndarray], chain: Chain, poses: np.ndarray
) -> np.ndarray:
    """``first(poses)`` (another search's distinct branches, ``(N, MAX_BRANCHES, 6)``), with
    this search's merged in where it found none or an odd number: a 6R arm has an even
    number of answers of a pose that is not singular (the real roots of a real polynomial),
    so one is missing, or the pose is singular or out of reach (at ~3 ms more per pose)."""
    out = first(poses)
    found = np.isfinite(out).all(axis=-1).sum(axis=-1)
    redo = np.flatnonzero((found == 0) | (found % 2 == 1))
    if len(redo):
        out = out.copy()
        out[redo] = merged(out[redo], branches(chain, poses[redo]))
    return out


def merged(*sets: np.ndarray) -> np.ndarray:
    """The distinct branches ``(N, MAX_BRANCHES, n)`` of branch sets ``(N, B_i, n)`` of the
    same poses (NaN where none), in order: of branches within ``CLUSTER_TOL`` rad of each
    other on every joint, the first."""
    q = np.concatenate(sets, axis=1)
    return _clustered_chunks(q, np.isfinite(q).all(axis=-1))


def _clustered_chunks(q: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """:func:`_clustered` of ``q`` ``(N, S, n)`` in chunks of ``CLUSTER_BYTES``."""
    N, S, n = q.shape
    out = np.full((N, MAX_BRANCHES, n), np.nan)
    step = max(1, CLUSTER_BYTES // (8 * n * S * S))
    for lo in range(0, N, step):
        out[lo : lo + step] = _clustered(q[lo : lo + step], ok[lo : lo + step])
    return out


def _clustered(q: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """One member of each cluster of the converged ends ``q`` ``(M, S, n)`` (``ok`` ``(M,
    S)``), first found first: ``(M, MAX_BRANCHES, n)``."""
    M, S, n = q.shape
    diff = q[:, :, None, :] - q[:, None, :, :]
    gap = np.abs(wrap_angle(diff)).max(axis=-1)  # (M, S, S)
    earlier = np.tri(S, S, -1, dtype=bool).T  # [i, j]: i < j
    close = (gap <= CLUSTER_TOL) & earlier & ok[:, :, None]
    first = ok & ~close.any(axis=1)  # converged, and no converged earlier end is this one
    rank = np.cumsum(first, axis=1) - 1
    keep = first & (rank < MAX_BRANCHES)
    out = np.full((M, MAX_BRANCHES, n), np.nan)
    m, s = np.nonzero(keep)
    out[m, rank[m, s]] = q[m, s]
    return out
