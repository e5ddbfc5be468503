/* Second-order kinematics of the end effector (the tool point): the Hessian of the geometric
 * Jacobian, its time derivative along joint velocities, and the gradient of Yoshikawa's
 * manipulability. Driven in batches by kinematics.c (chain_batch); Python in
 * py/bind_kinematics.c.
 *
 * The math, from the Jacobian J (6, n) of jacobian_lanes alone (base frame, rows [v; omega],
 * column i = [v_i; w_i]; a_i = w_i: the axis z_i of a revolute joint, 0 of a prismatic one).
 * Turning joint k (revolute) rotates everything after it about its axis; sliding it
 * (prismatic) translates it. Column i is made of free vectors of the links after joint i (z_i,
 * and v_i = z_i x (p - o_i) or z_i), so for k <= i it turns with joint k; for k > i its axis
 * stays and only the tool point p moves, by v_k:
 *
 *   dJ_i/dq_k = [a_k x v_i; a_k x w_i]   (k <= i),   [w_i x v_k; 0]   (k > i).
 *
 * (For k <= i, a_k x (z_i x d) = (a_k x z_i) x d + z_i x (a_k x d) is the rate of both
 * factors of a revolute column; a_k = 0 for a prismatic joint k.) Both are one bilinear rate
 * of column i: along a direction c (n,) of the joints,
 *
 *   dJ_i = [T_i x v_i + w_i x S_i; T_i x w_i],  T_i = sum_{k <= i} c_k a_k (the turn),
 *                                               S_i = sum_{k > i} c_k v_k (the slide)
 *
 * (column_rate, the one place of the formula): c = e_k gives the Hessian H[k] = dJ/dq_k
 * (T_i = a_k for i >= k, else 0; S_i = v_k for i < k, else 0), c = qd gives J_dot = sum_k
 * H[k] qd_k in O(n) per column. Every quantity is computed for LANES configurations at once
 * (the Jacobian of jacobian_lanes put lane-major), so that the loops over the lanes
 * vectorise.
 *
 * Manipulability m = sqrt(det A), A = J J^T (6 x 6) for n >= 6, A = J^T J (n x n) for n < 6
 * (kinchain.measures.manipulability: the product of the singular values). Its gradient
 * dm/dq_k = m tr(A^-1 dA_k) / 2 = m <X, H[k]> (Frobenius), X = A^-1 J for n >= 6 and
 * X = J A^-1 for n < 6 (both are pinv(J)^T at full rank), contracted with H[k] in O(n) (see
 * manipulability_gradient_lanes). A by the LDL^T of chain.h; where
 * a pivot is at most MANIP_SINGULAR times A's largest diagonal entry (sigma_min / sigma_max
 * <= 1e-7: a singularity within rounding), m is there at its minimum 0, which is not
 * differentiable, and the gradient returned is 0 (a member of its generalised gradient).
 */
#include "kinchain.h"

#define MANIP_SINGULAR 1e-14

/* Row r, column i of the Jacobian of the lanes, lane-major: JL(r, i)[b] is lane b's. */
#define JL(r, i) (Jl + ((ptrdiff_t)(r) * n + (i)) * LANES)

/* o = the rate of column i of the lanes' Jacobian Jl (6, n, LANES): [T x v_i + w_i x S;
 * T x w_i] for the turn T (3 rows of LANES, ts apart; NULL: 0) and the slide S (likewise). */
INLINE void column_rate(const double *restrict Jl, int n, int i, const double *T, ptrdiff_t ts,
                        const double *S, ptrdiff_t ss, double o[restrict 6][LANES], int W)
{
    const double *vx = JL(0, i), *vy = JL(1, i), *vz = JL(2, i);
    const double *wx = JL(3, i), *wy = JL(4, i), *wz = JL(5, i);
    for (int b = 0; b < W; b++) {
        double o0 = 0.0, o1 = 0.0, o2 = 0.0, o3 = 0.0, o4 = 0.0, o5 = 0.0;
        if (T) {
            const double tx = T[b], ty = T[ts + b], tz = T[2 * ts + b];
            o0 = ty * vz[b] - tz * vy[b];
            o1 = tz * vx[b] - tx * vz[b];
            o2 = tx * vy[b] - ty * vx[b];
            o3 = ty * wz[b] - tz * wy[b];
            o4 = tz * wx[b] - tx * wz[b];
            o5 = tx * wy[b] - ty * wx[b];
        }
        if (S) {
            const double sx = S[b], sy = S[ss + b], sz = S[2 * ss + b];
            o0 += wy[b] * sz - wz[b] * sy;
            o1 += wz[b] * sx - wx[b] * sz;
            o2 += wx[b] * sy - wy[b] * sx;
        }
        o[0][b] = o0;
        o[1][b] = o1;
        o[2][b] = o2;
        o[3][b] = o3;
        o[4][b] = o4;
        o[5][b] = o5;
    }
}

/* o = H[k]'s column i of the lanes: the rate along e_k (turn a_k for k <= i, else slide v_k) */
INLINE void hessian_column(const double *restrict Jl, int n, int k, int i,
                           double o[restrict 6][LANES], int W)
{
    const ptrdiff_t row = (ptrdiff_t)n * LANES;
    if (k <= i)
        column_rate(Jl, n, i, JL(3, k), row, NULL, 0, o, W);
    else
        column_rate(Jl, n, i, NULL, 0, JL(0, k), row, o, W);
}

/* J_dot of the lanes along qd (W, n) into out (W, 6, n); work: 3 n LANES doubles. */
INLINE void jacobian_dot_lanes(const double *restrict Jl, int n, const double *restrict qd,
                               double *restrict work, double *restrict out, int W)
{
    double s[3][LANES] = {{0.0}}, o[6][LANES];
    for (int i = n - 1; i >= 0; i--) { /* work[i] = V_i, the slide of the later joints */
        double *V = work + 3 * LANES * i;
        for (int r = 0; r < 3; r++) {
            const double *v = JL(r, i);
            for (int b = 0; b < W; b++) {
                V[r * LANES + b] = s[r][b];
                s[r][b] += qd[b * n + i] * v[b];
            }
        }
    }
    for (int r = 0; r < 3; r++)
        for (int b = 0; b < W; b++) s[r][b] = 0.0;
    for (int i = 0; i < n; i++) { /* s = T_i, the turn of the joints up to i */
        for (int r = 0; r < 3; r++) {
            const double *a = JL(3 + r, i);
            for (int b = 0; b < W; b++) s[r][b] += qd[b * n + i] * a[b];
        }
        column_rate(Jl, n, i, s[0], LANES, work + 3 * LANES * i, LANES, o, W);
        for (int b = 0; b < W; b++)
            for (int r = 0; r < 6; r++) out[b * 6 * n + r * n + i] = o[r][b];
    }
}

/* H of the lanes into out (W, n, 6, n). */
INLINE void hessian_lanes(const double *restrict Jl, int n, double *restrict out, int W)
{
    double o[6][LANES];
    const ptrdiff_t size = 6 * (ptrdiff_t)n * n; /* of one configuration's H */
    for (int k = 0; k < n; k++) {
        for (int i = 0; i < n; i++) {
            hessian_column(Jl, n, k, i, o, W);
            for (int b = 0; b < W; b++)
                for (int r = 0; r < 6; r++) out[b * size + (6 * k + r) * n + i] = o[r][b];
        }
    }
}

/* The gradient of m = sqrt(det A) of the lanes into out (W, n); work: (36 + 7 n) LANES. */
INLINE void manipulability_gradient_lanes(const double *restrict Jl, int n,
                                          double *restrict work, double *restrict out, int W)
{
    const int k = n >= 6 ? 6 : n;
    double *Al = work, *X = work + 36 * LANES; /* A (k, k, LANES); X (6, n, LANES) like Jl */
    double *G = X + 6 * LANES * n;             /* the gradient (n, LANES) */
    for (int i = 0; i < k; i++) { /* A = J J^T or J^T J */
        for (int j = 0; j <= i; j++) {
            double acc[LANES] = {0.0}, *a = Al + (i * k + j) * LANES; /* the lower triangle */
            if (n >= 6) {
                for (int c = 0; c < n; c++)
                    for (int b = 0; b < W; b++) acc[b] += JL(i, c)[b] * JL(j, c)[b];
            } else {
                for (int r = 0; r < 6; r++)
                    for (int b = 0; b < W; b++) acc[b] += JL(r, i)[b] * JL(r, j)[b];
            }
            for (int b = 0; b < W; b++) a[b] = acc[b];
        }
    }
    double m[LANES], biggest[LANES], det[LANES]; /* m where not singular */
    int singular[LANES];
    for (int b = 0; b < W; b++) {
        biggest[b] = 0.0;
        det[b] = 1.0;
    }
    for (int i = 0; i < k; i++)
        for (int b = 0; b < W; b++) {
            const double d = Al[(i * k + i) * LANES + b];
            biggest[b] = d > biggest[b] ? d : biggest[b];
        }
    factor_spd_lanes(Al, k, k, LANES, W);
    for (int b = 0; b < W; b++) singular[b] = !(biggest[b] > 0.0);
    for (int i = 0; i < k; i++) {
        for (int b = 0; b < W; b++) {
            const double d = 1.0 / Al[(i * k + i) * LANES + b]; /* D_i (1e-300 if not > 0) */
            singular[b] |= !(d > MANIP_SINGULAR * biggest[b]);
            det[b] *= d;
        }
    }
    for (int b = 0; b < W; b++) m[b] = sqrt(det[b]);
    double x[6 * LANES];
    const int rhs = n >= 6 ? n : 6; /* X = A^-1 J by the columns of J, or J A^-1 by its rows */
    for (int c = 0; c < rhs; c++) {
        for (int e = 0; e < k; e++) {
            const double *src = n >= 6 ? JL(e, c) : JL(c, e);
            for (int b = 0; b < W; b++) x[e * LANES + b] = src[b];
        }
        solve_factored_lanes(Al, k, x, k, LANES, W);
        for (int e = 0; e < k; e++) {
            const ptrdiff_t at = n >= 6 ? (ptrdiff_t)e * n + c : (ptrdiff_t)c * n + e;
            for (int b = 0; b < W; b++) X[at * LANES + b] = x[e * LANES + b];
        }
    }
    /* <X, H[q]> = sum_{i >= q} X_i . [a_q x v_i; a_q x w_i] + sum_{i < q} Xv_i . (w_i x v_q)
     * (column_rate's H[q]) = a_q . U_q + v_q . P_q by X . (a x v) = a . (v x X), with the
     * suffix U_q = sum_{i >= q} (v_i x Xv_i + w_i x Xw_i) and the prefix P_q = sum_{i < q}
     * Xv_i x w_i: O(n) instead of O(n^2). */
    double U[3][LANES] = {{0.0}}, P[3][LANES] = {{0.0}};
#define XL(r, i) (X + ((ptrdiff_t)(r) * n + (i)) * LANES)
    for (int q = n - 1; q >= 0; q--) { /* G_q = a_q . U_q */
        const double *vx = JL(0, q), *vy = JL(1, q), *vz = JL(2, q);
        const double *wx = JL(3, q), *wy = JL(4, q), *wz = JL(5, q);
        const double *xx = XL(0, q), *xy = XL(1, q), *xz = XL(2, q);
        const double *yx = XL(3, q), *yy = XL(4, q), *yz = XL(5, q);
        for (int b = 0; b < W; b++) {
            U[0][b] += (vy[b] * xz[b] - vz[b] * xy[b]) + (wy[b] * yz[b] - wz[b] * yy[b]);
            U[1][b] += (vz[b] * xx[b] - vx[b] * xz[b]) + (wz[b] * yx[b] - wx[b] * yz[b]);
            U[2][b] += (vx[b] * xy[b] - vy[b] * xx[b]) + (wx[b] * yy[b] - wy[b] * yx[b]);
            G[q * LANES + b] = wx[b] * U[0][b] + wy[b] * U[1][b] + wz[b] * U[2][b];
        }
    }
    for (int q = 0; q < n; q++) { /* G_q += v_q . P_q; times m */
        const double *vx = JL(0, q), *vy = JL(1, q), *vz = JL(2, q);
        const double *wx = JL(3, q), *wy = JL(4, q), *wz = JL(5, q);
        const double *xx = XL(0, q), *xy = XL(1, q), *xz = XL(2, q);
        for (int b = 0; b < W; b++) {
            const double g = G[q * LANES + b] + (vx[b] * P[0][b] + vy[b] * P[1][b] + vz[b] * P[2][b]);
            G[q * LANES + b] = singular[b] ? 0.0 : m[b] * g; /* X may overflow there */
            P[0][b] += xy[b] * wz[b] - xz[b] * wy[b];
            P[1][b] += xz[b] * wx[b] - xx[b] * wz[b];
            P[2][b] += xx[b] * wy[b] - xy[b] * wx[b];
        }
    }
#undef XL
    for (int b = 0; b < W; b++)
        for (int q = 0; q < n; q++) out[b * n + q] = G[q * LANES + b];
}

/* W lanes of kind: their Jacobian (jacobian_lanes; q checked finite there, qd here), put
 * lane-major, then the second-order quantity. 0, or -1 on a non-finite q or qd. */
INLINE int block(enum ChainKind kind, const Chain *ch, const double *q, const double *qd,
                 double *out, int W, double *scratch)
{
    const int n = ch->n;
    const JacOptions tip = {.link = n, .local = 0, .point = {0.0, 0.0, 0.0}};
    double *axes = scratch, *Jc = scratch + 6 * LANES * n, *Jl = Jc + 6 * LANES * n;
    double *work = Jl + 6 * LANES * n;
    if (jacobian_lanes(ch, q, Jc, W, &tip, axes, NULL)) return -1;
    if (kind == CHAIN_JACOBIAN_DOT) {
        int odd = 0;
        for (ptrdiff_t e = 0; e < (ptrdiff_t)W * n; e++) odd |= !(fabs(qd[e]) <= DBL_MAX);
        if (odd) return -1;
    }
    for (int e = 0; e < 6 * n; e++) /* lane-major */
        for (int b = 0; b < W; b++) Jl[e * LANES + b] = Jc[b * 6 * n + e];
    if (kind == CHAIN_JACOBIAN_DOT)
        jacobian_dot_lanes(Jl, n, qd, work, out, W);
    else if (kind == CHAIN_HESSIAN)
        hessian_lanes(Jl, n, out, W);
    else
        manipulability_gradient_lanes(Jl, n, work, out, W);
    return 0;
}

/* A full block as LANES lanes; a partial one (a single call, a batch's tail) one
 * configuration at a time, as one lane: the loops over the lanes then vanish (at W = 1 a
 * loop's overhead, not its body, is the cost). Each lane's arithmetic is the same either way,
 * so a batch gives bit-for-bit the results of single calls. */
CLONES int second_order_lanes(enum ChainKind kind, const Chain *ch, const double *q,
                              const double *qd, double *out, int W, double *scratch)
{
    if (W == LANES) return block(kind, ch, q, qd, out, LANES, scratch);
    const int n = ch->n;
    const ptrdiff_t size = kind == CHAIN_JACOBIAN_DOT ? 6 * n
                           : kind == CHAIN_HESSIAN    ? 6 * (ptrdiff_t)n * n
                                                      : n;
    for (int b = 0; b < W; b++)
        if (block(kind, ch, q + n * b, qd ? qd + n * b : NULL, out + size * b, 1, scratch))
            return -1;
    return 0;
}
