"""Plain-numpy reference of the kernels behind :mod:`kinchain._backend`: FK, frames, the
Jacobian and one damped-least-squares IK step, read from the same packed chain, the fit
of closed-form branches into the joint limits (``branches.c``), a 3-joint leg's branches
(``leg.c``) and a 6R closed form's (``six_r.c``, by :mod:`kinchain.ik.six_joint`'s numpy
classes). The 1-D search's is ``reference_search_1d.py``.

It is the tests' oracle and the template of another backend: it reads the layout of
:func:`kinchain.chain.pack` with its own constants (``NJ``, ``KIND_PRISMATIC``), which a test
holds equal to the kernels'. It is written for clarity, not speed: a Python loop over the
joints, numpy over the batch.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

NJ = 26  # numbers per joint in the packed chain: pre (12), post (12), kind, offset
KIND_PRISMATIC = 1.0
LAMBDA_FLOOR, LAMBDA_MIN = 0.1, 1e-12  # the DLS damping lambda = 0.1 (E + 1e-12) (ik.c)
CLAMP_REACH = 1e-6  # a branch's value this far beyond a limit is tried on it (limits.h)
CLOSED_FORM_SLACK = 1e-12  # relative slack on a closed form's reach boundaries (leg.c)


def _h(rows12: np.ndarray) -> np.ndarray:
    """A 4x4 transform from 12 numbers (rows 0..2, row-major)."""
    T = np.eye(4)
    T[:3] = rows12.reshape(3, 4)
    return T


def unpack(
    params: np.ndarray,
) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray, bool, float]]]:
    """(base 4x4, [(pre, post, prismatic, offset) per joint]) of a packed chain."""
    n = (len(params) - 24) // 38
    joints = []
    for i in range(n):
        o = 12 + NJ * i
        pre, post = _h(params[o : o + 12]), _h(params[o + 12 : o + 24])
        joints.append((pre, post, params[o + 24] == KIND_PRISMATIC, float(params[o + 25])))
    return _h(params[:12]), joints


def _motion(x: np.ndarray, prismatic: bool) -> np.ndarray:
    """J(x) (..., 4, 4): Rz(x) or Tz(x)."""
    M = np.zeros(x.shape + (4, 4))
    M[..., 3, 3] = 1.0
    if prismatic:
        M[..., 0, 0] = M[..., 1, 1] = M[..., 2, 2] = 1.0
        M[..., 2, 3] = x
    else:
        c, s = np.cos(x), np.sin(x)
        M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1] = c, -s, s, c
        M[..., 2, 2] = 1.0
    return M


def frames(params: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Frames ``(..., n + 1, 4, 4)``: T_0 = base, T_i = T_{i-1} pre_i J_i(q_i + offset_i) post_i."""
    base, joints = unpack(params)
    T = np.broadcast_to(base, q.shape[:-1] + (4, 4))
    out = [T]
    for i, (pre, post, prismatic, offset) in enumerate(joints):
        T = T @ pre @ _motion(q[..., i] + offset, prismatic) @ post
        out.append(T)
    return np.stack(out, axis=-3)


def fk(params: np.ndarray, q: np.ndarray) -> np.ndarray:
    """End-effector pose ``(..., 4, 4)``."""
    return frames(params, q)[..., -1, :, :]


def jacobian(params: np.ndarray, q: np.ndarray) -> np.ndarray:
    """End-effector geometric Jacobian ``(..., 6, n)`` in the base frame, rows [v; omega]."""
    base, joints = unpack(params)
    Ts = frames(params, q)
    p = Ts[..., -1, :3, 3]
    cols = []
    for i, (pre, _, prismatic, _) in enumerate(joints):
        F = Ts[..., i, :, :] @ pre  # joint i moves about / along the z axis of this frame
        z, o = F[..., :3, 2], F[..., :3, 3]
        if prismatic:
            cols.append(np.concatenate([z, np.zeros_like(z)], axis=-1))
        else:
            cols.append(np.concatenate([np.cross(z, p - o), z], axis=-1))
    return np.stack(cols, axis=-1)


def _rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vector (full angle) of one rotation matrix, away from angle pi."""
    angle = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.sin(angle)
    return axis * (0.5 if s < 1e-12 else angle / (2.0 * s))


def error(params: np.ndarray, q: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The kernel's error e = [p_t - p; R (2 log(R^T R_t))] (6,) of one configuration."""
    T = fk(params, q)
    e_rot = T[:3, :3] @ _rotvec(T[:3, :3].T @ target[:3, :3])
    return np.concatenate([target[:3, 3] - T[:3, 3], e_rot])


def dls_step(
    params: np.ndarray,
    q: np.ndarray,
    target: np.ndarray,
    weights: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """One step of the kernel's damped least squares from ``q`` (n,), first iteration:
    dq = J_w^T (J_w J_w^T + lambda I)^-1 r, lambda = 0.1 (E + 1e-12), joints on a limit that
    the step pushes outward frozen and the step solved again, then clamped into the limits
    (report eq. (5)). ``weights`` (6,) are the residual's (position rows already scaled)."""
    r = weights * error(params, q, target)
    Jw = weights[:, None] * jacobian(params, q)
    lam = LAMBDA_FLOOR * (0.5 * r @ r + LAMBDA_MIN)

    def step(J: np.ndarray) -> np.ndarray:
        return J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), r)

    dq = step(Jw)
    blocked = ((q <= lower) & (dq < 0)) | ((q >= upper) & (dq > 0))
    if blocked.any():
        dq = step(np.where(blocked[None, :], 0.0, Jw))
    return np.clip(q + dq, lower, upper)


def fit_limits(
    q: np.ndarray, ref: np.ndarray, lower: np.ndarray, upper: np.ndarray, revolute: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Branches ``q`` ``(N, B, n)`` moved into the limits where they can be: revolute angles
    by the multiple of 2 pi nearest ``ref`` ``(N, n)`` that lies within them. Returns (q,
    within limits (N, B), onto (N, B, n)): ``onto`` is q where a value fits, else the limit
    that a turn of it lies within ``CLAMP_REACH`` beyond (the nearest ``ref``), NaN if none
    (``_c/limits.h``)."""
    r = ref[:, None, :]
    k0 = np.round((r - q) / (2 * np.pi))
    best = np.full_like(q, np.nan)
    gap = np.full(q.shape, np.inf)
    onto = np.full_like(q, np.nan)
    ogap = np.full(q.shape, np.inf)
    for dk in (0.0, -1.0, 1.0):
        c = np.where(revolute, q + 2 * np.pi * (k0 + dk), q)
        ok = (c >= lower) & (c <= upper)
        d = np.where(ok, np.abs(c - r), np.inf)
        better = d < gap
        best = np.where(better, c, best)
        gap = np.where(better, d, gap)
        lim = np.where(c < lower, lower, upper)
        near = ((c < lower) & (c >= lower - CLAMP_REACH)) | (
            (c > upper) & (c <= upper + CLAMP_REACH)
        )
        e = np.where(near, np.abs(lim - r), np.inf)
        nearer = e < ogap
        onto = np.where(nearer, lim, onto)
        ogap = np.where(nearer, e, ogap)
    fits = np.isfinite(gap)
    inside = np.all(fits, axis=-1)
    return np.where(fits, best, q), inside, np.where(fits, best, onto)


def fit_checked(
    q: np.ndarray, ref: np.ndarray, lower: np.ndarray, upper: np.ndarray, revolute: np.ndarray,
    reaches: Callable[[np.ndarray], np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`fit_limits`, then each branch out of the limits whose every value has an
    ``onto`` moved there where ``reaches(branches (N, B, n)) -> (N, B)`` says it still reaches
    its target (the closed-form kernels' rule). Returns (q, within limits (N, B))."""
    fitted, inside, onto = fit_limits(q, ref, lower, upper, revolute)
    tried = ~inside & np.isfinite(onto).all(axis=-1)
    if tried.any():
        kept = tried & reaches(np.where(tried[..., None], onto, fitted))
        fitted = np.where(kept[..., None], onto, fitted)
        inside = inside | kept
    return fitted, inside


def six_r_branches(six, poses: np.ndarray) -> np.ndarray:
    """The branches ``(N, 8, 6)`` of a 6R closed form (:class:`kinchain.ik.six_joint.SixR`)
    by its numpy classes, polished as the kernel polishes them: the oracle of
    ``six.branches(poses)`` (``_c/six_r.c``)."""
    from kinchain.ik.six_joint import exact

    return exact(six.chain, six.scale, poses, six.form.branches(poses))


def leg_branches(
    F1inv: np.ndarray, M1: np.ndarray, offset1: float, pair, poses: np.ndarray
) -> np.ndarray:
    """(N, 4, 3): hip solutions of subproblem 4 x the knee branches of the planar pair, for
    the foot targets ``poses[:, :3, 3]``: the numpy transcription of ``_c/leg.c`` (its oracle).

    With ``P = F1^-1 p`` and ``n``, ``m`` joint 2's axis and origin in joint 1's rotated
    frame, the foot lies in the pitch plane when ``(Rz(t1) n) . P = d``: ``A cos t1 + B sin
    t1 = C`` (``A = n_x P_x + n_y P_y``, ``B = n_x P_y - n_y P_x``, ``C = d - n_z P_z``), so
    ``t1 = atan2(B, A) +- acos(C / |(A, B)|)``; then the planar pair solves the foot in
    joint 2's frame, ``M1^T (Rz(-t1) P - m)``. Branches [hip +, knee +], [hip +, knee -],
    [hip -, knee +], [hip -, knee -]; NaN out of reach."""
    p = poses[:, :3, 3] @ F1inv[:3, :3].T + F1inv[:3, 3]  # in joint 1's frame
    nrm, m = M1[:3, 2], M1[:3, 3]  # joint 2's axis and origin in joint 1's rotated frame
    d = pair.h + nrm @ m  # (Rz(t1) nrm) . p = d puts the foot in the pitch plane
    A = nrm[0] * p[:, 0] + nrm[1] * p[:, 1]
    Bs = nrm[0] * p[:, 1] - nrm[1] * p[:, 0]
    C = d - nrm[2] * p[:, 2]
    R = np.hypot(A, Bs)
    ratio = np.where(R > 0, C / np.where(R > 0, R, 1.0), np.nan)
    ratio = np.where(np.abs(ratio) <= 1.0 + CLOSED_FORM_SLACK, np.clip(ratio, -1, 1), np.nan)
    base = np.arctan2(Bs, A)
    out = np.empty((p.shape[0], 4, 3))
    for k, sign in enumerate((1.0, -1.0)):
        t1 = base + sign * np.arccos(ratio)
        c, s = np.cos(t1), np.sin(t1)
        # foot in joint 2's frame: M1^-1 Rz(-t1) p
        pr = np.stack([c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1], p[:, 2]], axis=1)
        p2 = (pr - m) @ M1[:3, :3]
        knee = pair.solve(p2)  # (N, 2, 2)
        out[:, 2 * k : 2 * k + 2, 0] = (t1 - offset1)[:, None]
        out[:, 2 * k : 2 * k + 2, 1:] = knee
    return out
