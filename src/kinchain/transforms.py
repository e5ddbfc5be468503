"""Elementary homogeneous transforms (4x4, float64), the building blocks of chains."""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "dh_modified",
    "dh_standard",
    "from_rotation_translation",
    "inverse",
    "rot_x",
    "rot_z",
    "trans",
]


def rot_x(angle: float) -> np.ndarray:
    """Rotation about x by ``angle`` (rad) as a 4x4 transform."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=np.float64)


def rot_z(angle: float) -> np.ndarray:
    """Rotation about z by ``angle`` (rad) as a 4x4 transform."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=np.float64)


def trans(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """Pure translation by (x, y, z) (m) as a 4x4 transform."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def from_rotation_translation(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """4x4 transform(s) from rotation(s) ``(..., 3, 3)`` and translation(s) ``(..., 3)``."""
    R = np.asarray(R, dtype=np.float64)
    T = np.zeros(R.shape[:-2] + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transform(s) ``(..., 4, 4)``: [R^T, -R^T p; 0, 1]."""
    R = np.swapaxes(T[..., :3, :3], -1, -2)
    return from_rotation_translation(R, -np.einsum("...ij,...j->...i", R, T[..., :3, 3]))


def dh_standard(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Standard DH link transform A = Rz(theta) Tz(d) Tx(a) Rx(alpha) (Spong (3.10)),
    written out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0.0, sa, ca, d],
         [0.0, 0.0, 0.0, 1.0]]
    )  # fmt: skip


def dh_modified(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Modified (Craig) DH link transform A = Rx(alpha) Tx(a) Rz(theta) Tz(d) (Craig (3.6)),
    written out."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return np.array(
        [[ct, -st, 0.0, a], [st * ca, ct * ca, -sa, -sa * d], [st * sa, ct * sa, ca, ca * d],
         [0.0, 0.0, 0.0, 1.0]]
    )  # fmt: skip
