"""The result of an inverse-kinematics solve: answers and how they were reached."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .. import _backend

# Why a solve stopped, by the status codes of the kernels (the backend's IK_* constants)
CONVERGED, BUDGET, STALLED, AT_LIMIT = (
    _backend.IK_CONVERGED,
    _backend.IK_BUDGET,
    _backend.IK_STALLED,
    _backend.IK_AT_LIMIT,
)
UNREACHABLE, TIMEOUT, NOT_ATTEMPTED = (
    _backend.IK_UNREACHABLE,
    _backend.IK_TIMEOUT,
    _backend.IK_NOT_ATTEMPTED,
)
NO_PROGRESS, NO_BRANCH = _backend.IK_NO_PROGRESS, _backend.IK_NO_BRANCH
_TEXT = {
    CONVERGED: "converged",
    BUDGET: "iteration budget exhausted",
    STALLED: "stalled in a local minimum",
    AT_LIMIT: "stalled at a joint limit",
    UNREACHABLE: "target unreachable: beyond the reach of the chain",
    TIMEOUT: "time budget exhausted",
    NOT_ATTEMPTED: "not attempted: the time budget ran out before this target was tried",
    NO_PROGRESS: "restarts made no progress: the target is likely out of reach of the chain "
    "within its joint limits",
    NO_BRANCH: "no branch found: the chain's IK is a search, not a closed form, and the target "
    "lies within its reach, so it may be reachable (method='auto' iterates)",
}
named = tuple.__new__  # named(Cls, fields): a NamedTuple of its fields in order, in half the time
MESSAGES = tuple(_TEXT[code] for code in range(_backend.IK_N_STATUS))  # index: status code


class IKResult(NamedTuple):
    """Joint solution(s) with success flags, errors and the reason each solve stopped.

    For one target the fields are scalars and ``q`` is ``(dof,)``; for a batch of targets of
    shape ``(...)`` they are arrays of that shape and ``q`` is ``(..., dof)``. ``q`` is always
    within the joint limits. ``position_error`` (m) and ``rotation_error`` (rad, full angle)
    are measured on the constrained axes of the target (a position-only target has rotation
    error 0), unweighted; ``success`` is true only where both are within the tolerances.
    Targets a ``timeout`` left untried keep their start, with infinite errors and the
    message "not attempted: ...". Closed-form
    solvers also fill ``solutions`` ``(..., branches, dof)`` with every branch. A named
    tuple: read its fields by name.
    """

    q: np.ndarray
    success: np.ndarray | bool
    iterations: np.ndarray | int
    position_error: np.ndarray | float
    rotation_error: np.ndarray | float
    status: np.ndarray | int
    solutions: np.ndarray | None = None

    @property
    def message(self) -> str | np.ndarray:
        """Why the solve stopped, e.g. "converged" (an array of strings for a batch)."""
        if np.ndim(self.status) == 0:
            return MESSAGES[int(self.status)]
        return np.array(MESSAGES, dtype=object)[np.asarray(self.status)]

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.success))

    def __repr__(self) -> str:
        if np.ndim(self.status) == 0:
            return (
                f"IKResult(success={bool(self.success)}, message={self.message!r}, "
                f"iterations={int(self.iterations)}, "
                f"position_error={float(self.position_error):.3g}, "
                f"rotation_error={float(self.rotation_error):.3g}, "
                f"q={np.round(self.q, 6).tolist()})"
            )
        return f"IKResult(batch {np.shape(self.status)}, success rate {self.success_rate:.4f})"


def record_dtype(dof: int) -> np.dtype:
    """The structured dtype of one solved target, the fields of an IKResult: ``q``
    ``(dof,)``, ``success``, ``position_error``, ``rotation_error``, ``iterations``,
    ``status`` (for record arrays: batch files, Dask blocks)."""
    return np.dtype(
        [
            ("q", np.float64, (dof,)),
            ("success", np.bool_),
            ("position_error", np.float64),
            ("rotation_error", np.float64),
            ("iterations", np.int64),
            ("status", np.int64),
        ]
    )


def as_records(res: IKResult) -> np.ndarray:
    """A batch result ``(N,)`` as a record array of :func:`record_dtype`."""
    q = np.asarray(res.q)
    out = np.empty(len(q), record_dtype(q.shape[-1]))
    for name in out.dtype.names or ():
        out[name] = getattr(res, name)
    return out


def no_iterations(n: int) -> np.ndarray:
    """The iteration counts ``(n,)`` of closed-form answers: 0 (read-only)."""
    return _ZERO if n == 1 else np.zeros(n, dtype=np.int64)


_ZERO = np.zeros(1, dtype=np.int64)
_ZERO.setflags(write=False)


def make_result(
    q: np.ndarray,
    status: np.ndarray,
    iterations: np.ndarray,
    position_error: np.ndarray,
    rotation_error: np.ndarray,
    batch: tuple[int, ...],
    solutions: np.ndarray | None = None,
) -> IKResult:
    """The result of ``N`` solves (arrays with a leading axis N) in the targets' batch shape;
    scalars for one target (``batch == ()``)."""
    if batch == ():  # the single-call path: the tuple built directly (half the time)
        s = status.item(0)
        return named(
            IKResult,
            (
                q[0],
                s == CONVERGED,
                iterations.item(0),
                position_error.item(0),
                rotation_error.item(0),
                s,
                None if solutions is None else solutions[0],
            ),
        )
    return IKResult(
        q.reshape(batch + q.shape[-1:]),
        (status == CONVERGED).reshape(batch),
        iterations.reshape(batch),
        position_error.reshape(batch),
        rotation_error.reshape(batch),
        status.reshape(batch),
        None if solutions is None else solutions.reshape(batch + solutions.shape[1:]),
    )


@dataclass(frozen=True)
class TreeIKResult:
    """The joint values of a tree's IK and, per tip, how its chain's solve went.

    For targets of batch shape ``(...)``: ``q`` ``(..., dof)`` (each tip's answer in its
    columns, always within the limits), ``success`` ``(...)`` (every tip reached; a bool
    for one configuration), ``tip_success``, ``position_error`` (m), ``rotation_error``
    (rad, full angle) and ``status`` ``(..., n_tips)`` in the order of ``tips``, and
    ``per_tip``: each tip's :class:`kinchain.ik.result.IKResult` (its ``solutions`` hold
    every closed-form branch with ``method="analytic"``).
    """

    q: np.ndarray
    success: np.ndarray | bool
    tip_success: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    status: np.ndarray
    tips: tuple[str, ...]
    per_tip: tuple[IKResult, ...]

    @property
    def message(self) -> np.ndarray:
        """Why each tip's solve stopped ``(..., n_tips)``, e.g. "converged"."""
        return np.stack([np.asarray(r.message, dtype=object) for r in self.per_tip], axis=-1)

    @property
    def solutions(self) -> tuple[np.ndarray | None, ...]:
        """Every closed-form branch per tip, ``(..., B, chain dof)`` each (``None`` for a
        numerical method)."""
        return tuple(r.solutions for r in self.per_tip)

    @property
    def success_rate(self) -> float:
        """Fraction of configurations whose tips all reached their targets."""
        return float(np.mean(self.success))

    def __repr__(self) -> str:
        if np.ndim(self.success) == 0:
            hits = ", ".join(f"{t}: {bool(s)}" for t, s in zip(self.tips, self.tip_success))
            return f"TreeIKResult(success={bool(self.success)}, {hits})"
        return f"TreeIKResult(batch {np.shape(self.success)}, success rate {self.success_rate:.4f})"
