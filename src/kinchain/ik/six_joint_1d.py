"""6R arms with only two intersecting or two parallel axes: every branch by a 1-D search.

The chain in product-of-exponentials form at q = 0, as in :mod:`.six_joint`: joint i turns
about the line through ``p_i`` along the unit ``h_i`` (base frame), ``R_i = R(h_i, q_i)``,
``R = R_t R_T(0)^T = R_1 .. R_6`` and ``p_t = p_1 + R_1 (p_2 - p_1) + .. + R_1 .. R_6 (p_T -
p_6)``. Neither class has a closed form: fixing one joint leaves a subproblem 5 or 6 and one
scalar condition, whose zeros the 1-D search finds (:mod:`.search_1d`; IK-Geo's
``IK_2_intersecting`` and ``IK_2_parallel``). Up to 16 branches.

- **axes 5 and 6 meeting** in ``o`` (:class:`TwoIntersecting`; no spherical wrist): the
  target fixes ``w = p_t - R (p_T - o)``, and for each ``q4`` ``R_1^T (w - p_1) - (p_2 -
  p_1) = R_2 ((p_3 - p_2) + R_3 ((p_4 - p_3) + R_4 (o - p_4)))`` is subproblem 5 in (q1, q2,
  q3): up to 4. With ``R_04 = R_1 .. R_4``, ``R_04^T R = R_5 R_6`` leaves ``h_5`` and
  ``h_6`` their angle: ``e(q4) = (R_04 h_5) . (R h_6) - h_5 . h_6 = 0``; then ``R_5 h_6 =
  R_04^T R h_6`` gives q5 and ``R_6 v = R_5^T R_04^T R v`` (``v`` normal to ``h_6``) q6
  (subproblem 1).
- **axes 2 and 3 parallel** (:class:`TwoParallel`; ``h_3 = s h_2``, ``R_2 R_3 = R(h_2,
  th)``, ``th = q2 + s q3``): with ``x = p_t - p_1 - R (p_T - p_6)`` and ``a = R^T R_1
  h_2``, for each ``q1`` the components along ``h_2`` of position and of ``h_5``,
  ``a . R(-h_6, q6) (p_6 - p_5) + h_2 . R(h_4, q4) (p_5 - p_4) = h_2 . (R_1^T x - (p_4 -
  p_1))`` and ``a . R(-h_6, q6) h_5 - h_2 . R(h_4, q4) h_5 = 0``, are subproblem 6 in (q6,
  q4): up to 4. Then ``R(h_2, th) R_4 h_5 = R_1^T R R_6^T h_5`` gives th (subproblem 1),
  ``v = R_1^T x - (p_2 - p_1) - R(h_2, th) ((p_4 - p_3) + R_4 (p_5 - p_4)) - R_1^T R R_6^T
  (p_6 - p_5)`` must be ``R_2 (p_3 - p_2)``: ``e(q1) = |v| - |p_3 - p_2|``; q2 from ``R_2
  (p_3 - p_2) = v``, q3 from th, q5 from ``R_5 = R_4^T R(h_2, -th) R_1^T R R_6^T``.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from .. import _backend
from ..chain import Chain
from . import lines, search_1d, subproblems

TWO_INTERSECTING = (
    "6R with axes 5 and 6 meeting (no spherical wrist): every branch by a 1-D search over "
    "joint 4 (subproblem 5)"
)
TWO_PARALLEL = (
    "6R with axes 2 and 3 parallel: every branch by a 1-D search over joint 1 (subproblem 6)"
)


def _rot(k: np.ndarray, t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``R(k, t) v``, ``t`` ``(...)`` and ``v`` ``(..., 3)`` broadcast."""
    return subproblems.rotate(k, t, v)


def _apply(R: np.ndarray, v: np.ndarray, transpose: bool = False) -> np.ndarray:
    """``R v`` (or ``R^T v``) of matrices ``(..., 3, 3)`` and vectors ``(..., 3)``."""
    return np.einsum("...ji,...j->...i" if transpose else "...ij,...j->...i", R, v)


class TwoIntersecting:
    """Axes 5 and 6 meeting in ``o``: the search over q4 (see the module's docstring)."""

    def __init__(self, h: np.ndarray, p: np.ndarray, o: np.ndarray, T0: np.ndarray) -> None:
        self.h, self.p, self.o = h, p, o
        self.R0, self.pT = T0[:3, :3], T0[:3, 3] - o
        self.n6 = lines.unit_normal(h[5])
        self.cos56 = float(h[4] @ h[5])

    def targets(self, poses: np.ndarray) -> search_1d.Data:
        R = poses[:, :3, :3] @ self.R0.T
        w = poses[:, :3, 3] - _apply(R, self.pT) - self.p[0]
        return {"w": w, "Rh6": R @ self.h[5], "Rn6": R @ self.n6}

    def errors(self, data: search_1d.Data, t: np.ndarray) -> search_1d.Errors:
        h, p = self.h, self.p
        p3 = (p[3] - p[2]) + _rot(h[3], t, self.o - p[3])  # (..., 3)
        w = np.broadcast_to(data["w"], p3.shape)
        q1, q2, q3, near = subproblems.sp5_near(p[0] - p[1], -h[0], w, h[1], p[2] - p[1], h[2], p3)
        a = _rot(h[1], q2, _rot(h[2], q3, _rot(h[3], t, h[4])[..., None, :]))
        a = _rot(h[0], q1, a)  # R_04 h_5: (..., 4, 3)
        e = np.einsum("...si,...i->...s", a, data["Rh6"]) - self.cos56
        return e, np.stack([q1, q2, q3], axis=-1), near

    def complete(self, data: search_1d.Data, t: np.ndarray, P: np.ndarray) -> np.ndarray:
        h = self.h
        q1, q2, q3 = P[..., 0], P[..., 1], P[..., 2]

        def back(v: np.ndarray) -> np.ndarray:  # R_04^T v
            return _rot(h[3], -t, _rot(h[2], -q3, _rot(h[1], -q2, _rot(h[0], -q1, v))))

        q5, _ = subproblems.sp1(h[4], h[5], back(data["Rh6"]))
        q6, _ = subproblems.sp1(h[5], self.n6, _rot(h[4], -q5, back(data["Rn6"])))
        return np.stack([q1, q2, q3, t, q5, q6], axis=-1)


class TwoParallel:
    """Axes 2 and 3 parallel: the search over q1 (see the module's docstring)."""

    def __init__(self, h: np.ndarray, p: np.ndarray, T0: np.ndarray) -> None:
        self.h, self.p = h, p
        self.R0, self.pT = T0[:3, :3], T0[:3, 3] - p[5]
        self.s3 = float(np.sign(h[2] @ h[1]))
        self.n5 = lines.unit_normal(h[4])
        self.l23 = float(np.linalg.norm(p[2] - p[1]))

    def targets(self, poses: np.ndarray) -> search_1d.Data:
        R = poses[:, :3, :3] @ self.R0.T
        x = poses[:, :3, 3] - self.p[0] - _apply(R, self.pT)
        return {"x": x, "R": R}

    def _rest(self, R: np.ndarray, q1: np.ndarray, q6: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``R_1^T R R_6^T v``; ``R`` ``(..., 3, 3)``, angles ``(..., m)``."""
        Rv = _apply(R[..., None, :, :], _rot(-self.h[5], q6, v))
        return _rot(self.h[0], -q1, Rv)

    def errors(self, data: search_1d.Data, t: np.ndarray) -> search_1d.Errors:
        h, p = self.h, self.p
        R = np.broadcast_to(data["R"], t.shape + (3, 3))
        a = _apply(R, _rot(h[0], t, h[1]), transpose=True)  # R^T R_1 h_2: (..., 3)
        xr = _rot(h[0], -t, np.broadcast_to(data["x"], t.shape + (3,)))  # R_1^T x
        d1 = (xr - (p[3] - p[0])) @ h[1]
        q6, q4, near = subproblems.sp6_near(
            (a, h[1], a, h[1]),
            (-h[5], h[3], -h[5], h[3]),
            (p[5] - p[4], p[4] - p[3], h[4], -h[4]),
            d1,
            np.zeros_like(d1),
        )  # fmt: skip  (..., 4) each
        q1 = t[..., None]
        th, _ = subproblems.sp1(h[1], _rot(h[3], q4, h[4]), self._rest(R, q1, q6, h[4]))
        arm = (p[3] - p[2]) + _rot(h[3], q4, p[4] - p[3])
        v = xr[..., None, :] - (p[1] - p[0]) - _rot(h[1], th, arm)
        v = v - self._rest(R, q1, q6, p[5] - p[4])
        e = np.sqrt(np.sum(v * v, axis=-1)) - self.l23
        q2, _ = subproblems.sp1(h[1], p[2] - p[1], v)
        return e, np.stack([q2, th, q4, q6], axis=-1), near

    def complete(self, data: search_1d.Data, t: np.ndarray, P: np.ndarray) -> np.ndarray:
        h = self.h
        q2, th, q4, q6 = P[..., 0], P[..., 1], P[..., 2], P[..., 3]
        m = self._rest(data["R"], t[..., None], q6[..., None], self.n5)[..., 0, :]
        q5, _ = subproblems.sp1(h[4], self.n5, _rot(h[3], -q4, _rot(h[1], -th, m)))
        q3 = self.s3 * (th - q2)
        return np.stack([t, q2, q3, q4, q5, q6], axis=-1)


@dataclasses.dataclass(frozen=True)
class Search1D:
    """A 1-D search class as detected: ``problem`` (its errors in numpy, which the tests'
    oracle ``tests/reference_search_1d.py`` searches) and ``packed``, the geometry vector of
    the compiled search (layout ``_backend.SEARCH_1D_LAYOUT``, read-only)."""

    chain: Chain
    scale: float
    problem: TwoIntersecting | TwoParallel
    packed: np.ndarray

    def branches(self, poses: np.ndarray) -> np.ndarray:
        """Every branch found ``(N, 16, 6)`` of poses ``(N, 4, 4)``, NaN-padded: the compiled
        search (``search_1d.c``), polished, checked and merged in the same call."""
        poses = np.ascontiguousarray(poses, dtype=np.float64)
        return _backend.search_1d_branches(self.packed, self.chain.params, poses)


def _pack(code: int, **fields: np.ndarray | float) -> np.ndarray:
    """The compiled search's geometry vector: each field at its
    ``_backend.SEARCH_1D_LAYOUT`` offset."""
    g = np.zeros(_backend.SEARCH_1D_SIZE)
    for name, value in dict(fields, code=code).items():
        start, size = _backend.SEARCH_1D_LAYOUT[name]
        g[start : start + size] = np.ravel(value)
    g.setflags(write=False)
    return g


def find(
    chain: Chain, dirs: np.ndarray, points: np.ndarray, scale: float, tol: float
) -> tuple[str, Search1D] | str:
    """(geometry, search) of a 6R chain with axes 5, 6 meeting (axes 1, 2 and 2, 3 not
    parallel) or axes 2, 3 parallel (axes 1, 2 and 3, 4 and 5, 6 not; axes 2, 3 apart),
    else why not; ``dirs``, ``points``, ``tol`` as for :func:`kinchain.ik.six_joint.find`."""
    h, p = dirs, points
    if not all(chain.revolute):
        return "a 1-D search needs 6 revolute joints"
    T0 = chain.fk(np.zeros(6))
    par = functools.partial(lines.parallel, tol=tol)
    if not par(h[4], h[5]) and not par(h[0], h[1]) and not par(h[1], h[2]):
        o, gap = lines.meet(p[4], h[4], p[5], h[5])
        if gap <= tol * scale:
            f = TwoIntersecting(h, p, o, T0)
            g = _pack(_backend.SEARCH_1D_INTERSECTING, h=h, p=p, o=o, R0=f.R0, pT=f.pT, n=f.n6,
                      cos56=f.cos56, scale=scale)  # fmt: skip
            return TWO_INTERSECTING, Search1D(chain, scale, f, g)
    if par(h[1], h[2]):
        offset = p[2] - p[1]
        apart = np.linalg.norm(offset - (offset @ h[1]) * h[1]) > tol * scale
        if apart and not (par(h[0], h[1]) or par(h[2], h[3]) or par(h[4], h[5])):
            f2 = TwoParallel(h, p, T0)
            g = _pack(_backend.SEARCH_1D_PARALLEL, h=h, p=p, R0=f2.R0, pT=f2.pT, n=f2.n5, s3=f2.s3,
                      l23=f2.l23, scale=scale)  # fmt: skip
            return TWO_PARALLEL, Search1D(chain, scale, f2, g)
        return "axes 2, 3 are parallel, but so are axes 1, 2, 3, 4 or 5, 6, or 2, 3 coincide"
    return "neither do axes 5, 6 meet nor are axes 2, 3 parallel"
