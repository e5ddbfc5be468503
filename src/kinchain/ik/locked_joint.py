"""A 7R arm with one joint locked: the closed form of the 6R arm that remains.

Locking joint ``k`` at ``v`` folds its transform ``L(v) = pre_k Rz(v + offset_k) post_k``
into its neighbours: ``T = A(q_<k) L(v) B(q_>k)``. The 6R chain ``A L(v) B`` is solved by
its closed form (:func:`kinchain.ik.geometry.closed_form`), or, when it has none, by that of
the chain reversed (tool to base: ``T^-1 = tool^-1 ... post_i^-1 Rz(-(q_i + offset_i))
pre_i^-1 ... base^-1``, so a 6R whose first three axes meet, like an S-R-S arm without a
wrist joint, is a Pieper arm seen from its tool), and ``v`` is put back in place ``k``.

For the first and the last joint the 6R chain does not depend on ``v``: ``L(v)`` moves to
the target (``A^-1`` of the base side, or ``B^-1`` of the tool side), so the whole batch is
one call of one closed form. For a middle joint the constants of the 6R depend on ``v``;
its targets are solved in groups of equal ``v``: one 6R chain, built and detected, per
distinct value (an S-R-S arm does not come here: :func:`kinchain.ik.srs.locked` solves its
locked joints vectorized).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import transforms as tf
from ..chain import Chain, Joint
from ..errors import InputError, NoSphericalWristError
from .decoupled import find_wrist
from .geometry import closed_form
from .reverse import from_tool, reverse

MIDDLE_PROBE = 0.5  # rad: the value at which a middle joint's 6R is checked for a closed form
Solve6 = Callable[[np.ndarray], np.ndarray]


def _why(exc: InputError) -> str:
    text = str(exc)
    return text.split("closed-form IK: ", 1)[-1].split(". Closed forms exist for", 1)[0]


def solver6(chain: Chain, flip: bool | None = None) -> tuple[str, Solve6, bool] | str:
    """(geometry, branches(poses) -> (N, B, 6), reversed) of a 6R chain's closed form, the
    chain direct or reversed (``flip``: only that way; None: direct, else reversed); else
    why it has none. Not cached (a chain per locked value would crowd closed_form's cache):
    :func:`_fixed_solver6` is."""
    why = []
    detect = closed_form.__wrapped__
    for rev in (False, True) if flip is None else (flip,):
        try:
            form = detect(reverse(chain) if rev else chain)
        except InputError as exc:
            why.append(("reversed (tool to base), " if rev else "") + _why(exc))
            continue
        if form.search:  # a general 6R: searched by solve_all, no closed form to lock with
            why.append(("reversed (tool to base), " if rev else "") + form.search)
            continue
        if not rev:
            return form.geometry, form.branches, False
        solve = functools.partial(from_tool, form.branches)
        return f"{form.geometry}, solved from the tool (the chain reversed)", solve, True
    return "; and ".join(why)


@functools.lru_cache(maxsize=64)
def _fixed_solver6(chain: Chain, flip: bool) -> tuple[str, Solve6, bool] | str:
    return solver6(chain, flip)


def _lz(j: Joint, v: np.ndarray) -> np.ndarray:
    """``pre Rz(v + offset) post`` of joint j for values v (N,): (N, 4, 4)."""
    t = v + j.offset
    R = np.zeros(v.shape + (4, 4))
    R[..., 0, 0] = R[..., 1, 1] = np.cos(t)
    R[..., 1, 0] = np.sin(t)
    R[..., 0, 1] = -R[..., 1, 0]
    R[..., 2, 2] = R[..., 3, 3] = 1.0
    return j.pre @ R @ j.post


def _middle_chain(chain: Chain, k: int, value: float) -> Chain:
    J = chain.joints
    prev = J[k - 1]
    post = prev.post @ _lz(J[k], np.array(value))
    folded = Joint(prev.name, prev.kind, prev.pre, post, prev.offset, prev.lower, prev.upper,
                   prev.home)  # fmt: skip
    return Chain(f"{chain.name}[{J[k].name} locked]", (*J[: k - 1], folded, *J[k + 1 :]),
                 chain.base, chain.tool)  # fmt: skip


@dataclass(frozen=True)
class Locked:
    """Joint ``k`` of ``chain`` locked; ``geometry`` names the 6R's closed form."""

    chain: Chain
    k: int
    geometry: str
    fixed: Chain | None  # the first or last joint: the 6R chain, the same for every value
    flip: bool  # the 6R is solved reversed (from its tool)

    def branches(self, poses: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(branches (N, 8, 7), singular (N,)) of targets (N, 4, 4) with joint k at values
        (N,); NaN where a branch misses its target; singular where the value's 6R has no
        closed form (a middle joint at a value that makes two axes coincide, say: NaN)."""
        N, k, J = poses.shape[0], self.k, self.chain.joints
        if self.fixed is not None:
            found = _fixed_solver6(self.fixed, self.flip)
            assert not isinstance(found, str), "checked by locked()"
            L = _lz(J[k], values)
            if k == 0:
                targets = tf.inverse(self.chain.base @ L) @ poses
            else:
                targets = poses @ tf.inverse(L @ self.chain.tool)
            q6 = found[1](np.ascontiguousarray(targets))
            return _insert(q6, k, values), np.zeros(N, bool)
        uniq, inv = np.unique(values, return_inverse=True)
        out = np.full((N, 8, 7), np.nan)
        singular = np.zeros(N, bool)
        for i, u in enumerate(uniq):  # one 6R chain per distinct value
            rows = np.flatnonzero(inv == i)
            got = solver6(_middle_chain(self.chain, k, float(u)), self.flip)
            if isinstance(got, str):
                singular[rows] = True
                continue
            q6 = got[1](np.ascontiguousarray(poses[rows]))
            out[rows, : q6.shape[1]] = _insert(q6, k, values[rows])
        return out, singular


def _insert(q6: np.ndarray, k: int, values: np.ndarray) -> np.ndarray:
    v = np.broadcast_to(values[:, None, None], q6.shape[:2] + (1,))
    return np.concatenate([q6[..., :k], v, q6[..., k:]], axis=-1)


@functools.lru_cache(maxsize=256)
def locked(chain: Chain, k: int) -> Locked:
    """The structure of ``chain`` with joint ``k`` (0-based) locked, or an InputError saying
    why its 6R has no closed form (checked at joint k = 0.5 rad for a middle joint)."""
    J = chain.joints
    name = f"joint {k + 1} ({J[k].name!r})"
    if J[k].kind != "revolute":
        raise InputError(f"robot {chain.name!r}: {name} is prismatic; lock a revolute joint")
    fixed: Chain | None = None
    if k == 0:
        fixed = Chain(f"{chain.name}[{J[0].name} locked]", J[1:], np.eye(4), chain.tool)
        probe = fixed
    elif k == len(J) - 1:
        fixed = Chain(f"{chain.name}[{J[k].name} locked]", J[:k], chain.base, np.eye(4))
        probe = fixed
    else:
        probe = _middle_chain(chain, k, MIDDLE_PROBE)
    found = solver6(probe)
    if isinstance(found, str):
        raise InputError(
            f"robot {chain.name!r} with {name} locked has no closed-form IK: the 6R arm left "
            f"{found}. Lock another joint, or give the arm angle if it is an S-R-S arm"
        )
    if _meets(probe) and _meets(reverse(probe)):
        raise InputError(
            f"robot {chain.name!r} with {name} locked still moves with its target fixed: the "
            "first three and the last three axes of the 6R arm left each meet in a point, and "
            "the joint between them alone fixes their distance (an S-R-S arm's elbow). Lock "
            "another joint, or give the arm angle"
        )
    return Locked(chain, k, f"7R with {name} locked: {found[0]}", fixed, found[2])


def _meets(chain: Chain) -> bool:
    """Whether the chain's last three axes meet in a point (a spherical wrist)."""
    try:
        find_wrist(chain)
    except NoSphericalWristError:
        return False
    return True
