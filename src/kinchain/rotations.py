"""Rotations in 3-D: matrices, unit quaternions, rotation vectors and Euler angles.

Conventions, used by every function here and by the rest of kinchain:

* Unit quaternions are ``(w, x, y, z)``, scalar first, always.  Functions that turn a
  rotation into a quaternion (:func:`quat_from_matrix`) return the canonical sign
  ``w >= 0``; for ``w == 0`` exactly the sign is whatever the formula gives, which is a
  deterministic function of the input.  The algebraic operations (:func:`quat_multiply`,
  :func:`quat_conjugate`, :func:`quat_exp`) return the exact algebraic result, unflipped.
* Rotation matrices act on column vectors: ``v_world = R @ v_body``.
* The quaternion exponential follows the minibot-7R report, ``exp(phi u) = cos(phi) + sin(phi) u``,
  so in :func:`quat_exp` / :func:`quat_log` ``phi`` is HALF the rotation angle: the quaternion of
  a rotation by ``theta`` about the unit axis ``u`` is ``exp((theta / 2) u)``.
* Every angle or error a function reports (:func:`rotation_angle`, :func:`rotation_error`,
  :func:`rotvec_from_matrix`) is the FULL rotation angle, in radians.
* All functions broadcast over leading batch axes: ``(..., 3, 3)``, ``(..., 4)``, ``(..., 3)``.
  Inputs are converted with ``np.asarray(x, dtype=float)``; a wrong trailing shape or a zero
  quaternion raises :class:`~kinchain.errors.InputError`.  Orthonormality is not checked
  (use :func:`is_rotation_matrix`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._backend import euler_zyz
from .errors import InputError

__all__ = [
    "euler_zyz_from_matrix",
    "is_rotation_matrix",
    "matrix_from_euler_zyz",
    "matrix_from_quat",
    "matrix_from_rotvec",
    "matrix_from_rpy",
    "quat_conjugate",
    "quat_exp",
    "quat_from_matrix",
    "quat_log",
    "quat_multiply",
    "rotation_angle",
    "rotation_error",
    "rotvec_from_matrix",
    "rpy_from_matrix",
]

_SMALL = 1e-6  # below this |x| the Taylor series are used (their error is < 1e-30)
_SINGULAR = 1e-13  # |sin| (|cos pitch|) below which Euler (RPY) angles are singular


def _check(x: ArrayLike, trailing: tuple[int, ...], func: str, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim < len(trailing) or arr.shape[arr.ndim - len(trailing) :] != trailing:
        want = "(..., " + ", ".join(str(n) for n in trailing) + ")"
        raise InputError(f"{func}: expected {name} of shape {want}, got {arr.shape}")
    return arr


def _matrix(*rows: np.ndarray) -> np.ndarray:
    """Stack nine broadcastable entries r11, r12, ..., r33 into an array (..., 3, 3)."""
    entries = np.broadcast_arrays(*rows)
    return np.stack(entries, axis=-1).reshape(entries[0].shape + (3, 3))


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x) / x, with the series 1 - x^2/6 + x^4/120 for |x| < _SMALL."""
    small = np.abs(x) < _SMALL
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0 + x**4 / 120.0, np.sin(xs) / xs)


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped into (-pi, pi] (elementwise)."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def _normalized(q: np.ndarray, func: str) -> np.ndarray:
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0.0):
        raise InputError(f"{func}: quaternion of norm 0 cannot be normalized")
    return q / n


def _log_unit(q: np.ndarray) -> np.ndarray:
    """Half-angle log of unit quaternions with w >= 0: v * atan2(|v|, w) / |v|."""
    w, v = q[..., 0], q[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    small = s < _SMALL
    ss = np.where(small, 1.0, s)
    wi = 1.0 / np.where(small, w, 1.0)  # w ~ 1 wherever s is small
    t2 = (s * wi) ** 2
    factor = np.where(small, wi * (1.0 - t2 / 3.0 + t2 * t2 / 5.0), np.arctan2(s, w) / ss)
    return v * factor[..., None]


def quat_from_matrix(R: ArrayLike) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of rotation matrices, shape (..., 3, 3) -> (..., 4).

    Shepperd's method: of the four quantities 4w^2 = 1 + tr R, 4x^2 = 1 + r11 - r22 - r33,
    4y^2 = 1 - r11 + r22 - r33, 4z^2 = 1 - r11 - r22 + r33, the largest is used per element, e.g.
    4w * (w, x, y, z) = (1 + tr R, r32 - r23, r13 - r31, r21 - r12).  The result is normalized
    and has w >= 0 (for w == 0 the chosen component is positive).
    """
    R = _check(R, (3, 3), "quat_from_matrix", "R")
    r11, r12, r13 = R[..., 0, 0], R[..., 0, 1], R[..., 0, 2]
    r21, r22, r23 = R[..., 1, 0], R[..., 1, 1], R[..., 1, 2]
    r31, r32, r33 = R[..., 2, 0], R[..., 2, 1], R[..., 2, 2]
    cand = np.stack(
        [
            np.stack([1.0 + r11 + r22 + r33, r32 - r23, r13 - r31, r21 - r12], axis=-1),
            np.stack([r32 - r23, 1.0 + r11 - r22 - r33, r12 + r21, r13 + r31], axis=-1),
            np.stack([r13 - r31, r12 + r21, 1.0 - r11 + r22 - r33, r23 + r32], axis=-1),
            np.stack([r21 - r12, r13 + r31, r23 + r32, 1.0 - r11 - r22 + r33], axis=-1),
        ],
        axis=-2,
    )
    best = np.argmax(np.stack([r11 + r22 + r33, r11, r22, r33], axis=-1), axis=-1)
    q = np.take_along_axis(cand, best[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def matrix_from_quat(q: ArrayLike) -> np.ndarray:
    """Rotation matrices of quaternions (w, x, y, z), shape (..., 4) -> (..., 3, 3).

    q is normalized first (InputError if its norm is 0); q and -q give the same matrix:
    R = I + 2w [v]x + 2 [v]x^2 with v = (x, y, z).
    """
    q = _normalized(_check(q, (4,), "matrix_from_quat", "q"), "matrix_from_quat")
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return _matrix(
        *(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        *(2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        *(2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def quat_multiply(a: ArrayLike, b: ArrayLike) -> np.ndarray:
    """Hamilton product a o b, shapes (..., 4) x (..., 4) -> (..., 4), batch axes broadcast.

    (wa, va) o (wb, vb) = (wa wb - va . vb, wa vb + wb va + va x vb), so that
    matrix_from_quat(a o b) = matrix_from_quat(a) @ matrix_from_quat(b).  No sign flip.
    """
    a = _check(a, (4,), "quat_multiply", "a")
    b = _check(b, (4,), "quat_multiply", "b")
    wa, va, wb, vb = a[..., :1], a[..., 1:], b[..., :1], b[..., 1:]
    w = wa * wb - np.sum(va * vb, axis=-1, keepdims=True)
    v = wa * vb + wb * va + np.cross(va, vb)
    return np.concatenate([w, v], axis=-1)


def quat_conjugate(q: ArrayLike) -> np.ndarray:
    """Conjugate (w, -x, -y, -z), shape (..., 4) -> (..., 4); the inverse of a unit quaternion."""
    q = _check(q, (4,), "quat_conjugate", "q")
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_exp(v: ArrayLike) -> np.ndarray:
    """Quaternion exponential, shape (..., 3) -> (..., 4): exp(phi u) = (cos phi, sin(phi) u).

    HALF-angle convention: phi = |v| is half the rotation angle, so quat_exp((theta/2) u) rotates
    by theta about u.  sin(phi)/phi uses its Taylor series near 0.  w = cos|v| is negative for
    |v| > pi/2 (the result is not sign-flipped).
    """
    v = _check(v, (3,), "quat_exp", "v")
    phi = np.linalg.norm(v, axis=-1)
    return np.concatenate([np.cos(phi)[..., None], v * _sinc(phi)[..., None]], axis=-1)


def quat_log(q: ArrayLike) -> np.ndarray:
    """Quaternion logarithm, shape (..., 4) -> (..., 3), the inverse of :func:`quat_exp`.

    q is normalized and flipped to w >= 0 first (at w = 0, to a positive first non-zero
    component of (x, y, z)), so q and -q have the same log; the result phi u has
    phi = atan2(|v|, w) in [0, pi/2] (HALF the rotation angle), with a series for atan(s)/s
    near the identity.  InputError if the norm of q is 0.
    """
    q = _normalized(_check(q, (4,), "quat_log", "q"), "quat_log")
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    lead = np.where(x != 0.0, x, np.where(y != 0.0, y, z))  # first non-zero of (x, y, z)
    flip = (w < 0.0) | ((w == 0.0) & (lead < 0.0))
    return _log_unit(np.where(flip[..., None], -q, q))


def matrix_from_rotvec(w: ArrayLike) -> np.ndarray:
    """Rodrigues' formula, rotation vectors (..., 3) -> matrices (..., 3, 3).

    theta = |w| is the FULL angle: R = cos(theta) I + sinc(theta) [w]x + (1 - cos theta)/theta^2
    w w^T, the last coefficient computed as sinc(theta/2)^2 / 2 (Taylor series near 0).
    """
    w = _check(w, (3,), "matrix_from_rotvec", "w")
    theta = np.linalg.norm(w, axis=-1)
    a = _sinc(theta)[..., None, None]
    b = (0.5 * _sinc(0.5 * theta) ** 2)[..., None, None]
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    zero = np.zeros_like(x)
    K = _matrix(zero, -z, y, z, zero, -x, -y, x, zero)
    return (
        np.cos(theta)[..., None, None] * np.eye(3) + a * K + b * (w[..., :, None] * w[..., None, :])
    )


def rotvec_from_matrix(R: ArrayLike) -> np.ndarray:
    """SO(3) logarithm, matrices (..., 3, 3) -> rotation vectors theta u (..., 3).

    theta in [0, pi] is the FULL angle.  Computed as 2 log(q) from Shepperd's quaternion, so it is
    accurate near 0 and near pi (no division by sin theta); at theta = pi the sign of u follows the
    quaternion's.
    """
    R = _check(R, (3, 3), "rotvec_from_matrix", "R")
    return 2.0 * _log_unit(quat_from_matrix(R))


def rotation_angle(R: ArrayLike) -> np.ndarray:
    """FULL rotation angle in [0, pi] of matrices, shape (..., 3, 3) -> (...).

    theta = atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2): accurate at small angles and near pi,
    unlike arccos((tr R - 1) / 2).
    """
    R = _check(R, (3, 3), "rotation_angle", "R")
    vee = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    return np.arctan2(
        0.5 * np.linalg.norm(vee, axis=-1), 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    )


def rotation_error(R_a: ArrayLike, R_b: ArrayLike) -> np.ndarray:
    """FULL angle (rad) of R_a^T R_b, shapes (..., 3, 3) x (..., 3, 3) -> (...), batch broadcast."""
    R_a = _check(R_a, (3, 3), "rotation_error", "R_a")
    R_b = _check(R_b, (3, 3), "rotation_error", "R_b")
    return rotation_angle(np.swapaxes(R_a, -1, -2) @ R_b)


def matrix_from_euler_zyz(angles: ArrayLike) -> np.ndarray:
    """ZYZ Euler angles (phi, theta, psi), shape (..., 3) -> (..., 3, 3).

    R = Rz(phi) Ry(theta) Rz(psi) (Spong, Robot Modeling and Control, sec. 2.5.1, eq. (2.27)).
    """
    angles = _check(angles, (3,), "matrix_from_euler_zyz", "angles")
    cf, ct, cp = np.cos(angles[..., 0]), np.cos(angles[..., 1]), np.cos(angles[..., 2])
    sf, st, sp = np.sin(angles[..., 0]), np.sin(angles[..., 1]), np.sin(angles[..., 2])
    return _matrix(
        *(cf * ct * cp - sf * sp, -cf * ct * sp - sf * cp, cf * st),
        *(sf * ct * cp + cf * sp, -sf * ct * sp + cf * cp, sf * st),
        *(-st * cp, st * sp, ct),
    )


def euler_zyz_from_matrix(R: ArrayLike) -> np.ndarray:
    """Both ZYZ Euler solutions (phi, theta, psi) of matrices, shape (..., 3, 3) -> (..., 2, 3).

    With R = Rz(phi) Ry(theta) Rz(psi) (Spong sec. 2.5.1 / 5.4):

    * branch 0, sin theta >= 0: theta = atan2(sqrt(1 - r33^2), r33) in [0, pi],
      phi = atan2(r23, r13), psi = atan2(r32, -r31);
    * branch 1: (phi + pi, -theta, psi + pi), phi and psi wrapped into (-pi, pi].

    For accuracy near the singularities sin theta is the norm of (r13, r23, r31, r32)/sqrt(2), and
    psi is taken from the better-conditioned of phi + psi = atan2(r21 - r12, r11 + r22) (used for
    r33 >= 0) and phi - psi = atan2(-(r12 + r21), r22 - r11) (used for r33 < 0).  Singular case,
    sin theta < 1e-13: only phi + psi (theta = 0) or phi - psi (theta = pi) is determined; theta
    is set to exactly 0 or pi, psi = 0, phi = phi + psi resp. phi - psi from the formulas above
    (for theta = pi this is atan2(-r12, -r11)), and both branches are equal.
    """
    R = _check(R, (3, 3), "euler_zyz_from_matrix", "R")
    flat = np.ascontiguousarray(R).reshape(-1, 3, 3)
    return euler_zyz(flat).reshape(R.shape[:-2] + (2, 3))  # compiled: one pass, no temporaries


def matrix_from_rpy(rpy: ArrayLike) -> np.ndarray:
    """URDF roll-pitch-yaw, shape (..., 3) -> (..., 3, 3).

    rpy = (roll, pitch, yaw) about the FIXED axes X, Y, Z in that order:
    R = Rz(yaw) Ry(pitch) Rx(roll).
    """
    rpy = _check(rpy, (3,), "matrix_from_rpy", "rpy")
    cr, cp, cy = np.cos(rpy[..., 0]), np.cos(rpy[..., 1]), np.cos(rpy[..., 2])
    sr, sp, sy = np.sin(rpy[..., 0]), np.sin(rpy[..., 1]), np.sin(rpy[..., 2])
    return _matrix(
        *(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        *(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        *(-sp, cp * sr, cp * cr),
    )


def rpy_from_matrix(R: ArrayLike) -> np.ndarray:
    """URDF roll-pitch-yaw of matrices, shape (..., 3, 3) -> (..., 3), inverse of matrix_from_rpy.

    pitch = atan2(-r31, cos pitch) in [-pi/2, pi/2] with cos pitch the norm of
    (r11, r21, r32, r33)/sqrt(2); yaw = atan2(r21, r11) in (-pi, pi]; roll in (-pi, pi] from the
    better-conditioned of roll - yaw = atan2(r12 - r23, r13 + r22) (pitch >= 0) and
    roll + yaw = atan2(-(r12 + r23), r22 - r13) (pitch < 0), which equals atan2(r32, r33) but
    stays accurate near gimbal lock.  At gimbal lock, cos pitch < 1e-13: pitch = +-pi/2
    exactly, roll = 0 and the whole rotation about z goes into yaw.
    """
    R = _check(R, (3, 3), "rpy_from_matrix", "R")
    r11, r12, r13 = R[..., 0, 0], R[..., 0, 1], R[..., 0, 2]
    r21, r22, r23 = R[..., 1, 0], R[..., 1, 1], R[..., 1, 2]
    r31, r32, r33 = R[..., 2, 0], R[..., 2, 1], R[..., 2, 2]
    c_pitch = np.sqrt(0.5 * (r11**2 + r21**2 + r32**2 + r33**2))
    diff = np.arctan2(r12 - r23, r13 + r22)  # roll - yaw, well conditioned unless pitch ~ -pi/2
    total = np.arctan2(-(r12 + r23), r22 - r13)  # roll + yaw, well conditioned unless ~ +pi/2
    up = r31 <= 0.0  # pitch >= 0
    lock = c_pitch < _SINGULAR
    pitch = np.where(lock, np.where(up, 0.5 * np.pi, -0.5 * np.pi), np.arctan2(-r31, c_pitch))
    yaw = np.where(lock, np.where(up, wrap_angle(-diff), total), np.arctan2(r21, r11))
    roll = np.where(lock, 0.0, wrap_angle(np.where(up, diff + yaw, total - yaw)))
    return np.stack([roll, pitch, yaw], axis=-1)


def is_rotation_matrix(R: ArrayLike, tol: float = 1e-9) -> np.ndarray:
    """Whether matrices (..., 3, 3) are rotations -> bool (...).

    True where max |R^T R - I| <= tol and |det R - 1| <= tol (NaN gives False).
    """
    R = _check(R, (3, 3), "is_rotation_matrix", "R")
    ortho = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    with np.errstate(invalid="ignore"):
        det = np.linalg.det(R)
    return (ortho <= tol) & (np.abs(det - 1.0) <= tol)
