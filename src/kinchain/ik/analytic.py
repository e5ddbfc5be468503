"""``method="analytic"``: the closed form of the chain's geometry, every branch.

The geometry is detected from the chain (:mod:`kinchain.ik.geometry`); ``.q`` is the branch
within the limits nearest ``q0`` (home by default) among those that reach the target, and
``.solutions`` holds every branch (NaN where out of reach). :func:`solve_all` returns the
branches that reach, with a count and a within-limits flag each.
"""

from __future__ import annotations

import dataclasses
from typing import Any, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike

from .. import _backend
from ..chain import Chain
from ..errors import InputError
from . import options, redundancy, request
from .geometry import ClosedForm
from .kernel_results import Checked
from .numeric import kernel_bounds
from .redundancy import Redundancy
from .redundancy import check as check_redundancy
from .registry import Solver, register
from .request import IKRequest
from .result import NO_BRANCH, UNREACHABLE, IKResult, make_result, named, no_iterations


@dataclasses.dataclass(frozen=True)
class AnalyticOptions(options.Tolerances):
    method = "analytic"
    redundancy: Redundancy | None = options.option(
        None, check_redundancy, "a 7R arm's arm angle or locked joint (kinchain.ik.Redundancy)"
    )


def solve(chain: Chain, req: IKRequest) -> IKResult:
    """Every branch of the chain's closed form; the in-limit one nearest q0 that reaches."""
    return _solve(chain, redundancy.expand(req))


def checked(chain: Chain, req: IKRequest) -> tuple[ClosedForm, Checked]:
    """The closed form's branches of every target of ``req``, checked: (form,
    :class:`~kinchain.ik.kernel_results.Checked`); see
    ``src/kinchain/_c/branches.c`` (``six_r.c`` for a 6R form: its kernel checks and
    chooses in the same call). A search (``form.search``: no branch found is no proof)
    says ``NO_BRANCH`` where no branch reaches a target within the chain's reach ball, and
    ``UNREACHABLE`` beyond it only."""
    o = req.options  # analytic's, or another method's tolerances (auto's): no redundancy
    assert isinstance(o, options.Tolerances)
    form = redundancy.form(chain, getattr(o, "redundancy", None), req)
    if form.poses and req.position_only:
        raise InputError(
            f"method 'analytic' on robot {chain.name!r} ({form.geometry}) needs full poses "
            f"(..., 4, 4) as targets, got positions of shape {req.batch + (3,)}"
        )
    if form.six_r is not None:  # the 6R kernel checks and chooses in the same call (six_r.c)
        sols, hits, inside, _, _, q, status, pe, re = _six_r(
            chain, form, req, False, (len(req.poses),)
        )
        return form, named(Checked, (sols, hits, inside, q, status, pe, re))
    with np.errstate(invalid="ignore"):  # NaN marks the branches out of reach
        raw = np.ascontiguousarray(form.branches(req.poses), dtype=np.float64)  # (N, B, n)
    box, reach = kernel_bounds(chain)
    args = (req.poses, req.weights, req.q0, o.tol_position, o.tol_rotation)
    out = named(Checked, _backend.check_branches(chain.params, box, raw, *args))
    if form.search:  # not a complete formulation: "unreachable" only beyond the reach ball
        status = out.status
        far = np.linalg.norm(req.poses[:, :3, 3] - reach[1:4], axis=-1) > reach[4] + o.tol_position
        status[(status == UNREACHABLE) & ~far] = NO_BRANCH
    return form, out


def _solve(chain: Chain, req: IKRequest) -> IKResult:
    _, out = checked(chain, req)
    q, status, pe, re = out.q, out.status, out.position_error, out.rotation_error
    return make_result(q, status, no_iterations(len(q)), pe, re, req.batch, out.branches)


def _six_r(
    chain: Chain, form: ClosedForm, req: IKRequest, only_hits: bool, batch: tuple[int, ...]
) -> tuple[Any, ...]:
    """The 6R kernel's outputs for a 6R arm's targets (``_backend.six_r_solve``): every branch in
    the shape ``batch``, and with ``only_hits`` False the chosen answer too."""
    o, six = req.options, form.six_r
    return _backend.six_r_solve(
        six.packed, chain.params, req.poses, req.q0, six.box, req.weights,  # type: ignore[union-attr]
        o.tol_position, o.tol_rotation, only_hits, batch,  # type: ignore[attr-defined]
    )  # fmt: skip


class IKBranches(NamedTuple):
    """Every closed-form answer of a target: :func:`solve_all`'s result, a named tuple.

    For targets of batch shape ``(...)``: ``q`` ``(..., B, dof)``, the branches that reach
    the target within the tolerances (revolute angles moved by multiples of 2 pi into the
    limits where they fit, nearest ``q0``), NaN where a branch does not exist or misses the
    target; ``count`` ``(...)``, how many reach; ``within_limits`` ``(..., B)``, which of
    them lie within the joint limits; ``geometry``, the closed form's name. At a singular
    target two branches may coincide (the elbow straight), or one stand for a family (the
    wrist aligned: one of its angles is chosen). ``singular`` ``(...)`` bool, for a 7R arm
    given a redundancy parameter: where the parameter does not fix the branches (see
    :mod:`kinchain.ik.redundancy`); None otherwise.
    """

    q: np.ndarray
    count: np.ndarray  # type: ignore[assignment]  # the field hides tuple.count
    within_limits: np.ndarray
    geometry: str
    singular: np.ndarray | None = None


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
    ``robot.ik(target, method="analytic")``, and for a 7R arm ``redundancy``, a
    :class:`kinchain.ik.Redundancy` (an arm angle or a locked joint, whose values broadcast
    against the targets' batch shape). A chain without a closed form raises InputError
    naming the geometries that have one; a ``robot`` that is not a Robot, an InputError
    saying what it got."""
    chain = request.chain_of(robot, "solve_all")
    req = request.make(chain, _SOLVER, target, q0, options)
    red = req.options.redundancy  # type: ignore[attr-defined]
    if red is not None:  # its values broadcast against the targets
        req = redundancy.expand(req)
    form = redundancy.form(chain, red, req)
    if form.six_r is not None and not req.position_only:  # one kernel call does it all
        sols, _, inside, count, *_ = _six_r(chain, form, req, True, req.batch)
        return named(IKBranches, (sols, count, inside, form.geometry, None))
    form, out = checked(chain, req)
    sols, hits, inside = out.branches, out.hits, out.inside
    q = np.where(hits[..., None], sols, np.nan)
    q.setflags(write=False)
    shape = req.batch + sols.shape[1:]
    count, within = hits.sum(axis=-1).reshape(req.batch), (inside & hits).reshape(shape[:-1])
    return IKBranches(
        q.reshape(shape), count, within, form.geometry, redundancy.singular(form, req.batch)
    )


_SOLVER = register(
    Solver(
        "analytic",
        "the closed form of the chain's geometry (planar 2R, 3-joint leg, spherical wrist, "
        "6R with a spherical wrist or three parallel axes, 7R given redundancy=), every branch; "
        "6R arms with two axes meeting or parallel by a 1-D search, near a class by its "
        "branches polished, any other by a many-start search",
        AnalyticOptions,
        solve,
        rank=50,
    )
)
