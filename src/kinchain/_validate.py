"""Checks at the public boundary: shapes, dtypes and finiteness of user input."""

from __future__ import annotations

import numbers
import operator
from collections.abc import Collection
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._backend import MAX_JOINT_DIMS, rigid_defects
from .errors import InputError

NUMERIC_KINDS = "fiub"  # float, signed and unsigned int, bool: converted to float64 exactly
RIGID_TOL = 1e-6  # of a transform: max |R^T R - I| and max |last row - [0 0 0 1]|
INT_MAX = 2**62  # bound of integer options (seeds, budgets): they must fit the int64 kernels


def _describe(x: Any) -> str:
    """``type value`` of a bad argument, shortened (``None`` alone)."""
    if x is None:
        return "None"
    text = f"{type(x).__name__} {x!r}"
    return text if len(text) <= 60 else text[:57] + "..."


def as_float_array(x: ArrayLike, what: str, finite: bool = True) -> np.ndarray:
    """Return ``x`` as a float64 array; raise InputError on non-numeric input or NaN/inf.

    Accepted: real numbers and (nested sequences or arrays of) float, int or bool values.
    Refused with an InputError naming the problem: None, strings and bytes, complex values
    (the imaginary part would be dropped silently), datetimes, ragged nesting and object
    arrays holding anything but real numbers. ``finite=False`` skips the NaN/inf scan, for
    callers whose kernel checks it anyway.
    """
    arr = x if type(x) is np.ndarray and x.dtype == np.float64 else _to_float64(x, what)
    if finite and not np.isfinite(arr).all():
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(
            f"{what} must be finite, got {arr[tuple(bad)]} at index {tuple(int(i) for i in bad)}"
        )
    return arr


def _to_float64(x: ArrayLike, what: str) -> np.ndarray:
    """The conversion of :func:`as_float_array`, refusing what is not real numbers."""
    allowed = "a real number or an array of real numbers (float, int or bool)"
    if x is None or isinstance(x, (str, bytes)):
        raise InputError(f"{what} must be {allowed}, got {_describe(x)}")
    try:
        raw = np.asarray(x)
    except (TypeError, ValueError) as exc:  # ragged nesting, unconvertible objects
        raise InputError(f"{what} must be {allowed}, got {type(x).__name__}: {exc}") from None
    kind = raw.dtype.kind
    if kind == "O":
        for index, item in np.ndenumerate(raw):
            if not isinstance(item, numbers.Real):
                raise InputError(
                    f"{what} must be {allowed}, got {_describe(item)} "
                    f"at index {tuple(int(i) for i in index)}"
                )
    elif kind == "c":
        raise InputError(f"{what} must be real, got complex values (dtype {raw.dtype}); {allowed}")
    elif kind not in NUMERIC_KINDS:
        raise InputError(f"{what} must be {allowed}, got an array of dtype {raw.dtype}")
    try:
        return np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InputError(f"{what} must be {allowed}: {exc}") from None


def joints(q: ArrayLike, dof: int, what: str = "q", finite: bool = True) -> np.ndarray:
    """Validate joint values of shape ``(..., dof)``; return a C-contiguous float64 array."""
    arr = as_float_array(q, what, finite)
    if arr.ndim == 0 or arr.shape[-1] != dof:
        raise InputError(
            f"{what} must have shape (..., {dof}) for this {dof}-joint robot, got shape {arr.shape}"
        )
    if arr.ndim > MAX_JOINT_DIMS:
        raise InputError(
            f"{what} must have at most {MAX_JOINT_DIMS - 1} batch dimensions (numpy arrays have "
            f"at most {MAX_JOINT_DIMS + 2} and the outputs add 2: frames (..., {dof + 1}, 4, 4)"
            f"), got {arr.ndim - 1}"
        )
    return np.ascontiguousarray(arr)


def transforms(T: ArrayLike, what: str = "T", tol: float = RIGID_TOL) -> np.ndarray:
    """Validate homogeneous transforms ``(..., 4, 4)``: rigid rotation and last row [0 0 0 1].

    The rotation block must satisfy max |R^T R - I| <= tol and det R > 0, the last row must
    be [0, 0, 0, 1] within tol (it is returned exactly [0, 0, 0, 1]).
    """
    arr = as_float_array(T, what)
    if arr.ndim < 2 or arr.shape[-2:] != (4, 4):
        raise InputError(f"{what} must have shape (..., 4, 4), got shape {arr.shape}")
    arr = np.ascontiguousarray(arr)
    defects = rigid_defects(arr.reshape(-1, 4, 4), tol)  # compiled; None: all are rigid
    if defects is None:
        out = arr.copy()
        out[..., 3, :] = (0.0, 0.0, 0.0, 1.0)
        return out
    ortho, det, last = (defects[:, c].reshape(arr.shape[:-2]) for c in range(3))
    bad = (ortho > tol) | (det <= 0)
    if np.any(bad):
        i = tuple(int(k) for k in np.argwhere(bad)[0])
        at = f" at index {i}" if i else ""
        raise InputError(
            f"{what} must have an orthonormal rotation block with det +1 (tolerance {tol}); "
            f"max |R^T R - I| = {float(ortho[i]):.3g} and det R = {float(det[i]):.6g}{at}"
        )
    if np.any(last > tol):
        i = tuple(int(k) for k in np.argwhere(last > tol)[0])
        at = f" at index {i}" if i else ""
        raise InputError(
            f"{what} must have last row [0, 0, 0, 1], got {arr[i + (3,)].tolist()}{at}"
        )
    out = np.array(arr, dtype=np.float64, order="C")
    out[..., 3, :] = [0.0, 0.0, 0.0, 1.0]
    return out


def transform(T: ArrayLike, what: str, tol: float = RIGID_TOL) -> np.ndarray:
    """Validate one homogeneous transform of shape exactly ``(4, 4)`` (see :func:`transforms`)."""
    arr = as_float_array(T, what)
    if arr.shape != (4, 4):
        raise InputError(f"{what} must be one 4x4 transform of shape (4, 4), got shape {arr.shape}")
    return transforms(arr, what, tol)


def vectors(v: ArrayLike, n: int, what: str) -> np.ndarray:
    """Validate an array of shape ``(..., n)``."""
    arr = as_float_array(v, what)
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise InputError(f"{what} must have shape (..., {n}), got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def real(
    v: Any, what: str, *, positive: bool = False, nonnegative: bool = False, finite: bool = True
) -> float:
    """Validate one real number (int, float or numpy scalar; not bool); return it as float."""
    if positive:
        rule = "a positive number (finite, > 0)" if finite else "a positive number (> 0)"
    elif nonnegative:
        rule = "a non-negative number (finite, >= 0)" if finite else "a number >= 0"
    else:
        rule = "a finite real number" if finite else "a real number (not NaN)"
    ok = isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_))
    if isinstance(v, np.ndarray) and v.ndim == 0 and v.dtype.kind in "fiu":
        v, ok = v.item(), True
    if not ok:
        raise InputError(f"{what} must be {rule}, got {_describe(v)}")
    x = float(v)
    if (finite and not np.isfinite(x)) or np.isnan(x):
        raise InputError(f"{what} must be {rule}, got {x!r}")
    if (positive and not x > 0) or (nonnegative and not x >= 0):
        raise InputError(f"{what} must be {rule}, got {x!r}")
    return x


def integer(v: Any, what: str, lo: int = 0, hi: int = INT_MAX) -> int:
    """Validate an integer (int or numpy integer; not bool, not float) in [lo, hi]."""
    span = f"[{lo}, {'2**62' if hi == INT_MAX else hi}]"
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (numbers.Integral, np.integer)):
        raise InputError(f"{what} must be an integer in {span}, got {_describe(v)}")
    i = operator.index(v)
    if not lo <= i <= hi:
        raise InputError(f"{what} must be an integer in {span}, got {i}")
    return i


def choice(v: Any, what: str, options: Collection[str]) -> str:
    """Validate a string option against the allowed values."""
    if not isinstance(v, str) or v not in options:
        raise InputError(f"{what} must be one of {list(options)}, got {_describe(v)}")
    return v


def base_pose(base: ArrayLike, batch: tuple[int, ...]) -> tuple[np.ndarray, tuple[int, ...]]:
    """The floating base ``T_world_base`` ``(4, 4)`` or ``(..., 4, 4)``, rigid, and the
    batch shape it broadcasts to with ``batch`` (numpy's rules)."""
    B = transforms(base, "base")
    try:
        return B, np.broadcast_shapes(B.shape[:-2], batch)
    except ValueError:
        raise InputError(
            f"base must be a pose T_world_base (4, 4) or a batch (..., 4, 4) that broadcasts "
            f"with the batch shape {batch}, got shape {B.shape}"
        ) from None


def within_limits(q: ArrayLike, lower: np.ndarray, upper: np.ndarray, tol: float) -> np.ndarray:
    """Boolean ``(...)``: every joint of ``q`` ``(..., dof)`` within [lower - tol, upper +
    tol] (``q`` and ``tol`` >= 0 checked here): ``Robot.within_limits``, ``Tree.within_limits``."""
    Q = joints(q, len(lower))
    tol = real(tol, "tol", nonnegative=True)
    return np.all((Q >= lower - tol) & (Q <= upper + tol), axis=-1)
