"""The numpy transcription of the 1-D search of ``search_1d.c`` (:mod:`kinchain.ik.search_1d`
states its steps): the oracle the tests hold the kernel to, batched over targets x samples.

``search_1d_branches(form, poses)``: every branch ``(N, MAX_BRANCHES, 6)`` of a
:class:`kinchain.ik.six_joint_1d.Search1D` form, NaN-padded, as the kernel's
``form.branches(poses)`` finds them.
"""

from __future__ import annotations

import numpy as np

from kinchain.chain import Chain
from kinchain.ik import search, six_joint
from kinchain.ik.search_1d import (
    GRID,
    ISLAND_RATIO,
    ISLAND_REACH,
    ISLAND_STEPS,
    MATCH_TOL,
    NEWTON_NEAR,
    NEWTON_STEPS,
    PROBE_RATIO,
    PROBE_STEPS,
    PROBE_SWING,
    REFINE_STEPS,
    SPLITS,
    SUB,
    Data,
    Problem,
)
from kinchain.rotations import wrap_angle


def search_1d_branches(form, poses: np.ndarray) -> np.ndarray:
    """The same search as ``form.branches(poses)`` (the compiled one), in numpy."""
    return roots(form.problem, form.chain, form.scale, poses)


def _gap(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The largest wrapped difference of two angle vectors over the last axis, inf for NaN."""
    d = np.abs(wrap_angle(a - b)).max(axis=-1)
    return np.where(np.isnan(d), np.inf, d)


def _take(data: Data, idx: np.ndarray) -> Data:
    return {k: v[idx] for k, v in data.items()}


def _nearest(
    problem: Problem, data: Data, t: np.ndarray, guess: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e, P, found) of the slot at ``t`` ``(M,)`` nearest ``guess`` ``(M, k)``."""
    e, P, _ = problem.errors(data, t)  # (M, S), (M, S, k)
    d = _gap(P, guess[:, None])
    s = np.argmin(d, axis=-1)
    rows = np.arange(len(t))
    return e[rows, s], P[rows, s], d[rows, s] <= MATCH_TOL


def _refine(
    problem: Problem, data: Data, br: tuple[np.ndarray, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Regula falsi (Illinois) on the brackets ``(n, lo, hi, e_lo, e_hi, P_lo, P_hi)``:
    ``(t, P)`` of each bracket's end with the smaller ``|e|``."""
    n, lo, hi, e_lo, e_hi, P_lo, P_hi = (np.array(x, dtype=float) for x in br)
    n = n.astype(np.intp)
    sub = _take(data, n)
    side = np.zeros(len(n))  # the end moved last: -1 lo, +1 hi
    for _ in range(REFINE_STEPS):
        den = e_hi - e_lo
        w = np.where(den != 0, -e_lo / np.where(den != 0, den, 1.0), 0.5)
        w = np.clip(w, 0.0, 1.0)
        t = lo + w * (hi - lo)
        guess = P_lo + w[:, None] * wrap_angle(P_hi - P_lo)
        e, P, found = _nearest(problem, sub, t, guess)
        low = found & (np.sign(e) == np.sign(e_lo))
        high = found & ~low
        e_hi = np.where(low & (side < 0), 0.5 * e_hi, e_hi)  # Illinois: the stuck end halved
        e_lo = np.where(high & (side > 0), 0.5 * e_lo, e_lo)
        lo, e_lo = np.where(low, t, lo), np.where(low, e, e_lo)
        hi, e_hi = np.where(high, t, hi), np.where(high, e, e_hi)
        P_lo, P_hi = np.where(low[:, None], P, P_lo), np.where(high[:, None], P, P_hi)
        side = np.where(low, -1.0, np.where(high, 1.0, side))
    # the halved ends' errors are not their values: the end at the last sample is the root's
    at_hi = side > 0
    return np.where(at_hi, hi, lo), np.where(at_hi[:, None], P_hi, P_lo)


def roots(problem: Problem, chain: Chain, scale: float, poses: np.ndarray) -> np.ndarray:
    """Every answer found for ``poses`` ``(N, 4, 4)``: ``(N, MAX_BRANCHES, 6)``, NaN-padded."""
    N = len(poses)
    data = problem.targets(poses)
    step = 2 * np.pi / GRID
    rows = np.arange(N)  # the grid over [-pi, pi + step]: the minima at -pi have neighbours
    t = np.tile(-np.pi + step * np.arange(GRID + 2), (N, 1))
    brackets: list[list[np.ndarray]] = []
    seeds: list[tuple[np.ndarray, ...]] = []
    with np.errstate(invalid="ignore", divide="ignore"):
        for level in range(SPLITS + 1):
            br, sd, ends, split, islands = _scan(problem, data, rows, t, level > 0, level < SPLITS)
            brackets += br
            seeds.append(sd)
            if level == SPLITS or not (len(split[0]) or len(islands[0])):
                seeds.append(ends)  # the last samples before branches end: Newton seeds
                break
            t = np.concatenate([_subdivided(t, *split), islands[1]])
            rows = np.concatenate([rows[split[0]], rows[islands[0]]])
        flat = tuple(np.concatenate(x) for x in zip(*brackets))
        t, P = _refine(problem, data, flat)
        n = np.concatenate([flat[0].astype(np.intp)] + [x[0] for x in seeds])
        t = np.concatenate([t] + [x[1] for x in seeds])
        P = np.concatenate([P] + [x[2] for x in seeds])
        q = problem.complete(_take(data, n), t, P)  # (M, 6)
    return finish(chain, scale, poses, n, q)


def finish(
    chain: Chain, scale: float, poses: np.ndarray, n: np.ndarray, q: np.ndarray
) -> np.ndarray:
    """The candidates ``q`` ``(M, 6)`` of targets ``n`` ``(M,)`` wrapped, polished by Newton
    steps, FK-checked and merged: ``(N, MAX_BRANCHES, 6)``."""
    q = wrap_angle(q)
    with np.errstate(invalid="ignore"):
        q = six_joint.exact(chain, scale, poses[n], q[:, None], NEWTON_NEAR, NEWTON_STEPS)
    return _merged(len(poses), n, q[:, 0])


def _subdivided(t: np.ndarray, m: np.ndarray, k: np.ndarray) -> np.ndarray:
    """The samples ``(len(m), SUB + 5)`` of the intervals ``k`` of rows ``m`` of ``t`` cut in
    ``SUB``, with one step of the cut beyond each end and the samples before and after
    them (else two steps of the cut beyond): a minimum at either end has neighbours on both
    sides, the near one and the far one."""
    K = t.shape[1]
    step = (t[m, k + 1] - t[m, k]) / SUB
    out = t[m, k, None] + step[:, None] * np.arange(-2, SUB + 3)
    out[:, 0] = np.where(k >= 1, t[m, np.maximum(k - 1, 0)], out[:, 0])
    out[:, -1] = np.where(k + 2 < K, t[m, np.minimum(k + 2, K - 1)], out[:, -1])
    return out


def _scan(
    problem: Problem, data: Data, rows: np.ndarray, t: np.ndarray, padded: bool, follow: bool
) -> tuple[list[list[np.ndarray]], tuple[np.ndarray, ...], tuple[np.ndarray, ...], tuple,
           tuple[np.ndarray, np.ndarray]]:  # fmt: skip
    """One pass over the samples ``t`` ``(M, K)`` of targets ``rows`` ``(M,)`` (``padded``:
    the first and last two intervals lie outside the interval subdivided: their sign
    changes count, but their branch ends are another interval's): (brackets (n, lo, hi,
    e_lo, e_hi, P_lo, P_hi), tangency seeds (n, t, P), the seeds of the branches that end
    (n, t, P), the intervals to subdivide (m, k), the islands found where ``follow`` (m,
    samples (len(m), SUB + 5)))."""
    E, P, near = problem.errors(_take(data, rows[:, None]), t)  # (M, K, S), (M, K, S, k)
    d = _gap(P[:, :-1, :, None], P[:, 1:, None, :])  # (M, K - 1, S, S)
    order = np.argsort(d, axis=-1)
    nxt = order[..., 0]
    best = np.take_along_axis(d, nxt[..., None], -1)[..., 0]
    second = np.take_along_axis(d, order[..., 1:2], -1)[..., 0]
    linked = (best <= MATCH_TOL) & (second > 2 * best)  # a clear continuation
    e_next = np.take_along_axis(E[:, 1:], nxt, -1)
    P_next = np.take_along_axis(P[:, 1:], nxt[..., None], -2)
    finite = np.isfinite(E)
    has_prev = np.zeros_like(finite)
    m, g, s = np.nonzero(linked)
    has_prev[m, g + 1, nxt[m, g, s]] = True
    inside = np.ones(t.shape[1] - 1, dtype=bool)
    inside[[0, 1, -2, -1]] = not padded
    inside = inside[None, :, None]
    end, begin = finite[:, :-1] & ~linked & inside, finite[:, 1:] & ~has_prev[:, 1:] & inside
    pair_e, pair_b = _pairs(end, E[:, :-1]), _pairs(begin, E[:, 1:])
    split = np.nonzero(end.any(axis=-1) | begin.any(axis=-1))
    m, g, s = np.nonzero(linked & (np.sign(E[:, :-1]) != np.sign(e_next)))
    br = [[rows[m], t[m, g], t[m, g + 1], E[m, g, s], e_next[m, g, s], P[m, g, s],
           P_next[m, g, s]]]  # fmt: skip
    probe, touch = _minima(problem, data, rows, t, E, P, nxt, linked, e_next, P_next)
    m, g, s = np.nonzero(pair_e)
    m2, g2, s2 = np.nonzero(pair_b)
    ends = (
        np.concatenate([rows[m], rows[m2]]),
        np.concatenate([t[m, g], t[m2, g2 + 1]]),
        np.concatenate([P[m, g, s], P[m2, g2 + 1, s2]]),
    )
    islands = (
        _islands(problem, data, rows, t, finite.sum(axis=-1), near)
        if follow
        else (np.zeros(0, np.intp), np.zeros((0, SUB + 5)))
    )
    return br + [probe], touch, ends, split, islands


def _islands(
    problem: Problem, data: Data, rows: np.ndarray, t: np.ndarray, count: np.ndarray,
    near: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Where new branches may appear between samples: a local minimum of ``g = near^2``
    (``count`` ``(M, K)`` slots the same there and at both neighbours) within
    ``ISLAND_RATIO`` times its larger change to a neighbour of 0. ``near`` goes to 0 like
    the square root of the distance to where a complex pair of the quartic turns real, so
    ``g`` falls about linearly there, a "V" whose tip may hold an island of new branches
    narrower than the samples; up to ``ISLAND_STEPS`` samples, each ``ISLAND_REACH`` times
    as far from the least sample as the arm on the far side meets 0 (5 % inside the
    bracket at most), bracketing the minimum, until one has another count of slots.
    Returns (the index into ``rows`` of each found, its samples
    (n, SUB + 5): the bracket cut in ``SUB``, the sample nearest the one found replaced by
    it, with two more each side, as :func:`_subdivided` lays them out)."""
    g = near * near
    c, gm, g0, gp = count[:, 1:-1], g[:, :-2], g[:, 1:-1], g[:, 2:]
    with np.errstate(invalid="ignore"):
        swing = np.maximum(gm - g0, gp - g0)
        low = (count[:, :-2] == c) & (count[:, 2:] == c) & np.isfinite(gm + g0 + gp)
        low &= (g0 <= gm) & (g0 <= gp) & (g0 <= ISLAND_RATIO * swing)
    m, j = np.nonzero(low)
    j = j + 1
    tm, t0, tp = t[m, j - 1], t[m, j], t[m, j + 1]
    gm, g0, gp, c0 = g[m, j - 1], g[m, j], g[m, j + 1], count[m, j]
    sub = _take(data, rows[m])
    found = np.zeros(len(m), dtype=bool)
    at = t0.copy()
    active = np.ones(len(m), dtype=bool)
    for _ in range(ISLAND_STEPS):
        if not active.any():
            break
        right = gp < gm  # the minimum lies on the side of the lower neighbour
        with np.errstate(divide="ignore", invalid="ignore"):
            xr = t0 + ISLAND_REACH * (t0 - tm) * g0 / (gm - g0)  # past the left arm's zero
            xl = t0 - ISLAND_REACH * (tp - t0) * g0 / (gp - g0)  # past the right arm's zero
        xr = np.clip(np.where(np.isnan(xr) | (xr > tp), tp, xr), t0 + 0.05 * (tp - t0),
                     tp - 0.05 * (tp - t0))  # fmt: skip
        xl = np.clip(np.where(np.isnan(xl) | (xl < tm), tm, xl), tm + 0.05 * (t0 - tm),
                     t0 - 0.05 * (t0 - tm))  # fmt: skip
        x = np.where(right, xr, xl)
        e, _, nx = problem.errors(sub, x)
        cx, gx = np.isfinite(e).sum(axis=-1), nx * nx
        hit = active & (cx != c0)
        found |= hit
        at = np.where(hit, x, at)
        active &= ~hit
        better = active & (gx < g0)
        worse = active & ~better
        up = x > t0
        tm, gm = np.where(better & up, t0, tm), np.where(better & up, g0, gm)
        tp, gp = np.where(better & ~up, t0, tp), np.where(better & ~up, g0, gp)
        t0, g0 = np.where(better, x, t0), np.where(better, gx, g0)
        tp, gp = np.where(worse & up, x, tp), np.where(worse & up, gx, gp)
        tm, gm = np.where(worse & ~up, x, tm), np.where(worse & ~up, gx, gm)
    m, tm, tp, at = m[found], tm[found], tp[found], at[found]
    step = (tp - tm) / SUB
    out = tm[:, None] + step[:, None] * np.arange(-2, SUB + 3)
    i = np.clip(np.rint((at - tm) / step), 1, SUB - 1).astype(np.intp) + 2
    out[np.arange(len(m)), i] = at
    return m, out


def _pairs(end: np.ndarray, E: np.ndarray) -> np.ndarray:
    """The branches that end (or begin) at a sample ``end`` ``(M, K, S)`` where another one
    that ends there has the other sign of ``e``: the two join between the samples, and a
    zero lies on the way."""
    pos = (end & (E > 0)).any(axis=-1, keepdims=True)
    neg = (end & (E < 0)).any(axis=-1, keepdims=True)
    return end & pos & neg


def _minima(
    problem: Problem, data: Data, rows: np.ndarray, t: np.ndarray, E: np.ndarray,
    P: np.ndarray, nxt: np.ndarray, linked: np.ndarray, e_next: np.ndarray,
    P_next: np.ndarray,
) -> tuple[list[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]:  # fmt: skip
    """The near-zero minima of ``|e|`` along the branches, probed at their parabola's vertex:
    (the brackets a sign change there gives, the tangency seeds (n, t, P))."""
    M, K, S = E.shape
    prev = np.full((M, K, S), -1)
    m, g, s = np.nonzero(linked)
    prev[m, g + 1, nxt[m, g, s]] = s
    inner = np.zeros((M, K, S), dtype=bool)
    inner[:, 1:-1] = linked[:, 1:]
    m, g, s = np.nonzero(inner & (prev >= 0))
    sp_ = prev[m, g, s]
    e_m, e_0, e_p = E[m, g - 1, sp_], E[m, g, s], e_next[m, g, s]
    same = (np.sign(e_m) == np.sign(e_0)) & (np.sign(e_p) == np.sign(e_0))
    low = same & (np.abs(e_0) <= np.abs(e_m)) & (np.abs(e_0) <= np.abs(e_p))
    near = low & _near_zero(t[m, g - 1] - t[m, g], t[m, g + 1] - t[m, g], e_m, e_0, e_p)
    m, g, s, sp_ = m[near], g[near], s[near], sp_[near]
    three = (
        t[m, g - 1], E[m, g - 1, sp_], P[m, g - 1, sp_], t[m, g], E[m, g, s], P[m, g, s],
        t[m, g + 1], e_next[m, g, s], P_next[m, g, s],
    )  # fmt: skip
    return _probe(problem, data, rows[m], three)


def _near_zero(
    dm: np.ndarray, dp: np.ndarray, e_m: np.ndarray, e_0: np.ndarray, e_p: np.ndarray
) -> np.ndarray:
    """Whether the parabola ``e_0 + b x + a x^2`` through ``(dm, e_m), (0, e_0), (dp, e_p)``
    reaches the other sign, or comes within ``PROBE_RATIO |e_0|`` of 0, at its vertex."""
    with np.errstate(divide="ignore", invalid="ignore"):
        sm, sp_ = (e_m - e_0) / dm, (e_p - e_0) / dp
        a = (sm - sp_) / (dm - dp)
        b = sm - a * dm
        vertex = e_0 - b * b / (4 * a)
    swing = np.maximum(np.abs(e_m - e_0), np.abs(e_p - e_0))
    return (a != 0) & (
        (np.sign(vertex) != np.sign(e_0))
        | (np.abs(vertex) <= PROBE_RATIO * np.abs(e_0))
        | (np.abs(e_0) <= PROBE_SWING * swing)
    )


def _probe(
    problem: Problem, data: Data, n: np.ndarray, three: tuple[np.ndarray, ...]
) -> tuple[list[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Successive parabolic interpolation on ``e`` along each branch from three samples
    ``(t, e, P)`` of one sign, the middle one the least ``|e|`` (up to ``PROBE_STEPS``
    vertices): a vertex of the other sign gives two brackets (between it and the samples on
    either side); else the least ``|e|`` found is a tangency seed (n, t, P)."""
    tm, em, Pm, t0, e0, P0, tp, ep, Pp = (np.array(x) for x in three)
    sign = np.sign(e0)
    active = np.ones(len(n), dtype=bool)
    brackets: list[list[np.ndarray]] = []
    sub = _take(data, n)
    split_any = np.zeros(len(n), dtype=bool)
    for _ in range(PROBE_STEPS):
        u, w = (t0 - tm) * (e0 - ep), (t0 - tp) * (e0 - em)
        den = u - w
        ok = active & (den != 0)
        den = np.where(ok, den, 1.0)
        tv = t0 - 0.5 * ((t0 - tm) * u - (t0 - tp) * w) / den
        tv = np.where(ok, np.clip(tv, np.minimum(tm, tp), np.maximum(tm, tp)), t0)
        right = tv > t0
        t_side, P_side, e_side = (
            np.where(right, tp, tm),
            np.where(right[:, None], Pp, Pm),
            (np.where(right, ep, em)),
        )
        span = np.where(t_side != t0, t_side - t0, 1.0)
        frac = np.clip((tv - t0) / span, 0.0, 1.0)
        guess = P0 + frac[:, None] * wrap_angle(P_side - P0)
        ev, Pv, found = _nearest(problem, sub, tv, guess)
        ok &= found
        split = ok & (np.sign(ev) != sign)
        k = split
        brackets.append([np.concatenate([n[k], n[k]]), np.concatenate([t0[k], tv[k]]),
                         np.concatenate([tv[k], t_side[k]]), np.concatenate([e0[k], ev[k]]),
                         np.concatenate([ev[k], e_side[k]]), np.concatenate([P0[k], Pv[k]]),
                         np.concatenate([Pv[k], P_side[k]])])  # fmt: skip
        better = ok & ~split & (np.abs(ev) < np.abs(e0))
        worse = ok & ~split & ~better
        # a better vertex is the new middle, the old middle its bound on the other side
        mr, ml = better & right, better & ~right
        tm, em, Pm = (np.where(mr, t0, tm), np.where(mr, e0, em), np.where(mr[:, None], P0, Pm))
        tp, ep, Pp = (np.where(ml, t0, tp), np.where(ml, e0, ep), np.where(ml[:, None], P0, Pp))
        # a worse vertex is the new bound on its side
        wr, wl = worse & right, worse & ~right
        tp, ep, Pp = (np.where(wr, tv, tp), np.where(wr, ev, ep), np.where(wr[:, None], Pv, Pp))
        tm, em, Pm = (np.where(wl, tv, tm), np.where(wl, ev, em), np.where(wl[:, None], Pv, Pm))
        t0, e0, P0 = (np.where(better, tv, t0), np.where(better, ev, e0),
                      np.where(better[:, None], Pv, P0))  # fmt: skip
        active = ok & ~split
        split_any |= split
    out = (
        [np.concatenate(x) for x in zip(*brackets)]
        if brackets
        else [np.zeros(0, np.intp), *(np.zeros(0),) * 4, *(np.zeros((0, P0.shape[-1])),) * 2]
    )
    touch = ~split_any
    return out, (n[touch], t0[touch], P0[touch])


def _merged(N: int, n: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The distinct exact answers ``q`` ``(M, 6)`` of targets ``n`` ``(M,)``, per target:
    ``(N, MAX_BRANCHES, 6)``."""
    ok = np.isfinite(q).all(axis=-1)
    n, q = n[ok], q[ok]
    order = np.argsort(n, kind="stable")
    n, q = n[order], q[order]
    counts = np.bincount(n, minlength=N)
    width = max(1, int(counts.max(initial=0)))
    rank = np.arange(len(n)) - (np.cumsum(counts) - counts)[n]
    padded = np.zeros((N, width, 6))
    filled = np.zeros((N, width), dtype=bool)
    padded[n, rank], filled[n, rank] = q, True
    return search._clustered(padded, filled)
