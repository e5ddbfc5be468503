/* The error of a pose against its target, shared by the IK kernels (ik.c, branches.c).
 *
 *   e = [p_t - p ;  R 2 log(q_e^* o q_t)]   position error (m) and rotation error (rad, full
 *                                            angle, base frame; report IV-B)
 */
#ifndef KINCHAIN_POSE_ERROR_H
#define KINCHAIN_POSE_ERROR_H

#include <math.h>

static inline double at_least_zero(double x) { return 0.0 > x ? 0.0 : x; } /* NaN stays NaN */

/* e[3:6] = R (2 phi u), phi u = log(q_e^* o q_t) of R_err = R^T R_t (Shepperd); T, Tt 4x4. */
static inline void rot_error(const double *T, const double *Tt, double *e)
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
    const double bx = k * x, by = k * y, bz = k * z; /* body-frame rotation vector */
    for (int i = 0; i < 3; i++) e[3 + i] = T[4 * i] * bx + T[4 * i + 1] * by + T[4 * i + 2] * bz;
}

/* From the pose T: e (unweighted error), r = w * e; returns E = r.r / 2. */
static inline double residual(const double *Tt, const double *wt, const double *T, double *e, double *r)
{
    for (int i = 0; i < 3; i++) e[i] = Tt[4 * i + 3] - T[4 * i + 3];
    rot_error(T, Tt, e);
    double E = 0.0;
    for (int i = 0; i < 6; i++) {
        r[i] = wt[i] * e[i];
        E += r[i] * r[i];
    }
    return 0.5 * E;
}

/* Position (m) and rotation (rad) error norms on the constrained axes (w != 0). */
static inline void errors(const double *e, const double *wt, double *pe, double *re)
{
    double p = 0.0, a = 0.0;
    for (int i = 0; i < 3; i++) {
        if (wt[i] != 0.0) p += e[i] * e[i];
        if (wt[3 + i] != 0.0) a += e[3 + i] * e[3 + i];
    }
    *pe = sqrt(p);
    *re = sqrt(a);
}

#endif
