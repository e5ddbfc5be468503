/* The algebra of the 6R closed forms (six_r.c): Paden-Kahan subproblems 1-4 in IK-Geo's forms,
 * subproblems 5 and 6 (six_r_quartic.h), and the geometries of kinchain.ik.six_joint, whose
 * numpy classes are the reference (formulas and conventions in their docstrings).
 *
 * One lane per branch: the 8 branches of a target are computed at once, each lane taking its
 * own root at every fork (lane b of the three-parallel arm takes root b >> 2 of q1, (b >> 1) & 1
 * of q5, b & 1 of q3; lane b of a spherical-wrist arm takes arm branch b >> 1 and wrist
 * solution b & 1; of the quartic classes, lane b takes the quartic's root b >> 1, found once per
 * target, and the fork b & 1 after it: at most 4 x 2 = 8 branches), so that every loop below is a loop over 8 lanes of straight-line code that
 * the compiler turns into SIMD; the sin and cos of chain.h and lane_atan2 keep them branch-free
 * (within 2 ulp of the C library's). Each lane computes only the roots it takes (one atan2 per
 * root of subproblems 3 and 4 instead of the reference's atan2 and acos). Angles here stay within
 * +-4 pi (sums of subproblem roots), where chain.h's sin and cos hold.
 */
#ifndef KINCHAIN_SIX_R_ALGEBRA_H
#define KINCHAIN_SIX_R_ALGEBRA_H

#include "chain.h"
#include "six_r_quartic.h"

#define BRANCHES 8
#define FREE 1e-10    /* |h_2 x R_1^T R h_6| below this: the UR wrist singular */
#define TANGENT 1e-14 /* subproblems 3, 4: |cos| within 1 +- this of 1 is one root */
#define LS 1e-12      /* subproblems: relative size of an equation's error */

typedef double V[BRANCHES];            /* a number per lane */
typedef struct { V x, y, z; } V3;      /* a vector per lane */

/* ------------------------------------------------------------------ lane vectors */
INLINE void v3_set(V3 *o, const double *a)
{
    for (int b = 0; b < BRANCHES; b++) o->x[b] = a[0], o->y[b] = a[1], o->z[b] = a[2];
}
/* o = s a + t c (a, c: lane vectors) */
INLINE void v3_comb(double s, const V3 *a, double t, const V3 *c, V3 *o)
{
    for (int b = 0; b < BRANCHES; b++) {
        o->x[b] = s * a->x[b] + t * c->x[b];
        o->y[b] = s * a->y[b] + t * c->y[b];
        o->z[b] = s * a->z[b] + t * c->z[b];
    }
}
INLINE void v3_norm(const V3 *a, double *o)
{
    for (int b = 0; b < BRANCHES; b++)
        o[b] = sqrt(a->x[b] * a->x[b] + a->y[b] * a->y[b] + a->z[b] * a->z[b]);
}
/* s, c = sin t, cos t of every lane */
INLINE void sincos_lanes(const double *t, double *s, double *c)
{
    for (int b = 0; b < BRANCHES; b++) poly_sincos(t[b], &s[b], &c[b]);
}

/* o = R(k, t) v = v cos t + (k x v) sin t + k (k.v)(1 - cos t) (Rodrigues); k one axis, the
 * sines S and cosines C of the lanes' t */
INLINE void v3_turn(const double *k, const double *S, const double *C, const V3 *v, V3 *o)
{
    for (int b = 0; b < BRANCHES; b++) {
        const double s = S[b], c = C[b];
        const double x = v->x[b], y = v->y[b], z = v->z[b];
        const double f = (k[0] * x + k[1] * y + k[2] * z) * (1.0 - c);
        const double cx = k[1] * z - k[2] * y, cy = k[2] * x - k[0] * z, cz = k[0] * y - k[1] * x;
        o->x[b] = x * c + cx * s + k[0] * f;
        o->y[b] = y * c + cy * s + k[1] * f;
        o->z[b] = z * c + cz * s + k[2] * f;
    }
}
/* o = R(k, t) v */
INLINE void v3_rotate(const double *k, const double *t, const V3 *v, V3 *o)
{
    V S, C;
    sincos_lanes(t, S, C);
    v3_turn(k, S, C, v, o);
}

/* o = M^T a for one 3x3 M (row-major) */
INLINE void v3_tmul(const double *M, const V3 *a, V3 *o)
{
    for (int b = 0; b < BRANCHES; b++) {
        const double x = a->x[b], y = a->y[b], z = a->z[b];
        o->x[b] = M[0] * x + M[3] * y + M[6] * z;
        o->y[b] = M[1] * x + M[4] * y + M[7] * z;
        o->z[b] = M[2] * x + M[5] * y + M[8] * z;
    }
}

/* numpy's pi - mod(pi - t, 2 pi), into (-pi, pi], for every lane. For x = pi - t in
 * [-2 pi, 4 pi) fmod(x, 2 pi) is x or x - 2 pi, both exact (Sterbenz): numpy's bits. */
INLINE void wrap_mod(double *t)
{
    const double y = 2 * PI_HI;
    int odd = 0;
    V x;
    for (int b = 0; b < BRANCHES; b++) {
        x[b] = PI_HI - t[b];
        double m = x[b] >= y ? x[b] - y : x[b];
        m = m < 0.0 ? m + y : m;
        t[b] = PI_HI - (m == 0.0 ? 0.0 : m);
        odd |= !(x[b] >= -y && x[b] < 2 * y);
    }
    if (!odd) return;
    for (int b = 0; b < BRANCHES; b++) {
        if (x[b] >= -y && x[b] < 2 * y) continue; /* done; NaN stays NaN */
        double m = fmod(x[b], y);
        m = m < 0.0 ? m + y : m;
        t[b] = PI_HI - (m == 0.0 ? 0.0 : m);
    }
}

/* atan2(y, x) as chain.h's poly_atan2 (the same reduction, polynomial and signs), with one
 * division instead of two: the reduced argument (a - c) / (1 + a c) of a = num / den is
 * (num - c den) / (den + c num), and a's interval is read from num against den. */
INLINE double lane_atan2(double y, double x)
{
    const double ax = fabs(x), ay = fabs(y);
    const double num = ay > ax ? ax : ay, den = ay > ax ? ay : ax;
    const double B2 = 0.6681786379192989, B1 = 0.198912367379658; /* tan(3pi/16), tan(pi/16) */
    const int high = num > B2 * den, mid = num > B1 * den;
    const double c = high ? 1.0 : mid ? ATAN_C1 : 0.0;
    const double hi = high ? PIO4_HI : mid ? ATAN_C1_HI : 0.0;
    const double lo = high ? PIO4_LO : mid ? ATAN_C1_LO : 0.0;
    const double under = den + c * num;
    const double t = (num - c * den) / (under > 0.0 ? under : 1.0); /* 0 / 0 -> 0 */
    return atan2_finish(t, hi, lo, ax, ay, x, y);
}

/* ------------------------------------------------------------------ subproblems */
/* 1: t with R(k, t) p1 = p2: t = atan2(k . (a x b), a . b), a = k x p1, b = k x p2 */
INLINE void sp1(const double *k, const V3 *p1, const V3 *p2, double *t)
{
    for (int b = 0; b < BRANCHES; b++) {
        const double ax = k[1] * p1->z[b] - k[2] * p1->y[b], ay = k[2] * p1->x[b] - k[0] * p1->z[b];
        const double az = k[0] * p1->y[b] - k[1] * p1->x[b];
        const double bx = k[1] * p2->z[b] - k[2] * p2->y[b], by = k[2] * p2->x[b] - k[0] * p2->z[b];
        const double bz = k[0] * p2->y[b] - k[1] * p2->x[b];
        const double s = k[0] * (ay * bz - az * by) + k[1] * (az * bx - ax * bz) +
                         k[2] * (ax * by - ay * bx);
        t[b] = lane_atan2(s, ax * bx + ay * by + az * bz);
    }
}

/* 4: t with h . R(k, t) p = d: lane b takes root 1 where b & bit, else root 0 (NaN where
 * root 1 is none: one root, free or least squares). With A cos t + B sin t = C (reference:
 * t = atan2(B, A) +- acos(C / r), r = hypot(A, B)), each root by one atan2: with S = sqrt((r
 * - C)(r + C)), t = atan2(B C +- A S, A C -+ B S) (the sine and cosine of the sum, times r^2);
 * S = 0 beyond reach gives the nearer extreme, as the clipped acos does. */
INLINE void sp4(const V3 *h, const double *k, const V3 *p, const double *d, int bit, double *t)
{
    for (int b = 0; b < BRANCHES; b++) {
        const double hx = h->x[b], hy = h->y[b], hz = h->z[b];
        const double px = p->x[b], py = p->y[b], pz = p->z[b];
        const double kp = k[0] * px + k[1] * py + k[2] * pz, kh = k[0] * hx + k[1] * hy + k[2] * hz;
        const double A = (hx * px + hy * py + hz * pz) - kp * kh;
        const double B = hx * (k[1] * pz - k[2] * py) + hy * (k[2] * px - k[0] * pz) +
                         hz * (k[0] * py - k[1] * px);
        const double C = d[b] - kp * kh, r = sqrt(A * A + B * B);
        const double size =
            LS * (sqrt((hx * hx + hy * hy + hz * hz) * (px * px + py * py + pz * pz)) + fabs(d[b]));
        /* the flags as doubles (0 or 1) and every choice a select: the loop vectorises */
        const double free = r <= size ? 1.0 : 0.0;
        const double ratio = C / (free != 0.0 ? 1.0 : r);
        const double one = free == 0.0 && fabs(fabs(ratio) - 1.0) <= TANGENT ? 1.0 : 0.0;
        const double off = free != 0.0 ? fabs(C) - size : fabs(ratio) - 1.0;
        const double drop = free != 0.0 || one != 0.0 || off > 0.0 ? 1.0 : 0.0;
        const double S2 = (r - C) * (r + C), S = one != 0.0 ? 0.0 : sqrt(S2 < 0.0 ? 0.0 : S2);
        const double sg = (b & bit) ? -1.0 : 1.0;
        const double root = lane_atan2(B * C + sg * (A * S), A * C - sg * (B * S));
        t[b] = free != 0.0 ? ((b & bit) ? NAN : 0.0) : (b & bit) && drop != 0.0 ? NAN : root;
    }
}

/* 3: t with |R(k, t) p1 - p2| = d: 4 on p2 . R(k, t) p1 = (|p1|^2 + |p2|^2 - d^2) / 2, for one
 * p1, p2 (roots as sp4's) */
INLINE void sp3(const double *k, const double *p1, const double *p2, const double *d, int bit,
                double *t)
{
    V3 P1, P2;
    V rhs;
    v3_set(&P1, p1);
    v3_set(&P2, p2);
    const double s = p1[0] * p1[0] + p1[1] * p1[1] + p1[2] * p1[2] + p2[0] * p2[0] +
                     p2[1] * p2[1] + p2[2] * p2[2];
    for (int b = 0; b < BRANCHES; b++) rhs[b] = 0.5 * (s - d[b] * d[b]);
    sp4(&P2, k, &P1, rhs, bit, t);
}

/* 2: (t1, t2) with R(k1, t1) p1 = R(k2, t2) p2; k1, k2 one pair of axes, not parallel. Lane b
 * takes root 0 where root1[b] = 0, root 1 where 1 (NaN where the roots are one: one[b] = 1),
 * and where 2 root 1, or root 0 where they are one. */
INLINE void sp2(const double *k1, const double *k2, const V3 *p1, const V3 *p2,
                const double *root1, double *t1, double *t2, double *one)
{
    double cr[3] = {k1[1] * k2[2] - k1[2] * k2[1], k1[2] * k2[0] - k1[0] * k2[2],
                    k1[0] * k2[1] - k1[1] * k2[0]};
    const double c = k1[0] * k2[0] + k1[1] * k2[1] + k1[2] * k2[2];
    const double s2 = cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2], rs2 = sqrt(s2), is2 = 1 / s2;
    V3 u1, u2, x;
    for (int b = 0; b < BRANCHES; b++) {
        const double n1 = sqrt(p1->x[b] * p1->x[b] + p1->y[b] * p1->y[b] + p1->z[b] * p1->z[b]);
        const double n2 = sqrt(p2->x[b] * p2->x[b] + p2->y[b] * p2->y[b] + p2->z[b] * p2->z[b]);
        const double i1 = 1.0 / (n1 > 0.0 ? n1 : 1.0), i2 = 1.0 / (n2 > 0.0 ? n2 : 1.0);
        const double ux = p1->x[b] * i1, uy = p1->y[b] * i1, uz = p1->z[b] * i1;
        const double vx = p2->x[b] * i2, vy = p2->y[b] * i2, vz = p2->z[b] * i2;
        u1.x[b] = ux, u1.y[b] = uy, u1.z[b] = uz, u2.x[b] = vx, u2.y[b] = vy, u2.z[b] = vz;
        const double a1 = k1[0] * ux + k1[1] * uy + k1[2] * uz;
        const double a2 = k2[0] * vx + k2[1] * vy + k2[2] * vz;
        const double a = (a1 - c * a2) * is2, bb = (a2 - c * a1) * is2;
        const double ex = k1[1] * uz - k1[2] * uy, ey = k1[2] * ux - k1[0] * uz;
        const double ez = k1[0] * uy - k1[1] * ux;
        const double r = sqrt(ex * ex + ey * ey + ez * ez) * rs2, d = a2 - c * a1;
        const double g2 = (r - d) * (r + d) * (is2 * is2), q = (r + fabs(d)) * is2;
        one[b] = fabs(g2) <= 8 * DBL_EPSILON * (q * q) || g2 < 0.0 ? 1.0 : 0.0;
        const double g = sqrt(g2 < 0.0 ? 0.0 : g2);
        const double sg = root1[b] == 1.0 || (root1[b] == 2.0 && one[b] == 0.0) ? -g : g;
        x.x[b] = (a * k1[0] + bb * k2[0]) + sg * cr[0];
        x.y[b] = (a * k1[1] + bb * k2[1]) + sg * cr[1];
        x.z[b] = (a * k1[2] + bb * k2[2]) + sg * cr[2];
    }
    sp1(k1, &u1, &x, t1);
    sp1(k2, &u2, &x, t2);
    for (int b = 0; b < BRANCHES; b++) {
        const int none = root1[b] == 1.0 && one[b] != 0.0;
        t1[b] = none ? NAN : t1[b];
        t2[b] = none ? NAN : t2[b];
    }
}

/* root1 of sp2: 1 where lane b & bit */
INLINE void roots_of(int bit, double *root1)
{
    for (int b = 0; b < BRANCHES; b++) root1[b] = (b & bit) ? 1.0 : 0.0;
}

/* ------------------------------------------------------------------ the geometries */
/* Geometry vector offsets (six_r.c exports them as SIX_R_LAYOUT). */
enum Geometry { MEETING, SLIDE, PARALLEL, THREE, SPHERICAL_GENERAL, THREE_SKEW, N_GEOMETRIES };
enum Layout {
    G_CODE = 0, G_SCALE = 1, G_H = 2, G_P = 20, G_O = 38, G_C = 41, G_CEE = 44, G_WAXES = 47,
    G_WR0 = 56, G_WOFF = 65, G_F3 = 68, G_WP = 77, G_R0 = 80, G_P6T = 89, G_S3 = 92, G_S4 = 93,
    G_V = 94, SIX_R_SIZE = 97
};

/* q (8, 6) of the lanes' angles q1..q6 */
INLINE void store(double *const t[6], double q[8][6])
{
    for (int b = 0; b < BRANCHES; b++)
        for (int j = 0; j < 6; j++) q[b][j] = t[j][b];
}

/* Lane b's wrist solution b & 1 of its arm branch (q1, q2, q3): q4, q5, q6 (offsets removed,
 * wrapped). With K = R_t R0_w^T, G = R_3^T K = F3^T R(h3, -q3) R(h2, -q2) R(h1, -q1) K is
 * applied to w3 and to the normal of w3 (the reference forms G itself). */
INLINE void with_wrist(const double *g, const double *Rt, const double *q1, const double *q2,
                       const double *q3, double *t4, double *t5, double *t6)
{
    const double *h = g + G_H, *w1 = g + G_WAXES, *w2 = w1 + 3, *w3 = w1 + 6, *n = g + G_WP;
    double K[9], Kw[3], Kn[3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            K[3 * i + j] = Rt[3 * i] * g[G_WR0 + 3 * j] + Rt[3 * i + 1] * g[G_WR0 + 3 * j + 1] +
                           Rt[3 * i + 2] * g[G_WR0 + 3 * j + 2];
    for (int i = 0; i < 3; i++) {
        Kw[i] = K[3 * i] * w3[0] + K[3 * i + 1] * w3[1] + K[3 * i + 2] * w3[2];
        Kn[i] = K[3 * i] * n[0] + K[3 * i + 1] * n[1] + K[3 * i + 2] * n[2];
    }
    V3 a, c, Gw, Gn, W3;
    V m1, m2, m3, S1, C1, S2, C2, S3, C3;
    for (int b = 0; b < BRANCHES; b++) m1[b] = -q1[b], m2[b] = -q2[b], m3[b] = -q3[b];
    sincos_lanes(m1, S1, C1);
    sincos_lanes(m2, S2, C2);
    if (g[G_CODE] != SLIDE) sincos_lanes(m3, S3, C3);
    for (int pass = 0; pass < 2; pass++) { /* G w3, then G n */
        v3_set(&a, pass ? Kn : Kw);
        v3_turn(h, S1, C1, &a, &c);
        v3_turn(h + 3, S2, C2, &c, &a);
        if (g[G_CODE] != SLIDE) {
            v3_turn(h + 6, S3, C3, &a, &c);
            a = c;
        }
        v3_tmul(g + G_F3, &a, pass ? &Gn : &Gw);
    }
    v3_set(&W3, w3);
    const double mw1[3] = {-w1[0], -w1[1], -w1[2]};
    /* solution 0: sp2's root 1 (the intermediate axis on the w1 x w2 side), solution 1: root
     * 0; where the roots are one, both take root 0 */
    V root1, one;
    for (int b = 0; b < BRANCHES; b++) root1[b] = (b & 1) ? 0.0 : 2.0;
    sp2(mw1, w2, &Gw, &W3, root1, t4, t5, one);
    for (int b = 0; b < BRANCHES; b++) m1[b] = -t4[b], m2[b] = -t5[b];
    v3_rotate(w1, m1, &Gn, &a);
    v3_rotate(w2, m2, &a, &c);
    v3_set(&a, n);
    sp1(w3, &a, &c, t6);
    for (int b = 0; b < BRANCHES; b++) {
        t4[b] -= g[G_WOFF], t5[b] -= g[G_WOFF + 1], t6[b] -= g[G_WOFF + 2];
    }
    wrap_mod(t4);
    wrap_mod(t5);
    wrap_mod(t6);
}

/* Spherical wrist, axes 1 and 2 meeting in o (joint 3 prismatic when SLIDE): lane b's arm
 * branch b >> 1 is q3's root b >> 2 and subproblem 2's root (b >> 1) & 1. */
INLINE void meeting(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *o = g + G_O, *c = g + G_C, *p3 = g + G_P + 6, *ce = g + G_CEE;
    double w[3], cp[3], op[3], u[3];
    for (int i = 0; i < 3; i++) {
        const double rc = Rt[3 * i] * ce[0] + Rt[3 * i + 1] * ce[1] + Rt[3 * i + 2] * ce[2];
        w[i] = (T[4 * i + 3] + rc) - o[i];
        cp[i] = c[i] - p3[i], op[i] = o[i] - p3[i], u[i] = c[i] - o[i];
    }
    const double r = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    V q1, q2, q3, q4, q5, q6, R;
    V3 v, a;
    if (g[G_CODE] == SLIDE) {
        const double bb = h[6] * u[0] + h[7] * u[1] + h[8] * u[2];
        const double disc = bb * bb - (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) + r * r;
        const double root = sqrt(disc < 0.0 ? 0.0 : disc);
        for (int b = 0; b < BRANCHES; b++)
            q3[b] = (b & 4) ? (disc > 0.0 ? -bb - root : NAN) : -bb + root;
        for (int b = 0; b < BRANCHES; b++) {
            v.x[b] = u[0] + q3[b] * h[6], v.y[b] = u[1] + q3[b] * h[7];
            v.z[b] = u[2] + q3[b] * h[8];
        }
    } else {
        for (int b = 0; b < BRANCHES; b++) R[b] = r;
        sp3(h + 6, cp, op, R, 4, q3);
        v3_set(&a, cp);
        v3_rotate(h + 6, q3, &a, &v);
        for (int b = 0; b < BRANCHES; b++)
            v.x[b] += p3[0] - o[0], v.y[b] += p3[1] - o[1], v.z[b] += p3[2] - o[2];
    }
    const double mh1[3] = {-h[0], -h[1], -h[2]};
    V root1, one;
    roots_of(2, root1);
    v3_set(&a, w);
    sp2(mh1, h + 3, &a, &v, root1, q1, q2, one); /* R_1^T w = R_2 v */
    with_wrist(g, Rt, q1, q2, q3, q4, q5, q6);
    double *const t[6] = {q1, q2, q3, q4, q5, q6};
    store(t, q);
}

/* Spherical wrist, axes 2 and 3 parallel: lane b's arm branch b >> 1 is q1's root b >> 2 and
 * q3's root (b >> 1) & 1. */
INLINE void parallel(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *p = g + G_P, *c = g + G_C, *ce = g + G_CEE;
    double w[3], cp3[3], p23[3], p32[3], p21[3], d;
    for (int i = 0; i < 3; i++) {
        const double rc = Rt[3 * i] * ce[0] + Rt[3 * i + 1] * ce[1] + Rt[3 * i + 2] * ce[2];
        w[i] = (T[4 * i + 3] + rc) - p[i];
        cp3[i] = c[i] - p[6 + i], p23[i] = p[3 + i] - p[6 + i], p32[i] = p[6 + i] - p[3 + i];
        p21[i] = p[3 + i] - p[i];
    }
    d = h[3] * (c[0] - p[0]) + h[4] * (c[1] - p[1]) + h[5] * (c[2] - p[2]);
    const double mh1[3] = {-h[0], -h[1], -h[2]};
    V q1, q2, q3, q4, q5, q6, D, m;
    V3 H2, Wv, delta, a, e;
    v3_set(&H2, h + 3);
    v3_set(&Wv, w);
    for (int b = 0; b < BRANCHES; b++) D[b] = d;
    sp4(&H2, mh1, &Wv, D, 4, q1);
    for (int b = 0; b < BRANCHES; b++) m[b] = -q1[b];
    v3_rotate(h, m, &Wv, &delta);
    for (int b = 0; b < BRANCHES; b++)
        delta.x[b] -= p21[0], delta.y[b] -= p21[1], delta.z[b] -= p21[2];
    v3_norm(&delta, D);
    sp3(h + 6, cp3, p23, D, 2, q3);
    v3_set(&a, cp3);
    v3_rotate(h + 6, q3, &a, &e);
    for (int b = 0; b < BRANCHES; b++)
        e.x[b] = p32[0] + e.x[b], e.y[b] = p32[1] + e.y[b], e.z[b] = p32[2] + e.z[b];
    sp1(h + 3, &e, &delta, q2);
    with_wrist(g, Rt, q1, q2, q3, q4, q5, q6);
    double *const t[6] = {q1, q2, q3, q4, q5, q6};
    store(t, q);
}

/* Joints 2-4 of an arm with axes 2-4 parallel (directions h + 3, h + 6): with xr = R_1^T x
 * and w, the step from joint 4 to the wrist turned by total = q2 + q3 + q4 (lanes), the
 * planar 2R of joints 2, 3 (subproblem 3 for q3, subproblem 1 for q2; p21, p23, p34 the steps
 * between the axes' points, m23 = -p23), then q4 = s4 (total - q2 - s3 q3), wrapped. */
INLINE void elbow_23(const double *h, const double *p21, const double *p23, const double *p34,
                     const double *m23, double s3, double s4, const V3 *xr, const V3 *w,
                     const double *total, double *q2, double *q3, double *q4)
{
    V D;
    V3 delta, a, c;
    for (int b = 0; b < BRANCHES; b++) {
        delta.x[b] = (xr->x[b] - p21[0]) - w->x[b];
        delta.y[b] = (xr->y[b] - p21[1]) - w->y[b];
        delta.z[b] = (xr->z[b] - p21[2]) - w->z[b];
    }
    v3_norm(&delta, D);
    sp3(h + 6, p34, m23, D, 1, q3);
    v3_set(&a, p34);
    v3_rotate(h + 6, q3, &a, &c);
    for (int b = 0; b < BRANCHES; b++)
        c.x[b] = p23[0] + c.x[b], c.y[b] = p23[1] + c.y[b], c.z[b] = p23[2] + c.z[b];
    sp1(h + 3, &c, &delta, q2);
    for (int b = 0; b < BRANCHES; b++) q4[b] = s4 * (total[b] - q2[b] - s3 * q3[b]);
    wrap_mod(q4);
}

/* Axes 2-4 parallel, axes 5 and 6 meeting in o56: lane b takes q1's root b >> 2, q5's
 * (b >> 1) & 1, q3's b & 1. */
INLINE void three(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *p = g + G_P, *o56 = g + G_O, *v = g + G_V, *R0 = g + G_R0;
    const double s3 = g[G_S3], s4 = g[G_S4];
    double R[9], x[3], p21[3], p23[3], p34[3], m23[3], p45[3], Rh6[3], Rv[3];
    for (int i = 0; i < 3; i++) /* R = R_t R0^T */
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = Rt[3 * i] * R0[3 * j] + Rt[3 * i + 1] * R0[3 * j + 1] +
                           Rt[3 * i + 2] * R0[3 * j + 2];
    const double *P6 = g + G_P6T, *h6 = h + 15;
    for (int i = 0; i < 3; i++) {
        const double rp = R[3 * i] * P6[0] + R[3 * i + 1] * P6[1] + R[3 * i + 2] * P6[2];
        x[i] = (T[4 * i + 3] - p[i]) - rp;
        Rh6[i] = R[3 * i] * h6[0] + R[3 * i + 1] * h6[1] + R[3 * i + 2] * h6[2];
        Rv[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
        p21[i] = p[3 + i] - p[i], p23[i] = p[6 + i] - p[3 + i], p34[i] = p[9 + i] - p[6 + i];
        m23[i] = -p23[i], p45[i] = o56[i] - p[9 + i];
    }
    const double fixed = 0.5 * ((p45[0] * p45[0] + p45[1] * p45[1] + p45[2] * p45[2]) -
                                (p23[0] * p23[0] + p23[1] * p23[1] + p23[2] * p23[2]) -
                                (p34[0] * p34[0] + p34[1] * p34[1] + p34[2] * p34[2]));
    const double d1 = h[3] * (o56[0] - p[0]) + h[4] * (o56[1] - p[1]) + h[5] * (o56[2] - p[2]);
    const double mh1[3] = {-h[0], -h[1], -h[2]};
    V q1, q2, q3, q4, q5, q6, t0, D, m, total, mid;
    V3 H2, X, xr, y, Mv, a, c, P45;
    v3_set(&H2, h + 3);
    v3_set(&X, x);
    for (int b = 0; b < BRANCHES; b++) D[b] = d1;
    sp4(&H2, mh1, &X, D, 4, q1);
    V S1, C1;
    for (int b = 0; b < BRANCHES; b++) m[b] = -q1[b];
    sincos_lanes(m, S1, C1);
    v3_turn(h, S1, C1, &X, &xr); /* R_1^T x */
    v3_set(&a, Rh6);
    v3_turn(h, S1, C1, &a, &y); /* M h_6, M = R_1^T R */
    v3_set(&a, Rv);
    v3_turn(h, S1, C1, &a, &Mv);
    v3_set(&a, h6);
    V root1, one;
    roots_of(2, root1);
    sp2(h + 3, h + 12, &y, &a, root1, total, q5, one); /* R(h_2, -total) M h_6 = R_5 h_6 */
    /* the wrist singular: total and q6 turn about one axis; the planar arm mid-reach */
    V3 A;
    int any_free = 0;
    for (int b = 0; b < BRANCHES; b++) {
        total[b] = -total[b];
        const double cx = h[4] * y.z[b] - h[5] * y.y[b], cy = h[5] * y.x[b] - h[3] * y.z[b];
        const double cz = h[3] * y.y[b] - h[4] * y.x[b];
        m[b] = sqrt(cx * cx + cy * cy + cz * cz) <= FREE;
        any_free |= m[b] != 0.0;
        A.x[b] = xr.x[b] - p21[0], A.y[b] = xr.y[b] - p21[1], A.z[b] = xr.z[b] - p21[2];
        mid[b] = 0.5 * (A.x[b] * A.x[b] + A.y[b] * A.y[b] + A.z[b] * A.z[b]) + fixed;
    }
    if (any_free) {
        v3_set(&P45, p45);
        sp4(&A, h + 3, &P45, mid, 0, t0);
        for (int b = 0; b < BRANCHES; b++) total[b] = m[b] != 0.0 ? t0[b] : total[b];
    }
    V St, Ct, mSt;
    sincos_lanes(total, St, Ct);
    for (int b = 0; b < BRANCHES; b++) mSt[b] = -St[b];
    v3_turn(h + 3, mSt, Ct, &Mv, &a); /* by -total */
    for (int b = 0; b < BRANCHES; b++) m[b] = -q5[b];
    v3_rotate(h + 12, m, &a, &c);
    v3_set(&a, v);
    sp1(h6, &a, &c, q6);
    v3_set(&P45, p45);
    v3_turn(h + 3, St, Ct, &P45, &a);
    elbow_23(h, p21, p23, p34, m23, s3, s4, &xr, &a, total, q2, q3, q4);
    double *const t[6] = {q1, q2, q3, q4, q5, q6};
    store(t, q);
}

/* lanes whose root (b >> 1) is NaN: every angle NaN */
INLINE void drop_missing(const double *root, double *const t[6])
{
    for (int b = 0; b < BRANCHES; b++)
        if (isnan(root[b >> 1]))
            for (int j = 0; j < 6; j++) t[j][b] = NAN;
}

/* Spherical wrist, axes 1-3 general: subproblem 5 (p0 = p_1 - p_2, k1 = -h_1, p1 = w - p_1,
 * k2 = h_2, p2 = p_3 - p_2, k3 = h_3, p3 = c - p_3) by subproblem 6 in (q1, q3), then q2 by
 * subproblem 1; lane b takes arm root b >> 1 and wrist solution b & 1. */
INLINE void spherical_general(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *p = g + G_P, *c = g + G_C, *ce = g + G_CEE;
    double W[3], p0[3], p2[3], p3[3], k1[3], mk2[3], hp0[3], mp2[3];
    for (int i = 0; i < 3; i++) {
        const double rc = Rt[3 * i] * ce[0] + Rt[3 * i + 1] * ce[1] + Rt[3 * i + 2] * ce[2];
        W[i] = (T[4 * i + 3] + rc) - p[i];
        p0[i] = p[i] - p[3 + i], p2[i] = p[6 + i] - p[3 + i], p3[i] = c[i] - p[6 + i];
        k1[i] = -h[i], mk2[i] = -h[3 + i], hp0[i] = 2.0 * p0[i], mp2[i] = -2.0 * p2[i];
    }
    const double *k2 = h + 3, *k3 = h + 6;
    const double d1 = dot3(k2, p2) - dot3(k2, p0);
    const double d2 = dot3(p2, p2) + dot3(p3, p3) - dot3(p0, p0) - dot3(W, W);
    const double *const hh[4] = {k2, mk2, hp0, mp2}, *const kk[4] = {k1, k3, k1, k3};
    const double *const pp[4] = {W, p3, W, p3};
    double r1[4], r3[4];
    double near;
    sp6_pair(hh, kk, pp, d1, d2, r1, r3, &near);
    V q1, q2, q3, q4, q5, q6;
    V3 a, x, y;
    for (int b = 0; b < BRANCHES; b++) q1[b] = r1[b >> 1], q3[b] = r3[b >> 1];
    v3_set(&a, W);
    v3_rotate(k1, q1, &a, &x);
    v3_set(&a, p3);
    v3_rotate(k3, q3, &a, &y);
    for (int b = 0; b < BRANCHES; b++) {
        x.x[b] += p0[0], x.y[b] += p0[1], x.z[b] += p0[2];
        y.x[b] += p2[0], y.y[b] += p2[1], y.z[b] += p2[2];
    }
    sp1(k2, &y, &x, q2);
    with_wrist(g, Rt, q1, q2, q3, q4, q5, q6);
    double *const t[6] = {q1, q2, q3, q4, q5, q6};
    drop_missing(r1, t);
    store(t, q);
}

/* Axes 2-4 parallel, axes 5 and 6 skew: subproblem 6 in (q1, q5) on h_2 . R(-h_1, q1) x -
 * h_2 . R_5 (p_6 - p_5) = h_2 . (p_5 - p_1) and h_2 . R(-h_1, q1) R h_6 - h_2 . R_5 h_6 = 0;
 * lane b takes root b >> 1 of (q1, q5) and q3's root b & 1. */
INLINE void three_skew(const double *g, const double *T, const double *Rt, double q[8][6])
{
    const double *h = g + G_H, *p = g + G_P, *v = g + G_V, *R0 = g + G_R0, *P6 = g + G_P6T;
    const double s3 = g[G_S3], s4 = g[G_S4], *h2 = h + 3, *h5 = h + 12, *h6 = h + 15;
    double R[9], x[3], Rh6[3], Rv[3], p21[3], p23[3], p34[3], m23[3], p45[3], p56[3];
    double mh1[3], mh2[3], d1;
    for (int i = 0; i < 3; i++) /* R = R_t R0^T */
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = Rt[3 * i] * R0[3 * j] + Rt[3 * i + 1] * R0[3 * j + 1] +
                           Rt[3 * i + 2] * R0[3 * j + 2];
    for (int i = 0; i < 3; i++) {
        const double rp = R[3 * i] * P6[0] + R[3 * i + 1] * P6[1] + R[3 * i + 2] * P6[2];
        x[i] = (T[4 * i + 3] - p[i]) - rp;
        Rh6[i] = R[3 * i] * h6[0] + R[3 * i + 1] * h6[1] + R[3 * i + 2] * h6[2];
        Rv[i] = R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
        p21[i] = p[3 + i] - p[i], p23[i] = p[6 + i] - p[3 + i], p34[i] = p[9 + i] - p[6 + i];
        m23[i] = -p23[i], p45[i] = p[12 + i] - p[9 + i], p56[i] = p[15 + i] - p[12 + i];
        mh1[i] = -h[i], mh2[i] = -h2[i];
    }
    {
        const double p51[3] = {p[12] - p[0], p[13] - p[1], p[14] - p[2]};
        d1 = dot3(h2, p51);
    }
    const double *const hh[4] = {h2, mh2, h2, mh2}, *const kk[4] = {mh1, h5, mh1, h5};
    const double *const pp[4] = {x, p56, Rh6, h6};
    double r1[4], r5[4];
    double near;
    sp6_pair(hh, kk, pp, d1, 0.0, r1, r5, &near);
    V q1, q2, q3, q4, q5, q6, m, S1, C1, total, t0, mid;
    V3 a, c, X, xr, y, Mv, e, A;
    for (int b = 0; b < BRANCHES; b++) q1[b] = r1[b >> 1], q5[b] = r5[b >> 1], m[b] = -q1[b];
    sincos_lanes(m, S1, C1);
    v3_set(&X, x);
    v3_turn(h, S1, C1, &X, &xr); /* R_1^T x */
    v3_set(&a, Rh6);
    v3_turn(h, S1, C1, &a, &y); /* M h_6, M = R_1^T R */
    v3_set(&a, Rv);
    v3_turn(h, S1, C1, &a, &Mv);
    V S5, C5;
    sincos_lanes(q5, S5, C5);
    v3_set(&a, h6);
    v3_turn(h5, S5, C5, &a, &c); /* R_5 h_6 */
    sp1(h2, &c, &y, total);
    v3_set(&a, p56);
    v3_turn(h5, S5, C5, &a, &e);
    int any_free = 0;
    const double fixed = dot3(p23, p23) + dot3(p34, p34);
    for (int b = 0; b < BRANCHES; b++) {
        e.x[b] += p45[0], e.y[b] += p45[1], e.z[b] += p45[2];
        const double cx = h2[1] * y.z[b] - h2[2] * y.y[b], cy = h2[2] * y.x[b] - h2[0] * y.z[b];
        const double cz = h2[0] * y.y[b] - h2[1] * y.x[b];
        m[b] = sqrt(cx * cx + cy * cy + cz * cz) <= FREE;
        any_free |= m[b] != 0.0;
        A.x[b] = xr.x[b] - p21[0], A.y[b] = xr.y[b] - p21[1], A.z[b] = xr.z[b] - p21[2];
        const double ee = e.x[b] * e.x[b] + e.y[b] * e.y[b] + e.z[b] * e.z[b];
        mid[b] = 0.5 * (A.x[b] * A.x[b] + A.y[b] * A.y[b] + A.z[b] * A.z[b]) +
                 0.5 * (ee - fixed);
    }
    if (any_free) { /* the wrist singular: the planar arm of joints 2, 3 mid-reach */
        sp4(&A, h2, &e, mid, 0, t0);
        for (int b = 0; b < BRANCHES; b++) total[b] = m[b] != 0.0 ? t0[b] : total[b];
    }
    V St, Ct, mSt, mS5;
    sincos_lanes(total, St, Ct);
    for (int b = 0; b < BRANCHES; b++) mSt[b] = -St[b], mS5[b] = -S5[b];
    v3_turn(h2, mSt, Ct, &Mv, &a); /* by -total */
    v3_turn(h5, mS5, C5, &a, &c);  /* by -q5 */
    v3_set(&a, v);
    sp1(h6, &a, &c, q6);
    v3_turn(h2, St, Ct, &e, &a);
    elbow_23(h, p21, p23, p34, m23, s3, s4, &xr, &a, total, q2, q3, q4);
    double *const t[6] = {q1, q2, q3, q4, q5, q6};
    drop_missing(r1, t);
    store(t, q);
}

#endif
