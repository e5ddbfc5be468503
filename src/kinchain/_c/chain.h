/* The chain model's arithmetic, shared by the kinematics and the IK kernels.
 *
 * Every robot compiles to one flat float64 vector `params` (layout: kinchain.chain.pack,
 * NJ = 26 numbers per joint, a fast section of one fixed 3x4 product per joint). These
 * functions evaluate W <= LANES configurations at once: each quantity is an array over the
 * lanes, so that the compiler turns every loop over the lanes into SIMD instructions (16
 * lanes: two AVX-512 or four AVX2 registers per quantity, the fastest width measured). One
 * configuration is the same code with one lane, so a batch gives bit-for-bit the results of
 * single calls.
 *
 * sin and cos: Cody-Waite reduction by pi/2 in three parts and Taylor polynomials on
 * [-pi/4, pi/4] (the remainders are below 1e-18), branch-free so that they vectorise;
 * error within 2 ulp. Arguments beyond +-1e6 rad use the C library instead. No fast-math,
 * no FMA contraction (-ffp-contract=off): results do not depend on the instruction set.
 */
#ifndef KINCHAIN_CHAIN_H
#define KINCHAIN_CHAIN_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define NJ 26
#ifndef LANES
#define LANES 16
#endif
#define TRIG_BIG 1.0e6

#if defined(CLONES)
/* set by the build */
#elif defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
/* compiled for AVX-512, AVX2 and baseline x86-64; the loader picks one for the CPU. Each
 * starts on a cache line, so that its speed does not depend on where the linker puts it
 * (measured: the same code 5% slower 32 bytes off). */
#define CLONES                                                                              \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default"), aligned(64)))
#else
#define CLONES
#endif
#if defined(__GNUC__) || defined(__clang__)
#define INLINE static inline __attribute__((always_inline))
#elif defined(_MSC_VER)
#define INLINE static __forceinline
#else
#define INLINE static inline
#endif

/* ------------------------------------------------------------------ sin and cos */
static const double PIO2_1 = 0x1.921fb54400000p+0;  /* pi/2 = PIO2_1 + PIO2_2 + PIO2_3 */
static const double PIO2_2 = 0x1.0b4611a600000p-34; /* (33 + 33 + 53 bits) */
static const double PIO2_3 = 0x1.3198a2e037073p-69;
static const double INV_PIO2 = 0x1.45f306dc9c883p-1;
static const double SHIFTER = 0x1.8p52; /* x + SHIFTER - SHIFTER rounds x to an integer */

/* sin, cos of x for |x| <= TRIG_BIG: k = round(2x/pi), r = x - k pi/2, quadrant k mod 4. */
INLINE void poly_sincos(double x, double *s, double *c)
{
    double t = x * INV_PIO2 + SHIFTER;
    double k = t - SHIFTER;
    uint64_t bits;
    memcpy(&bits, &t, sizeof bits);
    uint64_t quadrant = bits & 3u; /* the low mantissa bits of t hold k (two's complement) */
    double r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    /* Taylor polynomials in z = r^2 by Estrin's scheme (short dependency chains) */
    const double z = r * r, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
    const double s01 = -1.0 / 6 + z * (1.0 / 120), s23 = -1.0 / 5040 + z * (1.0 / 362880);
    const double s45 = -1.0 / 39916800 + z * (1.0 / 6227020800.0);
    const double s67 = -1.0 / 1307674368000.0 + z * (1.0 / 355687428096000.0);
    const double s8 = -1.0 / 121645100408832000.0;
    const double sp = r + r * z * ((s01 + z2 * s23) + z4 * (s45 + z2 * s67) + z8 * s8);
    const double c01 = 1.0 / 24 + z * (-1.0 / 720), c23 = 1.0 / 40320 + z * (-1.0 / 3628800);
    const double c45 = 1.0 / 479001600 + z * (-1.0 / 87178291200.0);
    const double c67 = 1.0 / 20922789888000.0 + z * (-1.0 / 6402373705728000.0);
    const double c8 = 1.0 / 2432902008176640000.0;
    const double cp = 1.0 - 0.5 * z + z2 * ((c01 + z2 * c23) + z4 * (c45 + z2 * c67) + z8 * c8);
    double so = (quadrant & 1u) ? cp : sp;
    double co = (quadrant & 1u) ? sp : cp;
    *s = (quadrant & 2u) ? -so : so;
    *c = ((quadrant + 1u) & 2u) ? -co : co;
}

/* atan2(y, x), branch-free so that loops over lanes vectorise; the C library's results for
 * the signs of zero, for x < 0 and for NaN; error within 2 ulp. |a| = min / max of |x|, |y|
 * in [0, 1] is reduced to |t| <= tan(pi/16) by atan(a) = atan(c) + atan((a - c) / (1 + a c))
 * with c = 0, tan(pi/8) or 1, then a Taylor polynomial to t^23 (remainder below 1e-18). */
static const double ATAN_C1 = 0x1.a827999fcef32p-2;     /* tan(pi/8) rounded */
static const double ATAN_C1_HI = 0x1.921fb54442d18p-2;  /* atan(ATAN_C1) = HI + LO */
static const double ATAN_C1_LO = 0x1.c398861b78b56p-59;
static const double PIO4_HI = 0x1.921fb54442d18p-1, PIO4_LO = 0x1.1a62633145c07p-55;
static const double PIO2_HI = 0x1.921fb54442d18p+0, PIO2_LO = 0x1.1a62633145c07p-54;
static const double PI_HI = 0x1.921fb54442d18p+1, PI_LO = 0x1.1a62633145c07p-53;

/* The end of atan2(y, x) (ax = |x|, ay = |y|) reduced to t = tan(atan(a) - atan(c)),
 * a = min(ax, ay) / max(ax, ay), |t| <= tan(pi/16), hi + lo = atan(c): the polynomial, the
 * octant and the signs. Shared by poly_atan2 and six_r_algebra.h's lane_atan2. */
INLINE double atan2_finish(double t, double hi, double lo, double ax, double ay, double x,
                           double y)
{
    const double z = t * t, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
    const double p01 = -1.0 / 3 + z * (1.0 / 5), p23 = -1.0 / 7 + z * (1.0 / 9);
    const double p45 = -1.0 / 11 + z * (1.0 / 13), p67 = -1.0 / 15 + z * (1.0 / 17);
    const double p89 = -1.0 / 19 + z * (1.0 / 21), p10 = -1.0 / 23;
    const double P = (p01 + z2 * p23) + z4 * (p45 + z2 * p67) + z8 * (p89 + z2 * p10);
    const double at = hi + (lo + (t + t * z * P)); /* atan(a) in [0, pi/4] */
    double r = ay > ax ? (PIO2_HI - at) + PIO2_LO : at;
    const double reflected = (PI_HI - r) + PI_LO; /* x < 0, or x = -0 with y = 0 */
    r = x < 0.0 ? reflected : r;
    r = x == 0.0 && y == 0.0 && 1.0 / x < 0.0 ? reflected : r; /* 1 / -0 = -inf */
    r = y < 0.0 || (y == 0.0 && 1.0 / y < 0.0) ? -r : r;
    return (x != x || y != y) ? x + y : r;
}

INLINE double poly_atan2(double y, double x)
{
    /* every choice below is a select between doubles: loops over lanes then vectorise */
    const double ax = fabs(x), ay = fabs(y);
    const double num = ay > ax ? ax : ay, den = ay > ax ? ay : ax;
    const double a = num / (den > 0.0 ? den : 1.0); /* 0 / 0 -> 0 */
    const double B2 = 0.6681786379192989, B1 = 0.198912367379658; /* tan(3pi/16), tan(pi/16) */
    const double c = a > B2 ? 1.0 : a > B1 ? ATAN_C1 : 0.0;
    const double hi = a > B2 ? PIO4_HI : a > B1 ? ATAN_C1_HI : 0.0;
    const double lo = a > B2 ? PIO4_LO : a > B1 ? ATAN_C1_LO : 0.0;
    return atan2_finish((a - c) / (1.0 + a * c), hi, lo, ax, ay, x, y);
}

/* a . b of 3-vectors */
INLINE double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* a wrapped into (-pi, pi], for |a| < 3 pi (differences of two angles), branch-free */
INLINE double wrap_angle(double a)
{
    a = a > PI_HI ? a - 2.0 * PI_HI : a;
    return a <= -PI_HI ? a + 2.0 * PI_HI : a;
}

/* ------------------------------------------------------------------ lane arithmetic */
typedef struct {
    const double *p; /* params */
    int n;           /* joints */
} Chain;

#define FAST(ch) ((ch)->p + 12 + NJ * (ch)->n)

/* T[:, b] = M (one 3x4 transform for every lane) */
INLINE void lanes_load(double T[12][LANES], const double *M, int W)
{
    for (int r = 0; r < 12; r++)
        for (int b = 0; b < W; b++) T[r][b] = M[r];
}

/* T = T @ M, M a fixed 3x4 transform (homogeneous) */
INLINE void lanes_mul(double T[12][LANES], const double *M, int W)
{
    for (int b = 0; b < W; b++) {
        for (int row = 0; row < 3; row++) {
            double a0 = T[4 * row][b], a1 = T[4 * row + 1][b], a2 = T[4 * row + 2][b];
            double a3 = T[4 * row + 3][b];
            T[4 * row][b] = a0 * M[0] + a1 * M[4] + a2 * M[8];
            T[4 * row + 1][b] = a0 * M[1] + a1 * M[5] + a2 * M[9];
            T[4 * row + 2][b] = a0 * M[2] + a1 * M[6] + a2 * M[10];
            T[4 * row + 3][b] = a0 * M[3] + a1 * M[7] + a2 * M[11] + a3;
        }
    }
}

/* s, c = sin v, cos v of W lanes: poly_sincos, and the C library beyond +-TRIG_BIG (the
 * polynomial's reduction holds up to there). Returns 0, or -1 on a non-finite value. The
 * loops are separate so that the first two vectorise. */
INLINE int lanes_sincos(const double *v, double *s, double *c, int W)
{
    int odd = 0;
    for (int b = 0; b < W; b++) poly_sincos(v[b], &s[b], &c[b]);
    for (int b = 0; b < W; b++) odd |= !(fabs(v[b]) <= TRIG_BIG);
    for (int b = 0; odd && b < W; b++) {
        if (fabs(v[b]) <= TRIG_BIG) continue;
        if (!isfinite(v[b])) return -1;
        s[b] = sin(v[b]);
        c[b] = cos(v[b]);
    }
    return 0;
}

/* 0 if the W lane values v are finite (a prismatic joint's displacement), else -1. */
INLINE int lanes_finite(const double *v, int W)
{
    int odd = 0;
    for (int b = 0; b < W; b++) odd |= !(fabs(v[b]) <= DBL_MAX);
    return odd ? -1 : 0;
}

/* T = T @ Rz(q + offset) (revolute) or T @ Tz(q + offset) (prismatic) for joint i, with the
 * joint values of lane b at q[b * qs + i]. Returns 0, or -1 on a non-finite joint value. */
INLINE int lanes_joint(double T[12][LANES], const Chain *ch, int i, const double *q,
                       ptrdiff_t qs, int W)
{
    const double *J = ch->p + 12 + NJ * i;
    const double offset = J[25];
    double v[LANES], s[LANES], c[LANES];
    for (int b = 0; b < W; b++) v[b] = q[b * qs + i] + offset;
    if (J[24] == 0.0) {
        if (lanes_sincos(v, s, c, W)) return -1;
        for (int b = 0; b < W; b++) {
            for (int row = 0; row < 3; row++) {
                double t0 = T[4 * row][b], t1 = T[4 * row + 1][b];
                T[4 * row][b] = c[b] * t0 + s[b] * t1;
                T[4 * row + 1][b] = c[b] * t1 - s[b] * t0;
            }
        }
    } else {
        if (lanes_finite(v, W)) return -1;
        for (int b = 0; b < W; b++) {
            T[3][b] += v[b] * T[2][b];
            T[7][b] += v[b] * T[6][b];
            T[11][b] += v[b] * T[10][b];
        }
    }
    return 0;
}

/* out[b * stride + 0..15] = T[:, b] as a homogeneous 4x4 */
INLINE void lanes_store(double *out, ptrdiff_t stride, double T[12][LANES], int W)
{
    for (int b = 0; b < W; b++) {
        double *o = out + b * stride;
        for (int r = 0; r < 12; r++) o[r] = T[r][b];
        o[12] = 0.0;
        o[13] = 0.0;
        o[14] = 0.0;
        o[15] = 1.0;
    }
}

/* ------------------------------------------------------------------ the three kernels */
/* Arguments of a Jacobian: the point (in frame `link`) and the frame of the rows. */
typedef struct {
    int link;
    int local;
    double point[3];
} JacOptions;

/* End-effector pose: the fast section, one product per joint; lane b's 4x4 at out + b *
 * stride. */
INLINE int fk_lanes_strided(const Chain *ch, const double *q, double *out, ptrdiff_t stride,
                            int W)
{
    double T[12][LANES];
    const double *M = FAST(ch);
    lanes_load(T, M, W);
    for (int i = 0; i < ch->n; i++) {
        if (lanes_joint(T, ch, i, q, ch->n, W)) return -1;
        lanes_mul(T, M + 12 * (i + 1), W);
    }
    lanes_store(out, stride, T, W);
    return 0;
}

INLINE int fk_lanes(const Chain *ch, const double *q, double *out, int W)
{
    return fk_lanes_strided(ch, q, out, 16, W);
}

/* End-effector position (x[b], y[b], z[b]) alone, from the tool end: v = M_n e4, then per
 * joint i = n-1..0, v = M_i J_i(q_i + offset_i) v (the fast section as in fk_lanes, a
 * matrix-vector product per joint instead of a matrix product). Returns 0, or -1 on a
 * non-finite joint value. */
INLINE int fk_position_lanes(const Chain *ch, const double *q, int W, double *restrict x,
                             double *restrict y, double *restrict z)
{
    const double *M = FAST(ch);
    const int n = ch->n;
    for (int b = 0; b < W; b++) {
        x[b] = M[12 * n + 3];
        y[b] = M[12 * n + 7];
        z[b] = M[12 * n + 11];
    }
    for (int i = n - 1; i >= 0; i--) {
        const double *J = ch->p + 12 + NJ * i, *A = M + 12 * i;
        double v[LANES], s[LANES], c[LANES];
        for (int b = 0; b < W; b++) v[b] = q[b * n + i] + J[25];
        if (J[24] == 0.0) {
            if (lanes_sincos(v, s, c, W)) return -1;
            for (int b = 0; b < W; b++) { /* Rz v */
                const double vx = x[b];
                x[b] = c[b] * vx - s[b] * y[b];
                y[b] = s[b] * vx + c[b] * y[b];
            }
        } else {
            if (lanes_finite(v, W)) return -1;
            for (int b = 0; b < W; b++) z[b] += v[b];
        }
        for (int b = 0; b < W; b++) { /* A v, A a 3x4 transform */
            const double vx = x[b], vy = y[b], vz = z[b];
            x[b] = A[0] * vx + A[1] * vy + A[2] * vz + A[3];
            y[b] = A[4] * vx + A[5] * vy + A[6] * vz + A[7];
            z[b] = A[8] * vx + A[9] * vy + A[10] * vz + A[11];
        }
    }
    return 0;
}

/* Frames 0..n: base, then pre_i @ J_i @ post_i per joint. */
INLINE int frames_lanes(const Chain *ch, const double *q, double *out, int W)
{
    double T[12][LANES];
    const ptrdiff_t stride = 16 * (ch->n + 1);
    lanes_load(T, ch->p, W);
    lanes_store(out, stride, T, W);
    for (int i = 0; i < ch->n; i++) {
        const double *J = ch->p + 12 + NJ * i;
        lanes_mul(T, J, W);
        if (lanes_joint(T, ch, i, q, ch->n, W)) return -1;
        lanes_mul(T, J + 12, W);
        lanes_store(out + 16 * (i + 1), stride, T, W);
    }
    return 0;
}

/* Geometric Jacobian (6, n), rows [v; omega], of `point` in frame `link`. Column i is
 * [z_i x (p - o_i); z_i] (revolute) or [z_i; 0] (prismatic), z_i and o_i the axis of joint i
 * and its origin (report eqs. (3)-(4)); zero for joints after `link`. `local` expresses
 * both rows in frame `link`. `axes` is scratch of 6 * n * LANES doubles; `pose`, unless NULL,
 * receives frame `link` of each lane as a 4x4 (16 doubles per lane). */
INLINE int jacobian_lanes(const Chain *ch, const double *q, double *out, int W,
                          const JacOptions *opt, double *axes, double *pose)
{
    const int n = ch->n, link = opt->link;
    double T[12][LANES];
    const double *fast = FAST(ch);
    lanes_load(T, link == n ? fast : ch->p, W);
    for (int i = 0; i < link; i++) {
        const double *J = ch->p + 12 + NJ * i;
        if (link != n) lanes_mul(T, J, W);
        double *a = axes + 6 * LANES * i;
        for (int b = 0; b < W; b++) {
            a[b] = T[2][b];
            a[LANES + b] = T[6][b];
            a[2 * LANES + b] = T[10][b];
            a[3 * LANES + b] = T[3][b];
            a[4 * LANES + b] = T[7][b];
            a[5 * LANES + b] = T[11][b];
        }
        if (lanes_joint(T, ch, i, q, n, W)) return -1;
        lanes_mul(T, link == n ? fast + 12 * (i + 1) : J + 12, W);
    }
    for (int i = link; i < n; i++) { /* later joints: finiteness only, zero columns */
        for (int b = 0; b < W; b++) {
            if (!isfinite(q[b * n + i])) return -1;
        }
    }
    const double x = opt->point[0], y = opt->point[1], z = opt->point[2];
    double px[LANES], py[LANES], pz[LANES];
    for (int b = 0; b < W; b++) {
        px[b] = T[3][b] + T[0][b] * x + T[1][b] * y + T[2][b] * z;
        py[b] = T[7][b] + T[4][b] * x + T[5][b] * y + T[6][b] * z;
        pz[b] = T[11][b] + T[8][b] * x + T[9][b] * y + T[10][b] * z;
    }
    if (pose) lanes_store(pose, 16, T, W);
    const ptrdiff_t stride = 6 * n;
    for (int i = 0; i < n; i++) {
        if (i >= link) {
            for (int b = 0; b < W; b++)
                for (int r = 0; r < 6; r++) out[b * stride + r * n + i] = 0.0;
            continue;
        }
        const double *a = axes + 6 * LANES * i;
        const int revolute = ch->p[12 + NJ * i + 24] == 0.0;
        for (int b = 0; b < W; b++) {
            double zx = a[b], zy = a[LANES + b], zz = a[2 * LANES + b];
            double vx, vy, vz, wx, wy, wz;
            if (revolute) {
                double dx = px[b] - a[3 * LANES + b];
                double dy = py[b] - a[4 * LANES + b];
                double dz = pz[b] - a[5 * LANES + b];
                vx = zy * dz - zz * dy;
                vy = zz * dx - zx * dz;
                vz = zx * dy - zy * dx;
                wx = zx;
                wy = zy;
                wz = zz;
            } else {
                vx = zx;
                vy = zy;
                vz = zz;
                wx = wy = wz = 0.0;
            }
            double *o = out + b * stride + i;
            if (opt->local) { /* R^T v, R^T w */
                o[0] = T[0][b] * vx + T[4][b] * vy + T[8][b] * vz;
                o[n] = T[1][b] * vx + T[5][b] * vy + T[9][b] * vz;
                o[2 * n] = T[2][b] * vx + T[6][b] * vy + T[10][b] * vz;
                o[3 * n] = T[0][b] * wx + T[4][b] * wy + T[8][b] * wz;
                o[4 * n] = T[1][b] * wx + T[5][b] * wy + T[9][b] * wz;
                o[5 * n] = T[2][b] * wx + T[6][b] * wy + T[10][b] * wz;
            } else {
                o[0] = vx;
                o[n] = vy;
                o[2 * n] = vz;
                o[3 * n] = wx;
                o[4 * n] = wy;
                o[5 * n] = wz;
            }
        }
    }
    return 0;
}

/* ------------------------------------------------------------------ small dense algebra */
INLINE double at_least_zero(double x) { return 0.0 > x ? 0.0 : x; } /* NaN stays NaN */

/* v = 2 phi u, the rotation vector (full angle) of R_err = R^T R_t in the frame of R, by
 * its quaternion phi u = log(q_e^* o q_t) (Shepperd's branches); T, Tt 4x4 row-major. */
INLINE void body_rotvec(const double *T, const double *Tt, double *v)
{
    double m[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[i][j] = T[i] * Tt[j] + T[4 + i] * Tt[4 + j] + T[8 + i] * Tt[8 + j];
    const double tr = m[0][0] + m[1][1] + m[2][2];
    double w, x, y, z, f;
    if (tr >= m[0][0] && tr >= m[1][1] && tr >= m[2][2]) {
        w = 0.5 * sqrt(at_least_zero(1.0 + tr));
        f = 0.25 / w;
        x = (m[2][1] - m[1][2]) * f;
        y = (m[0][2] - m[2][0]) * f;
        z = (m[1][0] - m[0][1]) * f;
    } else if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
        x = 0.5 * sqrt(at_least_zero(1.0 + 2 * m[0][0] - tr));
        f = 0.25 / x;
        w = (m[2][1] - m[1][2]) * f;
        y = (m[0][1] + m[1][0]) * f;
        z = (m[0][2] + m[2][0]) * f;
    } else if (m[1][1] >= m[2][2]) {
        y = 0.5 * sqrt(at_least_zero(1.0 + 2 * m[1][1] - tr));
        f = 0.25 / y;
        w = (m[0][2] - m[2][0]) * f;
        x = (m[0][1] + m[1][0]) * f;
        z = (m[1][2] + m[2][1]) * f;
    } else {
        z = 0.5 * sqrt(at_least_zero(1.0 + 2 * m[2][2] - tr));
        f = 0.25 / z;
        w = (m[1][0] - m[0][1]) * f;
        x = (m[0][2] + m[2][0]) * f;
        y = (m[1][2] + m[2][1]) * f;
    }
    if (w < 0.0) {
        w = -w;
        x = -x;
        y = -y;
        z = -z;
    }
    const double s = sqrt(x * x + y * y + z * z);
    const double phi = atan2(s, w); /* half angle */
    const double k = s > 1e-300 ? 2.0 * phi / s : 2.0;
    v[0] = k * x;
    v[1] = k * y;
    v[2] = k * z;
}

/* The root-free Cholesky factorisation A = L D L^T of the leading k x k SPD block of A
 * (leading dimension ld), in place (no square roots on the critical path): the diagonal
 * keeps 1 / D (a non-positive pivot counts as 1e-300), the lower triangle L, the upper L D.
 * Of W <= LANES matrices at once: entry (i, j) of matrix b at A[(i ld + j) S + b]. */
INLINE void factor_spd_lanes(double *restrict A, int ld, int k, ptrdiff_t S, int W)
{
#define AT(i, j) (A + ((ptrdiff_t)(i) * ld + (j)) * S)
    for (int j = 0; j < k; j++) {
        double d[LANES], inv[LANES];
        for (int b = 0; b < W; b++) d[b] = AT(j, j)[b];
        for (int p = 0; p < j; p++) /* L_jp (L_jp D_p) */
            for (int b = 0; b < W; b++) d[b] -= AT(j, p)[b] * AT(p, j)[b];
        for (int b = 0; b < W; b++) {
            inv[b] = d[b] > 0.0 ? 1.0 / d[b] : 1e300;
            AT(j, j)[b] = inv[b];
        }
        for (int i = j + 1; i < k; i++) {
            double t[LANES];
            for (int b = 0; b < W; b++) t[b] = AT(i, j)[b];
            for (int p = 0; p < j; p++)
                for (int b = 0; b < W; b++) t[b] -= AT(i, p)[b] * AT(p, j)[b];
            for (int b = 0; b < W; b++) {
                AT(j, i)[b] = t[b];          /* upper triangle: L_ij D_j */
                AT(i, j)[b] = t[b] * inv[b]; /* lower triangle: L_ij */
            }
        }
    }
}

/* b <- A^-1 b for W <= LANES matrices A factored by factor_spd_lanes (same layout), entry e
 * of lane b's right-hand side at x[e S + b]. */
INLINE void solve_factored_lanes(const double *restrict A, int ld, double *restrict x, int k,
                                 ptrdiff_t S, int W)
{
    for (int i = 0; i < k; i++) { /* L y = b */
        double t[LANES];
        for (int b = 0; b < W; b++) t[b] = x[i * S + b];
        for (int p = 0; p < i; p++)
            for (int b = 0; b < W; b++) t[b] -= AT(i, p)[b] * x[p * S + b];
        for (int b = 0; b < W; b++) x[i * S + b] = t[b];
    }
    for (int i = k - 1; i >= 0; i--) { /* L^T x = D^-1 y */
        double t[LANES];
        for (int b = 0; b < W; b++) t[b] = x[i * S + b] * AT(i, i)[b];
        for (int p = i + 1; p < k; p++)
            for (int b = 0; b < W; b++) t[b] -= AT(p, i)[b] * x[p * S + b];
        for (int b = 0; b < W; b++) x[i * S + b] = t[b];
    }
#undef AT
}

/* factor_spd_lanes of one matrix; solve_factored_lanes of one. */
INLINE void factor_spd(double *restrict A, int ld, int k) { factor_spd_lanes(A, ld, k, 1, 1); }
INLINE void solve_factored(const double *restrict A, int ld, double *restrict b, int k)
{
    solve_factored_lanes(A, ld, b, k, 1, 1);
}

/* Solve A x = b in place (b <- x) for the leading k x k SPD block of A (leading dimension
 * ld): factor_spd, then solve_factored. */
INLINE void solve_spd(double *restrict A, int ld, double *restrict b, int k)
{
    factor_spd(A, ld, k);
    solve_factored(A, ld, b, k);
}

/* dq = J^T (J J^T + lam I)^-1 r: the damped least-squares step of the 6 residuals r for J
 * (6, n) row-major (the row space form: a 6 x 6 solve whatever n). */
INLINE void dls_step(const double *J, int n, double lam, const double *r, double *dq)
{
    double A[36], y[6];
    for (int i = 0; i < 6; i++) {
        for (int j = 0; j <= i; j++) {
            double s = 0.0;
            for (int c = 0; c < n; c++) s += J[i * n + c] * J[j * n + c];
            A[i * 6 + j] = s;
            A[j * 6 + i] = s;
        }
        A[i * 6 + i] += lam;
        y[i] = r[i];
    }
    solve_spd(A, 6, y, 6);
    for (int c = 0; c < n; c++) {
        double s = 0.0;
        for (int i = 0; i < 6; i++) s += J[i * n + c] * y[i];
        dq[c] = s;
    }
}

#endif
