/* The closed forms' shared arithmetic (closed_form.c, leg.c): the planar 2R pair of
 * lanes and the batching by LANES. */
#ifndef KINCHAIN_CLOSED_FORM_H
#define KINCHAIN_CLOSED_FORM_H

#include "kinchain.h"

#define SLACK 1e-12      /* relative slack on the workspace boundary (rounding of the inputs) */

/* numpy's maximum(x, 0): NaN stays NaN */
static inline double nonnegative(double x) { return x < 0.0 ? 0.0 : x; }

/* W targets of planar_2r: both shoulder angles t1 (2, W), the elbow t2 (W,) (negated in the
 * second branch) and ok (W,), 1.0 where reached.
 *
 * With r = |(x, y)|, A = (l1 + l2)^2 - r^2 = (l1 + l2 - r)(l1 + l2 + r) and
 * B = r^2 - (l1 - l2)^2 = (r - |l1 - l2|)(r + |l1 - l2|), both factored so that neither
 * cancels, and A + B = 4 l1 l2: cos theta2 = (B - A) / (4 l1 l2), sin theta2 = sqrt(AB) /
 * (2 l1 l2), so theta2 = 2 atan2(sqrt A, sqrt B) and, scaling both arguments by 4 l1 l2,
 * theta1 = atan2(y, x) - atan2(+-2 l2 sqrt(AB), (l1 + l2) B + (l1 - l2) A). The law of
 * cosines' acos loses half the digits where it is flat, near the folded (B = 0) and
 * stretched (A = 0) arm; these do not. */
INLINE void planar_angles(const double *restrict x, const double *restrict y, double l1,
                          double l2, int W, double *restrict t1a, double *restrict t1b,
                          double *restrict t2, double *restrict ok)
{
    const double sum = l1 + l2, gap = fabs(l1 - l2), slack = SLACK * 2 * l1 * l2;
    double sA[LANES], sB[LANES], across[LANES]; /* three loops: as one, gcc does not vectorise */
    for (int b = 0; b < W; b++) {
        const double r = sqrt(x[b] * x[b] + y[b] * y[b]);
        const double A0 = (sum - r) * (sum + r), B0 = (r - gap) * (r + gap);
        ok[b] = A0 >= -slack && B0 >= -slack ? 1.0 : 0.0; /* |cos theta2| <= 1 + SLACK */
        const double A = ok[b] != 0.0 ? nonnegative(A0) : NAN, B = nonnegative(B0);
        sA[b] = sqrt(A);
        sB[b] = sqrt(B);
        across[b] = sum * B + (l1 - l2) * A;
    }
    for (int b = 0; b < W; b++) t2[b] = 2.0 * poly_atan2(sA[b], sB[b]);
    for (int b = 0; b < W; b++) {
        const double base = poly_atan2(y[b], x[b]), h = 2.0 * l2 * (sA[b] * sB[b]);
        t1a[b] = wrap_angle(base - poly_atan2(h, across[b]));
        t1b[b] = wrap_angle(base - poly_atan2(-h, across[b]));
    }
}

/* planar_angles as the branches (theta1, theta2), (theta1', -theta2) per lane: out (W, 2, 2) */
INLINE void planar_lanes(const double *restrict x, const double *restrict y, double l1,
                         double l2, int W, double *restrict out, Flag *restrict reach)
{
    double t2[LANES], t1[2][LANES], ok[LANES];
    planar_angles(x, y, l1, l2, W, t1[0], t1[1], t2, ok);
    for (int b = 0; b < W; b++) {
        reach[b] = ok[b] != 0.0;
        out[4 * b] = t1[0][b];
        out[4 * b + 1] = t2[b];
        out[4 * b + 2] = t1[1][b];
        out[4 * b + 3] = -t2[b];
    }
}

/* Full groups of LANES with a literal width (so that they vectorise), then the rest. */
#define BY_LANES(N, CALL)                                                                    \
    for (ptrdiff_t k = 0; k < (N); k += LANES) {                                              \
        const int W = (N) - k >= LANES ? LANES : (int)((N) - k);                             \
        if (W == LANES) {                                                                    \
            CALL(LANES);                                                                     \
        } else {                                                                             \
            CALL(W);                                                                         \
        }                                                                                    \
    }

#endif
