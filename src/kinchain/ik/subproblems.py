"""Paden-Kahan subproblems 1-4, and subproblems 5 and 6, in the form of IK-Geo (Elias & Wen,
"IK-Geo: unified robot inverse kinematics using subproblem decomposition", 2022), batched
over leading axes.

``R(k, t)`` is the rotation by ``t`` (rad, right hand) about the unit axis ``k``. Vectors are
``(..., 3)`` (a ``(3,)`` vector is shared by the whole batch), angles ``(...)``. Each function
returns every solution, NaN where a slot has none, and ``ls`` ``(...)`` bool: True where the
equation has no exact solution and the angles returned minimise its error (least squares).

Counts: subproblem 1 has one solution; 2, 3 and 4 have two, or one (slot 0, slot 1 NaN) where
the two coincide within rounding (for 3 and 4: within ``TANGENT_TOL``; a tangency), where the
equation holds for every angle (slot 0 is then 0), or in the least-squares case. Tolerances
are relative to the problem's size (unit vectors: absolute).

Subproblems 5 and 6 (:func:`sp5`, :func:`sp6`) reduce to two equations linear in the cosines
and sines of two angles (:func:`two_angles`), a quartic: up to 4 solutions ``(..., 4)``,
exact ones only (NaN-padded; no least-squares answers), the roots of a tangency within
rounding kept once, to about half the digits of the others.
"""

from __future__ import annotations

import numpy as np

from .. import _backend
from ..rotations import wrap_angle

TANGENT_TOL = _backend.SP_TANGENT_TOL  # |cos| within 1 +- this of 1: the two roots are one
EPS = float(np.finfo(np.float64).eps)
LS_TOL = _backend.SP_LS_TOL  # relative: an equation off by more than this x its size has no root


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


# ---------------------------------------------------------------- subproblems 5 and 6
IMAG_TOL = _backend.SP_IMAG_TOL  # a quartic root |Im x| <= this x (1 + |x|): real (near-double)
DUP_TOL = _backend.SP_DUP_TOL  # rad: two roots closer than this are one (a tangency)
FLAT_TOL = (
    _backend.SP_FLAT_TOL
)  # relative: a trig quartic this flat holds for every angle (or none)
NEWTON_STEPS = _backend.SP_NEWTON_STEPS


def _harmonic(k: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``(c0, cc, cs)`` ``(..., 3)`` with ``a . R(k, t) v = c0 + cc cos t + cs sin t``
    (Rodrigues: ``c0 = (a.k)(k.v)``, ``cc = a.v - c0``, ``cs = a . (k x v)``)."""
    c0 = _dot(a, k) * _dot(k, v)
    return np.stack(np.broadcast_arrays(c0, _dot(a, v) - c0, _dot(a, cross(k, v))), axis=-1)


def _trig(c: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``F(t) = c0 + c1 cos t + c2 sin t + c3 cos 2t + c4 sin 2t`` and ``F'(t)``;
    ``c`` ``(..., 5)``, ``t`` ``(..., m)``."""
    c = c[..., None, :]
    C, S, C2, S2 = np.cos(t), np.sin(t), np.cos(2 * t), np.sin(2 * t)
    f = c[..., 0] + c[..., 1] * C + c[..., 2] * S + c[..., 3] * C2 + c[..., 4] * S2
    df = -c[..., 1] * S + c[..., 2] * C - 2 * c[..., 3] * S2 + 2 * c[..., 4] * C2
    return f, df


def _trig_roots(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The real roots ``(..., 4)`` (NaN-padded) of ``F(t) = 0`` (:func:`_trig`, ``c``
    ``(..., 5)``; ``t = 0`` where ``F`` vanishes for every ``t``), and how near the quartic
    is to more real roots ``(...)``: the least ``|Im x| / (1 + |x|)`` of its roots not taken
    as real (inf where there are none; see below).

    With ``a`` the angle of the largest of 8 samples of ``|F|``, ``b = a + pi`` and ``t = b +
    2 atan(x)`` (``x`` infinite at ``t = a``): ``(1 + x^2)^2 F`` is the quartic ``sum e_i x^i`` with
    ``e_4 = F(a)``, ``e_3 = 2 c1' - 4 c4'``, ``e_2 = 2 c0 - 6 c3'``, ``e_1 = 2 c1' + 4 c4'``,
    ``e_0 = c0 + c1' + c3'`` (``c'``: the coefficients of ``F(b + s)`` in ``s``), whose
    leading coefficient is as far from 0 as the samples allow. Its roots are the eigenvalues
    of the companion matrix; those within ``IMAG_TOL`` of the real axis are taken (a double
    root splits into a complex pair about 1e-8 off it), each polished by up to
    ``NEWTON_STEPS`` Newton steps on ``F``, each taken only where it lowers ``|F|`` (near a
    double root, where ``F'`` vanishes too, a full step would leave it), and roots within
    ``DUP_TOL`` of each other merged. A complex pair's ``|Im x|`` goes to 0 as the pair
    becomes two real roots, like the square root of the distance to where it does: the
    1-D search (:mod:`.search_1d`) follows it between samples to find where new real roots
    appear."""
    c = np.asarray(c, dtype=np.float64)
    shape = c.shape[:-1]
    c = c.reshape(-1, 5)
    n = len(c)
    size = np.abs(c).sum(axis=-1)
    samples = np.arange(8) * (np.pi / 4)
    f, _ = _trig(c, np.broadcast_to(samples, (n, 8)))
    b = samples[np.argmax(np.abs(f), axis=-1)] + np.pi
    z1 = (c[:, 1] - 1j * c[:, 2]) * np.exp(1j * b)  # c1' - i c2'
    z2 = (c[:, 3] - 1j * c[:, 4]) * np.exp(2j * b)
    c1, c2, c3, c4 = z1.real, -z1.imag, z2.real, -z2.imag
    e = np.stack(
        [c[:, 0] + c1 + c3, 2 * c2 + 4 * c4, 2 * c[:, 0] - 6 * c3, 2 * c2 - 4 * c4,
         c[:, 0] - c1 + c3],
        axis=-1,
    )  # fmt: skip
    flat = np.abs(c[:, 1:]).sum(axis=-1) <= FLAT_TOL * size
    lead = np.where(flat | (e[:, 4] == 0), 1.0, e[:, 4])
    comp = np.zeros((n, 4, 4))
    comp[:, 0, :] = -e[:, 3::-1] / lead[:, None]
    comp[:, 1, 0] = comp[:, 2, 1] = comp[:, 3, 2] = 1.0
    x = np.linalg.eigvals(comp)
    size_x = 1.0 + np.abs(x)
    real = np.abs(x.imag) <= IMAG_TOL * size_x
    closest = np.where(real | flat[:, None], np.inf, np.abs(x.imag) / size_x).min(axis=-1)
    t = np.where(real, b[:, None] + 2 * np.arctan(x.real), np.nan)
    f, df = _trig(c, t)
    for _ in range(NEWTON_STEPS):  # a step is taken only where it makes |F| smaller
        step = np.where(np.abs(df) > 0, f / np.where(df == 0, 1.0, df), 0.0)
        t_new = t - np.clip(step, -0.1, 0.1)
        f_new, df_new = _trig(c, t_new)
        better = np.abs(f_new) < np.abs(f)
        t, f, df = (
            np.where(better, t_new, t),
            np.where(better, f_new, f),
            np.where(better, df_new, df),
        )
    t = wrap_angle(t)
    t = np.sort(t, axis=-1)  # NaN last
    for i in range(1, 4):
        near = np.abs(np.angle(np.exp(1j * (t[:, i : i + 1] - t[:, :i]))))
        t[:, i] = np.where((near < DUP_TOL).any(axis=-1), np.nan, t[:, i])
    free = flat & (np.abs(c[:, 0]) <= FLAT_TOL * size)
    none = flat & ~free
    t[free] = [0.0, np.nan, np.nan, np.nan]
    t[none] = np.nan
    return np.sort(t, axis=-1).reshape(shape + (4,)), closest.reshape(shape)


def two_angles(A: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`two_angles_near` without ``near``."""
    t1, t2, _ = two_angles_near(A, d)
    return t1, t2


def two_angles_near(A: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t1, t2, near)``: ``t1``, ``t2`` ``(..., 4)`` each with ``A [cos t1, sin t1, cos t2,
    sin t2] = d``, ``A`` ``(..., 2, 4)``, ``d`` ``(..., 2)``: two lines in the plane of ``u =
    (cos, sin)`` of each angle, up to 4 solutions (two conics meet in 4 points), NaN-padded.

    With ``A = [M1 M2]``, the angle of the block with the larger ``|det| / |M|_F^2`` is
    solved for, the other is free: for ``M2``, ``u2 = adj(M2) (d - M1 u1) / det M2`` and
    ``|u2|^2 = 1`` is ``F(t1) = |g + G u1|^2 - det^2 = 0`` (``g = adj(M2) d``, ``G =
    -adj(M2) M1``), a trigonometric polynomial of degree 2 (:func:`_trig_roots`); then
    ``t2`` is the angle of ``sign(det) (g + G u1)``. Where both blocks are singular (the
    lines of one angle parallel in both equations) the roots lose accuracy; the callers
    check their answers. ``near`` ``(...)``: how near the quartic is to more real roots
    (:func:`_trig_roots`)."""
    A = np.asarray(A, dtype=np.float64)
    shape = A.shape[:-2]
    A, d = A.reshape(-1, 2, 4), np.broadcast_to(d, shape + (2,)).reshape(-1, 2)

    def cond(M: np.ndarray) -> np.ndarray:
        det = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
        return np.abs(det) / np.maximum(np.sum(M * M, axis=(-1, -2)), 1e-300)

    swap = cond(A[:, :, :2]) > cond(A[:, :, 2:])
    Mf = np.where(swap[:, None, None], A[:, :, 2:], A[:, :, :2])  # the free angle's block
    Ms = np.where(swap[:, None, None], A[:, :, :2], A[:, :, 2:])
    det = Ms[:, 0, 0] * Ms[:, 1, 1] - Ms[:, 0, 1] * Ms[:, 1, 0]
    adj = np.stack([Ms[:, 1, 1], -Ms[:, 0, 1], -Ms[:, 1, 0], Ms[:, 0, 0]], -1).reshape(-1, 2, 2)
    g = (adj @ d[..., None])[..., 0]
    G = -adj @ Mf
    S = np.swapaxes(G, -1, -2) @ G
    lin = 2 * (np.swapaxes(G, -1, -2) @ g[..., None])[..., 0]
    coef = np.stack(
        [np.sum(g * g, axis=-1) - det * det + 0.5 * (S[:, 0, 0] + S[:, 1, 1]), lin[:, 0],
         lin[:, 1], 0.5 * (S[:, 0, 0] - S[:, 1, 1]), S[:, 0, 1]],
        axis=-1,
    )  # fmt: skip
    tf, near = _trig_roots(coef)  # (n, 4), (n,)
    u = np.stack([np.cos(tf), np.sin(tf)], axis=-1)  # (n, 4, 2)
    v = g[:, None] + u @ np.swapaxes(G, -1, -2)
    ts = np.arctan2(np.sign(det)[:, None] * v[..., 1], np.sign(det)[:, None] * v[..., 0])
    ts = np.where(np.isfinite(tf), ts, np.nan)
    t1 = np.where(swap[:, None], ts, tf).reshape(shape + (4,))
    t2 = np.where(swap[:, None], tf, ts).reshape(shape + (4,))
    return t1, t2, near.reshape(shape)


def sp6(
    h: tuple[np.ndarray, ...], k: tuple[np.ndarray, ...], p: tuple[np.ndarray, ...],
    d1: np.ndarray, d2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`sp6_near` without ``near``."""
    t1, t2, _ = sp6_near(h, k, p, d1, d2)
    return t1, t2


def sp6_near(
    h: tuple[np.ndarray, ...], k: tuple[np.ndarray, ...], p: tuple[np.ndarray, ...],
    d1: np.ndarray, d2: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Subproblem 6: ``(t1, t2, near)``, ``t1``, ``t2`` ``(..., 4)`` with ``h1 . R(k1, t1) p1 +
    h2 . R(k2, t2) p2 = d1`` and ``h3 . R(k3, t1) p3 + h4 . R(k4, t2) p4 = d2`` (``h``, ``k``,
    ``p``: the four vectors of each, ``(3,)`` or ``(..., 3)``); each term is ``c0 + cc cos t +
    cs sin t`` (:func:`_harmonic`), so the pair is :func:`two_angles_near`' linear system. Up to
    4; ``near`` ``(...)``: how near it is to more (:func:`_trig_roots`)."""
    H = [_harmonic(k[i], p[i], h[i]) for i in range(4)]
    shape = np.broadcast_shapes(*(x.shape[:-1] for x in H), np.shape(d1), np.shape(d2))
    A = np.empty(shape + (2, 4))
    A[..., 0, :2], A[..., 0, 2:] = H[0][..., 1:], H[1][..., 1:]
    A[..., 1, :2], A[..., 1, 2:] = H[2][..., 1:], H[3][..., 1:]
    rhs = np.stack(np.broadcast_arrays(d1 - H[0][..., 0] - H[1][..., 0],
                                       d2 - H[2][..., 0] - H[3][..., 0]), -1)  # fmt: skip
    return two_angles_near(A, rhs)


def sp5(
    p0: np.ndarray, k1: np.ndarray, p1: np.ndarray, k2: np.ndarray, p2: np.ndarray,
    k3: np.ndarray, p3: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`sp5_near` without ``near``."""
    t1, t2, t3, _ = sp5_near(p0, k1, p1, k2, p2, k3, p3)
    return t1, t2, t3


def sp5_near(
    p0: np.ndarray, k1: np.ndarray, p1: np.ndarray, k2: np.ndarray, p2: np.ndarray,
    k3: np.ndarray, p3: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Subproblem 5: ``(t1, t2, t3, near)``, ``t1``-``t3`` ``(..., 4)`` each with ``p0 + R(k1,
    t1) p1 = R(k2, t2) (p2 + R(k3, t3) p3)``, up to 4 solutions; the axes ``k`` are ``(3,)``,
    the points ``(3,)`` or ``(..., 3)``.

    ``R(k2, t2) y = x`` has a solution ``t2`` iff ``k2 . x = k2 . y`` and ``|x| = |y|``; with
    ``x = p0 + R(k1, t1) p1`` and ``y = p2 + R(k3, t3) p3`` these are ``k2 . R(k1, t1) p1 -
    k2 . R(k3, t3) p3 = k2 . (p2 - p0)`` and ``2 p0 . R(k1, t1) p1 - 2 p2 . R(k3, t3) p3 =
    |p2|^2 + |p3|^2 - |p0|^2 - |p1|^2``, subproblem 6 in ``(t1, t3)``; then ``t2`` by
    subproblem 1 on ``y``, ``x``; ``near`` ``(...)``: how near the subproblem 6 is to more
    solutions (:func:`_trig_roots`)."""
    rhs1 = _dot(k2, p2) - _dot(k2, p0)
    rhs2 = _dot(p2, p2) + _dot(p3, p3) - _dot(p0, p0) - _dot(p1, p1)
    m2p2, m2k2 = -2.0 * np.asarray(p2), -np.asarray(k2)
    t1, t3, near = sp6_near((k2, m2k2, 2.0 * np.asarray(p0), m2p2), (k1, k3, k1, k3),
                            (p1, p3, p1, p3), rhs1, rhs2)  # fmt: skip
    x = np.asarray(p0)[..., None, :] + rotate(k1, t1, np.asarray(p1)[..., None, :])
    y = np.asarray(p2)[..., None, :] + rotate(k3, t3, np.asarray(p3)[..., None, :])
    t2, _ = sp1(k2, y, x)
    t2 = np.where(np.isfinite(t1), t2, np.nan)
    return t1, t2, t3, near
