/* Closed-form IK of the 3-joint leg (kinchain.ik.geometry, "3-joint leg"), every branch,
 * and the whole solve of a tree's legs: branches, limits, check and choice in one call.
 *
 * A leg is a revolute hip joint, then two revolute joints with parallel axes not parallel to
 * the first, any offsets. Its constants are packed once at detection (geometry.pack_leg,
 * LEG_NC numbers, layout below); for a foot target p in the base frame, with P = F1^-1 p in
 * joint 1's frame (before its rotation), n and m joint 2's axis and origin in joint 1's
 * rotated frame:
 *
 *   hip (Paden-Kahan subproblem 4): (Rz(t1) n) . P = d, i.e. A cos t1 + B sin t1 = C with
 *     A = n_x P_x + n_y P_y, B = n_x P_y - n_y P_x, C = d - n_z P_z, R = |(A, B)|:
 *     t1 = atan2(B, A) +- acos(C / R), with cos t1 and sin t1 from those of the two angles
 *     (no trigonometric call); |C / R| <= 1 + SLACK, clamped, else no hip angle;
 *   knee: the foot in joint 2's frame, M1^T (Rz(-t1) P - m), solved by the planar 2R pair
 *     (planar_angles, closed_form.h): q2 = alpha - phi_c - o2, q3 = s (beta - phi_b + phi_c)
 *     - o3;
 *
 * branches [hip +, knee +], [hip +, knee -], [hip -, knee +], [hip -, knee -] of (t1 - o1,
 * q2, q3), NaN where the target is out of reach (kinchain.ik.geometry.leg_branches is the
 * numpy reference of the same formulas).
 */
#include "kinchain.h"

#include "closed_form.h"
#include "limits.h"

/* The packed leg: F1^-1 (3x4, row-major), n, m, M1's rotation (3x3, row-major), d, o1, then
 * the planar pair l1, l2, phi_c, phi_b, s, o2, o3. */
enum { L_F = 0, L_N = 12, L_M = 15, L_R = 18, L_D = 27, L_O1 = 28, L_L1 = 29, L_L2 = 30,
       L_PHIC = 31, L_PHIB = 32, L_S = 33, L_O2 = 34, L_O3 = 35 }; /* LEG_NC: kinchain.h */

#define BRANCHES LEG_BRANCHES
#define PARALLEL_MIN 2048 /* leg solves: ~0.3 ms on one core; waking the helpers: 20-100 us */
#define TASK 256          /* stances per work item */

/* The four branches raw[branch][joint][lane] of W targets p[axis][lane] (base frame). */
INLINE void leg_lanes(const double *restrict L, const double p[3][LANES], int W,
                      double raw[BRANCHES][3][LANES])
{
    double x2[2][LANES], y2[2][LANES], t1[2][LANES], knee[2][2][LANES], t3[2][LANES];
    double P1[3][LANES], Ab[2][LANES], ratio[LANES], sa[LANES], ok[LANES];
    const double *F = L + L_F, *n = L + L_N, *m = L + L_M, *R = L + L_R;
    for (int i = 0; i < 3; i++) /* P = F1^-1 p */
        for (int b = 0; b < W; b++)
            P1[i][b] = F[4 * i] * p[0][b] + F[4 * i + 1] * p[1][b] + F[4 * i + 2] * p[2][b] +
                       F[4 * i + 3];
    for (int b = 0; b < W; b++) {
        const double A = n[0] * P1[0][b] + n[1] * P1[1][b];
        const double B = n[0] * P1[1][b] - n[1] * P1[0][b];
        const double r = sqrt(A * A + B * B), safe = r > 0.0 ? r : 1.0;
        const double ratio0 = (L[L_D] - n[2] * P1[2][b]) / safe;
        const double clamped = ratio0 < -1.0 ? -1.0 : ratio0 > 1.0 ? 1.0 : ratio0;
        ratio[b] = r > 0.0 && fabs(ratio0) <= 1.0 + SLACK ? clamped : NAN;
        sa[b] = sqrt((1.0 - ratio[b]) * (1.0 + ratio[b])); /* acos(ratio) = atan2(sa, ratio) */
        Ab[0][b] = A / safe; /* cos and sin of atan2(B, A) */
        Ab[1][b] = B / safe;
    }
    for (int b = 0; b < W; b++) { /* (a loop of its own: one with six outputs does not vectorise) */
        const double base = poly_atan2(Ab[1][b], Ab[0][b]), half = poly_atan2(sa[b], ratio[b]);
        t1[0][b] = base + half;
        t1[1][b] = base - half;
    }
    for (int k = 0; k < 2; k++) {
        const double sign = k == 0 ? 1.0 : -1.0;
        for (int b = 0; b < W; b++) {
            const double cb = Ab[0][b], sb = Ab[1][b], px = P1[0][b], py = P1[1][b];
            const double c = cb * ratio[b] - sign * (sb * sa[b]);
            const double s = sb * ratio[b] + sign * (cb * sa[b]);
            const double u0 = (c * px + s * py) - m[0], u1 = (c * py - s * px) - m[1];
            const double u2 = P1[2][b] - m[2];
            x2[k][b] = u0 * R[0] + u1 * R[3] + u2 * R[6];
            y2[k][b] = u0 * R[1] + u1 * R[4] + u2 * R[7];
        }
    }
    const double phic = L[L_PHIC], phib = L[L_PHIB], s = L[L_S];
    for (int k = 0; k < 2; k++) {
        planar_angles(x2[k], y2[k], L[L_L1], L[L_L2], W, knee[k][0], knee[k][1], t3[k], ok);
        for (int b = 0; b < W; b++) {
            const double hip = t1[k][b] - L[L_O1], beta = t3[k][b];
            raw[2 * k][0][b] = raw[2 * k + 1][0][b] = hip;
            raw[2 * k][1][b] = knee[k][0][b] - phic - L[L_O2];
            raw[2 * k + 1][1][b] = knee[k][1][b] - phic - L[L_O2];
            raw[2 * k][2][b] = s * (beta - phib + phic) - L[L_O3];
            raw[2 * k + 1][2][b] = s * (-beta - phib + phic) - L[L_O3];
        }
    }
}

/* ------------------------------------------------------------------ one leg's branches */
CLONES void leg_branches_batch(const double *L, const double *p, ptrdiff_t N, double *out)
{
    double P[3][LANES], raw[BRANCHES][3][LANES];
    for (ptrdiff_t s = 0; s < N; s += LANES) {
        const int W = N - s >= LANES ? LANES : (int)(N - s);
        for (int b = 0; b < W; b++)
            for (int j = 0; j < 3; j++) P[j][b] = p[3 * (s + b) + j];
        if (W == LANES)
            leg_lanes(L, P, LANES, raw);
        else
            leg_lanes(L, P, W, raw);
        for (int b = 0; b < W; b++)
            for (int r = 0; r < BRANCHES; r++)
                for (int j = 0; j < 3; j++) out[12 * (s + b) + 3 * r + j] = raw[r][j][b];
    }
}

/* ------------------------------------------------------------------ a tree's legs, solved
 * Per leg and target, as kinchain.ik.analytic does for one chain: each branch's revolute
 * angles move by the multiple of 2 pi nearest q0 that lies within the limits (limits.h); a
 * branch reaches when it is finite and the FK of
 * its chain puts the foot within tol of the target; the answer is the reaching in-limit
 * branch nearest q0 (rank 0, then reaching but outside the limits, 1, then the rest, 2, each
 * plus |q - q0| / (1 + |q - q0|) / 2), else the start clamped into the limits; status
 * CONVERGED, AT_LIMIT (a branch reaches, none within the limits) or UNREACHABLE. */
/* LegsJob: kinchain.h */


/* The distance of each lane's FK position (the chain's kernel, fk_position_lanes) to P, for
 * joints q (W, 3); -1 if q is not finite. */
INLINE int reach_error(const Chain *ch, const double *q, const double P[3][LANES], int W,
                       double *err)
{
    double x[LANES], y[LANES], z[LANES];
    if (fk_position_lanes(ch, q, W, x, y, z)) return -1;
    for (int b = 0; b < W; b++) {
        const double dx = x[b] - P[0][b], dy = y[b] - P[1][b], dz = z[b] - P[2][b];
        err[b] = sqrt(dx * dx + dy * dy + dz * dz);
    }
    return 0;
}

/* Leg k of stances [s, s + W); 0, or -1 on a non-finite start. */
INLINE int legs_lanes(const LegsJob *job, int k, ptrdiff_t s, int W)
{
    const TreeModel *t = job->tree;
    const int K = t->tips, dof = t->dof;
    const double *L = job->legs + LEG_NC * k, *cols = t->cols[k];
    double P[3][LANES], q0[3][LANES], raw[BRANCHES][3][LANES], sol[BRANCHES][3][LANES];
    double qb[3 * LANES], pe[BRANCHES][LANES], fin[BRANCHES][LANES], ins[BRANCHES][LANES];
    double onto[3][LANES], tried[LANES], pc[LANES];
    double lo[3], hi[3];
    for (int j = 0; j < 3; j++) {
        const int c = (int)cols[j];
        lo[j] = job->lower[c];
        hi[j] = job->upper[c];
        for (int b = 0; b < W; b++) {
            P[j][b] = job->targets[3 * (K * (s + b) + k) + j];
            q0[j][b] = job->q0[job->q0_stride * (s + b) + c];
        }
    }
    leg_lanes(L, P, W, raw);
    for (int r = 0; r < BRANCHES; r++) {
        for (int b = 0; b < W; b++) fin[r][b] = ins[r][b] = tried[b] = 1.0;
        for (int j = 0; j < 3; j++) {
            const double l = lo[j], h = hi[j];
            for (int b = 0; b < W; b++) { /* reference.fit_limits: k0 + 0, -1, +1 turns */
                const double q = raw[r][j][b], ref = q0[j][b];
                const double k0 = nearbyint((ref - q) / TWO_PI);
                double best = NAN, gap = INFINITY, on = NAN, ogap = INFINITY;
                fit_candidate(q + TWO_PI * k0, ref, l, h, &best, &gap, &on, &ogap);
                fit_candidate(q + TWO_PI * (k0 - 1.0), ref, l, h, &best, &gap, &on, &ogap);
                fit_candidate(q + TWO_PI * (k0 + 1.0), ref, l, h, &best, &gap, &on, &ogap);
                const double v = best != best ? q : best;
                sol[r][j][b] = v;
                onto[j][b] = gap < INFINITY ? v : on;
                fin[r][b] = fabs(v) <= DBL_MAX ? fin[r][b] : 0.0;
                ins[r][b] = gap < INFINITY ? ins[r][b] : 0.0;
                tried[b] = on == on || gap < INFINITY ? tried[b] : 0.0;
            }
        }
        for (int j = 0; j < 3; j++)
            for (int b = 0; b < W; b++) qb[3 * b + j] = fin[r][b] != 0.0 ? sol[r][j][b] : 0.0;
        reach_error(&t->chain[k], qb, P, W, pe[r]); /* finite joints: never fails */
        int any = 0; /* out of the limits by a rounding: tried on them, kept where it reaches */
        for (int b = 0; b < W; b++) {
            tried[b] = fin[r][b] != 0.0 && ins[r][b] == 0.0 ? tried[b] : 0.0;
            any |= tried[b] != 0.0;
        }
        if (!any) continue;
        for (int j = 0; j < 3; j++)
            for (int b = 0; b < W; b++) qb[3 * b + j] = tried[b] != 0.0 ? onto[j][b] : 0.0;
        reach_error(&t->chain[k], qb, P, W, pc);
        for (int b = 0; b < W; b++) {
            const int keep = tried[b] != 0.0 && pc[b] <= job->tol;
            for (int j = 0; j < 3; j++) sol[r][j][b] = keep ? onto[j][b] : sol[r][j][b];
            ins[r][b] = keep ? 1.0 : ins[r][b];
            pe[r][b] = keep ? pc[b] : pe[r][b];
        }
    }
    double pick[3][LANES], best[LANES], err[LANES], good[LANES], any[LANES];
    for (int b = 0; b < W; b++) {
        best[b] = INFINITY;
        good[b] = any[b] = 0.0;
        err[b] = pe[0][b];
    }
    for (int j = 0; j < 3; j++)
        for (int b = 0; b < W; b++) pick[j][b] = sol[0][j][b];
    for (int r = 0; r < BRANCHES; r++) { /* short loops: gcc vectorises them, not one long */
        double take[LANES], rank[LANES], hits[LANES], both[LANES];
        for (int b = 0; b < W; b++) {
            const double e0 = sol[r][0][b] - q0[0][b], e1 = sol[r][1][b] - q0[1][b];
            const double e2 = sol[r][2][b] - q0[2][b];
            const double dist = sqrt(e0 * e0 + e1 * e1 + e2 * e2);
            const double h = pe[r][b] <= job->tol ? fin[r][b] : 0.0; /* fin: 0 or 1 */
            const double bo = h * ins[r][b];
            hits[b] = h;
            both[b] = bo;
            rank[b] = fin[r][b] != 0.0 ? (2.0 - h - bo) + 0.5 * (dist / (1.0 + dist)) : INFINITY;
        }
        for (int b = 0; b < W; b++) {
            take[b] = rank[b] < best[b] ? 1.0 : 0.0;
            best[b] = rank[b] < best[b] ? rank[b] : best[b];
        }
        for (int b = 0; b < W; b++) {
            good[b] = take[b] != 0.0 ? both[b] : good[b];
            err[b] = take[b] != 0.0 ? pe[r][b] : err[b];
            any[b] = hits[b] != 0.0 ? 1.0 : any[b];
        }
        for (int j = 0; j < 3; j++)
            for (int b = 0; b < W; b++) pick[j][b] = take[b] != 0.0 ? sol[r][j][b] : pick[j][b];
    }
    int missed = 0;
    for (int b = 0; b < W; b++) missed |= good[b] == 0.0;
    if (missed) { /* the starts clamped into the limits, and their errors */
        double clamped[LANES];
        for (int j = 0; j < 3; j++)
            for (int b = 0; b < W; b++) {
                const double v = q0[j][b] < lo[j] ? lo[j] : q0[j][b];
                qb[3 * b + j] = v > hi[j] ? hi[j] : v;
            }
        if (reach_error(&t->chain[k], qb, P, W, clamped)) return -1;
        for (int j = 0; j < 3; j++)
            for (int b = 0; b < W; b++) pick[j][b] = good[b] != 0.0 ? pick[j][b] : qb[3 * b + j];
        for (int b = 0; b < W; b++) err[b] = good[b] != 0.0 ? err[b] : clamped[b];
    }
    for (int b = 0; b < W; b++) {
        const ptrdiff_t at = K * (s + b) + k;
        for (int j = 0; j < 3; j++) job->q[dof * (s + b) + (int)cols[j]] = pick[j][b];
        for (int r = 0; r < BRANCHES; r++)
            for (int j = 0; j < 3; j++) job->sols[12 * at + 3 * r + j] = sol[r][j][b];
        job->status[at] = good[b] != 0.0 ? CONVERGED : any[b] != 0.0 ? AT_LIMIT : UNREACHABLE;
        job->pe[at] = err[b];
    }
    return 0;
}

CLONES static int legs_range(const LegsJob *job, ptrdiff_t s0, ptrdiff_t s1)
{
    for (ptrdiff_t s = s0; s < s1; s += LANES) {
        const int W = s1 - s >= LANES ? LANES : (int)(s1 - s);
        for (int k = 0; k < job->tree->tips; k++) {
            const int bad = W == LANES ? legs_lanes(job, k, s, LANES) : legs_lanes(job, k, s, W);
            if (bad) return -1;
        }
    }
    return 0;
}

static int legs_task(const void *arg, ptrdiff_t task, void *unused)
{
    (void)unused;
    const LegsJob *job = arg;
    const ptrdiff_t s1 = (task + 1) * TASK < job->N ? (task + 1) * TASK : job->N;
    return legs_range(job, task * TASK, s1);
}

int tree_legs_batch(const LegsJob *job)
{
    const int threads = job->N * job->tree->tips >= PARALLEL_MIN ? kinchain_threads() : 1;
    return threads == 1 ? legs_range(job, 0, job->N)
                        : parallel_run(job, (job->N + TASK - 1) / TASK, legs_task, 0, NULL,
                                       threads);
}

/* The leg and tree constants, exported: never mirrored by hand. */
static const IntConst LEG_INTS[] = {{"LEG_NC", LEG_NC}, {"TREE_MAX_TIPS", TREE_MAX_TIPS}};
static const RealConst LEG_REALS[] = {{"CLOSED_FORM_SLACK", SLACK}};
const Constants LEG_CONSTANTS = {LEG_INTS, 2, LEG_REALS, 1, NULL, NULL, 0};
