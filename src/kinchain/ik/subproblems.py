"""Paden-Kahan subproblems 1-4 in the form of IK-Geo (Elias & Wen, "IK-Geo: unified robot
inverse kinematics using subproblem decomposition", 2022), batched over leading axes.

``R(k, t)`` is the rotation by ``t`` (rad, right hand) about the unit axis ``k``. Vectors are
``(..., 3)`` (a ``(3,)`` vector is shared by the whole batch), angles ``(...)``. Each function
returns every solution, NaN where a slot has none, and ``ls`` ``(...)`` bool: True where the
equation has no exact solution and the angles returned minimise its error (least squares).

Counts: subproblem 1 has one solution; 2, 3 and 4 have two, or one (slot 0, slot 1 NaN) where
the two coincide within rounding (for 3 and 4: within ``TANGENT_TOL``; a tangency), where the
equation holds for every angle (slot 0 is then 0), or in the least-squares case. Tolerances
are relative to the problem's size (unit vectors: absolute).
"""

from __future__ import annotations

import numpy as np

from .. import _backend as B

TANGENT_TOL = B.SP_TANGENT_TOL  # |cos| within 1 +- this of 1: the two roots are one
EPS = float(np.finfo(np.float64).eps)
LS_TOL = B.SP_LS_TOL  # relative: an equation off by more than this x its size has no root


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if np.ndim(b) == 1:
        return a @ b
    if np.ndim(a) == 1:
        return b @ a
    return np.einsum("...i,...i->...", a, b)


def _skew(k: np.ndarray) -> np.ndarray:
    """``K`` with ``K v = k x v`` for one vector ``k`` ``(3,)``."""
    return np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` over the last axis (np.cross costs 4x more on small arrays; one shared
    vector is one matrix product)."""
    if np.ndim(a) == 1:
        return b @ _skew(a).T
    if np.ndim(b) == 1:
        return a @ _skew(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _norm(v: np.ndarray) -> np.ndarray:
    return np.sqrt(_dot(v, v))


def rotate(k: np.ndarray, t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(k, t) v`` by Rodrigues' formula, ``v cos t + (k x v) sin t + k (k.v)(1 - cos t)``."""
    c, s = np.cos(t)[..., None], np.sin(t)[..., None]
    return v * c + cross(k, v) * s + k * (_dot(k, v)[..., None] * (1.0 - c))


def rotation(k: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The matrices ``R(k, t)`` ``(..., 3, 3)`` (Rodrigues: ``I + sin t K + (1 - cos t) K^2``)."""
    k = np.asarray(k, dtype=np.float64)
    c, s = np.cos(t)[..., None, None], np.sin(t)[..., None, None]
    K = np.zeros(np.broadcast_shapes(k.shape, np.shape(t) + (3,)) + (3,))
    kx, ky, kz = k[..., 0], k[..., 1], k[..., 2]
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -kz, ky, -kx
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = kz, -ky, kx
    return np.eye(3) + s * K + (1.0 - c) * (K @ K)


def sp1(k: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Subproblem 1: ``t`` with ``R(k, t) p1 = p2``.

    ``t = atan2(k . (a x b), a . b)`` of ``a = k x p1``, ``b = k x p2`` (the parts normal to
    ``k`` turned by 90 degrees, without the cancellation of ``p - (k.p) k`` near the axis; the
    equal ``a . p2`` for the sine would bring it back).
    Least squares (``ls``) where ``|a| != |b|`` or ``k.p1 != k.p2``; every ``t`` solves it
    where ``p1`` and ``p2`` lie on the axis (``t = 0`` is returned). Returns (t, ls).
    """
    a = cross(k, p1)
    b = cross(k, p2)
    t = np.arctan2(_dot(k, cross(a, b)), _dot(a, b))
    size = LS_TOL * (1.0 + np.maximum(_norm(p1), _norm(p2)))
    off = np.abs(_dot(k, p1 - p2)) + np.abs(_norm(a) - _norm(b))
    return t, off > size


def sp4(
    h: np.ndarray, k: np.ndarray, p: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Subproblem 4: ``t`` with ``h . R(k, t) p = d``, up to two solutions ``(..., 2)``.

    By Rodrigues, ``A cos t + B sin t = C`` with ``A = h . (p - (k.p) k)``,
    ``B = h . (k x p)``, ``C = d - (k.p)(k.h)``, so ``t = atan2(B, A) +- acos(C / hypot(A,
    B))``; where ``|C| > hypot(A, B)`` the nearer extreme ``t = atan2(B, A)`` (or ``+ pi``) is
    the least-squares answer. ``h`` or ``p`` along ``k``: ``h . R p`` does not depend on ``t``
    (``t = 0``, least squares unless ``C = 0``). Returns (t, ls).
    """
    kp = _dot(k, p)
    A = _dot(h, p) - kp * _dot(k, h)
    B = _dot(h, cross(k, p))
    C = d - kp * _dot(k, h)
    r = np.hypot(A, B)
    scale = _norm(h) * _norm(p)
    free = r <= LS_TOL * (scale + np.abs(d))  # C does not depend on t
    ratio = C / np.where(free, 1.0, r)
    phi = np.arctan2(B, A)
    one = ~free & (np.abs(np.abs(ratio) - 1.0) <= TANGENT_TOL)
    ls = np.where(free, np.abs(C) > LS_TOL * (scale + np.abs(d)), np.abs(ratio) > 1.0) & ~one
    acos = np.arccos(np.clip(ratio, -1.0, 1.0))
    t = np.stack([phi + acos, np.where(one | ls, np.nan, phi - acos)], axis=-1)
    t[..., 0] = np.where(free, 0.0, t[..., 0])
    t[..., 1] = np.where(free, np.nan, t[..., 1])
    t = np.where(t > np.pi, t - 2 * np.pi, np.where(t < -np.pi, t + 2 * np.pi, t))
    return t, ls


def sp3(
    k: np.ndarray, p1: np.ndarray, p2: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Subproblem 3: ``t`` with ``|R(k, t) p1 - p2| = d`` (d >= 0), up to two ``(..., 2)``.

    Squared, it is subproblem 4: ``p2 . R(k, t) p1 = (|p1|^2 + |p2|^2 - d^2) / 2``; its
    least-squares answer also minimises ``| |R p1 - p2| - d |``. Returns (t, ls).
    """
    rhs = 0.5 * (_dot(p1, p1) + _dot(p2, p2) - np.square(d))
    return sp4(p2, k, p1, rhs)


def sp2(
    k1: np.ndarray, k2: np.ndarray, p1: np.ndarray, p2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Subproblem 2: ``(t1, t2)`` with ``R(k1, t1) p1 = R(k2, t2) p2``, axes not parallel;
    up to two solutions, each ``(..., 2)``.

    The common image ``x`` of the unit vectors ``u1 = p1 / |p1|``, ``u2 = p2 / |p2|`` lies on
    both cones: ``k1 . x = k1 . u1``, ``k2 . x = k2 . u2``, ``|x| = 1``; with
    ``x = a k1 + b k2 + g (k1 x k2)``, ``c = k1 . k2``, ``s = |k1 x k2|^2 = 1 - c^2``,
    ``a = (k1.u1 - c k2.u2) / s``, ``b = (k2.u2 - c k1.u1) / s`` and ``g^2 = (r - d)(r + d)
    / s^2`` with ``r = |k1 x u1| sqrt(s)``, ``d = k2.u2 - c k1.u1`` (the same as ``(1 - a^2 -
    b^2 - 2 a b c) / s``, without its cancellation where ``u1`` is near ``k1``: a wrist near
    its singularity); then ``t1``, ``t2`` by subproblem 1. The roots are one where ``g^2`` is 0
    within rounding. Least squares where ``|p1| != |p2|`` or the cones miss each other
    (``g = 0``: the closest pair). Returns (t1, t2, ls).
    """
    n1 = _norm(p1)
    n2 = _norm(p2)
    u1 = p1 / np.where(n1 > 0, n1, 1.0)[..., None]
    u2 = p2 / np.where(n2 > 0, n2, 1.0)[..., None]
    c = _dot(k1, k2)
    a1, a2 = _dot(k1, u1), _dot(k2, u2)
    cr = cross(k1, k2)
    s2 = _dot(cr, cr)
    a = (a1 - c * a2) / s2
    b = (a2 - c * a1) / s2
    r = _norm(cross(k1, u1)) * np.sqrt(s2)
    d = a2 - c * a1
    g2 = (r - d) * (r + d) / (s2 * s2)
    one = np.abs(g2) <= 8 * EPS * np.square((r + np.abs(d)) / s2)  # 0 within rounding
    ls = (g2 < 0) & ~one
    ls |= np.abs(n1 - n2) > LS_TOL * (1.0 + np.maximum(n1, n2))
    g = np.sqrt(np.maximum(g2, 0.0))
    base = a[..., None] * k1 + b[..., None] * k2
    t1 = np.empty(np.shape(g) + (2,))
    t2 = np.empty_like(t1)
    for slot, sign in enumerate((1.0, -1.0)):
        x = base + (sign * g)[..., None] * cr
        t1[..., slot] = sp1(k1, u1, x)[0]
        t2[..., slot] = sp1(k2, u2, x)[0]
    drop = one | (g2 < 0)
    t1[..., 1] = np.where(drop, np.nan, t1[..., 1])
    t2[..., 1] = np.where(drop, np.nan, t2[..., 1])
    return t1, t2, ls
