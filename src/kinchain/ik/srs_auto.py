"""``method="auto"``'s closed form on an S-R-S 7R arm (:mod:`.srs`): the branch within the
limits nearest ``q0`` that reaches the target, at a few arm angles.

First the arm angle of the start, ``psi0 = arm_angle(q0)`` (where ``q0`` itself reaches the
target it is one of the 8 branches at ``psi0``, so it is returned). Where ``psi0`` is
undefined (``q0`` stretched, or its wrist centre on axis 1: ``psi = 0`` is tried instead) or
no branch at it reaches the target within the limits, the arm angles ``psi0 + AROUND`` (or
``SPREAD``, where ``psi0`` is undefined) in one kernel call: 64 branches. The choice is the
compiled check's (``_backend.check_branches``: each revolute angle fitted into the limits nearest
``q0``, the FK within the tolerances, the nearest ``q0`` (Euclidean) among the in-limit hits;
status CONVERGED only then). The targets still unsolved are the caller's (auto's numerical
solver): a closed form at 9 arm angles does not cover the self-motion.
"""

from __future__ import annotations

import time

import numpy as np

from .. import _backend
from ..chain import Chain
from . import request
from .kernel_results import Answer
from .numeric import kernel_bounds
from .request import IKRequest
from .result import CONVERGED, named
from .srs import SRS

_STEP = np.pi / 8
AROUND = _STEP * np.array([-6.0, -4.0, -2.0, -1.0, 1.0, 2.0, 4.0, 6.0])  # from psi0 (rad)
SPREAD = _STEP * np.array([-7.0, -5.0, -3.0, -1.0, 1.0, 3.0, 5.0, 7.0])  # around 0, not it
assert len(AROUND) == len(SPREAD) <= _backend.SRS_MAX_ANGLES
CHUNK = 1024  # targets per kernel call under a deadline: ~5 ms
HANDOFF = 5e-7  # s per target left: auto's copy of those for the numerical solver, its marks


def solve(
    arm: SRS, chain: Chain, req: IKRequest, tol_position: float, tol_rotation: float
) -> Answer:
    """The :class:`~kinchain.ik.kernel_results.Answer` (q (N, 7), status (N,), position and
    rotation errors of q (N,)) of the targets of
    ``req`` (full poses): as ``_backend.check_branches`` returns them for the chosen branch; status
    CONVERGED where a branch reaches within the limits, else the start clamped. With a
    deadline, batches go in chunks of ``CHUNK`` targets; a chunk is not begun if it (as long
    as the last one) and the hand-off of the targets left (``HANDOFF`` each) would end past
    the deadline: those are NOT_ATTEMPTED (q0, infinite errors)."""
    tol = (tol_position, tol_rotation)
    N = len(req.poses)
    if not req.deadline or N <= CHUNK:
        return _solve(arm, chain, req, tol)
    out = Answer(
        req.q0.copy(),
        np.full(N, _backend.IK_NOT_ATTEMPTED),
        np.full(N, np.inf),
        np.full(N, np.inf),
    )
    took = 0.0  # the last chunk's time
    for start in range(0, N, CHUNK):
        began = time.monotonic()
        if began + took + HANDOFF * (N - start) >= req.deadline:  # it would end too late
            break
        rows = np.arange(start, min(N, start + CHUNK))
        for a, r in zip(out, _solve(arm, chain, request.subset(req, rows), tol)):
            a[rows] = r
        took = time.monotonic() - began
    return out


def _solve(arm: SRS, chain: Chain, req: IKRequest, tol: tuple[float, float]) -> Answer:
    """:func:`solve` of every target: at psi0, then at the angles around it (module)."""
    psi0 = _backend.srs_arm_angle(arm.packed, chain.params, req.q0)
    defined = psi0 == psi0  # not NaN
    first = (psi0 if defined.all() else np.where(defined, psi0, 0.0))[:, None]
    out = _choose(arm, chain, req, first, tol)
    status = out.status
    if len(status) and (status.item(0) if len(status) == 1 else status.max()) != CONVERGED:
        rest = np.flatnonzero(status != CONVERGED)
        sub = request.subset(req, rest)
        angles = np.where(defined[rest, None], first[rest] + AROUND, SPREAD)
        for a, r in zip(out, _choose(arm, chain, sub, np.ascontiguousarray(angles), tol)):
            a[rest] = r
    return out


def _choose(
    arm: SRS, chain: Chain, req: IKRequest, psi: np.ndarray, tol: tuple[float, float]
) -> Answer:
    """The compiled check's choice among the branches of every arm angle psi (N, K)."""
    raw, _ = _backend.srs_branches(arm.packed, chain.params, req.poses, psi)
    box, _ = kernel_bounds(chain)
    _, _, _, q, status, pe, re = _backend.check_branches(
        chain.params, box, raw, req.poses, req.weights, req.q0, *tol
    )  # branches, hits, inside (kinchain.ik.kernel_results.Checked), then the answer
    return named(Answer, (q, status, pe, re))
