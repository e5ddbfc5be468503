/* The error of a pose against its target, shared by the IK kernels (ik.c, branches.c,
 * six_r.c), and the choice among closed-form branches (branches.c, six_r.c).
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

/* max(|p_t - p| / scale, rotation angle) of the pose T against the target Tt on every axis,
 * the error vector (residual's e) into e: the stopping test of the closed forms' polish. */
static inline double scaled_error(const double *T, const double *Tt, double scale, double *e)
{
    static const double every[6] = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
    double r[6], pe, re;
    residual(Tt, every, T, e, r);
    errors(e, every, &pe, &re);
    pe /= scale;
    return pe > re ? pe : re;
}

/* The rank of a closed-form branch in the choice of kinchain.ik.analytic: the hits within
 * the limits first (0), then the other hits (1), then the rest (2); within each, nearer q0
 * first (d: the Euclidean distance to q0; 0.5 d / (1 + d) < 0.5 keeps the groups apart). */
static inline double branch_rank(int hit, int inside, double d)
{
    return (hit && inside ? 0.0 : hit ? 1.0 : 2.0) + 0.5 * (d / (1.0 + d));
}

/* The answer where no branch reaches within the limits: q0 clamped into them (n joints),
 * with its errors against the target Tt on the axes of weights wt (infinite if its FK is
 * not finite). */
static inline void clamped_start(const Chain *ch, const double *q0, const double *lower,
                                 const double *upper, const double *Tt, const double *wt,
                                 double *q, double *pe, double *re)
{
    double T[16], e[6], r[6];
    for (int i = 0; i < ch->n; i++)
        q[i] = q0[i] < lower[i] ? lower[i] : q0[i] > upper[i] ? upper[i] : q0[i];
    if (fk_lanes(ch, q, T, 1)) {
        *pe = *re = INFINITY;
        return;
    }
    residual(Tt, wt, T, e, r);
    errors(e, wt, pe, re);
}

#endif
