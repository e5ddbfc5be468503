"""The redundancy parameter of a 7R arm's closed form: an arm angle or a locked joint.

A 7R arm reaching a pose moves through a one-parameter family of configurations (its
self-motion). Fixing the parameter leaves finitely many branches, in closed form:

- ``Redundancy.arm_angle(psi)``: S-R-S arms (minibot-7R, the iiwa): the elbow's angle about
  the shoulder-wrist line (:mod:`.srs`, which states the convention): 8 branches;
- ``Redundancy.joint(k, value)``: joint ``k`` (0-based, as in ``q[..., k]``, or its name)
  held at ``value``: 8 branches; on an S-R-S arm by its own subproblems (:func:`.srs.locked`,
  any joint but the elbow), on any other 7R by the closed form of the 6R arm left
  (:mod:`.locked_joint`; the Panda's joints 6 and 7, say).

Values broadcast against the targets' batch shape: one pose and ``psi`` of shape ``(S,)``
is a sweep of the self-motion in one call, with results of batch shape ``(S,)``.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from .. import _backend, _validate
from ..chain import Chain
from ..errors import InputError
from . import srs
from .geometry import ClosedForm, closed_form
from .locked_joint import locked
from .request import IKRequest

EXPAND_BYTES = 1 << 31  # at most this much memory for targets broadcast against the values
TARGET_BYTES = 1024  # about what one target takes: its pose, weights, start, branches twice
USAGE = (
    "kinchain.ik.Redundancy.arm_angle(psi) (S-R-S arms) or "
    "kinchain.ik.Redundancy.joint(k, value) (joint k, 0-based, held at value)"
)


@dataclass(frozen=True, eq=False)
class Redundancy:
    """A 7R arm's redundancy parameter: ``kind`` "arm_angle" or "joint", ``value`` (rad,
    read-only, any shape broadcasting against the targets' batch) and, for a joint, its
    ``index`` (0-based) or name. Build it with :meth:`arm_angle` or :meth:`joint`."""

    kind: str
    value: np.ndarray
    index: int | str | None = None
    __hash__: ClassVar[None] = None  # type: ignore[assignment]  # holds an array

    @classmethod
    def arm_angle(cls, psi: ArrayLike) -> Redundancy:
        """The arm angle ``psi`` (rad) of an S-R-S arm; see :mod:`kinchain.ik.srs`."""
        return cls("arm_angle", _values(psi, "the arm angle psi"))

    @classmethod
    def joint(cls, joint: int | str, value: ArrayLike) -> Redundancy:
        """Joint ``joint`` (0-based index, or the joint's name) held at ``value`` (rad)."""
        if not isinstance(joint, str):
            joint = _validate.integer(joint, "the locked joint's index", 0, 6)
        return cls("joint", _values(value, f"the value of locked joint {joint!r}"), joint)

    def __repr__(self) -> str:
        v = self.value.item() if self.value.ndim == 0 else f"<array {self.value.shape}>"
        if self.kind == "joint":
            return f"Redundancy.joint({self.index!r}, {v})"
        return f"Redundancy.arm_angle({v})"


def _values(v: ArrayLike, what: str) -> np.ndarray:
    arr = np.array(_validate.as_float_array(v, what), dtype=np.float64)
    arr.setflags(write=False)
    return arr


def check(v: Any, dof: int) -> Redundancy | None:
    """The ``redundancy`` option: None, or a :class:`Redundancy` on a 7-joint chain."""
    if v is None:
        return None
    if not isinstance(v, Redundancy):
        raise InputError(f"redundancy must be None or {USAGE}, got {_validate._describe(v)}")
    if dof != 7:
        raise InputError(f"a redundancy parameter is for 7-joint arms; this robot has {dof}")
    return v


def expand(req: IKRequest) -> IKRequest:
    """The request broadcast to the batch shape of its targets and its redundancy values."""
    red = getattr(req.options, "redundancy", None)
    if red is None or red.value.shape == () or red.value.shape == req.batch:
        return req
    try:
        batch = np.broadcast_shapes(req.batch, red.value.shape)
    except ValueError:
        raise InputError(
            f"the redundancy values of shape {red.value.shape} do not broadcast with the "
            f"targets' batch shape {req.batch}"
        ) from None
    if batch == req.batch:
        return req
    n = int(np.prod(batch, dtype=np.float64))
    if n * TARGET_BYTES > EXPAND_BYTES:
        raise InputError(
            f"the redundancy values of shape {red.value.shape} broadcast with the targets' "
            f"batch shape {req.batch} to {batch}: {n:,} targets, about "
            f"{n * TARGET_BYTES / 2**30:.1f} GiB; at most {EXPAND_BYTES // TARGET_BYTES:,} "
            f"targets ({EXPAND_BYTES / 2**30:g} GiB) in one call: split it (a loop over the "
            "values or the targets)"
        )

    def grow(a: np.ndarray, tail: tuple[int, ...]) -> np.ndarray:
        full = np.broadcast_to(a.reshape(req.batch + tail), batch + tail)
        return np.ascontiguousarray(full).reshape((-1,) + tail)

    return req._replace(
        poses=grow(req.poses, (4, 4)),
        weights=grow(req.weights, (6,)),
        q0=grow(req.q0, (req.q0.shape[-1],)),
        batch=batch,
    )


@dataclass(frozen=True)
class RedundantForm(ClosedForm):
    """A 7R closed form at given redundancy values: ``branches`` is a :class:`_Branches`,
    whose ``singular`` (N,) says, once called, where the parameter does not fix them (see
    :func:`form`)."""


class _Branches:
    """The branches (N, 8, 7) of the request's targets at their redundancy values and where
    they are singular (N,): ``solve(poses) -> (q, singular)``, computed when first asked for
    (a form is built twice per call of solve_all; its branches are computed once)."""

    def __init__(self, solve: Callable[[np.ndarray], tuple[np.ndarray, ...]]) -> None:
        self.solve = solve
        self.q: np.ndarray | None = None
        self.singular: np.ndarray | None = None

    def __call__(self, poses: np.ndarray) -> np.ndarray:
        if self.q is None:
            self.q, self.singular = self.solve(poses)
        assert poses.shape[0] == self.q.shape[0], "the request's own targets"
        return self.q


def form(chain: Chain, red: Redundancy | None, req: IKRequest) -> ClosedForm:
    """The closed form of ``chain`` (with ``red`` on a 7R) for the request's targets."""
    if red is None:
        try:
            return closed_form(chain)
        except InputError as exc:
            if chain.dof != 7:
                raise
            fits = (
                " (an S-R-S arm: an arm angle fits)" if isinstance(srs.find(chain), srs.SRS) else ""
            )
            raise InputError(
                f"{exc}. A 7R arm moves with its target fixed: its closed form takes a "
                f"redundancy parameter{fits}: pass redundancy={USAGE}"
            ) from None
    N = req.poses.shape[0]
    if red.value.shape == req.batch:
        values = np.ascontiguousarray(red.value.reshape(N))
    else:
        values = np.full(N, float(red.value)) if red.value.ndim == 0 else (
            np.ascontiguousarray(np.broadcast_to(red.value, req.batch).reshape(N)))  # fmt: skip
    if red.kind == "arm_angle":
        arm = srs.find(chain)
        if isinstance(arm, str):
            raise InputError(
                f"robot {chain.name!r} has no arm angle: it is not an S-R-S arm ({srs.STRUCTURE}): "
                f"{arm}. Lock a joint instead: kinchain.ik.Redundancy.joint(k, value)"
            )
        psi = values[:, None]

        def at_angle(poses: np.ndarray, arm: srs.SRS = arm) -> tuple[np.ndarray, np.ndarray]:
            return _backend.srs_branches(arm.packed, chain.params, poses, psi)

        return RedundantForm(f"{srs.GEOMETRY}, at an arm angle", _Branches(at_angle), poses=True)
    k = _index(chain, red.index)
    arm = srs.find(chain)
    # S-R-S subproblems: a shoulder joint, or a wrist joint if the arm reversed is S-R-S too
    # (the elbow: locked() says why not)
    if isinstance(arm, srs.SRS) and (k < 3 or (k > 3 and srs.reversed_arm(chain) is not None)):
        geometry = f"{srs.GEOMETRY}, joint {k + 1} ({chain.joints[k].name!r}) locked"
        held = functools.partial(srs.locked, arm, k=k, value=values)
        return RedundantForm(geometry, _Branches(held), poses=True)
    lock = locked(chain, k)
    return RedundantForm(
        lock.geometry, _Branches(functools.partial(lock.branches, values=values)), poses=True
    )


def _index(chain: Chain, joint: int | str | None) -> int:
    names = [j.name for j in chain.joints]
    if isinstance(joint, str):
        if joint not in names:
            raise InputError(f"robot {chain.name!r} has no joint {joint!r}; its joints: {names}")
        return names.index(joint)
    assert isinstance(joint, int), "Redundancy.joint checked it"
    return joint


def singular(form: ClosedForm, batch: tuple[int, ...]) -> np.ndarray | None:
    """``(...)`` bool of a redundant form (see :class:`RedundantForm`), else None."""
    if not isinstance(form, RedundantForm) or not isinstance(form.branches, _Branches):
        return None
    bad = form.branches.singular
    return None if bad is None else bad.reshape(batch)
