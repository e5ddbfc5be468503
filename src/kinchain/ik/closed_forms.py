"""Closed-form inverse kinematics of the lecture and the report, as printed, from link
lengths; every branch, batched. The one way to every branch of a robot is
:func:`kinchain.ik.solve_all` (closed forms found by geometry: :mod:`.geometry`); these give
the same branches as it does for the matching robot (``planar2r``, ``quadruped_leg``: its
branches 0 and 1, the lecture's hip), equal modulo 2 pi (solve_all moves each angle into
the robot's limits), NaN where solve_all's are: a target out of reach gets a NaN branch
(never an exception), as everywhere in kinchain.ik.

The formulas run in C (``src/kinchain/_c/closed_form.c``); this module checks the input.
Each function returns all branches stacked before the joint axis.
"""

from __future__ import annotations

import numbers

import numpy as np
from numpy.typing import ArrayLike

from .. import _backend, _validate
from ..errors import InputError
from ..rotations import euler_zyz_from_matrix


def _positive_length(value: float, name: str, zero: bool = False) -> float:
    """A finite length > 0 (>= 0 with ``zero``)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    v = float(value) if ok else np.nan
    if not np.isfinite(v) or v < 0 or (v == 0 and not zero):
        rule = "a finite length >= 0" if zero else "a positive finite length"
        raise InputError(f"{name} must be {rule}, got {value!r}")
    return v


def planar_2r(x: ArrayLike, y: ArrayLike, l1: float, l2: float) -> np.ndarray:
    """Both elbow solutions of the 2-link planar arm (lecture, law of cosines).

    ``theta2 = +-acos((x^2 + y^2 - l1^2 - l2^2) / (2 l1 l2))``,
    ``theta1 = atan2(y, x) - atan2(l2 sin theta2, l1 + l2 cos theta2)``.
    Returns ``(..., 2, 2)``: branch 0 has ``theta2 >= 0``, branch 1 ``theta2 <= 0``; the last
    axis is ``(theta1, theta2)`` in rad; both branches NaN outside the reachable annulus
    ``|l1 - l2| <= sqrt(x^2 + y^2) <= l1 + l2``.
    """
    l1, l2 = _positive_length(l1, "l1"), _positive_length(l2, "l2")
    x = _validate.as_float_array(x, "x")
    y = _validate.as_float_array(y, "y")
    if x.shape != y.shape:
        try:
            x, y = np.broadcast_arrays(x, y)
        except ValueError:
            raise InputError(
                f"planar_2r: x and y must have broadcastable shapes, got {x.shape} and {y.shape}"
            ) from None
    flat = [np.ascontiguousarray(v, dtype=np.float64).reshape(-1) for v in (x, y)]
    sols, _ = _backend.planar_2r(flat[0], flat[1], l1, l2)  # NaN where out of reach
    return sols.reshape(x.shape + (2, 2))


def quadruped_leg(p: ArrayLike, l1: float, l2: float, l3: float) -> np.ndarray:
    """Both knee solutions of the lecture's 3-joint quadruped leg for a foot position.

    ``p`` ``(..., 3)`` is the foot in kinchain's leg base frame (the frame of
    ``kinchain.load("quadruped_leg")``, lecture DH table with a = +L1). The lecture's formulas
    hold there for the negated foot ``(x4, y4, z4) = -p`` (the lecture's printed T_0^1 carries
    -L1 where its table has +L1; kinchain follows the table)::

        D      = (x4^2 + y4^2 + z4^2 - L1^2 - L2^2 - L3^2) / (2 L2 L3)
        theta3 = atan2(+-sqrt(1 - D^2), D)
        theta1 = -atan2(-y4, x4) - atan2(sqrt(x4^2 + y4^2 - L1^2), -L1)
        theta2 = atan2(z4, sqrt(x4^2 + y4^2 - L1^2)) - atan2(L3 sin theta3, L2 + L3 cos theta3)

    Returns ``(..., 2, 3)``: branch 0 has the knee ``theta3 >= 0``, branch 1 ``theta3 <= 0``;
    both branches NaN for a foot out of reach (closer to the hip axis than ``L1``, or beyond
    the knee's reach ``[|L2 - L3|, L2 + L3]`` from the hip).
    """
    l1 = _positive_length(l1, "l1", zero=True)  # no hip offset: a leg all in one plane
    l2, l3 = _positive_length(l2, "l2"), _positive_length(l3, "l3")
    p = _validate.vectors(p, 3, "p")
    flat = np.ascontiguousarray(p).reshape(-1, 3)
    sols, ok = _backend.quadruped_leg(flat, l1, l2, l3, 1.0)  # the lecture's hip
    sols[~ok] = np.nan  # the kernel leaves the hip angle of a foot the knee cannot reach
    return sols.reshape(p.shape[:-1] + (2, 3))


def spherical_wrist_zyz(R: ArrayLike) -> np.ndarray:
    """Joints 5-7 of minibot-7R from ``R_4^7 = R_4^T R_t`` (report IV-A, Spong sec. 5.4).

    minibot-7R's wrist gives ``R_4^7 = Rz(theta5) Ry(theta6) Rz(theta7)`` (alpha5 = -90 deg,
    alpha6 = +90 deg, alpha7 = 0), so the wrist joints are the ZYZ Euler angles of ``R``.
    Returns ``(..., 2, 3)``: branch 0 with ``theta6`` in [0, pi], branch 1 with ``-theta6``;
    at the singularity ``sin theta6 = 0`` only theta5 +- theta7 is defined and kinchain sets
    ``theta7 = 0`` (both branches then coincide).
    """
    R = _validate.as_float_array(R, "R")
    if R.ndim < 2 or R.shape[-2:] != (3, 3):
        raise InputError(f"spherical_wrist_zyz: R must have shape (..., 3, 3), got {R.shape}")
    d = _backend.rotation_defects(np.ascontiguousarray(R).reshape(-1, 3, 3), 1e-6)  # None: all pass
    if d is not None:
        bad = ((d[:, 0] > 1e-6) | (d[:, 1] <= 0)).reshape(R.shape[:-2])
        i = tuple(int(k) for k in np.argwhere(bad)[0]) if bad.ndim else ()
        at = f" at index {i}" if i else ""
        raise InputError(
            f"spherical_wrist_zyz: R must be a rotation matrix (orthonormal, det +1, tolerance "
            f"1e-6){at}"
        )
    return euler_zyz_from_matrix(R)
