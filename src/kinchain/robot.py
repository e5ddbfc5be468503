"""The :class:`Robot`: an immutable serial chain with forward kinematics and Jacobians.

Frame naming: ``T_base_ee`` is the pose of the end effector in the robot's base (world)
frame; frame 0 is the base (the ``base`` transform included), frame i follows joint i, and
frame n is the end effector (the ``tool`` transform included), so ``frames(q)[..., -1, :, :]``
equals ``fk(q)``. All quantities are SI: metres and radians.
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, cast

import numpy as np
from numpy.typing import ArrayLike

from . import _backend, _validate
from .chain import REACH_RULE, Chain, DHRow, Joint, beyond_reach, dh_lengths
from .errors import InputError
from .ik import registry, request

if TYPE_CHECKING:
    from .ik.result import IKResult

__all__ = ["Robot"]


@dataclass(frozen=True, eq=False)
class Robot:
    """A serial chain of revolute and prismatic joints. Build it with :func:`kinchain.load`
    or :meth:`Robot.from_dh`; it never changes once built (``with_*`` return new robots).
    """

    name: str
    joints: tuple[Joint, ...]
    base: np.ndarray
    tool: np.ndarray
    description: str = ""
    source: str = ""
    convention: str = ""
    dh: tuple[DHRow, ...] | None = None
    chain: Chain = field(init=False, repr=False)
    _params: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for key in ("name", "description", "source", "convention"):
            if not isinstance(getattr(self, key), str):
                raise InputError(
                    f"robot {key} must be a str, got {type(getattr(self, key)).__name__}"
                )
        if not self.joints:
            raise InputError(f"robot {self.name!r} has no joints; a chain needs at least one")
        _check_joints(self.name, self.joints)
        counts = Counter(j.name for j in self.joints)
        dup = sorted(name for name, count in counts.items() if count > 1)
        if dup:
            raise InputError(f"robot {self.name!r}: duplicate joint names {dup}")
        for j in self.joints:
            if not (j.lower <= j.home <= j.upper):
                raise InputError(
                    f"robot {self.name!r}, joint {j.name!r}: need lower <= home <= upper, "
                    f"got lower={j.lower}, home={j.home}, upper={j.upper}"
                )
        base, tool = _validate.transform(self.base, "base"), _validate.transform(self.tool, "tool")
        _check_reach(self.name, base, self.joints, tool)
        base.setflags(write=False)
        tool.setflags(write=False)
        chain = Chain(self.name, tuple(self.joints), base, tool)
        object.__setattr__(self, "base", base)
        object.__setattr__(self, "tool", tool)
        object.__setattr__(self, "chain", chain)
        object.__setattr__(self, "_params", chain.params)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dh(
        cls,
        rows: Sequence[DHRow],
        convention: Literal["standard", "modified"] = "standard",
        *,
        name: str = "robot",
        base: ArrayLike | None = None,
        tool: ArrayLike | None = None,
        description: str = "",
        source: str = "",
    ) -> Robot:
        """Build a robot from DH rows (SI units) in the ``standard`` or ``modified`` convention."""
        from .chain import joints_from_dh

        if not isinstance(convention, str) or convention not in ("standard", "modified"):
            raise InputError(f"convention must be 'standard' or 'modified', got {convention!r}")
        if not isinstance(name, str):
            raise InputError(f"name must be a str, got {type(name).__name__} {name!r}")
        rows = _check_rows(rows)
        joints = joints_from_dh(rows, convention)
        B = np.eye(4) if base is None else _validate.transform(base, "base")
        T = np.eye(4) if tool is None else _validate.transform(tool, "tool")
        return cls(name, tuple(joints), B, T, description, source, convention, tuple(rows))

    def with_limits(self, lower: ArrayLike | None = None, upper: ArrayLike | None = None) -> Robot:
        """A copy with new joint limits (``(dof,)`` each, rad or m); ``None`` keeps the old.

        Limits may be infinite (``-inf`` lower, ``inf`` upper: an unlimited joint), not NaN.
        """
        lo = self.lower if lower is None else self._limits(lower, "lower")
        hi = self.upper if upper is None else self._limits(upper, "upper")
        bad = [f"{j.name} ({a:.6g} > {b:.6g})" for j, a, b in zip(self.joints, lo, hi) if a > b]
        if bad:
            raise InputError(
                f"need lower <= upper for every joint; lower limit above upper limit for "
                f"joints {', '.join(bad)}"
            )
        if np.any(lo == np.inf) or np.any(hi == -np.inf):
            raise InputError("a lower limit cannot be +inf, nor an upper limit -inf")
        joints = tuple(
            Joint(
                j.name,
                j.kind,
                j.pre,
                j.post,
                j.offset,
                float(a),
                float(b),
                float(np.clip(j.home, a, b)),
            )
            for j, a, b in zip(self.joints, lo, hi)
        )
        return self._replace(joints=joints)

    def _limits(self, v: ArrayLike, what: str) -> np.ndarray:
        arr = _validate.as_float_array(v, what, finite=False)
        if arr.shape != (self.dof,):
            raise InputError(
                f"{what} must have shape ({self.dof},), one limit per joint of this "
                f"{self.dof}-joint robot, got shape {arr.shape}"
            )
        if np.isnan(arr).any():
            raise InputError(f"{what} must not be NaN, got {arr.tolist()}")
        return arr

    def with_tool(self, tool: ArrayLike) -> Robot:
        """A copy with the tool transform (4x4, flange to end effector) replaced."""
        return self._replace(tool=_validate.transform(tool, "tool"))

    def with_base(self, base: ArrayLike) -> Robot:
        """A copy with the base transform (4x4, world to robot base) replaced."""
        return self._replace(base=_validate.transform(base, "base"))

    def _replace(self, **kw: Any) -> Robot:
        return dataclasses.replace(self, **kw)

    # ------------------------------------------------------------------ properties
    @property
    def dof(self) -> int:
        """Number of joint variables."""
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def joint_kinds(self) -> tuple[str, ...]:
        """ "revolute" or "prismatic" per joint."""
        return tuple(j.kind for j in self.joints)

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits ``(dof,)`` (rad or m), read-only."""
        return self.chain.lower

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits ``(dof,)`` (rad or m), read-only."""
        return self.chain.upper

    @property
    def home(self) -> np.ndarray:
        """Home configuration ``(dof,)`` (rad or m), read-only."""
        return self.chain.home

    def within_limits(self, q: ArrayLike, tol: float = 0.0) -> np.ndarray:
        """Boolean ``(...)``: all joints of ``q`` ``(..., dof)`` in [lower - tol, upper + tol]."""
        return _validate.within_limits(q, self.lower, self.upper, tol)

    # ------------------------------------------------------------------ kinematics
    def fk(self, q: ArrayLike) -> np.ndarray:
        """End-effector pose ``T_base_ee`` ``(..., 4, 4)`` of joint values ``q`` ``(..., dof)``.

        ``T = base @ A_1(q_1) @ ... @ A_n(q_n) @ tool`` (the lecture, "FK as a chain of DH
        transforms"; report f(q) = prod A_i). Joint values outside the limits are evaluated
        as given; check them with :meth:`within_limits`.
        """
        # lean path: the kernel takes a C-contiguous float64 array of finite values and
        # returns None for anything else, which _run converts or explains
        out = _backend.fk(self._params, q)
        return self._run(_backend.fk, q) if out is None else out

    def _run(self, kernel: Any, q: ArrayLike, *args: Any) -> np.ndarray:
        """Evaluate a C kernel on ``q`` ``(..., dof)`` converted to a C-contiguous float64
        array; a non-finite value (the kernel returns None) raises an InputError naming it."""
        Q = np.require(_validate.joints(q, self.dof, finite=False), requirements=("C", "A"))
        out = kernel(self._params, Q, *args)
        if out is None:
            _validate.joints(q, self.dof)  # raises the full message
            raise AssertionError("the kernel refused finite joint values")
        return cast(np.ndarray, out)

    def frames(self, q: ArrayLike) -> np.ndarray:
        """Frames ``Ts_base_link`` ``(..., dof + 1, 4, 4)``: 0 is the base, n the end effector."""
        out = _backend.frames(self._params, q)  # lean path, as in fk
        return self._run(_backend.frames, q) if out is None else out

    def jacobian(
        self,
        q: ArrayLike,
        *,
        frame: Literal["base", "local"] = "base",
        link: int | None = None,
        point: ArrayLike | None = None,
    ) -> np.ndarray:
        """Geometric Jacobian ``(..., 6, dof)``, rows [v; omega], of a point on a link.

        The point is ``point`` (default the origin) expressed in frame ``link`` (default n,
        the end effector); ``v`` is its linear velocity and ``omega`` the link's angular
        velocity. Column i is [z_{i-1} x (p - o_{i-1}); z_{i-1}] for a revolute joint and
        [z_{i-1}; 0] for a prismatic one (report eqs. (2)-(4)); joints after ``link`` give
        zero columns. ``frame="base"`` expresses v and omega in the base frame;
        ``frame="local"`` in frame ``link`` itself (the end-effector frame by default).
        The report's wrist-center Jacobian J_w is ``jacobian(q, link=5)[:3, :4]`` on
        minibot-7R: the wrist center is the origin of frames 5 and 6, and joint 5's axis
        passes through it, so column 5 of that block is zero.
        """
        n = self.dof
        if link is None and point is None and type(frame) is str and frame == "base":  # lean
            out = _backend.jacobian(self._params, q)
            return self._run(_backend.jacobian, q) if out is None else out
        integral = isinstance(link, (int, np.integer)) and not isinstance(link, (bool, np.bool_))
        k = n if link is None else int(link) if integral else -1
        if not 0 <= k <= n:
            raise InputError(f"link must be a frame index 0..{n} (an int), got {link!r}")
        p = np.zeros(3) if point is None else _validate.as_float_array(point, "point")
        if p.shape != (3,):
            raise InputError(
                f"point must have shape (3,) (x, y, z in frame {k}), got shape {p.shape}"
            )
        if not isinstance(frame, str) or frame not in ("base", "local"):
            raise InputError(f"frame must be 'base' or 'local', got {frame!r}")
        local = frame == "local"
        return self._run(_backend.jacobian, q, k, np.ascontiguousarray(p), local)

    # ------------------------------------------------------------------ second order
    def jacobian_dot(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Time derivative ``dJ/dt`` ``(..., 6, dof)`` of :meth:`jacobian` (the end effector's,
        base frame, rows [v; omega]) at ``q`` ``(..., dof)`` moving with joint velocities
        ``qd`` ``(..., dof)`` (rad/s or m/s; batch shapes broadcast against each other).

        ``J_dot = sum_k H[k] qd_k`` with ``H = hessian(q)``, computed in O(dof^2) per
        configuration; ``J_dot @ qd`` is the acceleration bias of the end effector's twist
        (its acceleration at ``qdd = 0``). See docs/conventions.md, "Second-order kinematics".
        """
        out = _backend.jacobian_dot(self._params, q, qd)  # lean path: one shape, float64
        if out is not None:
            return cast(np.ndarray, out)
        Q = _validate.joints(q, self.dof)
        Qd = _validate.joints(qd, self.dof, "qd")
        try:
            shape = np.broadcast_shapes(Q.shape, Qd.shape)
        except ValueError:
            raise InputError(
                f"q and qd must have batch shapes that broadcast, got shapes {Q.shape} and "
                f"{Qd.shape}"
            ) from None
        Q, Qd = (np.ascontiguousarray(np.broadcast_to(a, shape)) for a in (Q, Qd))
        out = _backend.jacobian_dot(self._params, Q, Qd)
        if out is None:
            raise AssertionError("the kernel refused finite joint values")
        return cast(np.ndarray, out)

    def hessian(self, q: ArrayLike) -> np.ndarray:
        """Hessian ``H`` ``(..., dof, 6, dof)`` of the end effector's :meth:`jacobian` (base
        frame, rows [v; omega]) at ``q`` ``(..., dof)``: ``H[..., k, :, :] = dJ/dq_k``
        (Robotics Toolbox's ``hessian0`` layout). With ``J_i = [v_i; w_i]`` and ``a_k = w_k``
        (the axis of a revolute joint, 0 for a prismatic one): ``dJ_i/dq_k = [a_k x v_i;
        a_k x w_i]`` for ``k <= i`` and ``[w_i x v_k; 0]`` for ``k > i``; the linear rows
        are symmetric in ``i, k``.
        """
        out = _backend.hessian(self._params, q)  # lean path, as in fk
        return self._run(_backend.hessian, q) if out is None else out

    def manipulability_gradient(self, q: ArrayLike) -> np.ndarray:
        """Gradient ``dm/dq`` ``(..., dof)`` of :meth:`manipulability` ``m = sqrt(det(J J^T))``
        (``sqrt(det(J^T J))`` for dof < 6) at ``q`` ``(..., dof)``.

        ``dm/dq_k = m tr(A^-1 dA/dq_k) / 2 = m <pinv(J)^T, H[k]>`` (``A`` = J J^T or J^T J,
        ``H = hessian(q)``). At a singularity m is 0, its minimum, and not differentiable:
        where ``A``'s LDL^T has a pivot at most 1e-14 times its largest diagonal entry
        (``sigma_min / sigma_max`` below about 1e-7) the gradient returned is 0 (a member
        of the generalised gradient there).
        """
        out = _backend.manipulability_gradient(self._params, q)  # lean path, as in fk
        return self._run(_backend.manipulability_gradient, q) if out is None else out

    def ik(
        self,
        target: ArrayLike,
        q0: ArrayLike | None = None,
        *,
        method: str = "auto",
        **options: Any,
    ) -> IKResult:
        """Inverse kinematics: joint values reaching ``target``, within the joint limits.

        ``target``: a pose ``(..., 4, 4)`` or a position ``(..., 3)``; ``weights=(6,)`` or
        ``(..., 6)`` scales the residual [x, y, z, rx, ry, rz] (0 frees an axis). ``q0``
        ``(dof,)`` or ``(..., dof)``: the starting point (default: home). ``method`` names a
        registered solver (``kinchain.ik.methods()``; ``kinchain ik --help`` lists them; the
        list below is read from the registry, :mod:`kinchain.ik.registry`):

        {methods}

        The closed-form methods put every branch in ``.solutions``; every branch of any
        robot with a closed form is ``kinchain.ik.solve_all(robot, target)``.
        Options (each method takes its own; an unknown one is an error naming those it
        takes): ``tol_position`` (1e-6 m), ``tol_rotation`` (1e-6 rad, full angle),
        ``max_iter``, ``restarts``, ``seed``, ``timeout`` (s), ``posture`` (preferred joints,
        reached in the null space without degrading the target), ``posture_gain`` and
        ``closed_form`` (auto's).
        The input is checked once here; an unreachable target gives ``success=False`` and
        says why in ``.message``.
        """
        solver = registry.get(method)
        return solver.solve(self.chain, request.make(self.chain, solver, target, q0, options))

    if ik.__doc__:  # the registered methods (the docstring is None under python -OO)
        ik.__doc__ = ik.__doc__.replace("{methods}", registry.listing(" " * 8).lstrip(), 1)

    # ------------------------------------------------------------------ dexterity, display
    def manipulability(self, q: ArrayLike) -> np.ndarray:
        """Yoshikawa's manipulability ``sqrt(det(J J^T))`` at ``q`` ``(..., dof) -> (...)``,
        of the end-effector Jacobian (``sqrt(det(J^T J))`` for dof < 6); 0 at a singularity.
        See :func:`kinchain.measures.manipulability`."""
        from .measures import manipulability

        return manipulability(self.jacobian(q))

    def condition(self, q: ArrayLike) -> np.ndarray:
        """Condition number ``sigma_max / sigma_min`` of the end-effector Jacobian at ``q``
        ``(..., dof) -> (...)``; ``inf`` at a singularity. See
        :func:`kinchain.measures.condition`."""
        from .measures import condition

        return condition(self.jacobian(q))

    def __repr__(self) -> str:
        """The DH table (or joint list) with limits and home; see :mod:`kinchain._display`."""
        from ._display import text

        return text(self)

    def _repr_html_(self) -> str:
        from ._display import html_table

        return html_table(self)


# ---------------------------------------------------------------------- argument checks
def _check_joints(robot: str, joints: Sequence[Joint]) -> None:
    """Every joint well formed: named, of a known kind, rigid transforms (as
    :func:`_validate.transform` checks), a finite offset and home, and limits that are not
    NaN."""
    for i, j in enumerate(joints):
        if not isinstance(j, Joint):
            raise InputError(f"robot {robot!r}: joint {i} must be a kinchain Joint, got {j!r}")
        if not isinstance(j.name, str) or not j.name:
            raise InputError(f"{_who(robot, i, j)}: the joint name must be a non-empty str")
        if j.kind not in ("revolute", "prismatic"):
            raise InputError(
                f"{_who(robot, i, j)}: kind must be 'revolute' or 'prismatic', got {j.kind!r}"
            )
        if not (_is_matrix(j.pre) and _is_matrix(j.post)):  # the slow path says what is wrong
            for key in ("pre", "post"):
                M = _validate.as_float_array(getattr(j, key), f"{_who(robot, i, j)}: {key}")
                if M.shape != (4, 4):
                    raise InputError(
                        f"{_who(robot, i, j)}: {key} must be a 4x4 transform, got shape {M.shape}"
                    )
        if not (_finite(j.offset) and _finite(j.home) and _real(j.lower) and _real(j.upper)):
            who = _who(robot, i, j)
            _validate.real(j.offset, f"{who}: offset")
            _validate.real(j.home, f"{who}: home")
            _validate.real(j.lower, f"{who}: lower", finite=False)
            _validate.real(j.upper, f"{who}: upper", finite=False)
    Ms = np.array([(j.pre, j.post) for j in joints], dtype=np.float64).reshape(-1, 4, 4)
    tol = _validate.RIGID_TOL
    defects = _backend.rigid_defects(Ms, tol)  # None: all rigid (NaN and inf are not)
    if defects is not None:
        rigid = (defects[:, 0] <= tol) & (defects[:, 1] > 0) & (defects[:, 2] <= tol)
        k = int(np.argmin(rigid))
        what = f"{_who(robot, k // 2, joints[k // 2])}: {('pre', 'post')[k % 2]}"
        _validate.transform(Ms[k], what, _validate.RIGID_TOL)  # raises the full message
        raise AssertionError("rigid_defects and transform disagree")


def _who(robot: str, i: int, j: Joint) -> str:
    return f"robot {robot!r}, joint {i} ({j.name!r})"


def _is_matrix(M: Any) -> bool:
    """A float64 array of shape (4, 4) (its values are checked with the others')."""
    return type(M) is np.ndarray and M.dtype == np.float64 and M.shape == (4, 4)


def _finite(x: Any) -> bool:
    """A finite plain float or int (anything else goes through _validate.real, which explains)."""
    return type(x) in (float, int) and math.isfinite(x)


def _real(x: Any) -> bool:
    """A plain float or int that is not NaN (infinite limits allowed)."""
    return type(x) in (float, int) and not math.isnan(x)


def _check_reach(robot: str, base: np.ndarray, joints: Sequence[Joint], tool: np.ndarray) -> None:
    """The chain's lengths add up to at most MAX_REACH (:func:`kinchain.chain.beyond_reach`):
    the largest coordinate of the translations of base, of every joint's pre and post and of
    the tool, and for a prismatic joint its offset plus the largest of its home and finite
    limits."""
    parts = np.array([base] + [M for j in joints for M in (j.pre, j.post)] + [tool])
    spans = np.abs(parts[:, :3, 3]).max(axis=1)  # of each translation its largest coordinate
    travel = [
        abs(j.offset) + max(abs(x) for x in (j.home, j.lower, j.upper) if math.isfinite(x))
        if j.kind == "prismatic"
        else 0.0
        for j in joints
    ]
    per_joint = np.column_stack([spans[1:-1:2], spans[2:-1:2], travel]).ravel()
    lengths = [float(spans[0]), *per_joint.tolist(), float(spans[-1])]
    k = beyond_reach(lengths)
    if k is None:
        return
    if k == 0 or k == len(lengths) - 1:
        what = "the base" if k == 0 else "the tool"
        label = f"robot {robot!r}: {what} translates by"
    else:
        i, part = divmod(k - 1, 3)
        label = f"{_who(robot, i, joints[i])}: " + (
            f"its {('pre', 'post')[part]} transform translates by"
            if part < 2
            else "its offset and travel reach"
        )
    raise InputError(f"{label} {lengths[k]:g} m; {REACH_RULE}")


DH_KINDS = ("revolute", "prismatic", "fixed")


def _check_rows(rows: Any) -> tuple[DHRow, ...]:
    """DH rows: each a DHRow with a name, a known kind, finite a/alpha/d/theta and, for
    moving rows, real limits (infinite allowed: an unlimited joint) and a finite home; all
    their lengths within MAX_REACH (:func:`kinchain.chain.dh_lengths`)."""
    if isinstance(rows, (str, bytes)):
        raise InputError(f"rows must be a sequence of kinchain.DHRow, got {type(rows).__name__}")
    try:
        out = tuple(rows)
    except TypeError:
        raise InputError(
            f"rows must be a sequence of kinchain.DHRow, got {type(rows).__name__}"
        ) from None
    for i, r in enumerate(out):
        if not isinstance(r, DHRow):
            raise InputError(f"DH row {i} must be a kinchain.DHRow, got {type(r).__name__} {r!r}")
        if not isinstance(r.name, str) or not r.name:
            raise InputError(f"DH row {i}: name must be a non-empty str, got {r.name!r}")
        if not isinstance(r.kind, str) or r.kind not in DH_KINDS:
            raise InputError(
                f"DH row {i} ({r.name!r}): kind must be one of {list(DH_KINDS)}, got {r.kind!r}"
            )
        plain = _finite(r.a) and _finite(r.alpha) and _finite(r.d) and _finite(r.theta)
        moving = r.kind != "fixed"
        if moving and not (_finite(r.home) and _real(r.lower) and _real(r.upper)):
            plain = False
        if not plain:  # the slow path says what is wrong
            who = f"DH row {i} ({r.name!r})"
            for key in ("a", "alpha", "d", "theta"):
                _validate.real(getattr(r, key), f"{who}: {key}")
            if moving:
                _validate.real(r.home, f"{who}: home")
                _validate.real(r.lower, f"{who}: lower", finite=False)
                _validate.real(r.upper, f"{who}: upper", finite=False)
    lengths = dh_lengths(out)
    k = beyond_reach(length for _, _, length in lengths)
    if k is not None:
        i, key, value = lengths[k]
        raise InputError(f"DH row {i} ({out[i].name!r}): {key} = {value:g} m; {REACH_RULE}")
    return out
