"""``method="analytic"``: the closed form of the chain's geometry, every branch.

The geometry is detected from the chain (:mod:`kinchain.ik.geometry`); ``.q`` is the branch
within the limits nearest ``q0`` (home by default) among those that reach the target, and
``.solutions`` holds every branch (NaN where out of reach). :func:`solve_all` returns the
branches that reach, with a count and a within-limits flag each.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike

from .. import _backend as B
from ..chain import Chain
from ..errors import InputError
from ..rotations import rotvec_from_matrix
from . import options as O
from . import request
from .geometry import ClosedForm, closed_form
from .registry import Solver, register
from .request import IKRequest
from .result import AT_LIMIT, CONVERGED, UNREACHABLE, IKResult, make_result

LIMIT_ULPS = B.LIMIT_ULPS  # a branch this many ulp beyond a limit is taken onto it


@dataclasses.dataclass(frozen=True)
class AnalyticOptions(O.Tolerances):
    method = "analytic"


def fit_limits(
    q: np.ndarray, ref: np.ndarray, lower: np.ndarray, upper: np.ndarray, revolute: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Branches ``q`` ``(N, B, n)`` moved into the limits where they can be: revolute angles
    by the multiple of 2 pi nearest ``ref`` ``(N, n)`` that lies within them, and values
    within LIMIT_ULPS ulp of a limit onto it. Returns (q, within limits (N, B))."""
    r = ref[:, None, :]
    k0 = np.round((r - q) / (2 * np.pi))
    best = np.full_like(q, np.nan)
    gap = np.full(q.shape, np.inf)
    slack_lo = LIMIT_ULPS * np.spacing(np.maximum(np.abs(lower), 1.0))
    slack_hi = LIMIT_ULPS * np.spacing(np.maximum(np.abs(upper), 1.0))
    for dk in (0.0, -1.0, 1.0):
        c = np.where(revolute, q + 2 * np.pi * (k0 + dk), q)
        c = np.where((c < lower) & (c >= lower - slack_lo), lower, c)
        c = np.where((c > upper) & (c <= upper + slack_hi), upper, c)
        ok = (c >= lower) & (c <= upper)
        d = np.where(ok, np.abs(c - r), np.inf)
        better = d < gap
        best = np.where(better, c, best)
        gap = np.where(better, d, gap)
    inside = np.all(np.isfinite(gap), axis=-1)
    return np.where(np.isnan(best), q, best), inside


def solve(chain: Chain, req: IKRequest) -> IKResult:
    """Every branch of the chain's closed form; the in-limit one nearest q0 that reaches."""
    with np.errstate(invalid="ignore"):  # NaN marks the branches out of reach
        return _solve(chain, req)


def _branches(
    chain: Chain, req: IKRequest
) -> tuple[ClosedForm, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """(form, branches (N, B, n) fitted into the limits, finite (N, B), reaching the target
    within the tolerances (N, B), within the limits (N, B), and from the kernel of a 6R arm
    the position and rotation errors (N, B, 2) of each, else None)."""
    o = req.options
    assert isinstance(o, AnalyticOptions)
    form = _form(chain, req)
    if form.six_r is not None:  # the compiled kernel: branches, fit and checks in one call
        sols, hits, inside, _, errors = _six_r(chain, form, req, False, (req.poses.shape[0],))
        return form, sols, np.isfinite(sols).all(axis=-1), hits, inside, errors
    poses, W = req.poses, req.weights
    N, n = poses.shape[0], chain.dof
    raw = form.branches(poses)  # (N, B, n)
    nb = raw.shape[1]
    sols, inside = fit_limits(raw, req.q0, chain.lower, chain.upper, chain.revolute)
    finite = np.isfinite(sols).all(axis=-1)
    flat = np.ascontiguousarray(np.where(finite[..., None], sols, 0.0).reshape(-1, n))
    T = chain.fk(flat).reshape(N, nb, 4, 4)
    pe = np.linalg.norm((T[..., :3, 3] - poses[:, None, :3, 3]) * (W[:, None, :3] > 0), axis=-1)
    rotation = bool(np.any(W[:, 3:] > 0))  # else every rotation error is 0: skip them
    R_err = np.swapaxes(T[..., :3, :3], -1, -2) @ poses[:, None, :3, :3] if rotation else None
    re = (
        np.linalg.norm(rotvec_from_matrix(R_err) * (W[:, None, 3:] > 0), axis=-1)
        if R_err is not None
        else np.zeros(pe.shape)
    )
    hits = finite & (pe <= o.tol_position) & (re <= o.tol_rotation)
    return form, sols, finite, hits, inside & finite, None


def _form(chain: Chain, req: IKRequest) -> ClosedForm:
    """The chain's closed form, if it solves the request's kind of target."""
    form = closed_form(chain)
    if form.poses and req.position_only:
        raise InputError(
            f"method 'analytic' on robot {chain.name!r} ({form.geometry}) needs full poses "
            f"(..., 4, 4) as targets, got positions of shape {req.batch + (3,)}"
        )
    return form


def _six_r(
    chain: Chain, form: ClosedForm, req: IKRequest, only_hits: bool, batch: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's (q (*batch, 8, 6), hits (*batch, 8), inside (*batch, 8), count (*batch),
    errors (*batch, 8, 2); hits and errors None with only_hits) of a 6R arm."""
    o, six = req.options, form.six_r
    assert isinstance(o, AnalyticOptions) and six is not None
    return B.six_r_solve(  # type: ignore[return-value]  # hits is None only with only_hits
        six.packed, chain.params, req.poses, req.q0, six.box, req.weights, o.tol_position,
        o.tol_rotation, only_hits, batch,
    )  # fmt: skip


def _solve(chain: Chain, req: IKRequest) -> IKResult:
    _, sols, finite, hits, inside, errors = _branches(chain, req)
    poses, W = req.poses, req.weights
    N = poses.shape[0]
    dist = np.linalg.norm(np.where(finite[..., None], sols, np.inf) - req.q0[:, None], axis=-1)
    # rank: reaching and within the limits, then reaching, then nearest
    near = np.where(np.isfinite(dist), dist / (1.0 + dist), 1.0) * 0.5  # in [0, 0.5]
    rank = np.where(hits & inside, 0.0, np.where(hits, 1.0, 2.0)) + near
    pick = np.argmin(np.where(finite, rank, np.inf), axis=1)
    rows = np.arange(N)
    good = (hits & inside)[rows, pick]
    q = np.where(good[:, None], sols[rows, pick], np.clip(req.q0, chain.lower, chain.upper))
    status = np.where(good, CONVERGED, np.where(hits.any(axis=1), AT_LIMIT, UNREACHABLE)).astype(
        np.int64
    )
    its = np.zeros(N, dtype=np.int64)
    if errors is not None and good.all():  # the kernel measured the picked branches
        pe_q, re_q = errors[rows, pick, 0], errors[rows, pick, 1]
        return make_result(q, status, its, pe_q, re_q, req.batch, sols)
    q_T = chain.fk(np.ascontiguousarray(q))
    pe_q = np.linalg.norm((q_T[:, :3, 3] - poses[:, :3, 3]) * (W[:, :3] > 0), axis=-1)
    re_q = (
        np.linalg.norm(
            rotvec_from_matrix(np.swapaxes(q_T[:, :3, :3], -1, -2) @ poses[:, :3, :3])
            * (W[:, 3:] > 0),
            axis=-1,
        )
        if np.any(W[:, 3:] > 0)
        else np.zeros(N)
    )
    return make_result(q, status, its, pe_q, re_q, req.batch, sols)


@dataclasses.dataclass(frozen=True)
class IKBranches:
    """Every closed-form answer of a target: :func:`solve_all`'s result.

    For targets of batch shape ``(...)``: ``q`` ``(..., B, dof)``, the branches that reach
    the target within the tolerances (revolute angles moved by multiples of 2 pi into the
    limits where they fit, nearest ``q0``), NaN where a branch does not exist or misses the
    target; ``count`` ``(...)``, how many reach; ``within_limits`` ``(..., B)``, which of
    them lie within the joint limits; ``geometry``, the closed form's name. At a singular
    target two branches may coincide (the elbow straight), or one stand for a family (the
    wrist aligned: one of its angles is chosen).
    """

    q: np.ndarray
    count: np.ndarray
    within_limits: np.ndarray
    geometry: str

    @classmethod
    def _of(
        cls, q: np.ndarray, count: np.ndarray, within_limits: np.ndarray, geometry: str
    ) -> IKBranches:
        """The same as ``IKBranches(...)`` in half the time (a call of one target takes a few
        microseconds): the fields go straight into the instance's dict, which the frozen
        dataclass's ``__init__`` fills one ``object.__setattr__`` at a time."""
        out = object.__new__(cls)
        vars(out).update(q=q, count=count, within_limits=within_limits, geometry=geometry)
        return out


class _HasChain(Protocol):  # a kinchain.Robot (the ik package never imports robot.py)
    @property
    def chain(self) -> Chain: ...


def solve_all(
    robot: _HasChain, target: ArrayLike, q0: ArrayLike | None = None, **options: Any
) -> IKBranches:
    """Every branch of ``robot``'s closed form that reaches ``target`` (a pose ``(..., 4, 4)``,
    or a position ``(..., 3)`` for the chains that solve positions), as an
    :class:`IKBranches`. ``q0`` (default home) picks the turn of each revolute angle;
    ``options``: ``tol_position`` (m) and ``tol_rotation`` (rad), as for
    ``robot.ik(target, method="analytic")``. A chain without a closed form raises
    InputError naming the geometries that have one."""
    chain = robot.chain
    req = request.make(chain, _SOLVER, target, q0, options)
    form = _form(chain, req)
    if form.six_r is not None:  # one kernel call does it all, in the batch's shape
        q, _, within, count, _ = _six_r(chain, form, req, True, req.batch)
        return IKBranches._of(q, count, within, form.geometry)
    with np.errstate(invalid="ignore"):
        _, sols, _, hits, inside, _ = _branches(chain, req)
    q = np.where(hits[..., None], sols, np.nan)
    q.setflags(write=False)
    shape = req.batch + sols.shape[1:]
    count, within = hits.sum(axis=-1).reshape(req.batch), (inside & hits).reshape(shape[:-1])
    return IKBranches(q.reshape(shape), count, within, form.geometry)


_SOLVER = register(
    Solver(
        "analytic",
        "the closed form of the chain's geometry (planar 2R, 3-joint leg, spherical wrist, "
        "6R with a spherical wrist or three parallel axes), every branch",
        AnalyticOptions,
        solve,
    )
)
