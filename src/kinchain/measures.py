"""Dexterity measures of a geometric Jacobian: manipulability and condition number.

Both are read from the singular values ``sigma_1 >= ... >= sigma_k`` of ``J`` ``(6, n)``,
``k = min(6, n)``, over stacks ``(..., 6, n) -> (...)``. Rows [v; omega] mix m/s and rad/s,
so both measures depend on the length unit (metres here). Expressing v and omega in another
frame (``frame="local"``) rotates the rows and leaves the singular values unchanged.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .errors import InputError

__all__ = ["condition", "manipulability"]


def _singular_values(J: ArrayLike) -> np.ndarray:
    J = _validate.as_float_array(J, "J")
    if J.ndim < 2 or J.shape[-2] != 6:
        raise InputError(f"J must have shape (..., 6, n) (rows [v; omega]), got {J.shape}")
    return np.linalg.svd(J, compute_uv=False)


def manipulability(J: ArrayLike) -> np.ndarray:
    """Yoshikawa's manipulability ``w = sqrt(det(J J^T))`` ``(...)``, the volume of the
    velocity ellipsoid: ``w = sigma_1 ... sigma_6`` for ``n >= 6`` joints. For ``n < 6``
    ``J J^T`` is always singular, and ``w = sqrt(det(J^T J)) = sigma_1 ... sigma_n``, the
    usual extension to the directions the chain can move. 0 at a singularity."""
    return np.prod(_singular_values(J), axis=-1)


def condition(J: ArrayLike) -> np.ndarray:
    """Condition number ``sigma_max / sigma_min`` ``(...)`` (1 is isotropic). ``inf`` at a
    singularity: where ``J`` is rank deficient by numpy's ``matrix_rank`` tolerance,
    ``sigma_min <= sigma_max * max(6, n) * eps``."""
    s = _singular_values(J)
    smax, smin = s[..., 0], s[..., -1]
    tol = smax * max(6, np.shape(J)[-1]) * np.finfo(np.float64).eps
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(smin > tol, smax / np.where(smin > tol, smin, 1.0), np.inf)
