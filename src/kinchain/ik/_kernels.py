"""Compiled numerical IK: the report's clamped iteration (eq. 5) with three choices of M.

Per iteration, with the weighted residual r = w * e and Jacobian J_w = diag(w) J::

    e     = [p_t - p ;  R 2 log(q_e^* o q_t)]     position error (m) and rotation error (rad,
                                                  full angle, base frame; report IV-B)
    dls   : dq = J_w^T (J_w J_w^T + lambda I)^-1 r, lambda = s (E + lambda_min), E = r.r / 2
            (Levenberg-Marquardt with Sugihara's damping; a step that raises E is retried
            with s 10x larger, an accepted one divides s by 10 down to LAMBDA_FLOOR; joints on
            a limit that the step pushes outward are frozen and the step re-solved)
    pinv  : dq = eta J_w^+ r                      (lecture: theta <- theta + eta J^+ dx)
    transpose: dq = alpha J_w^T r, alpha = <r, J J^T r> / |J J^T r|^2   (Buss's line step)
    q     <- clamp(q + dq, lower, upper)          (report eq. (5))

Attempt 0 starts at q0; later attempts restart uniformly within the sampling bounds, from
a splitmix64 stream seeded by (seed, target index): results do not depend on threading.
An attempt stops early when 10 steps in a row (200 for the transpose) improve E by less
than 1e-4 (1e-10) relatively: stalled, at a joint limit if the last step was clamped.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from ._chain import _fk_into, _jacobian_core, _store

DLS, PINV, TRANSPOSE = 0, 1, 2
CONVERGED, BUDGET, STALLED, AT_LIMIT = 0, 1, 2, 3
LAMBDA_MIN = 1e-12
LAMBDA_FLOOR = 0.1  # lowest multiplier of the damping E + LAMBDA_MIN (measured: 0.1 best)
PINV_MU = 1e-12


@njit(cache=True)
def _splitmix(state: np.ndarray) -> float:
    """Next uniform double in [0, 1) of the splitmix64 stream in ``state[0]``."""
    state[0] += np.uint64(0x9E3779B97F4A7C15)
    z = state[0]
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return float(z >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def _rot_error(T: np.ndarray, Tt: np.ndarray, e: np.ndarray) -> None:
    """e[3:6] = R (2 phi u), phi u = log(q_e^* o q_t) of R_err = R^T R_t (Shepperd)."""
    m00 = T[0, 0] * Tt[0, 0] + T[1, 0] * Tt[1, 0] + T[2, 0] * Tt[2, 0]
    m01 = T[0, 0] * Tt[0, 1] + T[1, 0] * Tt[1, 1] + T[2, 0] * Tt[2, 1]
    m02 = T[0, 0] * Tt[0, 2] + T[1, 0] * Tt[1, 2] + T[2, 0] * Tt[2, 2]
    m10 = T[0, 1] * Tt[0, 0] + T[1, 1] * Tt[1, 0] + T[2, 1] * Tt[2, 0]
    m11 = T[0, 1] * Tt[0, 1] + T[1, 1] * Tt[1, 1] + T[2, 1] * Tt[2, 1]
    m12 = T[0, 1] * Tt[0, 2] + T[1, 1] * Tt[1, 2] + T[2, 1] * Tt[2, 2]
    m20 = T[0, 2] * Tt[0, 0] + T[1, 2] * Tt[1, 0] + T[2, 2] * Tt[2, 0]
    m21 = T[0, 2] * Tt[0, 1] + T[1, 2] * Tt[1, 1] + T[2, 2] * Tt[2, 1]
    m22 = T[0, 2] * Tt[0, 2] + T[1, 2] * Tt[1, 2] + T[2, 2] * Tt[2, 2]
    tr = m00 + m11 + m22
    if tr >= m00 and tr >= m11 and tr >= m22:
        w = 0.5 * np.sqrt(max(1.0 + tr, 0.0))
        f = 0.25 / w
        x, y, z = (m21 - m12) * f, (m02 - m20) * f, (m10 - m01) * f
    elif m00 >= m11 and m00 >= m22:
        x = 0.5 * np.sqrt(max(1.0 + 2 * m00 - tr, 0.0))
        f = 0.25 / x
        w, y, z = (m21 - m12) * f, (m01 + m10) * f, (m02 + m20) * f
    elif m11 >= m22:
        y = 0.5 * np.sqrt(max(1.0 + 2 * m11 - tr, 0.0))
        f = 0.25 / y
        w, x, z = (m02 - m20) * f, (m01 + m10) * f, (m12 + m21) * f
    else:
        z = 0.5 * np.sqrt(max(1.0 + 2 * m22 - tr, 0.0))
        f = 0.25 / z
        w, x, y = (m10 - m01) * f, (m02 + m20) * f, (m12 + m21) * f
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = np.sqrt(x * x + y * y + z * z)
    phi = np.arctan2(s, w)  # half angle
    k = 2.0 * phi / s if s > 1e-300 else 2.0
    bx, by, bz = k * x, k * y, k * z  # body-frame rotation vector (full angle)
    for r in range(3):
        e[3 + r] = T[r, 0] * bx + T[r, 1] * by + T[r, 2] * bz


@njit(cache=True)
def _residual(Tt, w, T, e, r) -> float:
    """From the pose T: e (unweighted error), r = w * e; return E = r.r / 2."""
    for i in range(3):
        e[i] = Tt[i, 3] - T[i, 3]
    _rot_error(T, Tt, e)
    E = 0.0
    for i in range(6):
        r[i] = w[i] * e[i]
        E += r[i] * r[i]
    return 0.5 * E


@njit(cache=True)
def _evaluate(params, q, Tt, w, T, tmp, axes, zero3, J, e, r) -> float:
    """One pass over the chain: J (1, 6, n) at q, T = fk(q), then the residual; E = r.r / 2."""
    _store(T, _jacobian_core(params, q, 0, q.shape[0], q.shape[0], zero3, False, J, 0, axes))
    return _residual(Tt, w, T, e, r)


@njit(cache=True)
def _errors(e: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """Position (m) and rotation (rad) error norms on the constrained axes (w != 0)."""
    p = 0.0
    a = 0.0
    for i in range(3):
        if w[i] != 0.0:
            p += e[i] * e[i]
        if w[3 + i] != 0.0:
            a += e[3 + i] * e[3 + i]
    return np.sqrt(p), np.sqrt(a)


@njit(cache=True)
def _solve_spd(A: np.ndarray, b: np.ndarray, k: int) -> None:
    """Solve A x = b in place (b <- x) for the leading k x k SPD block of A (Cholesky)."""
    for j in range(k):
        s = A[j, j]
        for p in range(j):
            s -= A[j, p] * A[j, p]
        if s <= 0.0:
            s = 1e-300
        d = np.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, k):
            t = A[i, j]
            for p in range(j):
                t -= A[i, p] * A[j, p]
            A[i, j] = t / d
    for i in range(k):
        t = b[i]
        for p in range(i):
            t -= A[i, p] * b[p]
        b[i] = t / A[i, i]
    for i in range(k - 1, -1, -1):
        t = b[i]
        for p in range(i + 1, k):
            t -= A[p, i] * b[p]
        b[i] = t / A[i, i]


@njit(cache=True)
def _solve_spd6(A: np.ndarray, b: np.ndarray) -> None:
    """:func:`_solve_spd` for the 6 x 6 case, with literal bounds (unrolled by LLVM); the
    diagonal of A keeps the reciprocal pivots. The hot path of every 6-D IK step."""
    for j in range(6):
        s = A[j, j]
        for p in range(j):
            s -= A[j, p] * A[j, p]
        inv = 1.0 / np.sqrt(s) if s > 0.0 else 1e150
        A[j, j] = inv
        for i in range(j + 1, 6):
            t = A[i, j]
            for p in range(j):
                t -= A[i, p] * A[j, p]
            A[i, j] = t * inv
    for i in range(6):
        t = b[i]
        for p in range(i):
            t -= A[i, p] * b[p]
        b[i] = t * A[i, i]
    for i in range(5, -1, -1):
        t = b[i]
        for p in range(i + 1, 6):
            t -= A[p, i] * b[p]
        b[i] = t * A[i, i]


@njit(cache=True)
def _damped_step(Jw, r, lam, A, y, dq) -> None:
    """dq = J^T (J J^T + lam I)^-1 r or, equal, (J^T J + lam I)^-1 J^T r.

    The 6 x 6 form is used when the chain has at least as many joints as constrained
    rows (rows of weight 0 are zero in J and r and drop out), the n x n form otherwise.
    """
    n = Jw.shape[1]
    rows = 0
    for i in range(6):
        if r[i] != 0.0 or Jw[i, 0] != 0.0:
            rows += 1
    if n >= rows:
        for i in range(6):
            for j in range(i + 1):
                s = 0.0
                for c in range(n):
                    s += Jw[i, c] * Jw[j, c]
                A[i, j] = s
                A[j, i] = s
            A[i, i] += lam
            y[i] = r[i]
        _solve_spd6(A, y)
        for c in range(n):
            s = 0.0
            for i in range(6):
                s += Jw[i, c] * y[i]
            dq[c] = s
    else:
        for i in range(n):
            for j in range(i + 1):
                s = 0.0
                for k in range(6):
                    s += Jw[k, i] * Jw[k, j]
                A[i, j] = s
                A[j, i] = s
            A[i, i] += lam
            s = 0.0
            for k in range(6):
                s += Jw[k, i] * r[k]
            y[i] = s
        _solve_spd(A, y, n)
        for c in range(n):
            dq[c] = y[c]


@njit(cache=True)
def _attempt(params, Tt, w, lower, upper, q, method, eta, tol_p, tol_r, max_iter, ws):
    """Iterate from q (in place) until converged, stalled or out of iterations.

    Returns (status, iterations, E). ``ws`` holds scratch buffers; the Jacobian, error and
    residual of the current and the candidate point live in two buffer sets that swap.
    """
    T, tmp, J, Jw, A, e, r, y, dq, qn, axes, zero3, J2, e2, r2 = ws
    n = q.shape[0]
    E = _evaluate(params, q, Tt, w, T, tmp, axes, zero3, J, e, r)
    lam_scale = LAMBDA_FLOOR
    slow = 0
    clamped = False
    for it in range(max_iter):
        pe, re = _errors(e, w)
        if pe <= tol_p and re <= tol_r:
            return CONVERGED, it, E
        if slow >= (200 if method == TRANSPOSE else 10):
            return (AT_LIMIT if clamped else STALLED), it, E
        for i in range(6):
            for c in range(n):
                Jw[i, c] = w[i] * J[0, i, c]
        if method == TRANSPOSE:
            # g = J^T r, u = J g; alpha = <r, u> / <u, u>  (Buss's step)
            for c in range(n):
                s = 0.0
                for i in range(6):
                    s += Jw[i, c] * r[i]
                dq[c] = s
            num = 0.0
            den = 0.0
            for i in range(6):
                u = 0.0
                for c in range(n):
                    u += Jw[i, c] * dq[c]
                num += r[i] * u
                den += u * u
            alpha = num / den if den > 0.0 else 0.0
            for c in range(n):
                dq[c] *= alpha
        elif method == PINV:
            _damped_step(Jw, r, PINV_MU, A, y, dq)
            for c in range(n):
                dq[c] *= eta
        else:
            lam = lam_scale * (E + LAMBDA_MIN)
            _damped_step(Jw, r, lam, A, y, dq)
            # active set: joints resting on a limit that the step pushes further out are
            # frozen (their columns removed) and the step is solved again for the others
            blocked = False
            for c in range(n):
                if (q[c] <= lower[c] and dq[c] < 0.0) or (q[c] >= upper[c] and dq[c] > 0.0):
                    blocked = True
                    for i in range(6):
                        Jw[i, c] = 0.0
            if blocked:
                _damped_step(Jw, r, lam, A, y, dq)
        clamped = False
        step = 0.0
        for c in range(n):
            v = q[c] + dq[c]
            if v < lower[c]:
                v = lower[c]
                clamped = True
            elif v > upper[c]:
                v = upper[c]
                clamped = True
            qn[c] = v
            step += (v - q[c]) ** 2
        En = _evaluate(params, qn, Tt, w, T, tmp, axes, zero3, J2, e2, r2)
        if method == DLS and En > E:
            lam_scale *= 10.0
            if lam_scale > 1e8:
                return (AT_LIMIT if clamped else STALLED), it + 1, E
            continue  # J, e, r still describe q
        if method == DLS:
            lam_scale = max(lam_scale * 0.1, LAMBDA_FLOOR)
        # progress below 1e-4 per step counts as slow (1e-10 for the transpose, whose linear
        # convergence is legitimately slow on ill-conditioned Jacobians)
        rel = 1e-10 if method == TRANSPOSE else 1e-4
        slow = slow + 1 if (En > E * (1.0 - rel) or step < 1e-28) else 0
        for c in range(n):
            q[c] = qn[c]
        J, J2 = J2, J
        e, e2 = e2, e
        r, r2 = r2, r
        E = En
    pe, re = _errors(e, w)
    if pe <= tol_p and re <= tol_r:
        return CONVERGED, max_iter, E
    return BUDGET, max_iter, E


@njit(cache=True)
def _workspace(n):
    return (
        np.empty((4, 4)),
        np.empty((4, 4)),
        np.empty((1, 6, n)),
        np.empty((6, n)),
        np.empty((max(n, 6), max(n, 6))),
        np.empty(6),
        np.empty(6),
        np.empty(max(n, 6)),
        np.empty(n),
        np.empty(n),
        np.empty((n, 6)),
        np.zeros(3),
        np.empty((1, 6, n)),
        np.empty(6),
        np.empty(6),
    )


@njit(cache=True)
def _posture(params, Tt, w, lower, upper, q, posture, gain, tol_p, tol_r, ws, qbest) -> int:
    """Null-space descent toward ``posture``; a move is kept only if the target stays met.

    Each pass moves by dq = N gain (posture - q), N = I - J^+ J, then re-converges the
    primary task with a few DLS steps; it is accepted only when the primary errors stay
    within tolerance and the distance to the posture drops. Returns the iterations used.
    """
    T, tmp, J, Jw, A, e, r, y, dq, qn, axes, zero3, J2, e2, r2 = ws
    n = q.shape[0]
    used = 0
    for c in range(n):
        qbest[c] = q[c]
    for _ in range(30):
        _jacobian_core(params, qbest, 0, n, n, zero3, False, J, 0, axes)
        for i in range(6):
            for c in range(n):
                Jw[i, c] = w[i] * J[0, i, c]
        d = np.empty(n)
        for c in range(n):
            d[c] = gain * (posture[c] - qbest[c])
        # J d, then dq = d - J^+ (J d)
        jd = np.empty(6)
        for i in range(6):
            s = 0.0
            for c in range(n):
                s += Jw[i, c] * d[c]
            jd[i] = s
        _damped_step(Jw, jd, PINV_MU, A, y, dq)
        for c in range(n):
            q[c] = min(max(qbest[c] + d[c] - dq[c], lower[c]), upper[c])
        status, it, E = _attempt(params, Tt, w, lower, upper, q, DLS, 1.0, tol_p, tol_r, 10, ws)
        used += it + 1
        old = 0.0
        new = 0.0
        for c in range(n):
            old += (qbest[c] - posture[c]) ** 2
            new += (q[c] - posture[c]) ** 2
        if status != CONVERGED or new >= old * (1.0 - 1e-6):
            break
        for c in range(n):
            qbest[c] = q[c]
    for c in range(n):
        q[c] = qbest[c]
    return used


@njit(cache=True)
def _solve_one(
    params,
    Tt,
    w,
    lower,
    upper,
    slo,
    shi,
    q0,
    method,
    eta,
    tol_p,
    tol_r,
    max_iter,
    restarts,
    seed,
    index,
    posture,
    gain,
    use_posture,
    q_out,
):
    n = q0.shape[0]
    ws = _workspace(n)
    state = np.empty(1, dtype=np.uint64)
    state[0] = np.uint64(seed) * np.uint64(0xD1B54A32D192ED03) + np.uint64(index)
    q = np.empty(n)
    best_E = np.inf
    best_status = STALLED  # until an attempt converges (E may be inf or NaN throughout)
    total = 0
    for c in range(n):
        q_out[c] = min(max(q0[c], lower[c]), upper[c])
    for attempt in range(restarts + 1):
        for c in range(n):
            if attempt == 0:
                q[c] = min(max(q0[c], lower[c]), upper[c])
            else:
                q[c] = slo[c] + (shi[c] - slo[c]) * _splitmix(state)
        status, it, E = _attempt(
            params, Tt, w, lower, upper, q, method, eta, tol_p, tol_r, max_iter, ws
        )
        total += it
        if status == CONVERGED or E < best_E:
            best_E = E
            best_status = status
            for c in range(n):
                q_out[c] = q[c]
        if status == CONVERGED:
            break
    if best_status == CONVERGED and use_posture:
        total += _posture(
            params, Tt, w, lower, upper, q_out, posture, gain, tol_p, tol_r, ws, np.empty(n)
        )
    T, tmp, J, Jw, A, e, r, y, dq, qn, axes, zero3, J2, e2, r2 = ws
    _fk_into(params, q_out, T)
    _residual(Tt, w, T, e, r)
    pe, re = _errors(e, w)
    if not (pe <= tol_p and re <= tol_r):  # the returned joints decide, never the bookkeeping
        if best_status == CONVERGED:
            best_status = STALLED
    return best_status, total, pe, re


@njit(cache=True)
def _solve_k(k, params, targets, weights, lower, upper, slo, shi, q0s, opts, seed, posture, out):
    """Solve target k into row k of the outputs ``out = (q, status, iters, perr, rerr)``.

    ``opts`` = [method, eta, tol_p, tol_r, max_iter, restarts, posture gain, use posture].
    """
    q_out, status, iters, perr, rerr = out
    s, it, pe, re = _solve_one(
        params, targets[k], weights[k], lower, upper, slo, shi, q0s[k], int(opts[0]), opts[1],
        opts[2], opts[3], int(opts[4]), int(opts[5]), seed, k, posture, opts[6],
        opts[7] != 0.0, q_out[k],
    )  # fmt: skip
    status[k] = s
    iters[k] = it
    perr[k] = pe
    rerr[k] = re


@njit(cache=True)
def _outputs(N, n):
    return (
        np.empty((N, n)),
        np.empty(N, dtype=np.int64),
        np.empty(N, dtype=np.int64),
        np.empty(N),
        np.empty(N),
    )


@njit(cache=True, parallel=True)
def solve_many(params, targets, weights, lower, upper, slo, shi, q0s, opts, seed, posture):
    """Solve N targets (N, 4, 4) with weights (N, 6) and starts (N, n), in parallel.

    Call it under ``numba.parallel_chunksize(small)``: hard targets cluster (unreachable
    ones side by side), and static scheduling would give them all to one thread.
    """
    out = _outputs(targets.shape[0], q0s.shape[1])
    for k in prange(targets.shape[0]):
        _solve_k(k, params, targets, weights, lower, upper, slo, shi, q0s, opts, seed, posture, out)
    return out


@njit(cache=True)
def solve_few(params, targets, weights, lower, upper, slo, shi, q0s, opts, seed, posture):
    """:func:`solve_many` on one thread, for a few targets (no parallel start-up cost)."""
    out = _outputs(targets.shape[0], q0s.shape[1])
    for k in range(targets.shape[0]):
        _solve_k(k, params, targets, weights, lower, upper, slo, shi, q0s, opts, seed, posture, out)
    return out
