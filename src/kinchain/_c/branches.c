/* The branches of a closed form, checked and chosen (the compiled half of
 * kinchain.ik.analytic; the branches themselves come from the geometry's formulas).
 *
 * For target k with pose Tt, weights w, start q0 and branches q_b (B of them, NaN where a
 * branch does not exist):
 *   - fit: each revolute angle moves by the multiple of 2 pi that puts it within its limits
 *     nearest q0 (limits.h); a branch some of whose values fit nowhere keeps
 *     them and is not `inside` (each finite value is fitted, in a branch with NaN too),
 *     unless each of those lies within CLAMP_REACH beyond a limit and the branch moved onto
 *     its limits still hits: then it is inside, there;
 *   - hit: the FK of the fitted branch is within tol_p (m) and tol_r (rad) of Tt on the
 *     axes whose weight is not 0 (the errors of pose_error.h, unweighted);
 *   - choice: the nearest to q0 (Euclidean) of the hits within the limits; else of the
 *     hits (AT_LIMIT), else of the finite branches (UNREACHABLE); the answer q is the
 *     chosen branch where it hits within the limits (CONVERGED), else q0 clamped into the
 *     limits, with the errors of q.
 * Batches of at least BRANCHES_PARALLEL_MIN targets are shared among the cores. Every target
 * is computed alone, so a batch gives the results of single calls.
 */
#include "kinchain.h"

#include "limits.h"
#include "pose_error.h"

#define BRANCHES_PARALLEL_MIN 512 /* targets: ~0.3 ms of work for 8 branches of 6 joints */
#define MAX_BRANCHES CHECK_MAX_BRANCHES
#define MAX_JOINTS CHECK_MAX_JOINTS

typedef struct {
    BranchCheck in;
    int revolute[MAX_JOINTS];
} Job;

/* |q - q0| (n joints) */
static double distance(const double *q, const double *q0, int n)
{
    double d2 = 0.0;
    for (int i = 0; i < n; i++) d2 += (q[i] - q0[i]) * (q[i] - q0[i]);
    return sqrt(d2);
}

/* the errors of the pose T against target k */
static void errors_of(const BranchCheck *J, ptrdiff_t k, const double *T, double *pe, double *re)
{
    double e[6], r[6];
    residual(J->poses + 16 * k, J->weights + 6 * k, T, e, r);
    errors(e, J->weights + 6 * k, pe, re);
}

static int target_task(const void *arg, ptrdiff_t k, void *unused)
{
    (void)unused;
    const int *revolute = ((const Job *)arg)->revolute;
    const BranchCheck *J = &((const Job *)arg)->in;
    const int n = J->chain.n, B = J->B;
    const double *q0 = J->q0 + (ptrdiff_t)n * k;
    double *S = J->sols + (ptrdiff_t)n * B * k;
    double Q[MAX_BRANCHES * MAX_JOINTS], T[MAX_BRANCHES * 16], d[MAX_BRANCHES];
    double onto[MAX_BRANCHES * MAX_JOINTS];
    int finite[MAX_BRANCHES], in[MAX_BRANCHES], tried[MAX_BRANCHES];
    for (int b = 0; b < B; b++) { /* the fit, and the branches' FK inputs (0 for NaN) */
        const double *raw = J->raw + (ptrdiff_t)n * (B * k + b);
        double *s = S + n * b, *on = onto + n * b;
        finite[b] = in[b] = tried[b] = 1;
        for (int i = 0; i < n; i++) {
            int ok = 0;
            finite[b] &= isfinite(raw[i]) != 0;
            s[i] = isfinite(raw[i]) ? fit_value(raw[i], q0[i], J->lower[i], J->upper[i],
                                                revolute[i], &ok, &on[i])
                                    : raw[i];
            in[b] &= ok;
            tried[b] &= isfinite(raw[i]) && !isnan(on[i]);
        }
        d[b] = distance(s, q0, n);
        tried[b] &= finite[b] && !in[b];
        for (int i = 0; i < n; i++) Q[n * b + i] = finite[b] ? s[i] : 0.0;
    }
    for (int b = 0; b < B; b += LANES) {
        const int W = B - b < LANES ? B - b : LANES;
        if (fk_lanes(&J->chain, Q + n * b, T + 16 * b, W)) /* not expected: NaN fed as 0 */
            for (int c = b; c < b + W; c++) finite[c] = 0;
    }
    double rank_best = INFINITY, best_pe = NAN, best_re = NAN;
    int pick = -1;
    for (int b = 0; b < B; b++) {
        double pe = INFINITY, re = INFINITY;
        if (finite[b]) errors_of(J, k, T + 16 * b, &pe, &re);
        int hit = finite[b] && pe <= J->tol_p && re <= J->tol_r;
        if (tried[b]) { /* moved onto its limits: kept there where it still reaches */
            double Tc[16], pc, rc;
            if (!fk_lanes(&J->chain, onto + n * b, Tc, 1)) {
                errors_of(J, k, Tc, &pc, &rc);
                if (pc <= J->tol_p && rc <= J->tol_r) {
                    memcpy(S + n * b, onto + n * b, sizeof(double) * n);
                    in[b] = hit = 1, pe = pc, re = rc;
                    d[b] = distance(S + n * b, q0, n);
                }
            }
        }
        J->hits[(ptrdiff_t)B * k + b] = (Flag)hit;
        J->inside[(ptrdiff_t)B * k + b] = (Flag)(finite[b] && in[b]);
        if (!finite[b]) continue;
        const double rank = branch_rank(hit, in[b], d[b]);
        if (rank < rank_best) {
            rank_best = rank;
            pick = b;
            best_pe = pe;
            best_re = re;
        }
    }
    double *q = J->q + (ptrdiff_t)n * k;
    if (pick >= 0 && rank_best < 1.0) {
        memcpy(q, S + n * pick, sizeof(double) * n);
        J->pe[k] = best_pe;
        J->re[k] = best_re;
        J->status[k] = CONVERGED;
        return 0;
    }
    clamped_start(&J->chain, q0, J->lower, J->upper, J->poses + 16 * k, J->weights + 6 * k, q,
                  &J->pe[k], &J->re[k]);
    J->status[k] = pick >= 0 && rank_best < 2.0 ? AT_LIMIT : UNREACHABLE;
    return 0;
}

void check_branches_batch(const BranchCheck *in)
{
    Job J = {.in = *in};
    for (int i = 0; i < in->chain.n; i++) J.revolute[i] = in->chain.p[12 + NJ * i + 24] == 0.0;
    if (in->N >= BRANCHES_PARALLEL_MIN) {
        parallel_run(&J, in->N, target_task, 0, NULL, kinchain_threads());
    } else {
        for (ptrdiff_t k = 0; k < in->N; k++) target_task(&J, k, NULL);
    }
}
