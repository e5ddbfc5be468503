"""The one chain model every robot description compiles into.

A chain of ``n`` joints is ``T_0_n(q) = base @ prod_i (pre_i @ J_i(q_i + offset_i) @ post_i)``
where ``J_i`` is a rotation about (revolute) or a translation along (prismatic) the local z
axis and ``pre_i``, ``post_i`` are constant transforms. Standard DH, modified DH and URDF are
all written in this form by the builders below, and :func:`pack` lays it out for the compiled
kernels (:mod:`kinchain._ckernels`, sources in ``src/kinchain/_c``), FK and IK alike.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np

from . import _backend
from . import transforms as tf

__all__ = ["Chain", "DHRow", "Joint", "JointModel", "joints_from_dh", "pack"]

JointKind = Literal["revolute", "prismatic"]
KIND_CODE = {"revolute": 0.0, "prismatic": 1.0}
NJ = _backend.NJ  # numbers per joint in the packed chain (see pack), as the kernels read it
MAX_REACH = 1e100  # m: bound of the sum of a chain's lengths (see beyond_reach)
REACH_RULE = (
    f"the lengths of a chain (translations, DH a and d, prismatic travel) must add up to at "
    f"most {MAX_REACH:g} m, so that every pose stays finite"
)


class JointModel(Protocol):
    """What code that only shows or checks joint values reads of a model (a
    :class:`kinchain.Robot` or a :class:`kinchain.Tree`): its name and its joints in the
    order of ``q``, with their kinds ("revolute" or "prismatic"), limits and home."""

    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> tuple[str, ...]: ...
    @property
    def joint_kinds(self) -> tuple[str, ...]: ...
    @property
    def lower(self) -> np.ndarray: ...
    @property
    def upper(self) -> np.ndarray: ...
    @property
    def home(self) -> np.ndarray: ...


@dataclass(frozen=True)
class Joint:
    """One actuated joint of the canonical chain (SI units: rad or m)."""

    name: str
    kind: JointKind
    pre: np.ndarray
    post: np.ndarray
    offset: float
    lower: float
    upper: float
    home: float


@dataclass(frozen=True)
class DHRow:
    """One row of a DH table in SI units; ``kind`` "fixed" rows carry no joint variable.

    For a revolute row the joint angle is ``q + theta``; for a prismatic row the joint
    displacement is ``q + d``. ``lower``, ``upper``, ``home`` bound ``q`` (ignored when fixed).
    """

    name: str
    kind: Literal["revolute", "prismatic", "fixed"]
    a: float
    alpha: float
    d: float
    theta: float
    lower: float = 0.0
    upper: float = 0.0
    home: float = 0.0


def joints_from_dh(
    rows: Sequence[DHRow], convention: Literal["standard", "modified"]
) -> list[Joint]:
    """Compile a DH table to its joints (SI units).

    standard: A = Rz(theta) Tz(d) Tx(a) Rx(alpha); modified: A = Rx(alpha) Tx(a) Rz(theta) Tz(d).
    Fixed rows are folded into the neighbouring constant transforms.
    """
    link = tf.dh_standard if convention == "standard" else tf.dh_modified
    prefix = np.eye(4)
    joints: list[Joint] = []
    for r in rows:
        if r.kind == "fixed":
            A = link(r.a, r.alpha, r.d, r.theta)
            if joints:
                last = joints[-1]
                joints[-1] = _replace_post(last, last.post @ A)
            else:
                prefix = prefix @ A
            continue
        # each constant part is itself a link transform with some of a, alpha, d, theta zero
        if convention == "standard":
            if r.kind == "revolute":  # Rz(q+theta) . [Tz(d) Tx(a) Rx(alpha)]
                pre, post, offset = np.eye(4), link(r.a, r.alpha, r.d, 0.0), r.theta
            else:  # [Rz(theta)] . Tz(q+d) . [Tx(a) Rx(alpha)]
                pre, post, offset = tf.rot_z(r.theta), link(r.a, r.alpha, 0.0, 0.0), r.d
        else:
            if r.kind == "revolute":  # [Rx(alpha) Tx(a)] . Rz(q+theta) . [Tz(d)]
                pre, post, offset = link(r.a, r.alpha, 0.0, 0.0), tf.trans(z=r.d), r.theta
            else:  # [Rx(alpha) Tx(a) Rz(theta)] . Tz(q+d)
                pre, post, offset = link(r.a, r.alpha, 0.0, r.theta), np.eye(4), r.d
        joints.append(Joint(r.name, r.kind, pre, post, offset, r.lower, r.upper, r.home))
    if joints:  # leading fixed rows belong to the chain (not to the base): joint 1's pre
        joints[0] = Joint(
            joints[0].name, joints[0].kind, prefix @ joints[0].pre, joints[0].post,
            joints[0].offset, joints[0].lower, joints[0].upper, joints[0].home,
        )  # fmt: skip
    return joints


def beyond_reach(lengths: Iterable[float]) -> int | None:
    """Index of the first of ``lengths`` (m) at which the running sum of their magnitudes
    passes :data:`MAX_REACH`; None if it never does.

    A position along the chain is a sum of rotated translations, so its norm is at most that
    sum: within the bound every pose, and its products and squares, stays finite.
    """
    total = 0.0
    for i, length in enumerate(lengths):
        total += abs(float(length))
        if not total <= MAX_REACH:
            return i
    return None


def dh_lengths(rows: Sequence[DHRow]) -> list[tuple[int, str, float]]:
    """(row index, field, value) of every length of a DH table (m): ``a`` and ``d`` of each
    row, and a prismatic row's home and finite limits (how far its joint variable moves)."""
    out = []
    for i, r in enumerate(rows):
        out += [(i, "a", r.a), (i, "d", r.d)]
        if r.kind == "prismatic":
            out += [
                (i, k, v) for k, v in (("lower", r.lower), ("upper", r.upper)) if math.isfinite(v)
            ]
            out.append((i, "home", r.home))
    return out


def _replace_post(j: Joint, post: np.ndarray) -> Joint:
    return Joint(j.name, j.kind, j.pre, post, j.offset, j.lower, j.upper, j.home)


def pack(base: np.ndarray, joints: Sequence[Joint], tool: np.ndarray) -> np.ndarray:
    """Pack a chain into the flat float64 ``params`` vector the compiled kernels read.

    Layout for ``n`` joints (``NJ = 26`` numbers per joint), 3x4 transforms as rows 0..2 of
    the 4x4, row-major::

        params[0:12]                 base transform
        params[12 + NJ*i + 0 : +12]  fixed transform ``pre_i`` applied before joint i
        params[12 + NJ*i + 12: +24]  fixed transform ``post_i`` applied after joint i
        params[12 + NJ*i + 24]       joint kind: 0 revolute (about local z), 1 prismatic (along z)
        params[12 + NJ*i + 25]       joint offset added to q_i
        params[F + 12*i : +12]       fast section, F = 12 + NJ*n: M_i = post_{i-1} @ pre_i
                                     (M_0 = base @ pre_0), and at i = n: post_{n-1} @ tool

    so that frame i is ``T_0_i = base @ prod_{k<=i} pre_k @ J_k(q_k + offset_k) @ post_k``
    with ``J = Rz`` (revolute) or ``Tz`` (prismatic); joint i moves about/along the z axis of
    ``T_0_{i-1} @ pre_i``. FK and the end-effector Jacobian use the fast section: one 3x4
    product per joint. The tool is folded into the last joint's ``post`` so frame n is the
    end effector. The length is ``24 + 38 n``.
    """
    n = len(joints)
    fast = 12 + NJ * n
    params = np.empty(fast + 12 * (n + 1))
    params[:12] = base[:3].ravel()
    prev = base
    for i, j in enumerate(joints):
        post = j.post @ tool if i == n - 1 else j.post
        o = 12 + NJ * i
        params[o : o + 12] = j.pre[:3].ravel()
        params[o + 12 : o + 24] = post[:3].ravel()
        params[o + 24] = KIND_CODE[j.kind]
        params[o + 25] = j.offset
        params[fast + 12 * i : fast + 12 * (i + 1)] = (prev @ j.pre)[:3].ravel()
        prev = post
    params[fast + 12 * n :] = prev[:3].ravel()
    params.setflags(write=False)
    return params


def _readonly(a: Sequence[float] | np.ndarray, dtype: type = np.float64) -> np.ndarray:
    arr: np.ndarray = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Chain:
    """A compiled chain: what the kernels and the IK solvers need, nothing of how the robot
    was described. Built from checked joints and transforms (:class:`kinchain.Robot` builds
    one); it trusts them. Equal by identity, so caches may key on it.

    ``params`` is the packed vector of :func:`pack`; ``lower``, ``upper``, ``home`` are
    ``(n,)`` (rad or m) and ``revolute`` ``(n,)`` bool, all read-only.
    """

    name: str
    joints: tuple[Joint, ...]
    base: np.ndarray
    tool: np.ndarray
    params: np.ndarray = field(init=False, repr=False)
    lower: np.ndarray = field(init=False, repr=False)
    upper: np.ndarray = field(init=False, repr=False)
    home: np.ndarray = field(init=False, repr=False)
    revolute: np.ndarray = field(init=False, repr=False)
    dof: int = field(init=False, repr=False)  # the number of joints

    def __post_init__(self) -> None:
        init = object.__setattr__
        init(self, "dof", len(self.joints))
        init(self, "params", pack(self.base, self.joints, self.tool))
        for key in ("lower", "upper", "home"):
            init(self, key, _readonly([getattr(j, key) for j in self.joints]))
        init(self, "revolute", _readonly([j.kind == "revolute" for j in self.joints], bool))

    def link_length(self) -> float:
        """The sum of the chain's constant translations (m): every joint's pre and post and
        the tool; a length scale of the chain without its prismatic travel."""
        total = sum(
            float(np.linalg.norm(j.pre[:3, 3]) + np.linalg.norm(j.post[:3, 3])) for j in self.joints
        )
        return total + float(np.linalg.norm(self.tool[:3, 3]))

    def fk(self, q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """``T_base_ee`` ``(..., 4, 4)`` of finite C-contiguous float64 joints ``(..., n)``,
        written into ``out`` when given (C-contiguous float64 of that shape)."""
        T = _backend.fk(self.params, q) if out is None else _backend.fk(self.params, q, out)
        assert T is not None, "Chain.fk takes finite C-contiguous float64 joints"
        return T

    def frames(self, q: np.ndarray) -> np.ndarray:
        """Frames ``(..., n + 1, 4, 4)`` of finite C-contiguous float64 joints ``(..., n)``."""
        out = _backend.frames(self.params, q)
        assert out is not None, "Chain.frames takes finite C-contiguous float64 joints"
        return out
