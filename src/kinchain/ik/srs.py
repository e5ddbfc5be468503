"""S-R-S 7R arms (minibot-7R, the KUKA iiwa): every branch for a given arm angle, or with
one joint (not the elbow) locked.

An S-R-S arm (:func:`find`) has revolute joints whose axes 1, 2, 3 meet in the shoulder
``S``, axes 3 and 4 in the elbow ``E`` (so axis 3 is the line S-E), and axes 5, 6, 7 in the
wrist centre ``W`` (checked at q = 0 within ``GEOMETRY_TOL``, whatever the base, tool or DH
convention). In product-of-exponentials form at q = 0 (axes ``h_i``, base frame; ``E_0``,
``W_0`` the points at q = 0), ``E = S + R_1 R_2 (E_0 - S)`` and ``W - E = R_1 R_2 R_3 R_4
(W_0 - E_0)``: the target fixes ``W = p_t + R_t c_ee``, and with ``a = |E_0 - S|``, ``b =
|W_0 - E_0|``, ``r = |W - S|``, ``u = (W - S) / r`` the elbow lies on the circle

    E = S + x u + rho (cos psi v + sin psi (u x v)),
    x = (a^2 - b^2 + r^2) / (2 r),  rho = sqrt(a^2 - x^2).

**Convention.** ``psi`` is the arm angle: the right-handed rotation of the elbow about the
S->W line, from the reference plane that holds the S->W line and the direction ``h_1`` of
axis 1, with ``v = (h_1 - (h_1.u) u) / |h_1 - (h_1.u) u|`` (psi = 0: the elbow on the side
of the line that axis 1 points to; "elbow up" for an arm standing on its base). On
minibot-7R and the iiwa this is the plane of the elbow with joint 3 at zero (Shimizu et al.,
IEEE T-RO 24(5), 2008; their psi is ours or ours + pi). It says where the elbow is, whatever
the branch.

Then ``R_1 R_2 (E_0 - S) = E - S`` (subproblem 2) gives q1, q2 (2 ways), ``R_3 R_4 (W_0 -
E_0) = (R_1 R_2)^T (W - E)`` (subproblem 2) q3, q4 (2 ways), and the spherical wrist its 2
(:func:`kinchain.ik.decoupled.wrist_angles`): 8 branches per arm angle.

A locked joint (:func:`locked`): a shoulder joint held, ``|W - S|`` gives q4 (subproblem 3),
then subproblem 2 the two other shoulder joints; a wrist joint held is the same on the arm
reversed (tool to base), an S-R-S arm too. 8 branches.

Singular targets of the arm angle (``singular``): ``rho <= LINE_TOL`` x scale (S, E, W in
line, the arm stretched or folded: the arm angle moves nothing, the elbow's two branches are
one, and joints 3 and 5 turn about one line: q3 = 0 is returned) and ``|h_1 x u| <=
AXIS_TOL`` (the wrist centre on axis 1: no reference plane; the branches are NaN, lock a
joint instead).

At run time the compiled kernel (``src/kinchain/_c/srs.c``, ``_backend.srs_branches``) computes the
arm angle's branches from the geometry vector :attr:`SRS.packed`, with this module's
tolerances (exported by it); :meth:`SRS.branches` is its numpy reference.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _backend, _validate
from .. import transforms as tf
from ..chain import Chain
from ..errors import InputError, NoSphericalWristError
from ..rotations import rotvec_from_matrix, wrap_angle
from . import lines, subproblems
from .decoupled import Wrist, find_wrist, wrist_angles
from .geometry import GEOMETRY_TOL, _axes
from .request import chain_of
from .reverse import reverse

STRUCTURE = "axes 1-3 meet in the shoulder, 3 and 4 in the elbow, 5-7 in the wrist"
GEOMETRY = f"7R S-R-S ({STRUCTURE})"
EXACT_TOL = _backend.SRS_EXACT_TOL  # a branch's FK within this x (1 m + span) and rad, or NaN
POLISH_TOL = _backend.SRS_POLISH_TOL  # a branch this close (same units) is polished by Newton steps
POLISH_STEPS = _backend.SRS_POLISH_STEPS
POLISH_DAMPING = _backend.SRS_POLISH_DAMPING
AXIS_TOL = _backend.SRS_AXIS_TOL  # |h_1 x u| below this: the wrist centre on axis 1, no plane
LINE_TOL = _backend.SRS_LINE_TOL  # rho / (1 m + span) below this: S, E, W in line (rho ~1e-8 there)
REACH_TOL = _backend.SRS_REACH_TOL  # relative: |W - S| this far out of the elbow's range: its rim


def _off_line(x: np.ndarray, p: np.ndarray, h: np.ndarray) -> float:
    d = x - p
    return float(np.linalg.norm(d - (d @ h) * h))


@dataclass(frozen=True)
class SRS:
    """The geometry of an S-R-S arm read at q = 0 (base frame): axes ``h`` (7, 3), shoulder
    ``S``, elbow ``E0``, wrist centre ``W0``, the wrist, ``F4`` the rotation of DH frame 4 at
    q = 0, ``E_link`` the elbow in frame 3; ``scale`` = 1 m + the chain's span."""

    chain: Chain
    h: np.ndarray
    S: np.ndarray
    E0: np.ndarray
    W0: np.ndarray
    wrist: Wrist
    F4: np.ndarray
    E_link: np.ndarray
    scale: float
    packed: np.ndarray  # the compiled kernel's geometry vector (layout _backend.SRS_LAYOUT)

    def circle(self, poses: np.ndarray) -> tuple[np.ndarray, ...]:
        """(W, u, x, rho, v, on_axis) of targets (N, 4, 4): the elbow circle's frame; ``rho``
        NaN out of reach, ``v`` the reference direction (NaN where ``u`` is along h_1)."""
        W = poses[:, :3, 3] + poses[:, :3, :3] @ self.wrist.center_ee
        d = W - self.S
        r = np.linalg.norm(d, axis=-1)
        u = d / np.where(r > 0, r, 1.0)[:, None]
        a2 = float(np.sum((self.E0 - self.S) ** 2))
        b2 = float(np.sum((self.W0 - self.E0) ** 2))
        x = (a2 - b2 + r * r) / (2 * np.where(r > 0, r, 1.0))
        rho2 = a2 - x * x  # rounds to about eps a^2 at the arm stretched or folded
        reach = 2 * np.sqrt(a2) * REACH_TOL * self.scale  # |W - S| that far beyond: on the rim
        rho = np.where(rho2 >= -reach, np.sqrt(np.maximum(rho2, 0.0)), np.nan)
        rho = np.where(rho <= LINE_TOL * self.scale, 0.0, rho)  # in line: one elbow
        h1 = self.h[0]
        vv = h1 - (u @ h1)[:, None] * u
        n = np.linalg.norm(vv, axis=-1)
        on_axis = n <= AXIS_TOL
        v = vv / np.where(on_axis, np.nan, n)[:, None]
        v = v - (np.sum(v * u, axis=-1))[:, None] * u  # near axis 1, vv's rounding is not
        v = v / np.linalg.norm(v, axis=-1)[:, None]  # normal to u: once more, to eps
        return W, u, x, rho, v, on_axis

    def singular(self, poses: np.ndarray) -> np.ndarray:
        """(N,) True where the arm angle is singular at the target (see the module)."""
        _, _, _, rho, _, on_axis = self.circle(poses)
        return on_axis | (rho == 0.0)

    def branches(self, poses: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """Every branch (N, 8, 7) of targets (N, 4, 4) at arm angles psi (N,); NaN where a
        branch misses its target (out of reach, or the reference plane undefined)."""
        h, S = self.h, self.S
        W, u, x, rho, v, _ = self.circle(poses)
        w = subproblems.cross(u, v)
        c, s = np.cos(psi)[:, None], np.sin(psi)[:, None]
        E = S + x[:, None] * u + rho[:, None] * (c * v + s * w)  # (N, 3)
        q1, q2, _ = subproblems.sp2(-h[0], h[1], E - S, self.E0 - S)  # (N, 2)
        R12 = subproblems.rotation(h[0], q1) @ subproblems.rotation(h[1], q2)  # (N, 2, 3, 3)
        g = (np.swapaxes(R12, -1, -2) @ (W - E)[:, None, :, None])[..., 0]  # (N, 2, 3)
        f = self.W0 - self.E0
        q3, q4, _ = subproblems.sp2(-h[2], h[3], g, f)  # (N, 2, 2)
        # in line, g is along h_3: joint 3 turns with joint 5 about one line; take q3 = 0
        line = (rho == 0.0)[:, None, None]
        q3 = np.where(line, np.array([0.0, np.nan]), q3)
        q4 = np.where(line, subproblems.sp1(h[3], f, g[..., None, :])[0], q4)
        return self._finish(poses, None, q1[:, :, None], q2[:, :, None], q3, q4)

    def locked(self, poses: np.ndarray, k: int, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(branches (N, 8, 7), singular (N,)) of targets (N, 4, 4) with shoulder joint ``k``
        (0, 1 or 2) held at ``value`` (N,): ``|W - S| = |(E_0 - S) + R_4 (W_0 - E_0)|``
        (subproblem 3) gives q4 (2 ways), then ``R_1 R_2 R_3 f = W - S``, ``f = (E_0 - S) +
        R_4 (W_0 - E_0)``, with one of R_1, R_2, R_3 known, subproblem 2 the other two (2
        ways). Singular: joint 2 at a value that puts axes 1 and 3 in line (NaN)."""
        h, S, N = self.h, self.S, poses.shape[0]
        d = poses[:, :3, 3] + poses[:, :3, :3] @ self.wrist.center_ee - S
        q4, _ = subproblems.sp3(h[3], self.W0 - self.E0, S - self.E0, np.linalg.norm(d, axis=-1))
        f = (self.E0 - S) + subproblems.rotate(h[3], q4, self.W0 - self.E0)  # (N, 2, 3)
        v = value[:, None]
        lock = np.broadcast_to(v[..., None], (N, 2, 2))
        bad = np.zeros(N, bool)
        if k == 0:  # R_2 R_3 f = R_1^T (W - S)
            dd = subproblems.rotate(h[0], -value, d)[:, None]
            a, b, _ = subproblems.sp2(-h[1], h[2], np.broadcast_to(dd, f.shape), f)
            q = (lock, a, b)
        elif k == 1:  # R_1^T (W - S) = R(R_2 h_3, q3) R_2 f
            k2 = subproblems.rotate(h[1], value, h[2])  # along h_1: joints 1 and 3 turn as one
            bad = np.linalg.norm(subproblems.cross(h[0], k2), axis=-1) <= AXIS_TOL
            k2 = np.broadcast_to(np.where(bad[:, None], h[1], k2)[:, None], f.shape)
            a, b, _ = subproblems.sp2(
                -h[0], k2, np.broadcast_to(d[:, None], f.shape), subproblems.rotate(h[1], v, f)
            )
            q = (a, lock, b)
        else:  # R_1 R_2 (R_3 f) = W - S
            a, b, _ = subproblems.sp2(
                -h[0], h[1], np.broadcast_to(d[:, None], f.shape), subproblems.rotate(h[2], v, f)
            )
            q = (a, b, lock)
        q4 = np.where(bad[:, None], np.nan, q4)
        q4 = np.broadcast_to(q4[..., None], (N, 2, 2))
        return self._finish(poses, k, *q, q4), bad

    def _finish(self, poses: np.ndarray, lock: int | None, *arm: np.ndarray) -> np.ndarray:
        """The branches (N, 8, 7) of arm joints q1..q4 (each broadcasting to (N, 2, 2)) with
        both wrist solutions of each, checked by :meth:`exact` (joint ``lock`` held)."""
        h, N = self.h, poses.shape[0]
        R = subproblems.rotation(h[0], arm[0]) @ subproblems.rotation(h[1], arm[1])
        R4 = R @ subproblems.rotation(h[2], arm[2]) @ subproblems.rotation(h[3], arm[3]) @ self.F4
        R_rel = np.swapaxes(R4, -1, -2) @ poses[:, None, None, :3, :3]
        t = wrist_angles(self.wrist, R_rel) - self.wrist.offsets  # (N, 2, 2, 2, 3)
        shape = (N, 2, 2, 2)
        q = np.stack([np.broadcast_to(a[..., None], shape) for a in arm], axis=-1)
        q = np.concatenate([q, wrap_angle(t)], axis=-1).reshape(N, 8, 7)
        return self.exact(poses, q, lock)

    def exact(self, poses: np.ndarray, q: np.ndarray, lock: int | None = None) -> np.ndarray:
        """``q`` (N, B, 7) with NaN where a branch's FK misses its pose by more than
        ``EXACT_TOL`` (x scale in m; rad). A branch within ``POLISH_TOL`` first gets up to
        ``POLISH_STEPS`` damped Newton steps ``dq = J^T (J J^T + POLISH_DAMPING I)^-1 e`` on
        its 7 joints (the minimum-norm step, none of it along the self-motion: the arm
        angle moves by about the branch's error), or on
        the six others with joint ``lock`` held (a root of subproblem 3 near its tangency
        loses half its digits: the elbow near straight)."""
        N, nb, n = q.shape
        finite = np.isfinite(q).reshape(-1, n).all(axis=-1)
        flat = np.ascontiguousarray(np.where(finite[:, None], q.reshape(-1, n), 0.0))
        targets = np.repeat(poses, nb, axis=0)
        for step in range(POLISH_STEPS + 1):
            T = self.chain.fk(flat)
            e = np.empty((N * nb, 6))
            e[:, :3] = targets[:, :3, 3] - T[:, :3, 3]
            e[:, 3:] = rotvec_from_matrix(targets[:, :3, :3] @ np.swapaxes(T[:, :3, :3], -1, -2))
            err = np.maximum(
                np.linalg.norm(e[:, :3], axis=-1) / self.scale, np.linalg.norm(e[:, 3:], axis=-1)
            )
            rough = finite & (err > EXACT_TOL / 1000) & (err <= POLISH_TOL)
            if step == POLISH_STEPS or not rough.any():
                break
            J = _backend.jacobian(self.chain.params, np.ascontiguousarray(flat[rough]))
            assert J is not None, "finite C-contiguous float64 joints"
            if lock is not None:
                J = np.delete(J, lock, axis=-1)  # (k, 6, 6)
            JJ = J @ np.swapaxes(J, -1, -2) + POLISH_DAMPING * np.eye(6)
            dq = (np.swapaxes(J, -1, -2) @ np.linalg.solve(JJ, e[rough][..., None]))[..., 0]
            flat[rough] += dq if lock is None else np.insert(dq, lock, 0.0, axis=-1)
        ok = finite & (err <= EXACT_TOL)
        return np.where(ok[:, None], flat, np.nan).reshape(N, nb, n)

    def angle(self, q: np.ndarray) -> np.ndarray:
        """The arm angle (N,) of configurations q (N, 7); NaN where it is undefined (the
        wrist centre on axis 1, or S, E, W in line)."""
        F = self.chain.frames(q)  # (N, 8, 4, 4): frame 3 carries the elbow, 7 the tool
        e = F[:, 3, :3, :3] @ self.E_link + F[:, 3, :3, 3] - self.S
        _, u, _, rho, v, _ = self.circle(F[:, 7])
        e = e - np.sum(e * u, axis=-1)[:, None] * u  # psi = atan2(u . (v x e), v . e)
        psi = np.arctan2(np.sum(subproblems.cross(v, e) * u, axis=-1), np.sum(v * e, axis=-1))
        return np.where(rho > 0.0, psi, np.nan)


def arm_angle(robot: Any, q: ArrayLike) -> np.ndarray:
    """The arm angle ``psi`` (rad, in (-pi, pi]) of configurations ``q`` ``(..., 7) -> (...)``
    of an S-R-S arm (``robot``: a :class:`kinchain.Robot`), in this module's convention:
    ``solve_all(robot, robot.fk(q), redundancy=Redundancy.arm_angle(psi))`` has ``q``
    among its branches. NaN where it is undefined (the wrist centre on axis 1, or the
    shoulder, elbow and wrist centre in line); InputError on a chain that is not S-R-S."""
    chain = chain_of(robot, "arm_angle")
    arm = find(chain)
    if isinstance(arm, str):
        raise InputError(f"robot {chain.name!r} has no arm angle: it is not an S-R-S arm "
                         f"({STRUCTURE}): {arm}")  # fmt: skip
    Q = _validate.joints(q, chain.dof)
    flat = np.ascontiguousarray(Q.reshape(-1, chain.dof))
    with np.errstate(invalid="ignore"):
        return arm.angle(flat).reshape(Q.shape[:-1])


def locked(arm: SRS, poses: np.ndarray, k: int, value: np.ndarray) -> tuple[np.ndarray, ...]:
    """(branches (N, 8, 7), singular (N,)) of targets (N, 4, 4) with joint ``k`` (not the
    elbow, 3) held at ``value`` (N,): :meth:`SRS.locked` for the shoulder joints, and for the
    wrist joints the same on the arm reversed (tool to base: an S-R-S arm too), at the
    inverse targets. Singular: joint 2 (or 6) at a value that puts axes 1 and 3 (5 and 7)
    in line: those branches are NaN."""
    if k > 3:
        rev = reversed_arm(arm.chain)
        assert rev is not None, "the caller checks that the arm reversed is S-R-S"
        q, bad = locked(rev, np.ascontiguousarray(tf.inverse(poses)), 6 - k, -value)
        return -q[..., ::-1], bad
    return arm.locked(poses, k, value)


@functools.lru_cache(maxsize=64)
def reversed_arm(chain: Chain) -> SRS | None:
    """The S-R-S geometry of the chain reversed (tool to base), if it has one: when axis 5
    also passes through the elbow (minibot-7R, the iiwa); None otherwise."""
    rev = find(reverse(chain))
    return rev if isinstance(rev, SRS) else None


@functools.lru_cache(maxsize=64)
def find(chain: Chain) -> SRS | str:
    """The chain's S-R-S geometry, or why it has none (a sentence)."""
    if chain.dof != 7 or not chain.revolute.all():
        return f"it has {chain.dof} joints, not 7 revolute"
    h, p = _axes(chain)
    tol, scale = GEOMETRY_TOL, 1.0 + chain.link_length()
    for i, j in ((0, 1), (1, 2), (2, 3)):
        if np.linalg.norm(np.cross(h[i], h[j])) <= tol:
            return f"its axes {i + 1} and {j + 1} are parallel"
    S, gap = lines.meet(p[0], h[0], p[1], h[1])
    if gap > tol * scale:
        return f"its axes 1 and 2 miss each other by {gap:.3g} m (no shoulder)"
    miss = _off_line(S, p[2], h[2])
    if miss > tol * scale:
        return f"its axis 3 misses the shoulder (where axes 1 and 2 meet) by {miss:.3g} m"
    E0, gap = lines.meet(p[2], h[2], p[3], h[3])
    if gap > tol * scale:
        return f"its axes 3 and 4 miss each other by {gap:.3g} m (an elbow offset)"
    try:
        wrist = find_wrist(chain, tol)
    except NoSphericalWristError as exc:
        return str(exc).split(": ", 1)[1]
    T0 = chain.fk(np.zeros(7))
    W0 = T0[:3, :3] @ wrist.center_ee + T0[:3, 3]
    if min(np.linalg.norm(E0 - S), np.linalg.norm(W0 - E0)) <= tol * scale:
        return "its elbow (where axes 3 and 4 meet) is on the shoulder or the wrist centre"
    if _off_line(W0, p[3], h[3]) <= tol * scale:
        return "its wrist centre is on axis 4: the elbow does not change |W - S|"
    F = chain.frames(np.zeros(7))
    E_link = F[3, :3, :3].T @ (E0 - F[3, :3, 3])
    F4 = F[4, :3, :3]
    packed = _pack(
        scale=scale, h=h[:4], S=S, E0=E0, W0=W0, center_ee=wrist.center_ee,
        wrist_axes=wrist.axes, wrist_R0=wrist.R0, wrist_offsets=wrist.offsets, F4=F4,
        wrist_normal=lines.unit_normal(wrist.axes[2]), E_link=E_link,
    )  # fmt: skip
    return SRS(chain, h, S, E0, W0, wrist, F4, E_link, scale, packed)


def _pack(**fields: np.ndarray | float) -> np.ndarray:
    """The kernel's geometry vector: each field at its offset of ``_backend.SRS_LAYOUT``."""
    g = np.zeros(_backend.SRS_SIZE)
    for name, value in fields.items():
        start, size = _backend.SRS_LAYOUT[name]
        g[start : start + size] = np.ravel(value)
    g.setflags(write=False)
    return g
