/* Subproblems 5 and 6 of the 6R closed forms (six_r_algebra.h): two equations linear in the
 * cosines and sines of two angles, a trigonometric quartic. The numpy reference is
 * kinchain.ik.subproblems (two_angles, _trig_roots: formulas and conventions in their
 * docstrings); the same steps here, once per target (not per lane: the lanes then take one root
 * each), except the quartic's roots: numpy takes the eigenvalues of its companion matrix, this
 * file Aberth's simultaneous iteration on the same monic quartic (both then the same guarded
 * Newton steps on F, so simple roots agree to rounding; near-double roots to about 1e-8).
 */
#ifndef KINCHAIN_SIX_R_QUARTIC_H
#define KINCHAIN_SIX_R_QUARTIC_H

#include "chain.h"

#define IMAG_TOL 1e-6 /* a root |Im x| <= this x (1 + |x|) is real (a near-double root) */
#define DUP_TOL 1e-7  /* rad: two roots closer than this are one (a tangency) */
#define FLAT_TOL 1e-13 /* relative: a trig quartic this flat holds for every angle, or none */
#define NEWTON_STEPS 4
#define ABERTH_ITER 80

typedef struct { double re, im; } Cx;

INLINE Cx cx_mul(Cx a, Cx b) { return (Cx){a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
INLINE Cx cx_div(Cx a, Cx b)
{
    const double n = b.re * b.re + b.im * b.im;
    return (Cx){(a.re * b.re + a.im * b.im) / n, (a.im * b.re - a.re * b.im) / n};
}

/* (c0, cc, cs) with a . R(k, t) v = c0 + cc cos t + cs sin t (subproblems._harmonic) */
INLINE void harmonic(const double *k, const double *v, const double *a, double *c)
{
    const double kv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2],
                          k[0] * v[1] - k[1] * v[0]};
    c[0] = dot3(a, k) * dot3(k, v);
    c[1] = dot3(a, v) - c[0];
    c[2] = dot3(a, kv);
}

/* F(t) = c0 + c1 cos t + c2 sin t + c3 cos 2t + c4 sin 2t, and F'(t) into *df */
INLINE double trig_f(const double *c, double t, double *df)
{
    const double C = cos(t), S = sin(t), C2 = cos(2 * t), S2 = sin(2 * t);
    *df = -c[1] * S + c[2] * C - 2 * c[3] * S2 + 2 * c[4] * C2;
    return c[0] + c[1] * C + c[2] * S + c[3] * C2 + c[4] * S2;
}

/* The roots z (4) of the monic x^4 + a[3] x^3 + a[2] x^2 + a[1] x + a[0] (Aberth-Ehrlich: each
 * z_k moves by w = r / (1 - r sum_j 1 / (z_k - z_j)), r = p / p' at z_k, until every step is
 * within rounding of its root). */
static void quartic_roots(const double *a, Cx *z)
{
    double rho = fabs(a[3]);
    rho = fmax(rho, sqrt(fabs(a[2])));
    rho = fmax(rho, cbrt(fabs(a[1])));
    rho = fmax(rho, sqrt(sqrt(fabs(a[0]))));
    rho = rho > 0.0 ? rho : 1.0;
    for (int k = 0; k < 4; k++) { /* off the real axis and off symmetry */
        const double ang = 0.4 + k * (PI_HI / 2);
        z[k] = (Cx){rho * cos(ang), rho * sin(ang)};
    }
    double last[4] = {INFINITY, INFINITY, INFINITY, INFINITY};
    int done[4] = {0, 0, 0, 0};
    for (int it = 0; it < ABERTH_ITER; it++) {
        int moving = 0;
        for (int k = 0; k < 4; k++) {
            if (done[k]) continue;
            Cx p = {1.0, 0.0}, dp = {0.0, 0.0};
            for (int i = 3; i >= 0; i--) { /* Horner: p and p' */
                dp = cx_mul(dp, z[k]);
                dp.re += p.re, dp.im += p.im;
                p = cx_mul(p, z[k]);
                p.re += a[i];
            }
            if (p.re == 0.0 && p.im == 0.0) {
                done[k] = 1;
                continue;
            }
            if (dp.re == 0.0 && dp.im == 0.0) dp = (Cx){DBL_EPSILON, 0.0};
            const Cx r = cx_div(p, dp);
            Cx s = {0.0, 0.0};
            for (int j = 0; j < 4; j++) {
                if (j == k) continue;
                const Cx d = {z[k].re - z[j].re, z[k].im - z[j].im};
                if (d.re == 0.0 && d.im == 0.0) continue;
                const Cx q = cx_div((Cx){1.0, 0.0}, d);
                s.re += q.re, s.im += q.im;
            }
            const Cx rs = cx_mul(r, s);
            const Cx w = cx_div(r, (Cx){1.0 - rs.re, -rs.im});
            z[k].re -= w.re, z[k].im -= w.im;
            /* a root is done once its step is within rounding (|w| <= 4 eps max(|z|, 1);
             * squared: libm's hypot would be half the time), or stops shrinking below 1e-8
             * max(|z|, 1) (a cluster's rounding; near-double roots are then polished on F) */
            const double step2 = w.re * w.re + w.im * w.im;
            const double size2 = z[k].re * z[k].re + z[k].im * z[k].im;
            const double unit2 = size2 > 1.0 ? size2 : 1.0;
            done[k] = step2 <= 16 * DBL_EPSILON * DBL_EPSILON * unit2 ||
                      (step2 >= last[k] && step2 <= 1e-16 * unit2);
            last[k] = step2;
            moving |= !done[k];
        }
        if (!moving) break;
    }
}

/* numpy's pi - mod(pi - t, 2 pi) for one angle */
INLINE double wrap1(double t)
{
    const double y = 2 * PI_HI, x = PI_HI - t;
    double m = fmod(x, y);
    if (m != 0.0 && m < 0.0) m += y;
    return PI_HI - (m == 0.0 ? 0.0 : m);
}

/* four angles ascending, NaN last */
INLINE void sort4(double *t)
{
    for (int i = 1; i < 4; i++)
        for (int j = i; j > 0; j--) {
            const double a = t[j - 1], b = t[j];
            if (isnan(a) ? !isnan(b) : (!isnan(b) && b < a)) t[j - 1] = b, t[j] = a;
            else break;
        }
}

/* the wrapped difference |angle(e^{i (a - b)})| */
INLINE double angle_gap(double a, double b) { return fabs(atan2(sin(a - b), cos(a - b))); }

/* The real roots t (4, NaN-padded, ascending) of F(t) = 0 (trig_f; c (5)): t = b + 2 atan x,
 * b = a + pi, a the angle of the largest of 8 samples of |F|, x the real roots of (1 + x^2)^2 F
 * (subproblems._trig_roots); *near: the least |Im x| / (1 + |x|) of the roots not taken as
 * real (INFINITY where none), how near the quartic is to more real roots. */
static void trig_roots(const double *c, double *t, double *near)
{
    const double size = fabs(c[0]) + fabs(c[1]) + fabs(c[2]) + fabs(c[3]) + fabs(c[4]);
    const int flat = fabs(c[1]) + fabs(c[2]) + fabs(c[3]) + fabs(c[4]) <= FLAT_TOL * size;
    t[0] = t[1] = t[2] = t[3] = NAN;
    *near = INFINITY;
    if (flat) {
        if (fabs(c[0]) <= FLAT_TOL * size) t[0] = 0.0; /* every angle: one stands for them */
        return;
    }
    double best = -1.0, a = 0.0, df;
    for (int j = 0; j < 8; j++) {
        const double s = j * (PI_HI / 4), f = fabs(trig_f(c, s, &df));
        if (f > best) best = f, a = s;
    }
    const double b = a + PI_HI, cb = cos(b), sb = sin(b), c2b = cos(2 * b), s2b = sin(2 * b);
    const double c1 = c[1] * cb + c[2] * sb, c2 = c[2] * cb - c[1] * sb;
    const double c3 = c[3] * c2b + c[4] * s2b, c4 = c[4] * c2b - c[3] * s2b;
    const double e[5] = {c[0] + c1 + c3, 2 * c2 + 4 * c4, 2 * c[0] - 6 * c3, 2 * c2 - 4 * c4,
                         c[0] - c1 + c3};
    const double lead = e[4] == 0.0 ? 1.0 : e[4];
    const double m[4] = {e[0] / lead, e[1] / lead, e[2] / lead, e[3] / lead};
    Cx z[4];
    quartic_roots(m, z);
    for (int k = 0; k < 4; k++) {
        const double mod = hypot(z[k].re, z[k].im), off = fabs(z[k].im) / (1.0 + mod);
        if (!(fabs(z[k].im) <= IMAG_TOL * (1.0 + mod))) {
            *near = off < *near ? off : *near;
            continue;
        }
        double x = b + 2 * atan(z[k].re), d, f = trig_f(c, x, &d);
        for (int s = 0; s < NEWTON_STEPS; s++) { /* a step only where it lowers |F| */
            double step = d != 0.0 ? f / d : 0.0, dn;
            step = step > 0.1 ? 0.1 : step < -0.1 ? -0.1 : step;
            const double xn = x - step, fn = trig_f(c, xn, &dn);
            if (fabs(fn) < fabs(f)) x = xn, f = fn, d = dn;
        }
        t[k] = wrap1(x);
    }
    sort4(t);
    for (int i = 1; i < 4; i++)
        for (int j = 0; j < i; j++)
            if (angle_gap(t[i], t[j]) < DUP_TOL) t[i] = NAN;
    sort4(t);
}

/* (t1, t2) (4 each, NaN-padded) with A [cos t1, sin t1, cos t2, sin t2] = d, A (2 x 4,
 * row-major): the better-conditioned 2 x 2 block is solved for, the other angle is free;
 * *near as trig_roots (subproblems.two_angles_near) */
static void two_angles(const double *A, const double *d, double *t1, double *t2, double *near)
{
    const double *a1 = A, *a2 = A + 2; /* the blocks: rows at A[0..3], A[4..7] */
    double cond[2];
    for (int i = 0; i < 2; i++) {
        const double *M = i ? a2 : a1;
        const double det = M[0] * M[5] - M[1] * M[4];
        const double n = M[0] * M[0] + M[1] * M[1] + M[4] * M[4] + M[5] * M[5];
        cond[i] = fabs(det) / (n > 1e-300 ? n : 1e-300);
    }
    const int swap = cond[0] > cond[1];
    const double *F = swap ? a2 : a1, *S = swap ? a1 : a2; /* free, solved */
    const double det = S[0] * S[5] - S[1] * S[4];
    const double adj[4] = {S[5], -S[1], -S[4], S[0]};
    const double g[2] = {adj[0] * d[0] + adj[1] * d[1], adj[2] * d[0] + adj[3] * d[1]};
    const double G[4] = {-(adj[0] * F[0] + adj[1] * F[4]), -(adj[0] * F[1] + adj[1] * F[5]),
                         -(adj[2] * F[0] + adj[3] * F[4]), -(adj[2] * F[1] + adj[3] * F[5])};
    const double S00 = G[0] * G[0] + G[2] * G[2], S11 = G[1] * G[1] + G[3] * G[3];
    const double S01 = G[0] * G[1] + G[2] * G[3];
    const double coef[5] = {(g[0] * g[0] + g[1] * g[1]) - det * det + 0.5 * (S00 + S11),
                            2 * (G[0] * g[0] + G[2] * g[1]), 2 * (G[1] * g[0] + G[3] * g[1]),
                            0.5 * (S00 - S11), S01};
    double tf[4], ts[4];
    trig_roots(coef, tf, near);
    const double sg = det > 0.0 ? 1.0 : det < 0.0 ? -1.0 : 0.0;
    for (int k = 0; k < 4; k++) {
        const double u0 = cos(tf[k]), u1 = sin(tf[k]);
        const double v0 = g[0] + (G[0] * u0 + G[1] * u1), v1 = g[1] + (G[2] * u0 + G[3] * u1);
        ts[k] = isnan(tf[k]) ? NAN : atan2(sg * v1, sg * v0);
    }
    for (int k = 0; k < 4; k++) t1[k] = swap ? ts[k] : tf[k], t2[k] = swap ? tf[k] : ts[k];
}

/* Subproblem 6 on one pair of angles: h_i . R(k_i, t) p_i, i = 0..3, the first and third of
 * t1, the second and fourth of t2; sums d1, d2; *near as trig_roots (subproblems.sp6_near) */
static void sp6_pair(const double *const h[4], const double *const k[4], const double *const p[4],
                     double d1, double d2, double *t1, double *t2, double *near)
{
    double H[4][3];
    for (int i = 0; i < 4; i++) harmonic(k[i], p[i], h[i], H[i]);
    const double A[8] = {H[0][1], H[0][2], H[1][1], H[1][2], H[2][1], H[2][2], H[3][1], H[3][2]};
    const double d[2] = {d1 - H[0][0] - H[1][0], d2 - H[2][0] - H[3][0]};
    two_angles(A, d, t1, t2, near);
}

#endif
