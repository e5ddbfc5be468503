/* The error of a pose against its target, shared by the IK kernels (ik.c, branches.c).
 *
 *   e = [p_t - p ;  R 2 log(q_e^* o q_t)]   position error (m) and rotation error (rad, full
 *                                            angle, base frame; report IV-B)
 */
#ifndef KINCHAIN_POSE_ERROR_H
#define KINCHAIN_POSE_ERROR_H

#include "chain.h"

/* e[3:6] = R (2 phi u), phi u = log(q_e^* o q_t) of R_err = R^T R_t; T, Tt 4x4. */
static inline void rot_error(const double *T, const double *Tt, double *e)
{
    double b[3]; /* body-frame rotation vector */
    body_rotvec(T, Tt, b);
    for (int i = 0; i < 3; i++)
        e[3 + i] = T[4 * i] * b[0] + T[4 * i + 1] * b[1] + T[4 * i + 2] * b[2];
}

/* From the pose T: e (unweighted error), r = w * e; returns E = r.r / 2. */
static inline double residual(const double *Tt, const double *wt, const double *T, double *e,
                              double *r)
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
