/* Forward kinematics, frames, Jacobians and their derivatives (second_order.c) of batches of
 * configurations, and the rigidity checks of transforms (see chain.h for the math;
 * py/bind_kinematics.c for Python).
 *
 * Batches of at least PARALLEL_MIN configurations run on all cores (parallel.h).
 */
#include "kinchain.h"

#include <stdlib.h>

#define PARALLEL_MIN 2048 /* configurations: ~80 us of FK on one core; waking the helpers: 20-100 us */
#define TASK 256          /* configurations per work item */

/* ------------------------------------------------------------------ batch drivers */
typedef struct {
    enum ChainKind kind;
    Chain chain;
    const double *q;  /* (N, n) */
    const double *qd; /* (N, n), JACOBIAN_DOT's, else NULL */
    double *out;     /* (N, out_size) */
    ptrdiff_t out_size;
    JacOptions jac;
    ptrdiff_t N; /* configurations */
} Job;

/* Configurations [k0, k1) in blocks of LANES; 0, or -1 on a non-finite joint value. */
CLONES static int run_range(const Job *job, ptrdiff_t k0, ptrdiff_t k1, double *axes)
{
    const int n = job->chain.n;
    for (ptrdiff_t k = k0; k < k1; k += LANES) {
        const int W = k1 - k >= LANES ? LANES : (int)(k1 - k);
        const double *q = job->q + k * n;
        double *out = job->out + k * job->out_size;
        int bad;
        if (job->kind == CHAIN_FK)
            bad = W == LANES ? fk_lanes(&job->chain, q, out, LANES)
                             : fk_lanes(&job->chain, q, out, W);
        else if (job->kind == CHAIN_FRAMES)
            bad = W == LANES ? frames_lanes(&job->chain, q, out, LANES)
                             : frames_lanes(&job->chain, q, out, W);
        else if (job->kind == CHAIN_JACOBIAN)
            bad = W == LANES ? jacobian_lanes(&job->chain, q, out, LANES, &job->jac, axes, NULL)
                             : jacobian_lanes(&job->chain, q, out, W, &job->jac, axes, NULL);
        else
            bad = second_order_lanes(job->kind, &job->chain, q, job->qd ? job->qd + k * n : NULL,
                                     out, W, axes);
        if (bad) return -1;
    }
    return 0;
}

/* Work item t of a batch: configurations [t TASK, (t + 1) TASK). */
static int batch_task(const void *arg, ptrdiff_t t, void *axes)
{
    const Job *job = arg;
    const ptrdiff_t k1 = (t + 1) * TASK < job->N ? (t + 1) * TASK : job->N;
    return run_range(job, t * TASK, k1, axes);
}

/* All job->N configurations, on all cores from PARALLEL_MIN on. 0, -1 (non-finite), -2
 * (memory). */
static int run(const Job *job)
{
    const ptrdiff_t N = job->N;
    const size_t n = (size_t)job->chain.n;
    const size_t scratch = sizeof(double) * (job->kind <= CHAIN_JACOBIAN ? 6 * LANES * n
                                                                         : SECOND_ORDER_SCRATCH(n));
    const int threads = N >= PARALLEL_MIN ? kinchain_threads() : 1;
    int status;
    if (threads == 1) { /* no allocation for the usual small robot: single calls stay lean */
        double small[SECOND_ORDER_SCRATCH(8)];
        double *axes = scratch <= sizeof small ? small : malloc(scratch);
        status = axes ? run_range(job, 0, N, axes) : -2;
        if (axes != small) free(axes);
    } else {
        status = parallel_run(job, (N + TASK - 1) / TASK, batch_task, scratch, NULL, threads);
    }
    return status;
}

int chain_batch(enum ChainKind kind, const Chain *ch, const JacOptions *jac, const double *q,
                const double *qd, ptrdiff_t N, double *out, ptrdiff_t out_size)
{
    Job job = {
        .kind = kind, .chain = *ch, .q = q, .qd = qd, .out = out, .out_size = out_size, .N = N};
    if (jac) job.jac = *jac;
    return run(&job);
}

int transform_defects(const double *t, ptrdiff_t N, ptrdiff_t m, int rigid, double tol,
                      double *o)
{
    const ptrdiff_t width = rigid ? 3 : 2;
    int pass = tol >= 0.0;
    for (ptrdiff_t k = 0; k < N; k++, t += m * m, o += width) {
        double worst = 0.0;
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) {
                double s = t[i] * t[j] + t[m + i] * t[m + j] + t[2 * m + i] * t[2 * m + j];
                double e = fabs(s - (i == j ? 1.0 : 0.0));
                worst = e > worst || isnan(e) ? e : worst;
            }
        }
        o[0] = worst;
        o[1] = t[0] * (t[m + 1] * t[2 * m + 2] - t[m + 2] * t[2 * m + 1]) -
               t[1] * (t[m] * t[2 * m + 2] - t[m + 2] * t[2 * m]) +
               t[2] * (t[m] * t[2 * m + 1] - t[m + 1] * t[2 * m]);
        if (rigid) {
            const double *r = t + 3 * m;
            double e = fabs(r[0]);
            e = fmax(e, fabs(r[1]));
            e = fmax(e, fabs(r[2]));
            e = fmax(e, fabs(r[3] - 1.0));
            o[2] = e;
        }
        pass = pass && o[0] <= tol && o[1] > 0.0 && (!rigid || o[2] <= tol);
    }
    return pass;
}
