"""Joint axes as lines: the tests and constructions the closed-form detectors share.

An axis is a point ``p`` on it and a unit direction ``h`` (base frame, at q = 0);
tolerances are the detectors' (directions: ``|h_a x h_b|``; distances: metres, scaled by
the caller).
"""

from __future__ import annotations

import numpy as np


def parallel(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """Whether the unit directions ``a``, ``b`` are parallel: ``|a x b| <= tol``."""
    return bool(np.linalg.norm(np.cross(a, b)) <= tol)


def meet(
    pa: np.ndarray, ha: np.ndarray, pb: np.ndarray, hb: np.ndarray
) -> tuple[np.ndarray, float]:
    """The midpoint of the closest points of two non-parallel lines, and their distance."""
    A = np.array([[ha @ ha, -ha @ hb], [ha @ hb, -hb @ hb]])
    r = pb - pa
    s, t = np.linalg.solve(A, [ha @ r, hb @ r])
    a, b = pa + s * ha, pb + t * hb
    return (a + b) / 2, float(np.linalg.norm(a - b))


def unit_normal(v: np.ndarray) -> np.ndarray:
    """A unit vector normal to the unit ``v`` (``v x e_x``, else ``v x e_y``)."""
    n = np.cross(v, [1.0, 0.0, 0.0])
    if np.linalg.norm(n) < 0.5:
        n = np.cross(v, [0.0, 1.0, 0.0])
    return n / np.linalg.norm(n)
