"""The :class:`Tree`: several serial chains from one base, such as a quadruped's four legs.

Each tip (a foot, a hand) has its own serial :class:`Robot`, from the tree's base link to
that tip, and the tree's joint vector ``q`` ``(..., dof)`` gathers the joints of all of them,
each joint once (a joint that two chains share, such as a torso joint, is one column). Every
kinematic function runs each tip's compiled chain on its columns of ``q`` (a loop over the
few tips, never over configurations), so batches cost what the serial calls cost.

Frame naming as in :mod:`kinchain.robot`: ``T_base_tip`` is a tip's pose in the tree's base
frame; with a floating base ``T_world_base`` (``base=``), poses are ``T_world_tip =
T_world_base @ T_base_tip``.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import _backend, _validate
from ._backend import MAX_JOINT_DIMS
from .errors import InputError
from .ik import tree as tree_ik
from .ik.result import TreeIKResult
from .robot import Robot

__all__ = ["Tree"]


def _readonly(a: ArrayLike, dtype: Any = np.float64) -> np.ndarray:
    arr: np.ndarray = np.array(a, dtype=dtype)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Tree:
    """Serial chains from one base link to several tips. Build it with
    :func:`kinchain.load_tree`; it never changes once built.

    ``robots[k]`` is the chain from the base to ``tips[k]``, in the base frame; ``frame_names
    [k]`` names its frames 1..n (frame n is the tip). Joints of the same name in two chains
    are one joint of the tree. ``joint_names`` and ``joint_kinds`` ("revolute" or
    "prismatic") list the tree's joints in the order of ``q``.
    """

    name: str
    base_link: str
    tips: tuple[str, ...]
    robots: tuple[Robot, ...]
    frame_names: tuple[tuple[str, ...], ...]
    description: str = ""
    source: str = ""
    joint_names: tuple[str, ...] = field(init=False)
    joint_kinds: tuple[str, ...] = field(init=False)
    columns: tuple[np.ndarray, ...] = field(init=False, repr=False)
    links: tuple[str, ...] = field(init=False, repr=False)
    lower: np.ndarray = field(init=False, repr=False)
    upper: np.ndarray = field(init=False, repr=False)
    home: np.ndarray = field(init=False, repr=False)
    _frame_picks: tuple[tuple[np.ndarray, np.ndarray], ...] = field(init=False, repr=False)
    _params: np.ndarray = field(init=False, repr=False)
    _gathers: tuple[slice | np.ndarray, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for key in ("name", "base_link", "description", "source"):
            if not isinstance(getattr(self, key), str):
                raise InputError(f"tree {key} must be a str, got {getattr(self, key)!r}")
        tips, robots, names = tuple(self.tips), tuple(self.robots), tuple(self.frame_names)
        if not tips or len(robots) != len(tips) or len(names) != len(tips):
            raise InputError(
                f"tree {self.name!r} needs one robot and one tuple of frame names per tip, "
                f"got {len(tips)} tips, {len(robots)} robots, {len(names)} frame name tuples"
            )
        if len(set(tips)) != len(tips):
            raise InputError(f"tree {self.name!r}: duplicate tips in {list(tips)}")
        if len(tips) > (most := _backend.TREE_MAX_TIPS):
            raise InputError(f"tree {self.name!r} has {len(tips)} tips; a tree has at most {most}")
        joints: dict[str, Any] = {}  # name -> Joint, in order of first appearance
        for tip, robot, frames in zip(tips, robots, names):
            if not isinstance(robot, Robot):
                raise InputError(f"tree {self.name!r}: the chain of {tip!r} must be a Robot")
            if len(frames) != robot.dof:
                raise InputError(
                    f"tree {self.name!r}: the chain of {tip!r} has {robot.dof} joints but "
                    f"{len(frames)} frame names"
                )
            for j in robot.joints:
                first = joints.setdefault(j.name, j)
                if (first.kind, first.lower, first.upper) != (j.kind, j.lower, j.upper):
                    raise InputError(
                        f"tree {self.name!r}: joint {j.name!r} differs between chains (kind "
                        "or limits); a joint shared by chains must be the same joint"
                    )
        index = {name: i for i, name in enumerate(joints)}
        columns = tuple(_readonly([index[n] for n in r.joint_names], np.intp) for r in robots)
        links = [self.base_link]  # the base, then each chain's frames not listed yet
        listed, picks = {self.base_link}, []
        for tip, frames in zip(tips, names):
            if self.base_link in frames:
                raise InputError(
                    f"tree {self.name!r}: the chain of {tip!r} names a frame {self.base_link!r}, "
                    "the name of the base; frame names below the base must differ from it"
                )
            src = [i + 1 for i, n in enumerate(frames) if n not in listed]
            picks.append((_readonly(range(len(links), len(links) + len(src)), np.intp),
                          _readonly(src, np.intp)))  # fmt: skip
            links += [frames[i - 1] for i in src]
            listed.update(frames)
        init = object.__setattr__
        init(self, "tips", tips)
        init(self, "robots", robots)
        init(self, "frame_names", names)
        init(self, "joint_names", tuple(joints))
        init(self, "joint_kinds", tuple(j.kind for j in joints.values()))
        init(self, "columns", columns)
        init(self, "links", tuple(links))
        init(self, "_frame_picks", tuple(picks))
        init(self, "_gathers", tuple(_as_slice(c) for c in columns))
        init(self, "_params", pack(len(joints), columns, robots))
        for key in ("lower", "upper", "home"):
            init(self, key, _readonly([getattr(j, key) for j in joints.values()]))

    # ------------------------------------------------------------------ properties
    @property
    def dof(self) -> int:
        """Number of joint variables of the whole tree."""
        return len(self.joint_names)

    def robot_and_columns(self, tip: str) -> tuple[Robot, np.ndarray]:
        """The serial robot from the base to ``tip`` and the indices of its joints in ``q``
        (read-only ``(robot.dof,)`` ints): ``robot.fk(q[..., cols])`` is that tip's pose."""
        k = self._tip_index(tip)
        return self.robots[k], self.columns[k]

    def chain(self, tip: str) -> tuple[Robot, np.ndarray]:
        """Deprecated name of :meth:`robot_and_columns` (it returns a :class:`Robot`, not a
        :class:`kinchain.chain.Chain`); kept for one release."""
        warnings.warn(
            "Tree.chain(tip) is renamed Tree.robot_and_columns(tip)", DeprecationWarning, 2
        )
        return self.robot_and_columns(tip)

    def select(self, tips: Sequence[str]) -> Tree:
        """The tree of the chains to ``tips`` only, in that order (a non-empty list of
        distinct tip names)."""
        if isinstance(tips, str) or not isinstance(tips, Sequence) or not tips:
            raise InputError(f"tips must be a non-empty list of tip names, got {tips!r}")
        ks = [self._tip_index(t) for t in tips]
        if len(set(ks)) != len(ks):
            raise InputError(f"tips must be distinct, got {list(tips)}")
        return Tree(
            self.name, self.base_link, tuple(self.tips[k] for k in ks),
            tuple(self.robots[k] for k in ks), tuple(self.frame_names[k] for k in ks),
            self.description, self.source,
        )  # fmt: skip

    def _tip_index(self, tip: object) -> int:
        if not isinstance(tip, str) or tip not in self.tips:
            raise InputError(
                f"unknown tip {tip!r} of tree {self.name!r}; tips are {list(self.tips)}"
            )
        return self.tips.index(tip)

    def __repr__(self) -> str:
        legs = ", ".join(f"{t} ({r.dof})" for t, r in zip(self.tips, self.robots))
        return f"Tree({self.name!r}, dof={self.dof}, base {self.base_link!r}, tips: {legs})"

    # ------------------------------------------------------------------ kinematics
    def _q(self, q: ArrayLike, extra: int) -> np.ndarray:
        """``q`` ``(..., dof)`` checked, leaving room for ``extra`` output dimensions."""
        arr = _validate.joints(q, self.dof)
        if arr.ndim - 1 + extra > MAX_JOINT_DIMS + 1:
            raise InputError(
                f"q must have at most {MAX_JOINT_DIMS + 1 - extra} batch dimensions for a tree "
                f"(its outputs add {extra}), got {arr.ndim - 1}"
            )
        return arr

    def _gather(self, Q: np.ndarray, k: int) -> np.ndarray:
        """Tip k's joint values ``(..., robot.dof)``, C-contiguous, of checked ``Q``."""
        cols = self._gathers[k]
        return Q[..., cols].copy() if isinstance(cols, slice) else np.take(Q, cols, axis=-1)

    def fk(self, q: ArrayLike, base: ArrayLike | None = None) -> np.ndarray:
        """Poses of every tip ``(..., n_tips, 4, 4)`` at joint values ``q`` ``(..., dof)``,
        in the order of :attr:`tips`: ``T_base_tip``, or ``T_world_tip = base @ T_base_tip``
        when ``base`` gives the pose of the base in the world, ``(4, 4)`` or ``(..., 4, 4)``
        (broadcast against the batch of ``q``). Every tip's chain runs in one compiled call
        (``tree_fk``), as :meth:`Robot.fk` runs one chain."""
        # lean path: the kernel takes a C-contiguous float64 array of finite values and
        # returns None for anything else, which is then checked (and explained)
        out = _backend.tree_fk(self._params, q)
        if out is None:
            out = _backend.tree_fk(self._params, np.require(self._q(q, 3), requirements=("C", "A")))
            assert out is not None, "tree_fk refused checked joint values"
        return out if base is None else _in_world(base, out, out.shape[:-3])

    def frames(self, q: ArrayLike, base: ArrayLike | None = None) -> np.ndarray:
        """Frames ``Ts_base_link`` ``(..., len(links), 4, 4)`` in the order of :attr:`links`:
        the base link (the identity), then for each tip in the order of :attr:`tips` the
        frames 1..n of its chain not listed already (frame i is moved by the chain's joint i,
        frame n is the tip). ``base``: a floating base, as in :meth:`fk`."""
        Q = self._q(q, 3)
        out = np.empty(Q.shape[:-1] + (len(self.links), 4, 4))
        out[..., 0, :, :] = np.eye(4)
        for k, (robot, (dst, src)) in enumerate(zip(self.robots, self._frame_picks)):
            if src.size:
                out[..., dst, :, :] = robot.chain.frames(self._gather(Q, k))[..., src, :, :]
        return out if base is None else _in_world(base, out, Q.shape[:-1])

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobians of every tip ``(..., n_tips, 6, dof)`` at ``q`` ``(..., dof)``:
        rows [v; omega] of the tip frame's origin and rotation, expressed in the base frame;
        the columns of joints not on a tip's chain are zero (report eqs. (2)-(4) per chain)."""
        Q = self._q(q, 3)
        out = np.zeros(Q.shape[:-1] + (len(self.tips), 6, self.dof))
        for k, (robot, cols) in enumerate(zip(self.robots, self._gathers)):
            J = robot.jacobian(self._gather(Q, k))
            if isinstance(cols, slice):
                out[..., k, :, cols] = J
            else:
                for i, c in enumerate(cols):
                    out[..., k, :, c] = J[..., :, i]
        return out

    def within_limits(self, q: ArrayLike, tol: float = 0.0) -> np.ndarray:
        """Boolean ``(...)``: all joints of ``q`` ``(..., dof)`` in [lower - tol, upper + tol]."""
        return _validate.within_limits(q, self.lower, self.upper, tol)

    def ik(
        self,
        targets: ArrayLike,
        q0: ArrayLike | None = None,
        *,
        method: str = "auto",
        base: ArrayLike | None = None,
        **options: Any,
    ) -> TreeIKResult:
        """Joint values putting every tip on its target, by each tip's :meth:`Robot.ik`.

        ``targets``: one per tip in the order of :attr:`tips`, poses ``(..., n_tips, 4, 4)``
        or positions ``(..., n_tips, 3)``, in the base frame, or in the world frame when
        ``base`` gives the pose of the base in the world (``(4, 4)`` or ``(..., 4, 4)``).
        ``q0`` ``(dof,)`` or ``(..., dof)``: the start (default: home). ``method`` and
        ``options`` are those of :meth:`Robot.ik` and apply to every tip (a ``timeout``
        bounds the whole call); each tip is solved in one batched call, and when every tip
        is a 3-joint leg, ``method="analytic"`` on positions solves all legs in one
        compiled call (:mod:`kinchain.ik.tree_legs`). Chains that share
        joints are solved together by a stacked damped least squares
        (:mod:`kinchain.ik.tree_stacked`; ``method`` "auto" or "dls", options
        ``tol_position``, ``tol_rotation``, ``max_iter``, ``restarts``, ``seed``).
        """
        return tree_ik.solve(self, targets, q0, method, base, options)


def pack(dof: int, columns: Sequence[np.ndarray], robots: Sequence[Robot]) -> np.ndarray:
    """The tree packed for the compiled kernels (read-only float64): ``[K, dof``, then per
    tip ``n, its n columns of q, its chain's params]`` (:func:`kinchain.chain.pack`)."""
    parts: list[Any] = [[len(robots), dof]]
    for cols, robot in zip(columns, robots):
        parts += [[robot.dof], cols, robot.chain.params]
    return _readonly(np.concatenate(parts + [_tip_lanes(columns, robots)]))


def _tip_lanes(columns: Sequence[np.ndarray], robots: Sequence[Robot]) -> np.ndarray:
    """The packed tree's last section: ``[0]``, or ``[1, kinds (n), columns (n, LANES),
    offsets (n, LANES), fast section (n + 1, 12, LANES)]`` with lane b = tip b (tip 0 on
    the lanes past the last tip) when at most LANES tips have chains of the same n joints of
    the same kinds: a single stance then computes every tip at once."""
    n = robots[0].dof
    kinds = [tuple(j.kind for j in r.joints) for r in robots]
    if len(robots) > _backend.LANES or any(k != kinds[0] for k in kinds):
        return np.zeros(1)
    lane = [min(b, len(robots) - 1) if b < len(robots) else 0 for b in range(_backend.LANES)]
    fast = 12 + _backend.NJ * n
    P = np.array([robots[k].chain.params for k in lane])  # (LANES, 24 + 38 n)
    offsets = P[:, 12 + _backend.NJ * np.arange(n) + 25].T
    kind = P[0, 12 + _backend.NJ * np.arange(n) + 24]
    M = P[:, fast:].reshape(_backend.LANES, n + 1, 12).transpose(1, 2, 0)
    cols = np.array([columns[k] for k in lane], dtype=np.float64).T
    return np.concatenate([[1.0], kind, cols.ravel(), offsets.ravel(), M.ravel()])


def _as_slice(cols: np.ndarray) -> slice | np.ndarray:
    """``cols`` as a slice when they are consecutive (a faster gather), else themselves."""
    if cols.size and np.array_equal(cols, np.arange(cols[0], cols[0] + cols.size)):
        return slice(int(cols[0]), int(cols[0]) + cols.size)
    return cols


def _in_world(base: ArrayLike, Ts: np.ndarray, batch: tuple[int, ...]) -> np.ndarray:
    """``base[..., None, :, :] @ Ts`` for ``Ts`` ``batch + (m, 4, 4)``, ``base`` checked."""
    B, _ = _validate.base_pose(base, batch)
    return np.matmul(B[..., None, :, :], Ts)
