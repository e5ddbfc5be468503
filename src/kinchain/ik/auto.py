"""``method="auto"`` (the default): the chain's closed form where it has one, else (and for
the targets it leaves unsolved) the numerical solver with seeded restarts.

Where the chain's geometry has a closed form (:mod:`kinchain.ik.geometry`) and a target
constrains what that form solves (a 6R arm: every axis of a full pose; a planar 2R or a
3-joint leg: the position), the answer is the branch within the limits nearest ``q0`` among
those that reach the target, exact to rounding (``iterations`` 0); on an S-R-S 7R arm the
same among the branches at the arm angle of ``q0``, else at a few others
(:mod:`kinchain.ik.srs_auto`), with every axis of a full pose weighted and no ``posture``
(a null-space preference is the numerical solver's). Every other target, and
every target the closed form does not reach within the limits, goes to the numerical solver
of :mod:`kinchain.ik.numeric` with the same start, tolerances, budget and deadline: a
singular target whose family of answers has members within the limits the closed form did
not pick is still found, and an unreachable target is still reported so by the kernel.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from typing import Any

import numpy as np

from ..chain import Chain
from ..errors import InputError
from . import analytic, numeric, options, request, srs, srs_auto
from .geometry import ClosedForm, closed_form
from .registry import Solver, register
from .request import ALL_AXES, IKRequest
from .result import CONVERGED, NOT_ATTEMPTED, TIMEOUT, IKResult, make_result, no_iterations


@dataclasses.dataclass(frozen=True)
class AutoOptions(numeric.NumericOptions):
    method = "auto"
    max_iter: int = options.option(30, options.count("max_iter", 1), "iterations per attempt")
    restarts: int = options.option(
        200, options.count("restarts", 0), "random restarts within the limits"
    )
    closed_form: bool = options.option(
        True, options.boolean("closed_form"), "use the chain's closed form where it has one"
    )


@functools.lru_cache(maxsize=256)  # chains are immutable and hash by identity
def _form(chain: Chain) -> ClosedForm | srs.SRS | None:
    try:
        form = closed_form(chain)
    except InputError:  # no closed form: an S-R-S arm's arm angles, else numerical alone
        arm = srs.find(chain)
        return arm if isinstance(arm, srs.SRS) else None
    return None if form.search else form  # a search costs ~100 solves: one is enough


def _closed(form: ClosedForm | srs.SRS, req: IKRequest) -> Any:
    """Which targets the closed form takes: True (all), False (none) or a mask ``(N,)``."""
    if isinstance(form, ClosedForm) and not form.poses:  # a planar 2R, a leg, a wrist:
        return True  # every target, judged by its FK
    if req.position_only:  # a 6R or S-R-S arm needs a full pose with every axis weighted
        return False
    if req.weights is ALL_AXES:  # the default weights of one target
        return True
    weighted = req.weights > 0
    return True if weighted.all() else np.all(weighted, axis=1)


def solve(chain: Chain, req: IKRequest) -> IKResult:
    """The closed form's nearest in-limit branch where it reaches; the kernel elsewhere."""
    o = req.options
    assert isinstance(o, AutoOptions)
    form = _form(chain) if o.closed_form else None
    if isinstance(form, srs.SRS) and o.posture is not None:  # a null-space preference:
        form = None  # the numerical solver's, which the arm angles of q0 do not honour
    take = False if form is None or not len(req.poses) else _closed(form, req)  # 0 targets
    every = take is True
    if not every and not np.any(take):
        return numeric.solve(chain, req)
    sub = req if every else request.subset(req, np.asarray(take))
    if isinstance(form, srs.SRS):
        q, status, pe, re = srs_auto.solve(form, chain, sub, o.tol_position, o.tol_rotation)
    else:
        c = analytic.checked(chain, sub)[1]
        q, status, pe, re = c.q, c.status, c.position_error, c.rotation_error
    if every and (status.item(0) if len(status) == 1 else status.max()) == CONVERGED:
        return make_result(q, status, no_iterations(len(q)), pe, re, req.batch)
    done = status == CONVERGED
    n = len(req.poses)
    out = [np.empty((n,) + a.shape[1:], a.dtype) for a in (q, status, status, pe, re)]
    rows = np.arange(n) if every else np.flatnonzero(take)
    for a, r in zip(out, (q, status, np.zeros_like(status), pe, re)):
        a[rows] = r
    solved = np.zeros(n, dtype=bool)
    solved[rows[done]] = True
    if not solved.all() and req.deadline and time.monotonic() >= req.deadline:
        # no time left for the numerical solver (it would try none): a target the closed
        # form tried and missed ran out of time (its clamped start kept); one it did not
        # take was never tried (its start, infinite errors), as the solver would say
        tried = np.zeros(n, dtype=bool)
        tried[rows] = True
        out[1][~solved & tried & (out[1] != NOT_ATTEMPTED)] = TIMEOUT
        never = ~tried
        out[0][never], out[1][never], out[2][never] = req.q0[never], NOT_ATTEMPTED, 0
        out[3][never] = out[4][never] = np.inf
    elif not solved.all():
        rest = np.flatnonzero(~solved)
        run = numeric.run(chain, request.subset(req, ~solved))
        fields = (run.q, run.status, run.iterations, run.position_error, run.rotation_error)
        for a, r in zip(out, fields):
            a[rest] = r
    q, status, its, pe, re = out
    return make_result(q, status, its, pe, re, req.batch)


register(
    Solver(
        "auto",
        "the chain's closed form where it has one (nearest q0), else damped least squares "
        "with up to 200 seeded restarts within the limits (default)",
        AutoOptions,
        solve,
        rank=0,
    )
)
