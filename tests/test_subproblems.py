"""Subproblems 1-4: every returned angle solves its equation, the counts match a brute-force
root count, least-squares answers minimise the error, degenerate cases count right."""

from __future__ import annotations

import numpy as np
import pytest

from kinchain.ik.subproblems import (
    cross,
    rotate,
    rotation,
    sp1,
    sp2,
    sp3,
    sp4,
    sp5,
    sp6,
    two_angles,
)

GRID = np.linspace(-np.pi, np.pi, 20001)


def _units(rng: np.random.Generator, n: int) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _roots(f: np.ndarray) -> int:
    """Sign changes of f sampled over a full turn (periodic)."""
    s = np.sign(f)
    return int(np.count_nonzero(s != np.roll(s, 1)))


def _count(t: np.ndarray) -> np.ndarray:
    return np.isfinite(t).sum(axis=-1)


def test_rotate_equals_the_rotation_matrix():
    rng = np.random.default_rng(0)
    k, v, t = _units(rng, 50), rng.normal(size=(50, 3)), rng.uniform(-4, 4, 50)
    R = rotation(k, t)
    np.testing.assert_allclose(R @ v[..., None], rotate(k, t, v)[..., None], atol=1e-15)
    eye = np.broadcast_to(np.eye(3), R.shape)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), eye, atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)


def test_sp1_recovers_the_angle_and_flags_least_squares():
    rng = np.random.default_rng(1)
    k, p1, t = _units(rng, 1000), rng.normal(size=(1000, 3)), rng.uniform(-np.pi, np.pi, 1000)
    p2 = rotate(k, t, p1)
    got, ls = sp1(k, p1, p2)
    assert not ls.any()
    assert np.abs(rotate(k, got, p1) - p2).max() < 1e-12
    # a longer p2: no exact answer; the angle still minimises |R p1 - p2|
    got, ls = sp1(k[:20], p1[:20], 1.5 * p2[:20])
    assert ls.all()
    for i in range(20):
        err = np.linalg.norm(rotate(k[i], GRID, p1[i]) - 1.5 * p2[i], axis=-1)
        assert np.linalg.norm(rotate(k[i], got[i], p1[i]) - 1.5 * p2[i]) <= err.min() + 1e-9


def test_sp1_keeps_full_precision_near_the_axis():
    # p1 and p2 1e-9 from the axis: the angle between their normal parts, to 1e-6 of itself
    # (regression: the sine as (k x p1) . p2 was rounding noise there)
    R = np.linalg.qr(np.random.default_rng(6).normal(size=(3, 3)))[0]  # an oblique frame
    k = R[:, 2]
    for a, b in ((0.3, 2.9), (-1.0, 0.5), (2.0, -2.5)):
        p1 = R @ [1e-9 * np.cos(a), 1e-9 * np.sin(a), 1.0]
        p2 = R @ [1e-9 * np.cos(b), 1e-9 * np.sin(b), 1.0]
        t, ls = sp1(k, p1, p2)
        assert not ls and abs(np.angle(np.exp(1j * (t - (b - a))))) < 1e-6


def test_sp1_on_the_axis_returns_zero():
    k = np.array([0.0, 0.0, 1.0])
    t, ls = sp1(k, 2 * k, 2 * k)
    assert t == 0.0 and not ls
    assert sp1(k, 2 * k, 3 * k)[1]  # along the axis but longer: least squares


def test_sp2_both_solutions_solve_it():
    rng = np.random.default_rng(2)
    n = 1000
    k1, k2, p1 = _units(rng, n), _units(rng, n), rng.normal(size=(n, 3))
    x = rotate(k1, rng.uniform(-np.pi, np.pi, n), p1)
    p2 = rotate(k2, rng.uniform(-np.pi, np.pi, n), x)
    t1, t2, ls = sp2(k1, k2, p1, p2)
    assert not ls.any() and (_count(t1) == 2).all() and (_count(t2) == 2).all()
    lhs = rotate(k1[:, None], t1, p1[:, None])
    rhs = rotate(k2[:, None], t2, p2[:, None])
    assert np.abs(lhs - rhs).max() < 1e-12 * (1 + np.abs(p1).max())


def test_sp2_tangent_cones_give_one_solution_and_missing_cones_least_squares():
    z, x = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    a = np.deg2rad(30.0)
    p1 = np.array([np.sin(a), 0.0, np.cos(a)])  # 30 deg from z
    for b_deg, count, least in ((60.0, 1, False), (50.0, 1, True), (70.0, 2, False)):
        b = np.deg2rad(b_deg)
        p2 = np.array([np.cos(b), np.sin(b), 0.0])  # b from x
        t1, t2, ls = sp2(z, x, p1, p2)
        assert _count(t1) == count and _count(t2) == count and ls == least
        err = np.linalg.norm(rotate(z, t1[0], p1) - rotate(x, t2[0], p2))
        if not least:
            assert err < 1e-12
        else:  # the closest pair: no point of the 2-D grid does better
            T1, T2 = np.meshgrid(GRID[::50], GRID[::50], indexing="ij")
            best = np.linalg.norm(rotate(z, T1, p1) - rotate(x, T2, p2), axis=-1).min()
            assert err <= best + 1e-9


def test_sp2_keeps_full_precision_near_an_axis():
    # regression: g^2 = 1 - a^2 - b^2 - 2abc cancels where p1 is near k1 (a wrist near its
    # singularity): the two solutions, 2e-8 apart, came out 1e-8 off
    z, x, y = np.eye(3)[2], np.eye(3)[0], np.eye(3)[1]
    for eps in (1e-12, 1e-10, 1e-8, 1e-6):
        p1 = np.array([np.sin(eps), 0.0, np.cos(eps)])  # eps from k1 = z
        t1, t2, ls = sp2(z, y, p1, x)  # k2 = y; p2 = x on the great circle normal to y
        assert not ls and _count(t1) == 2
        err = np.linalg.norm(rotate(z, t1, p1) - rotate(y, t2, x), axis=-1)
        assert err.max() < 1e-15
        np.testing.assert_allclose(
            np.abs(np.pi / 2 - np.abs(t2)), [eps, eps], rtol=1e-6, atol=1e-15
        )


def test_sp3_counts_match_a_brute_force_root_count():
    rng = np.random.default_rng(3)
    n = 300
    k, p1, p2 = _units(rng, n), rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    d = rng.uniform(0, 3, n)
    t, ls = sp3(k, p1, p2, d)
    for i in range(n):
        f = np.linalg.norm(rotate(k[i], GRID, p1[i]) - p2[i], axis=-1) - d[i]
        roots = _roots(f)
        assert _count(t[i]) == max(roots, 1) and ls[i] == (roots == 0), i
        for r in t[i][np.isfinite(t[i])]:
            gap = abs(np.linalg.norm(rotate(k[i], r, p1[i]) - p2[i]) - d[i])
            if ls[i]:
                assert gap <= np.abs(f).min() + 1e-9
            else:
                assert gap < 1e-12 * (1 + np.abs(p1[i]).max() + np.abs(p2[i]).max())


def test_sp4_counts_match_a_brute_force_root_count():
    rng = np.random.default_rng(4)
    n = 300
    h, k, p = rng.normal(size=(n, 3)), _units(rng, n), rng.normal(size=(n, 3))
    d = rng.normal(size=n)
    t, ls = sp4(h, k, p, d)
    for i in range(n):
        f = rotate(k[i], GRID, p[i]) @ h[i] - d[i]
        roots = _roots(f)
        assert _count(t[i]) == max(roots, 1) and ls[i] == (roots == 0), i
        for r in t[i][np.isfinite(t[i])]:
            gap = abs(rotate(k[i], r, p[i]) @ h[i] - d[i])
            assert gap <= (np.abs(f).min() + 1e-9 if ls[i] else 1e-12 * (1 + abs(d[i])))


def test_sp4_tangent_and_free_cases():
    z, x = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    t, ls = sp4(x, z, x, 1.0)  # x . R(z, t) x = cos t = 1: t = 0 only
    assert _count(t) == 1 and not ls and abs(t[0]) < 1e-12
    t, ls = sp4(x, z, x, -1.0)  # cos t = -1: t = pi
    assert _count(t) == 1 and not ls and abs(abs(t[0]) - np.pi) < 1e-12
    t, ls = sp4(z, z, x + z, 1.0)  # h along k: h . R p = 1 whatever t
    assert _count(t) == 1 and not ls and t[0] == 0.0
    t, ls = sp4(z, z, x + z, 2.0)  # ... and never 2
    assert _count(t) == 1 and ls


@pytest.mark.parametrize("f", ["sp3", "sp4"])
def test_batched_equals_one_at_a_time(f):
    rng = np.random.default_rng(5)
    k, p1, p2 = _units(rng, 40), rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    d = rng.uniform(0, 2, 40)
    g = sp3 if f == "sp3" else lambda k_, a, b, c: sp4(b, k_, a, c)
    t, ls = g(k, p1, p2, d)
    for i in range(40):
        ti, li = g(k[i], p1[i], p2[i], d[i])
        np.testing.assert_allclose(ti, t[i], rtol=0, atol=1e-14)
        assert li == ls[i]
    # a (3,) axis shared by a (4, 10) batch
    t2, _ = g(k[0], p1.reshape(4, 10, 3), p2.reshape(4, 10, 3), d.reshape(4, 10))
    assert t2.shape == (4, 10, 2)


# ---------------------------------------------------------------- subproblems 5 and 6
def _distinct(t: np.ndarray, tol: float = 1e-6) -> list[np.ndarray]:
    reps: list[np.ndarray] = []
    for row in t:
        if not any(np.abs(np.angle(np.exp(1j * (row - r)))).max() < tol for r in reps):
            reps.append(row)
    return reps


def _newton(residual, jacobian, starts: np.ndarray, steps: int = 60) -> np.ndarray:
    """Converged ends (|r| < 1e-12) of Newton's method from every start ``(m, n)``."""
    t = starts.copy()
    for _ in range(steps):
        J, r = jacobian(t), residual(t)
        dt = np.linalg.solve(J + 1e-14 * np.eye(J.shape[-1]), -r[..., None])[..., 0]
        t = t + np.clip(dt, -0.3, 0.3)
    ok = np.linalg.norm(residual(t), axis=-1) < 1e-12
    return t[ok]


def _sp6_problem(rng):
    h, k, p = _units(rng, 4), _units(rng, 2), rng.normal(size=(4, 3))
    t = rng.uniform(-np.pi, np.pi, 2)
    d1 = h[0] @ rotate(k[0], t[0], p[0]) + h[1] @ rotate(k[1], t[1], p[1])
    d2 = h[2] @ rotate(k[0], t[0], p[2]) + h[3] @ rotate(k[1], t[1], p[3])
    return h, (k[0], k[1], k[0], k[1]), p, d1, d2, t


def _sp6_residual(h, k, p, d1, d2):
    def terms(t, i, j):  # h_i . R(k_i, t_j) p_i and its derivative
        R = rotate(k[i], t[:, j], p[i])
        return R @ h[i], cross(k[i], R) @ h[i]

    def residual(t):
        a, b, c, e = terms(t, 0, 0), terms(t, 1, 1), terms(t, 2, 0), terms(t, 3, 1)
        return np.stack([a[0] + b[0] - d1, c[0] + e[0] - d2], axis=-1)

    def jacobian(t):
        a, b, c, e = terms(t, 0, 0), terms(t, 1, 1), terms(t, 2, 0), terms(t, 3, 1)
        return np.stack([np.stack([a[1], b[1]], -1), np.stack([c[1], e[1]], -1)], -2)

    return residual, jacobian


def test_sp6_solutions_solve_it_and_count_as_a_many_start_newton_search():
    rng = np.random.default_rng(20)
    grid = np.stack(np.meshgrid(*[np.linspace(-np.pi, np.pi, 16, endpoint=False)] * 2), -1)
    counts = []
    for _ in range(25):
        h, k, p, d1, d2, truth = _sp6_problem(rng)
        t1, t2 = sp6(h, k, p, d1, d2)
        got = np.stack([t1, t2], -1)[np.isfinite(t1)]
        residual, jacobian = _sp6_residual(h, k, p, d1, d2)
        assert np.abs(residual(got)).max() < 1e-10
        assert np.abs(np.angle(np.exp(1j * (got - truth)))).max(axis=-1).min() < 1e-9
        found = _distinct(_newton(residual, jacobian, grid.reshape(-1, 2)))
        assert len(found) == len(got)
        counts.append(len(got))
    assert {2, 4} <= set(counts)  # both counts occur; no more than 4 (the shape)


def test_sp6_batched_equals_single():
    # (a batch of vectors takes other numpy products than one vector: 1e-15 apart)
    rng = np.random.default_rng(21)
    probs = [_sp6_problem(rng) for _ in range(6)]
    H = [np.stack([q[0][i] for q in probs]) for i in range(4)]
    P = [np.stack([q[2][i] for q in probs]) for i in range(4)]
    d1 = np.array([q[3] for q in probs])
    d2 = np.array([q[4] for q in probs])
    k_all = [np.stack([q[1][i] for q in probs]) for i in range(4)]
    t1, t2 = sp6(H, k_all, P, d1, d2)
    for i, q in enumerate(probs):
        one = sp6(q[0], q[1], q[2], q[3], q[4])
        np.testing.assert_allclose(one[0], t1[i], rtol=0, atol=1e-13)
        np.testing.assert_allclose(one[1], t2[i], rtol=0, atol=1e-13)


def test_sp5_solutions_solve_it_and_count_as_a_many_start_newton_search():
    rng = np.random.default_rng(22)
    g = np.linspace(-np.pi, np.pi, 8, endpoint=False)
    grid = np.stack(np.meshgrid(g, g, g), -1).reshape(-1, 3)
    k1, k2, k3 = _units(rng, 3)
    N = 12
    p1, p2, p3 = rng.normal(size=(3, N, 3))
    T = rng.uniform(-np.pi, np.pi, (N, 3))
    p0 = rotate(k2, T[:, 1], p2 + rotate(k3, T[:, 2], p3)) - rotate(k1, T[:, 0], p1)
    t1, t2, t3 = sp5(p0, k1, p1, k2, p2, k3, p3)  # batched
    counts = []
    for i in range(N):

        def residual(t, i=i):
            x = p0[i] + rotate(k1, t[:, 0], p1[i])
            return x - rotate(k2, t[:, 1], p2[i] + rotate(k3, t[:, 2], p3[i]))

        def jacobian(t, i=i):
            y = p2[i] + rotate(k3, t[:, 2], p3[i])
            c1 = cross(k1, rotate(k1, t[:, 0], p1[i]))
            c2 = -cross(k2, rotate(k2, t[:, 1], y))
            c3 = -rotate(k2, t[:, 1], cross(k3, rotate(k3, t[:, 2], p3[i])))
            return np.stack([c1, c2, c3], -1)

        got = np.stack([t1[i], t2[i], t3[i]], -1)[np.isfinite(t1[i])]
        assert np.abs(residual(got)).max() < 1e-10
        assert np.abs(np.angle(np.exp(1j * (got - T[i])))).max(axis=-1).min() < 1e-9
        one = sp5(p0[i], k1, p1[i], k2, p2[i], k3, p3[i])
        np.testing.assert_allclose(one[0], t1[i], rtol=0, atol=1e-11)  # batched ~ single
        found = _distinct(_newton(residual, jacobian, grid))
        assert len(found) == len(got), i
        counts.append(len(got))
    assert {2, 4} <= set(counts)


def test_two_angles_tangent_double_root_is_one_solution_and_a_miss_none():
    # u2 = u1 / 2 + (s, 0): a circle of radius 1/2 about (s, 0) against the unit circle
    A = np.array([[-0.5, 0.0, 1.0, 0.0], [0.0, -0.5, 0.0, 1.0]])
    for s, count in ((0.5, 1), (0.5 + 1e-3, 2), (0.5 - 1e-3, 0), (1.5, 1), (1.6, 0)):
        t1, t2 = two_angles(A, np.array([s, 0.0]))
        assert _count(t1) == count, s
        ok = np.isfinite(t1)
        u1 = np.stack([np.cos(t1[ok]), np.sin(t1[ok])], -1)
        u2 = np.stack([np.cos(t2[ok]), np.sin(t2[ok])], -1)
        err = np.abs(u2 - 0.5 * u1 - [s, 0.0])
        assert (err < 1e-7).all()  # a double root: half the digits
    # u1 = u2: every angle solves it, one (t = 0) stands for them
    t1, t2 = two_angles(np.array([[1.0, 0, -1, 0], [0, 1, 0, -1]]), np.zeros(2))
    assert _count(t1) == 1 and t1[0] == 0.0 and abs(t2[0]) < 1e-15
