/* The fit of a closed-form branch into the joint limits, shared by the closed-form kernels
 * (branches.c, six_r.c, leg.c); tests/reference.py's fit_limits is its numpy oracle.
 *
 * A revolute angle v moves by the multiple of 2 pi nearest the reference (q0's angle) among
 * k0 - 1, k0, k0 + 1 turns (k0 = round((ref - v) / 2 pi)) that lies within [lo, hi]; a
 * prismatic value stays. Where no candidate fits, the value stays as it was and the branch
 * is out of the limits; but a candidate within CLAMP_REACH beyond a limit gives `onto`, that
 * limit (the nearest ref of such), and a branch whose every value fits or has an onto is
 * tried there by its caller: moved onto its limits, it is kept there, within them, when its
 * FK still reaches the target within the tolerances (a branch computed at a limit comes out
 * a rounding beyond it, 1e-15 to 1e-8 near a singular configuration), else left as it was.
 */
#ifndef KINCHAIN_LIMITS_H
#define KINCHAIN_LIMITS_H

#include "chain.h"
#include "kinchain.h"

static const double TWO_PI = 2.0 * PI_HI;

/* One candidate c: its distance to ref if within [lo, hi], kept in (best, gap) when nearer;
 * if it lies within CLAMP_REACH beyond a limit, that limit and its distance to ref, kept in
 * (onto, ogap) when nearer. Branch-free: the lane loops of leg.c vectorise it. */
static inline void fit_candidate(double c, double ref, double lo, double hi, double *best,
                                 double *gap, double *onto, double *ogap)
{
    const double d = c >= lo && c <= hi ? fabs(c - ref) : INFINITY;
    *best = d < *gap ? c : *best;
    *gap = d < *gap ? d : *gap;
    const double l = c < lo ? lo : hi;
    const int near = (c < lo && c >= lo - CLAMP_REACH) || (c > hi && c <= hi + CLAMP_REACH);
    const double e = near ? fabs(l - ref) : INFINITY;
    *onto = e < *ogap ? l : *onto;
    *ogap = e < *ogap ? e : *ogap;
}

/* v fitted into [lo, hi] nearest ref; *ok = 0 where it fits nowhere (v is returned). *onto:
 * the value returned where it fits, else the limit within CLAMP_REACH of a turn of v (NaN
 * where none). */
static inline double fit_value(double v, double ref, double lo, double hi, int revolute,
                               int *ok, double *onto)
{
    *ok = 1; /* within the limits and nearer than 3.14159 < pi to ref: no turn is nearer */
    if (v >= lo && v <= hi && (!revolute || fabs(ref - v) < 3.14159)) return *onto = v;
    double best = NAN, gap = INFINITY, on = NAN, ogap = INFINITY;
    if (revolute) {
        const double k0 = nearbyint((ref - v) / TWO_PI);
        fit_candidate(v + TWO_PI * k0, ref, lo, hi, &best, &gap, &on, &ogap);
        fit_candidate(v + TWO_PI * (k0 - 1.0), ref, lo, hi, &best, &gap, &on, &ogap);
        fit_candidate(v + TWO_PI * (k0 + 1.0), ref, lo, hi, &best, &gap, &on, &ogap);
    } else {
        fit_candidate(v, ref, lo, hi, &best, &gap, &on, &ogap);
    }
    *ok = gap < INFINITY;
    *onto = *ok ? best : on;
    return *ok ? best : v;
}

#endif
