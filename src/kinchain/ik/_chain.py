"""The chain model in numba, for the compiled IK kernels of :mod:`kinchain.ik._kernels`.

The public FK, frames and Jacobians are the C kernels (:mod:`kinchain._ckernels`); the IK
iteration evaluates the chain inside its own compiled loop, so it needs the same products as
numba functions. They read the ``params`` layout of :func:`kinchain.chain.pack` and carry the
running 3x4 transform as a tuple of 12 floats (rows 0..2, row-major), which LLVM keeps in
registers. Both implementations are checked against each other to 1e-15 in the tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..chain import NJ


@njit(cache=True, inline="always")
def _load12(p: np.ndarray, m: int):
    """The 3x4 transform stored at p[m:m+12] as a 12-tuple."""
    return (
        p[m], p[m + 1], p[m + 2], p[m + 3], p[m + 4], p[m + 5],
        p[m + 6], p[m + 7], p[m + 8], p[m + 9], p[m + 10], p[m + 11],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _mul(T, p: np.ndarray, m: int):
    """T @ M for the 3x4 transform M stored at p[m:m+12] (both homogeneous)."""
    t00, t01, t02, t03, t10, t11, t12, t13, t20, t21, t22, t23 = T
    m00, m01, m02, m03 = p[m], p[m + 1], p[m + 2], p[m + 3]
    m10, m11, m12, m13 = p[m + 4], p[m + 5], p[m + 6], p[m + 7]
    m20, m21, m22, m23 = p[m + 8], p[m + 9], p[m + 10], p[m + 11]
    return (
        t00 * m00 + t01 * m10 + t02 * m20,
        t00 * m01 + t01 * m11 + t02 * m21,
        t00 * m02 + t01 * m12 + t02 * m22,
        t00 * m03 + t01 * m13 + t02 * m23 + t03,
        t10 * m00 + t11 * m10 + t12 * m20,
        t10 * m01 + t11 * m11 + t12 * m21,
        t10 * m02 + t11 * m12 + t12 * m22,
        t10 * m03 + t11 * m13 + t12 * m23 + t13,
        t20 * m00 + t21 * m10 + t22 * m20,
        t20 * m01 + t21 * m11 + t22 * m21,
        t20 * m02 + t21 * m12 + t22 * m22,
        t20 * m03 + t21 * m13 + t22 * m23 + t23,
    )


@njit(cache=True, inline="always")
def _joint(T, kind: float, v: float):
    """T @ Rz(v) (kind 0, revolute) or T @ Tz(v) (kind 1, prismatic)."""
    t00, t01, t02, t03, t10, t11, t12, t13, t20, t21, t22, t23 = T
    if kind == 0.0:
        c = np.cos(v)
        s = np.sin(v)
        return (
            c * t00 + s * t01, c * t01 - s * t00, t02, t03,
            c * t10 + s * t11, c * t11 - s * t10, t12, t13,
            c * t20 + s * t21, c * t21 - s * t20, t22, t23,
        )  # fmt: skip
    return (
        t00, t01, t02, t03 + v * t02,
        t10, t11, t12, t13 + v * t12,
        t20, t21, t22, t23 + v * t22,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _store(out: np.ndarray, T) -> None:
    """Write the 12-tuple T as a homogeneous 4x4 into ``out`` (4, 4)."""
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = T[0], T[1], T[2], T[3]
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = T[4], T[5], T[6], T[7]
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = T[8], T[9], T[10], T[11]
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(cache=True, inline="always")
def _fk_core(p: np.ndarray, qf: np.ndarray, at: int, n: int):
    """End-effector pose of ``qf[at:at+n]`` as a 12-tuple (fast section)."""
    fast = 12 + NJ * n
    T = _load12(p, fast)
    for i in range(n):
        o = 12 + NJ * i
        T = _joint(T, p[o + 24], qf[at + i] + p[o + 25])
        T = _mul(T, p, fast + 12 * (i + 1))
    return T


@njit(cache=True)
def _fk_into(params: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:
    """Write the 4x4 end-effector pose of one configuration ``q`` (n,) into ``out``."""
    _store(out, _fk_core(params, q, 0, q.shape[0]))


@njit(cache=True, inline="always")
def _jacobian_core(
    p: np.ndarray,
    qf: np.ndarray,
    at: int,
    n: int,
    link: int,
    point: np.ndarray,
    local: bool,
    J: np.ndarray,
    k: int,
    axes: np.ndarray,
):
    """Geometric Jacobian ``(6, n)`` [v; omega] of ``point`` (in frame ``link``) into ``J[k]``.

    Column i (revolute) is [z_i x (p - o_i); z_i], (prismatic) [z_i; 0], where z_i, o_i
    are the joint axis and its origin in the base frame (report eqs. (3)-(4)); columns of
    joints after ``link`` are zero. ``local`` re-expresses both rows in frame ``link``.
    Returns frame ``link`` as a 12-tuple (the end-effector pose for link n).
    """
    if link == n:  # end effector: fast section, one product per joint
        fast = 12 + NJ * n
        T = _load12(p, fast)
        for i in range(n):
            o = 12 + NJ * i
            axes[i, 0], axes[i, 1], axes[i, 2] = T[2], T[6], T[10]
            axes[i, 3], axes[i, 4], axes[i, 5] = T[3], T[7], T[11]
            T = _joint(T, p[o + 24], qf[at + i] + p[o + 25])
            T = _mul(T, p, fast + 12 * (i + 1))
    else:
        T = _load12(p, 0)
        for i in range(link):
            o = 12 + NJ * i
            T = _mul(T, p, o)
            axes[i, 0], axes[i, 1], axes[i, 2] = T[2], T[6], T[10]
            axes[i, 3], axes[i, 4], axes[i, 5] = T[3], T[7], T[11]
            T = _joint(T, p[o + 24], qf[at + i] + p[o + 25])
            T = _mul(T, p, o + 12)
    r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz = T
    px += r00 * point[0] + r01 * point[1] + r02 * point[2]
    py += r10 * point[0] + r11 * point[1] + r12 * point[2]
    pz += r20 * point[0] + r21 * point[1] + r22 * point[2]
    for i in range(n):
        if i >= link:
            for r in range(6):
                J[k, r, i] = 0.0
            continue
        zx, zy, zz = axes[i, 0], axes[i, 1], axes[i, 2]
        if p[12 + NJ * i + 24] == 0.0:
            dx = px - axes[i, 3]
            dy = py - axes[i, 4]
            dz = pz - axes[i, 5]
            vx = zy * dz - zz * dy
            vy = zz * dx - zx * dz
            vz = zx * dy - zy * dx
            wx, wy, wz = zx, zy, zz
        else:
            vx, vy, vz = zx, zy, zz
            wx, wy, wz = 0.0, 0.0, 0.0
        if local:  # rows expressed in frame `link`: R^T v, R^T w
            J[k, 0, i] = r00 * vx + r10 * vy + r20 * vz
            J[k, 1, i] = r01 * vx + r11 * vy + r21 * vz
            J[k, 2, i] = r02 * vx + r12 * vy + r22 * vz
            J[k, 3, i] = r00 * wx + r10 * wy + r20 * wz
            J[k, 4, i] = r01 * wx + r11 * wy + r21 * wz
            J[k, 5, i] = r02 * wx + r12 * wy + r22 * wz
        else:
            J[k, 0, i] = vx
            J[k, 1, i] = vy
            J[k, 2, i] = vz
            J[k, 3, i] = wx
            J[k, 4, i] = wy
            J[k, 5, i] = wz
    return T
