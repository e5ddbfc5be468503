"""Closed forms of 6-joint revolute arms, every branch, by subproblem decomposition (IK-Geo).

The chain is read in product-of-exponentials form at q = 0: joint i turns about the line
through ``p_i`` along the unit ``h_i`` (base frame), so ``T(q) = e^{[h_1] q_1} ... e^{[h_6]
q_6} T(0)`` whatever the DH convention, base or tool, with ``R_i = R(h_i, q_i)`` and the
position ``p_t = p_1 + R_1 (p_2 - p_1) + R_1 R_2 (p_3 - p_2) + ... + R_1..R_6 (p_T - p_6)``
for any points ``p_i`` on the axes (Elias & Wen's form). Geometries (:func:`find`):

- **spherical wrist** (Pieper): axes 4, 5, 6 meet in the wrist centre ``c``; the target
  fixes it, ``w = p_t + R_t c_ee``, and ``w - p_1 = R_1 [(p_2 - p_1) + R_2 ((p_3 - p_2) +
  R_3 (c - p_3))]``. With axes 1 and 2 meeting in ``o`` (``p_1 = p_2 = o``): subproblem 3 on
  ``|w - o|`` gives q3, subproblem 2 then q1, q2. With axes 2 and 3 parallel: ``h_2 . R_1^T
  (w - p_1) = h_2 . (c - p_1)`` (subproblem 4) gives q1, subproblem 3 q3, subproblem 1 q2.
  4 arm branches, then the wrist's 2 (:func:`kinchain.ik.decoupled.wrist_angles`): 8. A
  prismatic joint 3 (RRPRRR, the Stanford arm) with axes 1 and 2 meeting: q3 where the line
  ``c - o + h_3 q3`` meets the sphere of radius ``|w - o|``, then subproblem 2: 8 too.
- **three parallel axes** (the UR family): axes 2, 3, 4 parallel, axes 5 and 6 meeting in
  ``o_56``. With ``R = R_t R_T(0)^T = R_1 .. R_6``: ``h_2 . R_1^T (p_t - p_1 - R (p_T -
  o_56)) = h_2 . (o_56 - p_1)`` (subproblem 4) gives q1; with ``M = R_1^T R = R(h_2, s)
  R_5 R_6``, ``s = q2 + q3 + q4``: ``R(h_2, -s) M h_6 = R_5 h_6`` (subproblem 2) the sum
  and q5 (IK-Geo takes subproblem 4 for q5, which loses half the digits near the wrist
  singularity), ``R_6 v = R_5^T R(h_2, -s) M v`` (subproblem 1) q6; the planar 2R of joints
  2, 3 (subproblems 3 and 1) q2, q3; q4 from the sum: 2 x 2 x 2 = 8 branches.
- **spherical wrist, general axes 1-3** (:class:`_SphericalGeneral`): subproblem 5 (a quartic)
  positions the wrist centre, up to 4 arm branches (a general 3R reaches a point 4 ways at
  most) x the wrist's 2: 8.
- **three parallel axes, axes 5 and 6 skew** (:class:`_ThreeParallelGeneral`): subproblem 6
  (a quartic) gives (q1, q5), up to 4 pairs, each with one q6 and the planar elbow's 2: 8.
  So every class has at most 8 branches: the kernel's 8 lanes hold them all.

Near a singularity the subproblems' roots lose half their digits; such branches are polished
by a few Newton steps. Branches whose FK then misses the target by more than ``EXACT_TOL``
(least-squares answers of a subproblem: the target is out of reach) are NaN.

At run time the compiled kernel (``six_r.c``, :func:`kinchain._backend.six_r_solve`) computes
the branches from the geometry vector :meth:`SixR.packed` holds; the numpy classes here are
the formulas' one written form: :mod:`.near_class` seeds its polish with them at run time,
and the tests hold the kernel to them (``tests/reference.py``'s ``six_r_branches``: these
branches, polished by :func:`exact`).

The classes are found through a registry: each :class:`Family` (its detector and its
classes' names) is registered with :func:`register`, :func:`find` asks the families in rank
order and :func:`kinchain.ik.geometry.geometries` lists their names. A new 6R class is its
own module ``kinchain/ik/six_r_<name>.py`` (its numpy formulas, its detector, one
``register`` call; the package imports every module), its case in ``_c/six_r.c`` and a
test; its kernel code constant (``SIX_R_<NAME>``) is also exported by ``_c/module.c`` and
named in ``_backend.py``.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Protocol

import numpy as np

from .. import _backend
from ..chain import Chain
from ..errors import NoSphericalWristError
from ..rotations import rotvec_from_matrix, wrap_angle
from . import lines, subproblems
from .decoupled import Wrist, find_wrist, wrist_angles

EXACT_TOL = _backend.SIX_R_EXACT_TOL  # a branch's FK within this x (1 m + span) and rad, or NaN
POLISH_TOL = _backend.SIX_R_POLISH_TOL  # a branch this close (same units) gets Newton steps
POLISH_STEPS = _backend.SIX_R_POLISH_STEPS
POLISH_DAMPING = _backend.SIX_R_POLISH_DAMPING
FREE_TOL = _backend.SIX_R_FREE_TOL  # |h_2 x R_1^T R h_6| below this: the UR wrist singular
SPHERICAL = (
    "6R with a spherical wrist (axes 4-6 meet; axes 1, 2 meet or axes 2, 3 parallel; "
    "joint 3 may be prismatic when axes 1, 2 meet)"
)
THREE_PARALLEL = "6R with three parallel axes (axes 2-4 parallel, axes 5 and 6 meet)"
SPHERICAL_GENERAL = (
    "6R with a spherical wrist and general axes 1-3 (axes 4-6 meet; the arm by subproblem 5)"
)
THREE_PARALLEL_GENERAL = (
    "6R with three parallel axes, axes 5 and 6 not meeting (axes 2-4 parallel; subproblem 6)"
)


class Form(Protocol):
    """A 6R class's numpy formulas: raw branches ``(N, B, 6)`` of poses ``(N, 4, 4)``, before
    the polish (NaN where none)."""

    def branches(self, poses: np.ndarray) -> np.ndarray: ...


@dataclasses.dataclass(frozen=True)
class SixR:
    """A 6R closed form as detected: ``packed``, the geometry vector of the compiled kernel
    (layout ``_backend.SIX_R_LAYOUT``, read-only), ``box`` the chain's [lower, upper, revolute]
    (3, 6) of the kernel's limits fit, and ``form``, the numpy reference of the same algebra
    (``form.branches(poses)``: raw branches, before the polish)."""

    chain: Chain
    scale: float
    form: Form
    packed: np.ndarray
    box: np.ndarray = dataclasses.field(init=False)

    def __post_init__(self) -> None:
        box = np.array([self.chain.lower, self.chain.upper, self.chain.revolute], dtype=float)
        box.setflags(write=False)
        object.__setattr__(self, "box", box)

    def branches(self, poses: np.ndarray) -> np.ndarray:
        """Every exact branch ``(N, 8, 6)`` of poses ``(N, 4, 4)``, NaN where none (C)."""
        return _backend.six_r_branches(
            self.packed, self.chain.params, np.ascontiguousarray(poses, dtype=np.float64)
        )


def _pack(code: int, scale: float, **fields: np.ndarray | float) -> np.ndarray:
    """The kernel's geometry vector: each field at its offset of ``_backend.SIX_R_LAYOUT``, the
    fields a geometry does not use 0."""
    g = np.zeros(_backend.SIX_R_SIZE)
    for name, value in dict(fields, code=code, scale=scale).items():
        start, size = _backend.SIX_R_LAYOUT[name]
        g[start : start + size] = np.ravel(value)
    g.setflags(write=False)
    return g


def _wrist_fields(wrist: Wrist, F3: np.ndarray, c: np.ndarray) -> dict[str, np.ndarray]:
    return {
        "c": c, "center_ee": wrist.center_ee, "wrist_axes": wrist.axes, "wrist_R0": wrist.R0,
        "wrist_offsets": wrist.offsets, "F3": F3, "wrist_normal": lines.unit_normal(wrist.axes[2]),
    }  # fmt: skip


@dataclasses.dataclass(frozen=True)
class Arm:
    """A 6-joint chain as the class detectors read it: ``h``, ``p`` its joint axes at q = 0
    in the base frame ``(6, 3)``; axes are parallel when ``|h_a x h_b| <= tol``, lines meet
    within ``tol * scale``."""

    chain: Chain
    h: np.ndarray
    p: np.ndarray
    scale: float
    tol: float

    @functools.cached_property
    def T0(self) -> np.ndarray:
        return self.chain.fk(np.zeros(6))

    @functools.cached_property
    def slide(self) -> bool:  # RRPRRR: the Stanford arm
        return not self.chain.revolute[2]

    @functools.cached_property
    def three(self) -> bool:  # axes 2-4 parallel (joint 3 revolute)
        h, tol = self.h, self.tol
        return (
            not self.slide and lines.parallel(h[1], h[2], tol) and lines.parallel(h[2], h[3], tol)
        )


Detect = Callable[[Arm], "tuple[str, SixR] | str | None"]


@dataclasses.dataclass(frozen=True)
class Family:
    """A family of 6R classes that share their detection: ``detect(arm)`` gives (geometry,
    closed form) of an arm in one of its classes, why not (a string) of an arm it claims but
    cannot solve, or None for an arm it does not claim (the next family is asked).
    ``classes``: its geometries' names, each with its place in the listings (the error that
    names every closed form, :func:`kinchain.ik.geometry.geometries`). Families are asked
    in the order of ``rank``."""

    rank: int
    detect: Detect
    classes: tuple[tuple[int, str], ...]


_FAMILIES: list[Family] = []


def register(family: Family) -> Family:
    """Add a family of 6R classes; a new class registers in its own file (imported with the
    package), beside its C kernel code in ``six_r.c``."""
    _FAMILIES.append(family)
    _FAMILIES.sort(key=lambda f: f.rank)
    return family


def names() -> tuple[str, ...]:
    """Every registered 6R class's name, in the order of the listings."""
    return tuple(name for _, name in sorted(c for f in _FAMILIES for c in f.classes))


def find(
    chain: Chain, dirs: np.ndarray, points: np.ndarray, scale: float, tol: float
) -> tuple[str, SixR] | str:
    """(geometry, closed form) of a 6R chain in a registered class, else why not: the first
    family (in rank order) that claims the chain answers.

    ``dirs``, ``points``: the joint axes at q = 0 in the base frame ``(6, 3)``; axes are
    parallel when ``|h_a x h_b| <= tol``, lines meet within ``tol * scale``."""
    arm = Arm(chain, dirs, points, scale, tol)
    for family in _FAMILIES:
        found = family.detect(arm)
        if found is not None:
            return found
    return "it is in no 6R class"


def _three_parallel(arm: Arm) -> tuple[str, SixR] | str | None:
    """Axes 2-4 parallel: axes 5, 6 meeting (the UR family) or skew (subproblem 6)."""
    if not arm.three:
        return None
    h, p, tol, scale, chain, T0 = arm.h, arm.p, arm.tol, arm.scale, arm.chain, arm.T0
    if lines.parallel(h[0], h[1], tol) or lines.parallel(h[4], h[1], tol):
        return "axes 2-4 are parallel, but so are axis 1 or axis 5 to them"
    if lines.parallel(h[4], h[5], tol):
        return "axes 2-4 are parallel, but axes 5 and 6 are parallel too"
    o56, gap = lines.meet(p[4], h[4], p[5], h[5])
    if gap > tol * scale:
        skew = _ThreeParallelGeneral(h, p, T0)
        g = _pack(
            _backend.SIX_R_THREE_SKEW, scale, h=h, p=p, R0=skew.R0, p6T=skew.p6T, s3=skew.s3,
            s4=skew.s4, v=skew.v,
        )  # fmt: skip
        return THREE_PARALLEL_GENERAL, SixR(chain, scale, skew, g)
    form = _ThreeParallel(h, p, o56, T0)
    g = _pack(
        _backend.SIX_R_THREE, scale, h=h, p=p, o=o56, R0=form.R0, p6T=form.p6T, s3=form.s3,
        s4=form.s4, v=form.v,
    )  # fmt: skip
    return THREE_PARALLEL, SixR(chain, scale, form, g)


def _spherical(arm: Arm) -> tuple[str, SixR] | str | None:
    """A spherical wrist (axes 4-6 meet) after axes 1, 2 meeting, axes 2, 3 parallel, or
    general axes 1-3 (subproblem 5); it claims every arm the families before it did not."""
    h, p, tol, scale, chain, slide = arm.h, arm.p, arm.tol, arm.scale, arm.chain, arm.slide
    try:
        wrist = find_wrist(chain, tol)
    except NoSphericalWristError as exc:
        why = str(exc).split(": ", 1)[1]
        return why if slide else f"its axes 2-4 are not parallel, and {why}"
    T0 = arm.T0
    F3 = chain.frames(np.zeros(6))[3, :3, :3]
    c = T0[:3, :3] @ wrist.center_ee + T0[:3, 3]
    if not lines.parallel(h[0], h[1], tol):
        o12, gap = lines.meet(p[0], h[0], p[1], h[1])
        if gap <= tol * scale:
            meet = _SphericalMeeting(h, p, o12, c, wrist, F3, slide)
            code = _backend.SIX_R_SLIDE if slide else _backend.SIX_R_MEETING
            g = _pack(code, scale, h=h, p=p, o=o12, **_wrist_fields(wrist, F3, c))
            return SPHERICAL, SixR(chain, scale, meet, g)
        if lines.parallel(h[1], h[2], tol) and not slide:
            par = _SphericalParallel(h, p, c, wrist, F3)
            g = _pack(_backend.SIX_R_PARALLEL, scale, h=h, p=p, **_wrist_fields(wrist, F3, c))
            return SPHERICAL, SixR(chain, scale, par, g)
    if slide:
        return "it has a spherical wrist after a prismatic joint 3, but axes 1 and 2 do not meet"
    if lines.parallel(h[1], h[2], tol):
        return "it has a spherical wrist, but axes 1, 2 and 3 are parallel"
    general = _SphericalGeneral(h, p, c, wrist, F3)
    g = _pack(_backend.SIX_R_SPHERICAL_GENERAL, scale, h=h, p=p, **_wrist_fields(wrist, F3, c))
    return SPHERICAL_GENERAL, SixR(chain, scale, general, g)


register(Family(10, _three_parallel, ((2, THREE_PARALLEL), (4, THREE_PARALLEL_GENERAL))))
register(Family(90, _spherical, ((1, SPHERICAL), (3, SPHERICAL_GENERAL))))


def exact(
    chain: Chain, scale: float, poses: np.ndarray, q: np.ndarray, near: float = POLISH_TOL,
    steps: int = POLISH_STEPS,
) -> np.ndarray:  # fmt: skip
    """``q`` ``(N, B, 6)``, polished, with NaN where a branch's FK misses its pose.

    Near a singularity a subproblem's root loses half its digits (an acos or a square root
    near 0: 1e-8 of 1e-16); a branch within ``near`` (``POLISH_TOL``) of its pose gets up to
    ``steps`` (``POLISH_STEPS``) damped Newton steps ``dq = J^T (J J^T + POLISH_DAMPING I)^-1
    e`` (e: position and rotation-vector errors in the base frame); it is kept if it then
    lies within ``EXACT_TOL``."""
    N, nb, n = q.shape
    finite = np.isfinite(q).reshape(-1, n).all(axis=-1)
    flat = np.ascontiguousarray(np.where(finite[:, None], q.reshape(-1, n), 0.0))
    targets = np.repeat(poses, nb, axis=0)
    for step in range(steps + 1):
        T = chain.fk(flat)
        e = np.empty((N * nb, 6))
        e[:, :3] = targets[:, :3, 3] - T[:, :3, 3]
        e[:, 3:] = rotvec_from_matrix(targets[:, :3, :3] @ np.swapaxes(T[:, :3, :3], -1, -2))
        err = np.maximum(
            np.linalg.norm(e[:, :3], axis=-1) / scale, np.linalg.norm(e[:, 3:], axis=-1)
        )
        rough = finite & (err > EXACT_TOL / 1000) & (err <= near)
        if step == steps or not rough.any():
            break
        J = _backend.jacobian(chain.params, np.ascontiguousarray(flat[rough]))  # (k, 6, 6)
        assert J is not None, "finite C-contiguous float64 joints"
        JJ = J @ np.swapaxes(J, -1, -2) + POLISH_DAMPING * np.eye(6)
        flat[rough] += (np.swapaxes(J, -1, -2) @ np.linalg.solve(JJ, e[rough][..., None]))[..., 0]
    ok = finite & (err <= EXACT_TOL)
    return np.where(ok[:, None], flat, np.nan).reshape(N, nb, n)


def _with_wrist(
    wrist: Wrist, F3: np.ndarray, h: np.ndarray, arm: np.ndarray, R_t: np.ndarray,
    slide: bool = False,
) -> np.ndarray:  # fmt: skip
    """Arm branches ``(N, A, 3)`` -> ``(N, 2 A, 6)`` with both wrist solutions of each
    (``slide``: joint 3 is prismatic, it does not turn the wrist)."""
    N, A, _ = arm.shape
    R3 = subproblems.rotation(h[0], arm[..., 0]) @ subproblems.rotation(h[1], arm[..., 1])
    R3 = (R3 if slide else R3 @ subproblems.rotation(h[2], arm[..., 2])) @ F3
    R_rel = np.swapaxes(R3, -1, -2) @ R_t[:, None]
    w = wrist_angles(wrist, R_rel) - wrist.offsets  # (N, A, 2, 3)
    out = np.concatenate([np.broadcast_to(arm[:, :, None], (N, A, 2, 3)), wrap_angle(w)], axis=-1)
    return out.reshape(N, 2 * A, 6)


class _SphericalMeeting:
    """Spherical wrist, axes 1 and 2 meeting in ``o``: subproblem 3 (q3), then 2 (q1, q2).

    A prismatic joint 3 (``slide``, the Stanford arm) moves the wrist centre along ``h_3``:
    ``|c - o + h_3 q3| = |w - o|``, a line meeting a sphere, gives q3 instead."""

    def __init__(
        self, h: np.ndarray, p: np.ndarray, o: np.ndarray, c: np.ndarray, wrist: Wrist,
        F3: np.ndarray, slide: bool = False,
    ) -> None:  # fmt: skip
        self.h, self.p3, self.o, self.c, self.wrist, self.F3 = h, p[2], o, c, wrist, F3
        self.slide = slide

    def branches(self, poses: np.ndarray) -> np.ndarray:
        h, o, c, p3 = self.h, self.o, self.c, self.p3
        w = poses[:, :3, 3] + poses[:, :3, :3] @ self.wrist.center_ee - o  # (N, 3)
        r = np.linalg.norm(w, axis=-1)
        if self.slide:
            u = c - o
            b = h[2] @ u
            disc = b * b - u @ u + r * r  # (h_3 q3)^2 + 2 b q3 + |u|^2 - r^2 = 0
            root = np.sqrt(np.maximum(disc, 0.0))
            q3 = np.stack([-b + root, np.where(disc > 0, -b - root, np.nan)], axis=-1)
            v = u + q3[..., None] * h[2]  # (N, 2, 3)
        else:
            q3, _ = subproblems.sp3(h[2], c - p3, o - p3, r)  # (N, 2)
            v = (p3 - o) + subproblems.rotate(h[2], q3, c - p3)  # (N, 2, 3)
        q1, q2, _ = subproblems.sp2(-h[0], h[1], w[:, None], v)  # R_1^T w = R_2 v: (N, 2, 2)
        arm = np.stack([q1, q2, np.broadcast_to(q3[..., None], q1.shape)], axis=-1)
        R_t = poses[:, :3, :3]
        return _with_wrist(self.wrist, self.F3, h, arm.reshape(-1, 4, 3), R_t, self.slide)


class _SphericalParallel:
    """Spherical wrist, axes 2 and 3 parallel: subproblem 4 (q1), 3 (q3), then 1 (q2)."""

    def __init__(
        self, h: np.ndarray, p: np.ndarray, c: np.ndarray, wrist: Wrist, F3: np.ndarray
    ) -> None:
        self.h, self.p, self.c, self.wrist, self.F3 = h, p, c, wrist, F3

    def branches(self, poses: np.ndarray) -> np.ndarray:
        h, p, c = self.h, self.p, self.c
        w = poses[:, :3, 3] + poses[:, :3, :3] @ self.wrist.center_ee - p[0]  # (N, 3)
        q1, _ = subproblems.sp4(h[1], -h[0], w, np.full(w.shape[0], h[1] @ (c - p[0])))  # (N, 2)
        delta = subproblems.rotate(h[0], -q1, w[:, None]) - (
            p[1] - p[0]
        )  # R_1^T w - p_12: (N, 2, 3)
        q3, _ = subproblems.sp3(
            h[2], c - p[2], p[1] - p[2], np.linalg.norm(delta, axis=-1)
        )  # (N, 2, 2)
        u = (p[2] - p[1]) + subproblems.rotate(h[2], q3, c - p[2])  # (N, 2, 2, 3)
        q2, _ = subproblems.sp1(h[1], u, delta[:, :, None])
        arm = np.stack([np.broadcast_to(q1[..., None], q2.shape), q2, q3], axis=-1)
        return _with_wrist(self.wrist, self.F3, h, arm.reshape(-1, 4, 3), poses[:, :3, :3])


def _elbow_23(
    h: np.ndarray, p: np.ndarray, s3: float, s4: float, xr: np.ndarray, w: np.ndarray,
    total: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Joints 2-4 of an arm with axes 2-4 parallel: with ``xr = R_1^T x`` and ``w`` the step
    from joint 4 to the wrist turned by ``total = q2 + q3 + q4``, the planar 2R of joints 2,
    3 (subproblem 3 for q3, subproblem 1 for q2) and ``q4 = s4 (total - q2 - s3 q3)``,
    wrapped: (q2, q3, q4), each of ``total``'s shape + (2,) (the elbow's two branches)."""
    p23, p34 = p[2] - p[1], p[3] - p[2]
    delta = xr - (p[1] - p[0]) - w
    q3, _ = subproblems.sp3(h[2], p34, -p23, np.linalg.norm(delta, axis=-1))
    q2, _ = subproblems.sp1(h[1], p23 + subproblems.rotate(h[2], q3, p34), delta[..., None, :])
    return q2, q3, wrap_angle(s4 * (total[..., None] - q2 - s3 * q3))


class _ThreeParallel:
    """Axes 2-4 parallel, axes 5 and 6 meeting in ``o56``: 8 branches (q1 x q5 x q3)."""

    def __init__(self, h: np.ndarray, p: np.ndarray, o56: np.ndarray, T0: np.ndarray) -> None:
        self.h, self.p, self.o56 = h, p, o56
        self.R0, self.p6T = T0[:3, :3], T0[:3, 3] - o56
        self.s3, self.s4 = float(np.sign(h[2] @ h[1])), float(np.sign(h[3] @ h[1]))
        self.v = lines.unit_normal(h[5])  # a unit vector normal to axis 6

    def branches(self, poses: np.ndarray) -> np.ndarray:
        h, p, o56 = self.h, self.p, self.o56
        N = poses.shape[0]
        R = poses[:, :3, :3] @ self.R0.T  # R_1 .. R_6
        x = poses[:, :3, 3] - p[0] - R @ self.p6T  # (N, 3)
        q1, _ = subproblems.sp4(h[1], -h[0], x, np.full(N, h[1] @ (o56 - p[0])))  # (N, 2)
        M = subproblems.rotation(h[0], -q1) @ R[:, None]  # R_1^T R: (N, 2, 3, 3)
        # M = R(h_2, total) R_5 R_6, total = q2 + s3 q3 + s4 q4: R(h_2, -total) M h_6 = R_5 h_6
        y = M @ h[5]
        minus, q5, _ = subproblems.sp2(h[1], h[4], y, h[5])  # (N, 2, 2)
        total = -minus
        xr = subproblems.rotate(h[0], -q1, x[:, None])[:, :, None]  # R_1^T x: (N, 2, 1, 3)
        p23, p34, p45 = p[2] - p[1], p[3] - p[2], o56 - p[3]
        # the wrist singular (axis 6 along axis 2): total and q6 turn about one axis, any split
        # holds the rotation; take the total that puts the planar arm of joints 2, 3 mid-reach
        free = np.linalg.norm(subproblems.cross(h[1], y), axis=-1) <= FREE_TOL  # (N, 2)
        if free.any():
            A = xr[:, :, 0] - (p[1] - p[0])  # delta = A - R(h_2, total) p45
            mid = 0.5 * (A @ A.T if A.ndim == 1 else np.sum(A * A, axis=-1)) + 0.5 * (
                p45 @ p45 - p23 @ p23 - p34 @ p34
            )
            pick, _ = subproblems.sp4(A, h[1], p45, mid)  # A . R(h_2, t) p45 = mid: (N, 2, 2)
            total = np.where(free[..., None], pick[..., :1], total)
        Mv = (M @ self.v)[:, :, None]  # (N, 2, 1, 3)
        q6, _ = subproblems.sp1(
            h[5], self.v, subproblems.rotate(h[4], -q5, subproblems.rotate(h[1], -total, Mv))
        )
        w = subproblems.rotate(h[1], total, p45)  # (N, 2, 2, 3)
        q2, q3, q4 = _elbow_23(h, p, self.s3, self.s4, xr, w, total)  # (N, 2, 2, 2)
        shape = q3.shape
        q = np.stack(
            [
                np.broadcast_to(q1[:, :, None, None], shape),
                q2,
                q3,
                q4,
                np.broadcast_to(q5[..., None], shape),
                np.broadcast_to(q6[..., None], shape),
            ],
            axis=-1,
        )
        return q.reshape(N, 8, 6)


class _SphericalGeneral:
    """Spherical wrist, axes 1-3 in general position: subproblem 5 gives (q1, q2, q3).

    ``R_1^T (w - p_1) - (p_2 - p_1) = R_2 ((p_3 - p_2) + R_3 (c - p_3))`` is
    :func:`~kinchain.ik.subproblems.sp5` with ``p0 = p_1 - p_2``, ``k1 = -h_1`` (``R_1^T =
    R(-h_1, q_1)``), ``p1 = w - p_1``, ``k2 = h_2``, ``p2 = p_3 - p_2``, ``k3 = h_3``, ``p3 =
    c - p_3``: up to 4 arm branches (a general 3R positions a point 4 ways at most), x 2
    wrist solutions: 8."""

    def __init__(
        self, h: np.ndarray, p: np.ndarray, c: np.ndarray, wrist: Wrist, F3: np.ndarray
    ) -> None:
        self.h, self.p, self.c, self.wrist, self.F3 = h, p, c, wrist, F3

    def branches(self, poses: np.ndarray) -> np.ndarray:
        h, p = self.h, self.p
        w = poses[:, :3, 3] + poses[:, :3, :3] @ self.wrist.center_ee - p[0]  # (N, 3)
        q1, q2, q3 = subproblems.sp5(p[0] - p[1], -h[0], w, h[1], p[2] - p[1], h[2], self.c - p[2])
        arm = np.stack([q1, q2, q3], axis=-1)  # (N, 4, 3)
        return _with_wrist(self.wrist, self.F3, h, arm, poses[:, :3, :3])


class _ThreeParallelGeneral:
    """Axes 2-4 parallel, axes 5 and 6 not meeting: subproblem 6 gives (q1, q5).

    With ``R = R_1 .. R_6`` and ``x = p_t - p_1 - R (p_T - p_6) = R_1 [(p_2 - p_1) + R_2 (p_3
    - p_2) + .. + R_2 .. R_5 (p_6 - p_5)]``, and ``h_2 . R_2 R_3 R_4 = h_2``: ``h_2 .
    R(-h_1, q_1) x - h_2 . R_5 (p_6 - p_5) = h_2 . (p_5 - p_1)`` and ``h_2 . R(-h_1, q_1) R
    h_6 - h_2 . R_5 h_6 = 0`` (:func:`~kinchain.ik.subproblems.sp6`, up to 4 pairs). Then the
    sum ``s`` of joints 2-4 from ``R(h_2, s) R_5 h_6 = R_1^T R h_6`` (subproblem 1; where
    ``R_5 h_6`` lies along ``h_2``, the wrist singular, ``s`` puts the planar arm mid-reach),
    q6 by subproblem 1, and the planar 2R of joints 2, 3 on ``delta = R_1^T x - (p_2 - p_1)
    - R(h_2, s) ((p_5 - p_4) + R_5 (p_6 - p_5))`` (subproblems 3, 1), q4 from the sum: 4 x 2
    = 8 branches at most."""

    def __init__(self, h: np.ndarray, p: np.ndarray, T0: np.ndarray) -> None:
        self.h, self.p = h, p
        self.R0, self.p6T = T0[:3, :3], T0[:3, 3] - p[5]
        self.s3, self.s4 = float(np.sign(h[2] @ h[1])), float(np.sign(h[3] @ h[1]))
        self.v = lines.unit_normal(h[5])

    def branches(self, poses: np.ndarray) -> np.ndarray:
        h, p = self.h, self.p
        N = poses.shape[0]
        R = poses[:, :3, :3] @ self.R0.T  # R_1 .. R_6
        x = poses[:, :3, 3] - p[0] - R @ self.p6T  # (N, 3)
        Rh6 = R @ h[5]
        q1, q5 = subproblems.sp6(
            (h[1], -h[1], h[1], -h[1]),
            (-h[0], h[4], -h[0], h[4]),
            (x, p[5] - p[4], Rh6, h[5]),
            np.full(N, h[1] @ (p[4] - p[0])),
            np.zeros(N),
        )  # fmt: skip  (N, 4) each
        M = subproblems.rotation(h[0], -q1) @ R[:, None]  # R_1^T R: (N, 4, 3, 3)
        xr = subproblems.rotate(h[0], -q1, x[:, None])  # R_1^T x: (N, 4, 3)
        y = M @ h[5]
        total, _ = subproblems.sp1(h[1], subproblems.rotate(h[4], q5, h[5]), y)
        e = (p[4] - p[3]) + subproblems.rotate(h[4], q5, p[5] - p[4])  # (N, 4, 3)
        p23, p34 = p[2] - p[1], p[3] - p[2]
        free = np.linalg.norm(subproblems.cross(h[1], y), axis=-1) <= FREE_TOL
        if free.any():  # the wrist singular: the planar arm of joints 2, 3 mid-reach
            A = xr - (p[1] - p[0])
            mid = 0.5 * np.sum(A * A, axis=-1) + 0.5 * (
                np.sum(e * e, axis=-1) - p23 @ p23 - p34 @ p34
            )
            pick, _ = subproblems.sp4(A, h[1], e, mid)  # A . R(h_2, t) e = mid
            total = np.where(free, pick[..., 0], total)
        Mv = M @ self.v
        q6, _ = subproblems.sp1(
            h[5], self.v, subproblems.rotate(h[4], -q5, subproblems.rotate(h[1], -total, Mv))
        )
        w = subproblems.rotate(h[1], total, e)  # (N, 4, 3)
        q2, q3, q4 = _elbow_23(h, p, self.s3, self.s4, xr, w, total)  # (N, 4, 2)
        shape = q3.shape
        q = np.stack(
            [
                np.broadcast_to(q1[..., None], shape),
                q2,
                q3,
                q4,
                np.broadcast_to(q5[..., None], shape),
                np.broadcast_to(q6[..., None], shape),
            ],
            axis=-1,
        )
        return q.reshape(N, 8, 6)
