/* Closed-form IK of 6-joint arms, every branch, over batches: the C twin of the numpy
 * reference kinchain.ik.six_joint (the formulas, their conventions and the geometries are in
 * its docstrings; the tests hold this file to it).
 *
 * Per target: the raw branches of the geometry by Paden-Kahan subproblems 1-4 (IK-Geo's
 * forms), both spherical-wrist solutions of each arm branch (kinchain.ik.decoupled's
 * wrist_angles), then the FK of the 8 branches at once (the lanes of chain.h); a branch within
 * POLISH of its pose gets up to POLISH_STEPS damped Newton steps, and one whose FK then misses
 * by more than EXACT (x the geometry's scale in metres, and rad) is NaN. six_r_solve then fits
 * each revolute angle into the limits by the multiple of 2 pi nearest q0 (kinchain.ik.analytic's
 * fit_limits: LIMIT_ULPS ulp beyond a limit are taken onto it), FKs the branches it moved, and
 * flags those within the tolerances (hits) and within the limits (inside).
 *
 * Geometry vector g (SIX_R_SIZE doubles, packed once at detection by six_joint.pack): the
 * layout of the G_* offsets below. Targets are independent: batches of at least
 * SIX_R_PARALLEL_MIN targets are shared among the cores (parallel.h) in chunks of SIX_R_CHUNK.
 */
#include "kinchain.h"

#include "parallel.h"

/* Exported to Python (six_r_constants): never mirrored by hand. */
enum Geometry { MEETING, SLIDE, PARALLEL, THREE, N_GEOMETRIES };
enum Layout {
    G_CODE = 0, G_SCALE = 1, G_H = 2, G_P = 20, G_O = 38, G_C = 41, G_CEE = 44, G_WAXES = 47,
    G_WR0 = 56, G_WOFF = 65, G_F3 = 68, G_WP = 77, G_R0 = 80, G_P6T = 89, G_S3 = 92, G_S4 = 93,
    G_V = 94, SIX_R_SIZE = 97
};
#define BRANCHES 8
#define EXACT 1e-9       /* a branch's FK within this x scale (m) and rad, else NaN */
#define POLISH 1e-6      /* a branch this close gets Newton steps */
#define POLISH_STEPS 3
#define POLISH_DAMPING 1e-12
#define FREE 1e-10       /* |h_2 x R_1^T R h_6| below this: the UR wrist singular */
#define TANGENT 1e-14    /* subproblems 3, 4: |cos| within 1 +- this of 1 is one root */
#define LS 1e-12         /* subproblems: relative size of an equation's error */
#define LIMIT_ULPS 8
#define SIX_R_PARALLEL_MIN 128 /* targets: ~200 us of work; waking the helpers costs 20-100 us */
#define SIX_R_CHUNK 32

/* ------------------------------------------------------------------ vectors */
INLINE double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
INLINE double norm(const double *a) { return sqrt(dot(a, a)); }
INLINE void cross(const double *a, const double *b, double *o)
{
    const double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
    o[0] = x;
    o[1] = y;
}
INLINE void sincos_of(double t, double *s, double *c)
{
    if (fabs(t) <= TRIG_BIG) {
        poly_sincos(t, s, c);
    } else {
        *s = sin(t);
        *c = cos(t);
    }
}
/* o = R(k, t) v = v cos t + (k x v) sin t + k (k.v)(1 - cos t) (Rodrigues) */
INLINE void rotate(const double *k, double t, const double *v, double *o)
{
    double s, c, kv[3];
    sincos_of(t, &s, &c);
    cross(k, v, kv);
    const double f = dot(k, v) * (1.0 - c);
    for (int i = 0; i < 3; i++) o[i] = v[i] * c + kv[i] * s + k[i] * f;
}
/* R = R(k, t) = I + sin t K + (1 - cos t) K^2, row-major 3x3 */
INLINE void rotation(const double *k, double t, double *R)
{
    double s, c;
    sincos_of(t, &s, &c);
    const double x = k[0], y = k[1], z = k[2], v = 1.0 - c;
    R[0] = 1.0 + v * (-y * y - z * z), R[1] = -s * z + v * x * y, R[2] = s * y + v * x * z;
    R[3] = s * z + v * x * y, R[4] = 1.0 + v * (-x * x - z * z), R[5] = -s * x + v * y * z;
    R[6] = -s * y + v * x * z, R[7] = s * x + v * y * z, R[8] = 1.0 + v * (-x * x - y * y);
}
/* C = A B (3x3); A^T B when ta */
INLINE void matmul(const double *A, const double *B, double *C, int ta)
{
    double o[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0.0;
            for (int k = 0; k < 3; k++) s += (ta ? A[3 * k + i] : A[3 * i + k]) * B[3 * k + j];
            o[3 * i + j] = s;
        }
    memcpy(C, o, sizeof o);
}
INLINE void matvec(const double *A, const double *v, double *o)
{
    const double x = dot(A, v), y = dot(A + 3, v), z = dot(A + 6, v);
    o[0] = x, o[1] = y, o[2] = z;
}
/* the rotation block of a 4x4 pose, row-major 3x3 */
INLINE void block(const double *T, double *R)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) R[3 * i + j] = T[4 * i + j];
}
INLINE double wrap_pi(double t) { return t > PI_HI ? t - 2 * PI_HI : t < -PI_HI ? t + 2 * PI_HI : t; }
/* numpy's pi - mod(pi - t, 2 pi): into (-pi, pi] */
INLINE double wrap_mod(double t)
{
    double m = fmod(PI_HI - t, 2 * PI_HI);
    if (m != 0.0 && m < 0.0) m += 2 * PI_HI;
    if (m == 0.0) m = 0.0;
    return PI_HI - m;
}

/* ------------------------------------------------------------------ subproblems */
/* 1: t with R(k, t) p1 = p2, t = atan2(k . (a x b), a . b), a = k x p1, b = k x p2 */
INLINE double sp1(const double *k, const double *p1, const double *p2)
{
    double a[3], b[3], ab[3];
    cross(k, p1, a);
    cross(k, p2, b);
    cross(a, b, ab);
    return poly_atan2(dot(k, ab), dot(a, b));
}

/* 4: t with h . R(k, t) p = d, two roots (slot 1 NaN where one, free or least squares) */
INLINE void sp4(const double *h, const double *k, const double *p, double d, double *t)
{
    double kp_[3];
    const double kp = dot(k, p), kh = dot(k, h);
    const double A = dot(h, p) - kp * kh;
    cross(k, p, kp_);
    const double B = dot(h, kp_), C = d - kp * kh;
    const double r = hypot(A, B), size = LS * (norm(h) * norm(p) + fabs(d));
    const int free = r <= size;
    const double ratio = C / (free ? 1.0 : r);
    const double phi = poly_atan2(B, A);
    const int one = !free && fabs(fabs(ratio) - 1.0) <= TANGENT;
    const int ls = (free ? fabs(C) > size : fabs(ratio) > 1.0) && !one;
    const double ac = acos(ratio < -1.0 ? -1.0 : ratio > 1.0 ? 1.0 : ratio);
    t[0] = wrap_pi(free ? 0.0 : phi + ac);
    t[1] = free || one || ls ? NAN : wrap_pi(phi - ac);
}

/* 3: t with |R(k, t) p1 - p2| = d: 4 on p2 . R(k, t) p1 = (|p1|^2 + |p2|^2 - d^2) / 2 */
INLINE void sp3(const double *k, const double *p1, const double *p2, double d, double *t)
{
    sp4(p2, k, p1, 0.5 * (dot(p1, p1) + dot(p2, p2) - d * d), t);
}

/* 2: (t1, t2) with R(k1, t1) p1 = R(k2, t2) p2, two roots (slot 1 NaN where one) */
INLINE void sp2(const double *k1, const double *k2, const double *p1, const double *p2,
                double *t1, double *t2)
{
    const double n1 = norm(p1), n2 = norm(p2);
    double u1[3], u2[3], cr[3], k1u1[3];
    for (int i = 0; i < 3; i++) {
        u1[i] = p1[i] / (n1 > 0.0 ? n1 : 1.0);
        u2[i] = p2[i] / (n2 > 0.0 ? n2 : 1.0);
    }
    const double c = dot(k1, k2), a1 = dot(k1, u1), a2 = dot(k2, u2);
    cross(k1, k2, cr);
    const double s2 = dot(cr, cr);
    const double a = (a1 - c * a2) / s2, b = (a2 - c * a1) / s2;
    cross(k1, u1, k1u1);
    const double r = norm(k1u1) * sqrt(s2), d = a2 - c * a1;
    const double g2 = (r - d) * (r + d) / (s2 * s2);
    const double q = (r + fabs(d)) / s2;
    const int one = fabs(g2) <= 8 * DBL_EPSILON * (q * q);
    const double g = sqrt(g2 < 0.0 ? 0.0 : g2);
    for (int slot = 0; slot < 2; slot++) {
        const double sg = slot ? -g : g;
        double x[3];
        for (int i = 0; i < 3; i++) x[i] = (a * k1[i] + b * k2[i]) + sg * cr[i];
        t1[slot] = sp1(k1, u1, x);
        t2[slot] = sp1(k2, u2, x);
    }
    if (one || g2 < 0.0) t1[1] = t2[1] = NAN;
}

/* ------------------------------------------------------------------ the geometries */
/* Both wrist solutions of an arm branch (q1, q2, q3) into q[0..1][3..5]; q[0..1][0..2] = arm. */
static void with_wrist(const double *g, const double *arm, const double *Rt, double q[2][6])
{
    const double *h = g + G_H, *w1 = g + G_WAXES, *w2 = w1 + 3, *w3 = w1 + 6;
    double R3[9], M[9], G[9];
    rotation(h, arm[0], R3);
    rotation(h + 3, arm[1], M);
    matmul(R3, M, R3, 0);
    if (g[G_CODE] != SLIDE) {
        rotation(h + 6, arm[2], M);
        matmul(R3, M, R3, 0);
    }
    matmul(R3, g + G_F3, R3, 0);
    matmul(R3, Rt, M, 1);  /* R_rel = R3^T R_t */
    for (int i = 0; i < 3; i++) /* G = R_rel R0^T */
        for (int j = 0; j < 3; j++) G[3 * i + j] = dot(M + 3 * i, g + G_WR0 + 3 * j);
    double Gw3[3], t1[2], t2[2], mw1[3] = {-w1[0], -w1[1], -w1[2]};
    matvec(G, w3, Gw3);
    sp2(mw1, w2, Gw3, w3, t1, t2);
    /* branch 0: sp2's slot 1 (the intermediate axis on the w1 x w2 side); one root: both */
    double a1[2] = {t1[1], t1[0]}, a2[2] = {t2[1], t2[0]};
    if (a1[0] != a1[0]) a1[0] = a1[1], a2[0] = a2[1];
    if (a1[1] != a1[1]) a1[1] = a1[0], a2[1] = a2[0];
    double Gp[3];
    matvec(G, g + G_WP, Gp);
    for (int k = 0; k < 2; k++) {
        double v[3], u[3];
        rotate(w1, -a1[k], Gp, u);
        rotate(w2, -a2[k], u, v);
        const double t3 = sp1(w3, g + G_WP, v);
        const double t[3] = {a1[k], a2[k], t3};
        for (int j = 0; j < 3; j++) {
            q[k][j] = arm[j];
            q[k][3 + j] = wrap_mod(t[j] - g[G_WOFF + j]);
        }
    }
}

/* Spherical wrist, axes 1 and 2 meeting in o (a prismatic joint 3 when SLIDE). */
static void meeting(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *o = g + G_O, *c = g + G_C, *p3 = g + G_P + 6;
    double w[3], q3[2], v[2][3];
    matvec(Rt, g + G_CEE, w);
    for (int i = 0; i < 3; i++) w[i] += T[4 * i + 3] - o[i];
    const double r = norm(w);
    if (g[G_CODE] == SLIDE) {
        double u[3];
        for (int i = 0; i < 3; i++) u[i] = c[i] - o[i];
        const double b = dot(h + 6, u), disc = b * b - dot(u, u) + r * r;
        const double root = sqrt(disc < 0.0 ? 0.0 : disc);
        q3[0] = -b + root;
        q3[1] = disc > 0.0 ? -b - root : NAN;
        for (int k = 0; k < 2; k++)
            for (int i = 0; i < 3; i++) v[k][i] = u[i] + q3[k] * h[6 + i];
    } else {
        double cp[3], op[3];
        for (int i = 0; i < 3; i++) cp[i] = c[i] - p3[i], op[i] = o[i] - p3[i];
        sp3(h + 6, cp, op, r, q3);
        for (int k = 0; k < 2; k++) {
            rotate(h + 6, q3[k], cp, v[k]);
            for (int i = 0; i < 3; i++) v[k][i] += p3[i] - o[i];
        }
    }
    const double mh1[3] = {-h[0], -h[1], -h[2]};
    for (int k = 0; k < 2; k++) {
        double q1[2], q2[2];
        sp2(mh1, h + 3, w, v[k], q1, q2); /* R_1^T w = R_2 v */
        for (int s = 0; s < 2; s++) {
            const double arm[3] = {q1[s], q2[s], q3[k]};
            with_wrist(g, arm, Rt, q + 2 * (2 * k + s));
        }
    }
}

/* Spherical wrist, axes 2 and 3 parallel. */
static void parallel(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *p = g + G_P, *c = g + G_C;
    double w[3], q1[2], hc[3], cp3[3], p23[3], p32[3];
    matvec(Rt, g + G_CEE, w);
    for (int i = 0; i < 3; i++) {
        w[i] += T[4 * i + 3] - p[i];
        hc[i] = c[i] - p[i];
        cp3[i] = c[i] - p[6 + i];
        p23[i] = p[3 + i] - p[6 + i];
        p32[i] = p[6 + i] - p[3 + i];
    }
    const double mh1[3] = {-h[0], -h[1], -h[2]};
    sp4(h + 3, mh1, w, dot(h + 3, hc), q1);
    for (int a = 0; a < 2; a++) {
        double delta[3], q3[2];
        rotate(h, -q1[a], w, delta);
        for (int i = 0; i < 3; i++) delta[i] -= p[3 + i] - p[i];
        sp3(h + 6, cp3, p23, norm(delta), q3);
        for (int b = 0; b < 2; b++) {
            double u[3];
            rotate(h + 6, q3[b], cp3, u);
            for (int i = 0; i < 3; i++) u[i] = p32[i] + u[i];
            const double arm[3] = {q1[a], sp1(h + 3, u, delta), q3[b]};
            with_wrist(g, arm, Rt, q + 2 * (2 * a + b));
        }
    }
}

/* Axes 2-4 parallel, axes 5 and 6 meeting in o56: q1 x q5 x q3. */
static void three(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *p = g + G_P, *o56 = g + G_O, *v = g + G_V;
    const double s3 = g[G_S3], s4 = g[G_S4];
    double R[9], x[3], q1[2], d1[3], p21[3], p23[3], p34[3], m23[3], p45[3];
    for (int i = 0; i < 3; i++) /* R = R_t R0^T */
        for (int j = 0; j < 3; j++) R[3 * i + j] = dot(Rt + 3 * i, g + G_R0 + 3 * j);
    matvec(R, g + G_P6T, x);
    for (int i = 0; i < 3; i++) {
        x[i] = T[4 * i + 3] - p[i] - x[i];
        d1[i] = o56[i] - p[i];
        p21[i] = p[3 + i] - p[i];
        p23[i] = p[6 + i] - p[3 + i];
        p34[i] = p[9 + i] - p[6 + i];
        m23[i] = -p23[i];
        p45[i] = o56[i] - p[9 + i];
    }
    const double mh1[3] = {-h[0], -h[1], -h[2]};
    const double fixed = 0.5 * (dot(p45, p45) - dot(p23, p23) - dot(p34, p34));
    sp4(h + 3, mh1, x, dot(h + 3, d1), q1);
    for (int a = 0; a < 2; a++) {
        double M[9], y[3], hy[3], minus[2], q5[2], total[2], xr[3], Mv[3];
        rotation(h, -q1[a], M);
        matmul(M, R, M, 0); /* M = R_1^T R */
        matvec(M, h + 15, y);
        sp2(h + 3, h + 12, y, h + 15, minus, q5);
        total[0] = -minus[0], total[1] = -minus[1];
        rotate(h, -q1[a], x, xr);
        cross(h + 3, y, hy);
        if (norm(hy) <= FREE) { /* the wrist singular: the planar arm mid-reach */
            double A[3], pick[2];
            for (int i = 0; i < 3; i++) A[i] = xr[i] - p21[i];
            sp4(A, h + 3, p45, 0.5 * dot(A, A) + fixed, pick);
            total[0] = total[1] = pick[0];
        }
        matvec(M, v, Mv);
        for (int b = 0; b < 2; b++) {
            double u[3], w6[3], delta[3], q3[2];
            rotate(h + 3, -total[b], Mv, u);
            rotate(h + 12, -q5[b], u, w6);
            const double q6 = sp1(h + 15, v, w6);
            rotate(h + 3, total[b], p45, u);
            for (int i = 0; i < 3; i++) delta[i] = xr[i] - p21[i] - u[i];
            sp3(h + 6, p34, m23, norm(delta), q3);
            for (int k = 0; k < 2; k++) {
                double e[3];
                rotate(h + 6, q3[k], p34, e);
                for (int i = 0; i < 3; i++) e[i] = p23[i] + e[i];
                const double q2 = sp1(h + 3, e, delta);
                double *o = q[4 * a + 2 * b + k];
                o[0] = q1[a], o[1] = q2, o[2] = q3[k];
                o[3] = wrap_mod(s4 * (total[b] - q2 - s3 * q3[k]));
                o[4] = q5[b], o[5] = q6;
            }
        }
    }
}

/* ------------------------------------------------------------------ the checks */
/* error of pose T (4x4) against the target P: e = [p_P - p_T; R_T v_body]; returns
 * max(|e_p| / scale, |v|) */
INLINE double pose_error(const double *T, const double *P, double scale, double *e)
{
    double v[3];
    body_rotvec(T, P, v);
    for (int i = 0; i < 3; i++) {
        e[i] = P[4 * i + 3] - T[4 * i + 3];
        e[3 + i] = T[4 * i] * v[0] + T[4 * i + 1] * v[1] + T[4 * i + 2] * v[2];
    }
    const double pe = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) / scale, re = norm(v);
    return pe > re ? pe : re;
}

/* Up to POLISH_STEPS steps dq = J^T (J J^T + POLISH_DAMPING I)^-1 e on branch q (err its
 * error, T its pose); returns the final error, T its pose. */
static double polish(const Chain *ch, double scale, const double *P, double *q, double err,
                     double *T, double *axes)
{
    const JacOptions opt = {.link = 6, .local = 0, .point = {0.0, 0.0, 0.0}};
    for (int step = 0; step < POLISH_STEPS && err > EXACT / 1000 && err <= POLISH; step++) {
        double J[36], A[36], e[6], dq[6];
        if (jacobian_lanes(ch, q, J, 1, &opt, axes, T)) return NAN;
        pose_error(T, P, scale, e);
        for (int i = 0; i < 6; i++)
            for (int j = 0; j < 6; j++) {
                double s = 0.0;
                for (int c = 0; c < 6; c++) s += J[6 * i + c] * J[6 * j + c];
                A[6 * i + j] = s + (i == j ? POLISH_DAMPING : 0.0);
            }
        solve_spd(A, 6, e, 6);
        for (int c = 0; c < 6; c++) {
            double s = 0.0;
            for (int i = 0; i < 6; i++) s += J[6 * i + c] * e[i];
            dq[c] = s;
        }
        for (int c = 0; c < 6; c++) q[c] += dq[c];
        if (fk_lanes(ch, q, T, 1)) return NAN;
        err = pose_error(T, P, scale, e);
    }
    return err;
}

typedef struct { /* one call, shared by all targets */
    Chain chain;
    const double *g, *poses, *q0s, *lower, *upper, *revolute, *weights;
    npy_intp N, q0_step, w_step; /* rows of q0s and weights: 6 per target, or 0 (shared) */
    double tol_p, tol_r, slack_lo[6], slack_hi[6];
    int fit, only_hits;
    double *q;
    npy_bool *hits, *inside;
    int64_t *count;
} Job;

/* raw, polished, exact branches of target P into q (NaN where none); their poses into T */
static void exact_branches(const Job *J, const double *P, double q[8][6], double T[8][16],
                           double *axes)
{
    const double *g = J->g;
    double Rt[9];
    block(P, Rt);
    const int code = (int)g[G_CODE];
    if (code == THREE) three(g, P, Rt, q);
    else if (code == PARALLEL) parallel(g, P, Rt, q);
    else meeting(g, P, Rt, q);
    int finite[BRANCHES];
    for (int b = 0; b < BRANCHES; b++) {
        finite[b] = 1;
        for (int j = 0; j < 6; j++) finite[b] &= isfinite(q[b][j]) != 0;
        for (int j = 0; j < 6; j++) q[b][j] = finite[b] ? q[b][j] : 0.0;
    }
    fk_lanes(&J->chain, &q[0][0], &T[0][0], BRANCHES);
    for (int b = 0; b < BRANCHES; b++) {
        double e[6];
        double err = pose_error(T[b], P, g[G_SCALE], e);
        if (finite[b] && err > EXACT / 1000 && err <= POLISH)
            err = polish(&J->chain, g[G_SCALE], P, q[b], err, T[b], axes);
        if (!(finite[b] && err <= EXACT))
            for (int j = 0; j < 6; j++) q[b][j] = NAN;
    }
}

/* branches q (8, 6) fitted into the limits nearest q0 (fit_limits); inside (8,) */
static void fit(const Job *J, const double *q0, double q[8][6], int *inside)
{
    for (int b = 0; b < BRANCHES; b++) {
        inside[b] = 1;
        for (int j = 0; j < 6; j++) {
            const double v = q[b][j], r = q0[j], lo = J->lower[j], hi = J->upper[j];
            const double k0 = nearbyint((r - v) / (2 * PI_HI));
            double best = NAN, gap = INFINITY;
            for (int t = 0; t < 3; t++) {
                const double dk = t == 0 ? 0.0 : t == 1 ? -1.0 : 1.0;
                double c = J->revolute[j] != 0.0 ? v + 2 * PI_HI * (k0 + dk) : v;
                if (c < lo && c >= lo - J->slack_lo[j]) c = lo;
                if (c > hi && c <= hi + J->slack_hi[j]) c = hi;
                const double d = c >= lo && c <= hi ? fabs(c - r) : INFINITY;
                if (d < gap) best = c, gap = d;
            }
            q[b][j] = best != best ? v : best;
            inside[b] &= isfinite(gap) != 0;
        }
    }
}

/* target k: its branches (fitted, flagged when J->fit) into the outputs */
static void solve_target(const Job *J, npy_intp k, double *axes)
{
    const double *P = J->poses + 16 * k;
    double q[8][6], T[8][16], raw[8][6];
    exact_branches(J, P, q, T, axes);
    double *out = J->q + 48 * k;
    if (!J->fit) {
        memcpy(out, q, sizeof q);
        return;
    }
    int inside[BRANCHES], moved[BRANCHES], m = 0;
    memcpy(raw, q, sizeof q);
    fit(J, J->q0s + J->q0_step * k, q, inside);
    double Q[8][6], TQ[8][16];
    for (int b = 0; b < BRANCHES; b++) { /* FK again where the fit moved a branch */
        moved[b] = memcmp(raw[b], q[b], sizeof raw[b]) != 0 && isfinite(q[b][0]);
        if (moved[b]) memcpy(Q[m++], q[b], sizeof Q[0]);
    }
    if (m) fk_lanes(&J->chain, &Q[0][0], &TQ[0][0], m);
    const double *w = J->weights + J->w_step * k;
    int64_t count = 0;
    for (int b = 0, i = 0; b < BRANCHES; b++) {
        const double *Tb = moved[b] ? TQ[i++] : T[b];
        int finite = 1;
        for (int j = 0; j < 6; j++) finite &= isfinite(q[b][j]) != 0;
        double v[3], pe = 0.0, re = 0.0;
        body_rotvec(Tb, P, v);
        for (int a = 0; a < 3; a++) {
            const double d = Tb[4 * a + 3] - P[4 * a + 3];
            pe += w[a] > 0.0 ? d * d : 0.0;
            re += w[3 + a] > 0.0 ? v[a] * v[a] : 0.0;
        }
        const int hit = finite && sqrt(pe) <= J->tol_p && sqrt(re) <= J->tol_r;
        const int in = inside[b] && finite && (hit || !J->only_hits);
        count += hit;
        J->hits[8 * k + b] = (npy_bool)hit;
        J->inside[8 * k + b] = (npy_bool)in;
        for (int j = 0; j < 6; j++) out[6 * b + j] = hit || !J->only_hits ? q[b][j] : NAN;
    }
    J->count[k] = count;
}

static int solve_task(const void *job, ptrdiff_t task, void *scratch)
{
    const Job *J = job;
    const npy_intp first = (npy_intp)task * SIX_R_CHUNK;
    const npy_intp last = first + SIX_R_CHUNK < J->N ? first + SIX_R_CHUNK : J->N;
    for (npy_intp k = first; k < last; k++) solve_target(J, k, scratch);
    return 0;
}

#define AXES_BYTES (sizeof(double) * 6 * LANES * 6)

/* every target of the job, on the thread pool when the batch is large */
static int run(const Job *J)
{
    const ptrdiff_t tasks = (J->N + SIX_R_CHUNK - 1) / SIX_R_CHUNK;
    if (J->N < SIX_R_PARALLEL_MIN) {
        double axes[6 * LANES * 6];
        for (npy_intp k = 0; k < J->N; k++) solve_target(J, k, axes);
        return 0;
    }
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = parallel_run(J, tasks, solve_task, AXES_BYTES, NULL, kinchain_threads());
    Py_END_ALLOW_THREADS
    if (status) PyErr_NoMemory();
    return status;
}

/* The geometry g (SIX_R_SIZE,), the chain (6 joints) and the poses (N, 4, 4) into J. */
static int parse_common(PyObject *const *args, Job *J)
{
    memset(J, 0, sizeof *J);
    const npy_intp d_g[1] = {SIX_R_SIZE}, d_T[3] = {-1, 4, 4};
    J->g = f64_array(args[0], "six_r: geometry", 1, d_g);
    if (!J->g || parse_params(args[1], &J->chain)) return -1;
    if (J->chain.n != 6 || !(J->g[G_CODE] >= 0 && J->g[G_CODE] < N_GEOMETRIES)) {
        PyErr_Format(PyExc_ValueError, "six_r: needs a 6-joint chain and a geometry code in "
                     "0..%d, got %d joints and code %g", N_GEOMETRIES - 1, J->chain.n,
                     J->g[G_CODE]);
        return -1;
    }
    J->poses = f64_array(args[2], "six_r: poses", 3, d_T);
    if (!J->poses) return -1;
    J->N = PyArray_DIM((PyArrayObject *)args[2], 0);
    return 0;
}

static PyObject *new_q(npy_intp N, double **data)
{
    const npy_intp dims[3] = {N, BRANCHES, 6};
    PyObject *q = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (q) *data = PyArray_DATA((PyArrayObject *)q);
    return q;
}

/* six_r_branches(geometry, params, poses (N, 4, 4)) -> q (N, 8, 6), NaN where none */
PyObject *py_six_r_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) return PyErr_Format(PyExc_TypeError, "six_r_branches takes 3 arguments");
    Job J;
    if (parse_common(args, &J)) return NULL;
    PyObject *q = new_q(J.N, &J.q);
    if (!q) return NULL;
    if (run(&J)) {
        Py_DECREF(q);
        return NULL;
    }
    return q;
}

/* Rows of (N, 6) or (1, 6) shared: their data and step (6 or 0), or NULL with an error. */
static const double *rows6(PyObject *obj, const char *what, npy_intp N, npy_intp *step)
{
    const npy_intp any[2] = {-1, 6};
    const double *d = f64_array(obj, what, 2, any);
    if (!d) return NULL;
    const npy_intp M = PyArray_DIM((PyArrayObject *)obj, 0);
    if (M != N && M != 1) {
        PyErr_Format(PyExc_TypeError, "%s must have N = %ld rows or 1, got %ld", what, (long)N,
                     (long)M);
        return NULL;
    }
    *step = M == 1 ? 0 : 6;
    return d;
}

/* six_r_solve(geometry, params, poses (N, 4, 4), q0s (N | 1, 6), box (3, 6), weights
 * (N | 1, 6), tols (2,), only_hits) -> (q (N, 8, 6), hits (N, 8), inside (N, 8), count (N,)) */
PyObject *py_six_r_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 8) return PyErr_Format(PyExc_TypeError, "six_r_solve takes 8 arguments");
    Job J;
    if (parse_common(args, &J)) return NULL;
    const npy_intp d_box[2] = {3, 6}, d_tol[1] = {2};
    J.q0s = rows6(args[3], "six_r_solve: q0s", J.N, &J.q0_step);
    const double *box = J.q0s ? f64_array(args[4], "six_r_solve: box", 2, d_box) : NULL;
    J.weights = box ? rows6(args[5], "six_r_solve: weights", J.N, &J.w_step) : NULL;
    const double *tols = J.weights ? f64_array(args[6], "six_r_solve: tols", 1, d_tol) : NULL;
    if (!tols) return NULL;
    const int only_hits = PyObject_IsTrue(args[7]);
    if (only_hits < 0) return NULL;
    J.lower = box, J.upper = box + 6, J.revolute = box + 12;
    J.tol_p = tols[0], J.tol_r = tols[1];
    J.fit = 1, J.only_hits = only_hits;
    for (int j = 0; j < 6; j++) { /* numpy's LIMIT_ULPS * spacing(max(|limit|, 1)) */
        const double lo = fabs(J.lower[j]) > 1.0 ? fabs(J.lower[j]) : 1.0;
        const double hi = fabs(J.upper[j]) > 1.0 ? fabs(J.upper[j]) : 1.0;
        J.slack_lo[j] = LIMIT_ULPS * (nextafter(lo, INFINITY) - lo);
        J.slack_hi[j] = LIMIT_ULPS * (nextafter(hi, INFINITY) - hi);
    }
    const npy_intp d8[2] = {J.N, BRANCHES};
    PyObject *q = new_q(J.N, &J.q);
    PyObject *hits = PyArray_SimpleNew(2, d8, NPY_BOOL);
    PyObject *inside = PyArray_SimpleNew(2, d8, NPY_BOOL);
    PyObject *count = PyArray_SimpleNew(1, d8, NPY_INT64);
    if (!q || !hits || !inside || !count) goto fail;
    J.hits = PyArray_DATA((PyArrayObject *)hits);
    J.inside = PyArray_DATA((PyArrayObject *)inside);
    J.count = PyArray_DATA((PyArrayObject *)count);
    if (run(&J)) goto fail;
    return Py_BuildValue("(NNNN)", q, hits, inside, count);
fail:
    Py_XDECREF(q);
    Py_XDECREF(hits);
    Py_XDECREF(inside);
    Py_XDECREF(count);
    return NULL;
}

/* The geometry codes, the layout of the geometry vector ({name: (offset, size)}), its size and
 * the tolerances as module attributes. 0, or -1 with an
 * error. */
int six_r_constants(PyObject *m)
{
    static const struct {
        const char *name;
        int value;
    } ints[] = {{"SIX_R_MEETING", MEETING}, {"SIX_R_SLIDE", SLIDE}, {"SIX_R_PARALLEL", PARALLEL},
                {"SIX_R_THREE", THREE}, {"SIX_R_SIZE", SIX_R_SIZE}, {"SIX_R_BRANCHES", BRANCHES},
                {"SIX_R_POLISH_STEPS", POLISH_STEPS}, {"LIMIT_ULPS", LIMIT_ULPS}};
    static const struct {
        const char *name;
        double value;
    } reals[] = {{"SIX_R_EXACT_TOL", EXACT}, {"SIX_R_POLISH_TOL", POLISH},
                 {"SIX_R_POLISH_DAMPING", POLISH_DAMPING}, {"SIX_R_FREE_TOL", FREE},
                 {"SP_TANGENT_TOL", TANGENT}, {"SP_LS_TOL", LS}};
    static const struct {
        const char *name;
        int offset, size;
    } fields[] = {{"code", G_CODE, 1}, {"scale", G_SCALE, 1}, {"h", G_H, 18}, {"p", G_P, 18},
                  {"o", G_O, 3}, {"c", G_C, 3}, {"center_ee", G_CEE, 3},
                  {"wrist_axes", G_WAXES, 9}, {"wrist_R0", G_WR0, 9},
                  {"wrist_offsets", G_WOFF, 3}, {"F3", G_F3, 9}, {"wrist_normal", G_WP, 3},
                  {"R0", G_R0, 9}, {"p6T", G_P6T, 3}, {"s3", G_S3, 1}, {"s4", G_S4, 1},
                  {"v", G_V, 3}};
    PyObject *layout = PyDict_New();
    if (!layout) return -1;
    for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++) {
        PyObject *v = Py_BuildValue("(ii)", fields[i].offset, fields[i].size);
        if (!v || PyDict_SetItemString(layout, fields[i].name, v)) {
            Py_XDECREF(v);
            Py_DECREF(layout);
            return -1;
        }
        Py_DECREF(v);
    }
    if (PyModule_AddObject(m, "SIX_R_LAYOUT", layout)) {
        Py_DECREF(layout);
        return -1;
    }
    for (size_t i = 0; i < sizeof ints / sizeof ints[0]; i++)
        if (PyModule_AddIntConstant(m, ints[i].name, ints[i].value)) return -1;
    for (size_t i = 0; i < sizeof reals / sizeof reals[0]; i++) {
        PyObject *v = PyFloat_FromDouble(reals[i].value);
        if (!v || PyModule_AddObject(m, reals[i].name, v)) {
            Py_XDECREF(v);
            return -1;
        }
    }
    return 0;
}
