/* The fit of a closed-form branch into the joint limits, shared by the closed-form kernels
 * (branches.c, six_r.c, leg.c); kinchain._reference.fit_limits is its numpy oracle.
 *
 * A revolute angle v moves by the multiple of 2 pi nearest the reference (q0's angle) among
 * k0 - 1, k0, k0 + 1 turns (k0 = round((ref - v) / 2 pi)) that lies within [lo, hi]; a
 * prismatic value stays. A candidate within LIMIT_ULPS ulp of max(|limit|, 1) beyond a limit
 * is taken onto it (the rounding of a branch computed at a limit). Where no candidate fits,
 * the value stays as it was and the branch is out of the limits.
 */
#ifndef KINCHAIN_LIMITS_H
#define KINCHAIN_LIMITS_H

#include "chain.h"
#include "kinchain.h"

static const double TWO_PI = 2.0 * PI_HI;

/* LIMIT_ULPS ulp of max(|x|, 1) (numpy's LIMIT_ULPS * spacing); 0 at an infinite limit */
static inline double limit_slack(double x)
{
    if (!isfinite(x)) return 0.0;
    const double a = fabs(x) > 1.0 ? fabs(x) : 1.0;
    return LIMIT_ULPS * (nextafter(a, INFINITY) - a);
}

/* One candidate c: moved onto a limit within its slack (slo, shi); its distance to ref if
 * within [lo, hi], else infinity, kept in (best, gap) when nearer. Branch-free: the lane
 * loops of leg.c vectorise it. */
static inline void fit_candidate(double c, double ref, double lo, double hi, double slo,
                                 double shi, double *best, double *gap)
{
    c = c < lo && c >= lo - slo ? lo : c;
    c = c > hi && c <= hi + shi ? hi : c;
    const double d = c >= lo && c <= hi ? fabs(c - ref) : INFINITY;
    *best = d < *gap ? c : *best;
    *gap = d < *gap ? d : *gap;
}

/* v fitted into [lo, hi] (slacks slo, shi) nearest ref; *ok = 0 where it fits nowhere (v is
 * returned). */
static inline double fit_value(double v, double ref, double lo, double hi, double slo,
                               double shi, int revolute, int *ok)
{
    *ok = 1; /* within the limits and nearer than 3.14159 < pi to ref: no turn is nearer */
    if (v >= lo && v <= hi && (!revolute || fabs(ref - v) < 3.14159)) return v;
    double best = NAN, gap = INFINITY;
    if (revolute) {
        const double k0 = nearbyint((ref - v) / TWO_PI);
        fit_candidate(v + TWO_PI * k0, ref, lo, hi, slo, shi, &best, &gap);
        fit_candidate(v + TWO_PI * (k0 - 1.0), ref, lo, hi, slo, shi, &best, &gap);
        fit_candidate(v + TWO_PI * (k0 + 1.0), ref, lo, hi, slo, shi, &best, &gap);
    } else {
        fit_candidate(v, ref, lo, hi, slo, shi, &best, &gap);
    }
    *ok = gap < INFINITY;
    return *ok ? best : v;
}

#endif
