/* Numerical IK: the report's clamped iteration (eq. 5) with three choices of M.
 *
 * Per iteration, with the weighted residual r = w * e and Jacobian J_w = diag(w) J:
 *
 *   e     = [p_t - p ;  R 2 log(q_e^* o q_t)]     position error (m) and rotation error (rad,
 *                                                 full angle, base frame; report IV-B)
 *   dls   : dq = J_w^T (J_w J_w^T + lambda I)^-1 r, lambda = s (E + LAMBDA_MIN), E = r.r / 2
 *           (Levenberg-Marquardt with Sugihara's damping; a step that raises E is retried
 *           with s 10x larger, an accepted one divides s by 10 down to LAMBDA_FLOOR; joints on
 *           a limit that the step pushes outward are frozen and the step solved again)
 *   pinv  : dq = eta J_w^+ r                      (lecture: theta <- theta + eta J^+ dx)
 *   transpose: dq = alpha J_w^T r, alpha = <r, J J^T r> / |J J^T r|^2   (Buss's line step)
 *   q     <- clamp(q + dq, lower, upper)          (report eq. (5))
 *
 * The residual's position rows are multiplied by `scale` (1 / the chain's reach, so that the
 * step does not depend on the robot's size); success is judged on the unweighted errors of
 * every axis whose weight is not 0, against the tolerances, always.
 *
 * A call makes the attempts first..last of each target. Attempt 0 starts at q0; attempt
 * a > 0 restarts uniformly within the sampling bounds, from draws (a-1) n .. a n - 1 of a
 * splitmix64 stream seeded by (seed, target index): splitmix is a counter, so any attempt is
 * reached in O(1), results do not depend on threading, and a solve split into several calls
 * over consecutive attempt ranges makes the same attempts as one call.
 * An attempt stops early when 10 steps in a row (200 for the transpose) improve E by less
 * than 1e-4 (1e-10) relatively: stalled, at a joint limit if the last step was clamped.
 * A target stops early when its position lies beyond the chain's reach (one attempt, then
 * UNREACHABLE), or when `patience` attempts in a row did not lower the best E by 1e-9
 * relatively (NO_PROGRESS; patience 0: never). Past the deadline, targets not yet started
 * are NOT_ATTEMPTED. Batches of at least IK_PARALLEL_MIN targets are shared among all cores
 * (parallel.h, one target per work item: hard targets cluster).
 */
#include "kinchain.h"

#include <stdlib.h>
#include <time.h>

#include "pose_error.h"

/* Exported to Python as module constants (IK_CONSTANTS below), with the Status codes of
 * kinchain.h: never mirrored by hand. */
enum Method { DLS, PINV, TRANSPOSE, N_METHODS };
#define N_OPTS IK_N_OPTS
#define MAX_BUDGET IK_MAX_BUDGET

#define LAMBDA_MIN 1e-12
#define LAMBDA_FLOOR 0.1 /* lowest multiplier of the damping E + LAMBDA_MIN (measured best) */
#define PINV_MU 1e-12
#define IK_PARALLEL_MIN 8 /* targets: ~80 us of work; waking the helpers costs 20-100 us */

typedef IKOptions Options;
typedef IKProblem Problem;

typedef struct { /* scratch of one thread */
    double T[16], *J, *J2, *Jw, *A, *y, *dq, *qn, *q, *qbest, *d, *axes;
    double e[6], r[6], e2[6], r2[6];
    int ld; /* leading dimension of A: max(n, 6) */
} Work;

/* Doubles of scratch behind a Work for n joints (the sizes of work_bind, in order). */
#define WORK_SLOTS 11
static void work_sizes(int n, size_t sizes[WORK_SLOTS])
{
    const size_t m = n > 6 ? n : 6, k = n;
    const size_t s[WORK_SLOTS] = {6 * k, 6 * k, 6 * k, m * m, m, k, k, k, k, k, 6 * LANES * k};
    memcpy(sizes, s, sizeof s);
}

static size_t work_bytes(int n)
{
    size_t sizes[WORK_SLOTS], total = 0;
    work_sizes(n, sizes);
    for (int i = 0; i < WORK_SLOTS; i++) total += sizes[i];
    return sizeof(Work) + sizeof(double) * total;
}

/* Point the buffers of the Work at the start of `scratch` into the doubles behind it. */
static void work_bind(const void *job, void *scratch)
{
    const int n = ((const Problem *)job)->chain.n;
    Work *w = scratch;
    double *p = (double *)(w + 1);
    size_t sizes[WORK_SLOTS];
    work_sizes(n, sizes);
    double **slot[WORK_SLOTS] = {&w->J, &w->J2, &w->Jw, &w->A, &w->y, &w->dq, &w->qn, &w->q,
                                 &w->qbest, &w->d, &w->axes};
    for (int i = 0; i < WORK_SLOTS; i++) {
        *slot[i] = p;
        p += sizes[i];
    }
    w->ld = n > 6 ? n : 6;
}

/* Next uniform double in [0, 1) of the splitmix64 stream in *state. */
static double splitmix(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

/* Whether the call must stop: the caller raised its cancel flag (Python's KeyboardInterrupt,
 * seen by the thread that waits for this call), or the deadline (if any) has passed. Checked
 * before each target, between attempts and every DEADLINE_EVERY iterations, so a call stops
 * within one such stretch. */
#define DEADLINE_EVERY 64
static int past(const Problem *P)
{
    if (__atomic_load_n(P->cancel, __ATOMIC_RELAXED)) return 1;
    const double deadline = P->deadline;
    if (deadline <= 0.0) return 0;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec >= deadline;
}

/* One pass over the chain: J (6, n) and the pose at q, then the residual; E = r.r / 2. */
static double evaluate(const Chain *ch, const double *q, const double *Tt, const double *wt,
                       Work *w, double *J, double *e, double *r)
{
    const JacOptions opt = {.link = ch->n, .local = 0, .point = {0.0, 0.0, 0.0}};
    if (jacobian_lanes(ch, q, J, 1, &opt, w->axes, w->T)) { /* a non-finite step: E is NaN */
        for (int i = 0; i < 16; i++) w->T[i] = NAN;
        for (int i = 0; i < 6 * ch->n; i++) J[i] = NAN;
    }
    return residual(Tt, wt, w->T, e, r);
}

/* dq = J^T (J J^T + lam I)^-1 r or, equal, (J^T J + lam I)^-1 J^T r, Jw (6, n).
 * The 6 x 6 form when the chain has at least as many joints as constrained rows (rows of
 * weight 0 are zero in J and r and drop out), the n x n form otherwise. The 6 x 6 system
 * lives in local arrays of literal size, so that the compiler unrolls it into registers. */
static void damped_step(const double *restrict Jw, int n, const double *restrict r, double lam,
                        Work *w, double *restrict dq)
{
    int rows = 0;
    for (int i = 0; i < 6; i++) rows += r[i] != 0.0 || Jw[i * n] != 0.0;
    if (n >= rows) {
        dls_step(Jw, n, lam, r, dq);
    } else {
        double *A = w->A, *y = w->y;
        const int ld = w->ld;
        for (int i = 0; i < n; i++) {
            for (int j = 0; j <= i; j++) {
                double s = 0.0;
                for (int k = 0; k < 6; k++) s += Jw[k * n + i] * Jw[k * n + j];
                A[i * ld + j] = s;
                A[j * ld + i] = s;
            }
            A[i * ld + i] += lam;
            double s = 0.0;
            for (int k = 0; k < 6; k++) s += Jw[k * n + i] * r[k];
            y[i] = s;
        }
        solve_spd(A, ld, y, n);
        for (int c = 0; c < n; c++) dq[c] = y[c];
    }
}

static void weigh(const double *J, const double *wt, int n, double *Jw)
{
    for (int i = 0; i < 6; i++)
        for (int c = 0; c < n; c++) Jw[i * n + c] = wt[i] * J[i * n + c];
}

/* Iterate from q (in place) until converged, stalled or out of iterations; returns the
 * status and sets *iters and *E. wt weighs the residual, wu (the user's weights) says which
 * axes the tolerances judge. The Jacobian, error and residual of the current and the
 * candidate point live in two buffer sets that swap. */
static int attempt(const Problem *P, const double *Tt, const double *wt, const double *wu,
                   double *q, int method, long max_iter, Work *w, long *iters, double *E_out)
{
    const Chain *ch = &P->chain;
    const int n = ch->n;
    const double *lower = P->lower, *upper = P->upper;
    double *J = w->J, *J2 = w->J2, *e = w->e, *r = w->r, *e2 = w->e2, *r2 = w->r2;
    double *Jw = w->Jw, *dq = w->dq, *qn = w->qn;
    double E = evaluate(ch, q, Tt, wt, w, J, e, r);
    double lam_scale = LAMBDA_FLOOR;
    int slow = 0, clamped = 0;
    const int patience = method == TRANSPOSE ? 200 : 10;
    /* progress below 1e-4 per step counts as slow (1e-10 for the transpose, whose linear
     * convergence is legitimately slow on ill-conditioned Jacobians) */
    const double rel = method == TRANSPOSE ? 1e-10 : 1e-4;
    double pe, re;
    for (long it = 0; it < max_iter; it++) {
        errors(e, wu, &pe, &re);
        if (pe <= P->opt.tol_p && re <= P->opt.tol_r) {
            *iters = it;
            *E_out = E;
            return CONVERGED;
        }
        if (it % DEADLINE_EVERY == DEADLINE_EVERY - 1 && past(P)) {
            *iters = it;
            *E_out = E;
            return TIMEOUT;
        }
        if (slow >= patience) {
            *iters = it;
            *E_out = E;
            return clamped ? AT_LIMIT : STALLED;
        }
        weigh(J, wt, n, Jw);
        if (method == TRANSPOSE) { /* g = J^T r, u = J g; alpha = <r, u> / <u, u> */
            for (int c = 0; c < n; c++) {
                double s = 0.0;
                for (int i = 0; i < 6; i++) s += Jw[i * n + c] * r[i];
                dq[c] = s;
            }
            double num = 0.0, den = 0.0;
            for (int i = 0; i < 6; i++) {
                double u = 0.0;
                for (int c = 0; c < n; c++) u += Jw[i * n + c] * dq[c];
                num += r[i] * u;
                den += u * u;
            }
            const double alpha = den > 0.0 ? num / den : 0.0;
            for (int c = 0; c < n; c++) dq[c] *= alpha;
        } else if (method == PINV) {
            damped_step(Jw, n, r, PINV_MU, w, dq);
            for (int c = 0; c < n; c++) dq[c] *= P->opt.eta;
        } else {
            const double lam = lam_scale * (E + LAMBDA_MIN);
            damped_step(Jw, n, r, lam, w, dq);
            /* active set: joints resting on a limit that the step pushes further out are
             * frozen (their columns removed) and the step is solved again for the others */
            int blocked = 0;
            for (int c = 0; c < n; c++) {
                if ((q[c] <= lower[c] && dq[c] < 0.0) || (q[c] >= upper[c] && dq[c] > 0.0)) {
                    blocked = 1;
                    for (int i = 0; i < 6; i++) Jw[i * n + c] = 0.0;
                }
            }
            if (blocked) damped_step(Jw, n, r, lam, w, dq);
        }
        clamped = 0;
        double step = 0.0;
        for (int c = 0; c < n; c++) {
            double v = q[c] + dq[c];
            if (v < lower[c]) {
                v = lower[c];
                clamped = 1;
            } else if (v > upper[c]) {
                v = upper[c];
                clamped = 1;
            }
            qn[c] = v;
            step += (v - q[c]) * (v - q[c]);
        }
        const double En = evaluate(ch, qn, Tt, wt, w, J2, e2, r2);
        if (method == DLS && En > E) {
            lam_scale *= 10.0;
            if (lam_scale > 1e8) {
                *iters = it + 1;
                *E_out = E;
                return clamped ? AT_LIMIT : STALLED;
            }
            continue; /* J, e, r still describe q */
        }
        if (method == DLS) lam_scale = lam_scale * 0.1 > LAMBDA_FLOOR ? lam_scale * 0.1 : LAMBDA_FLOOR;
        slow = (En > E * (1.0 - rel) || step < 1e-28) ? slow + 1 : 0;
        memcpy(q, qn, sizeof(double) * n);
        double *t;
        t = J, J = J2, J2 = t;
        t = e, e = e2, e2 = t;
        t = r, r = r2, r2 = t;
        E = En;
    }
    /* the last candidate's buffers may be the swapped ones: keep w's pointers consistent */
    errors(e, wu, &pe, &re);
    *iters = max_iter;
    *E_out = E;
    return pe <= P->opt.tol_p && re <= P->opt.tol_r ? CONVERGED : BUDGET;
}

/* Null-space descent toward the posture; a move is kept only if the target stays met.
 * Each pass moves by dq = N gain (posture - q), N = I - J^+ J, then re-converges the
 * primary task with a few DLS steps; it is accepted only when the primary errors stay
 * within tolerance and the distance to the posture drops. Returns the iterations used. */
static long posture(const Problem *P, const double *Tt, const double *wt, const double *wu,
                    double *q, Work *w)
{
    const Chain *ch = &P->chain;
    const int n = ch->n;
    double *qbest = w->qbest, *d = w->d, *Jw = w->Jw, *dq = w->dq;
    long used = 0;
    memcpy(qbest, q, sizeof(double) * n);
    for (int pass = 0; pass < 30; pass++) {
        evaluate(ch, qbest, Tt, wt, w, w->J, w->e, w->r);
        weigh(w->J, wt, n, Jw);
        for (int c = 0; c < n; c++) d[c] = P->opt.gain * (P->posture[c] - qbest[c]);
        double jd[6]; /* J d, then dq = d - J^+ (J d) */
        for (int i = 0; i < 6; i++) {
            double s = 0.0;
            for (int c = 0; c < n; c++) s += Jw[i * n + c] * d[c];
            jd[i] = s;
        }
        damped_step(Jw, n, jd, PINV_MU, w, dq);
        for (int c = 0; c < n; c++) {
            double v = qbest[c] + d[c] - dq[c];
            v = v > P->lower[c] ? v : P->lower[c];
            q[c] = v < P->upper[c] ? v : P->upper[c];
        }
        long it;
        double E;
        int status = attempt(P, Tt, wt, wu, q, DLS, 10, w, &it, &E);
        used += it + 1;
        double old = 0.0, new = 0.0;
        for (int c = 0; c < n; c++) {
            old += (qbest[c] - P->posture[c]) * (qbest[c] - P->posture[c]);
            new += (q[c] - P->posture[c]) * (q[c] - P->posture[c]);
        }
        if (status != CONVERGED || new >= old * (1.0 - 1e-6)) break;
        memcpy(qbest, q, sizeof(double) * n);
    }
    memcpy(q, qbest, sizeof(double) * n);
    return used;
}

static inline double clamp(double v, double lo, double hi)
{
    v = v > lo ? v : lo; /* as min(max(v, lo), hi) */
    return v < hi ? v : hi;
}

/* Whether the target's position (all three axes constrained) lies beyond the reach ball. */
static int beyond_reach(const Problem *P, const double *Tt, const double *wt)
{
    if (wt[0] == 0.0 || wt[1] == 0.0 || wt[2] == 0.0) return 0;
    double d2 = 0.0;
    for (int i = 0; i < 3; i++) {
        const double d = Tt[4 * i + 3] - P->reach[i];
        d2 += d * d;
    }
    const double r = P->reach[3] + P->opt.tol_p;
    return d2 > r * r;
}

#define SPLITMIX_GAMMA 0x9E3779B97F4A7C15ull

/* Target k: attempts first..last until converged; q_out (n,) the best point, *E_out its E.
 * The returned joints decide the status, never the bookkeeping. */
static void solve_one(const Problem *P, const double *Tt, const double *wt_user,
                      const double *q0, long k, Work *w, double *q_out, int64_t *status_out,
                      int64_t *iters_out, double *pe_out, double *re_out, double *E_out)
{
    const int n = P->chain.n;
    const uint64_t stream = P->streams ? (uint64_t)P->streams[k] : (uint64_t)k;
    const uint64_t base = P->seed * 0xD1B54A32D192ED03ull + stream;
    double *q = w->q;
    double wt[6]; /* the residual's weights: the user's, position rows times scale */
    for (int i = 0; i < 6; i++) wt[i] = wt_user[i] * (i < 3 ? P->scale : 1.0);
    double best_E = INFINITY;
    int best_status = STALLED; /* until an attempt converges (E may be inf or NaN throughout) */
    long total = 0, stale = 0;
    for (int c = 0; c < n; c++) q_out[c] = clamp(q0[c], P->lower[c], P->upper[c]);
    if (past(P)) {
        *status_out = NOT_ATTEMPTED;
        *iters_out = 0;
        *pe_out = *re_out = *E_out = INFINITY;
        return;
    }
    const int far = beyond_reach(P, Tt, wt_user);
    const long last = far && P->last > P->first ? P->first : P->last;
    for (long a = P->first; a <= last; a++) {
        if (a == 0) {
            for (int c = 0; c < n; c++) q[c] = clamp(q0[c], P->lower[c], P->upper[c]);
        } else {
            uint64_t state = base + (uint64_t)(a - 1) * (uint64_t)n * SPLITMIX_GAMMA;
            for (int c = 0; c < n; c++)
                q[c] = P->slo[c] + (P->shi[c] - P->slo[c]) * splitmix(&state);
        }
        long it;
        double E;
        const int status =
            attempt(P, Tt, wt, wt_user, q, P->opt.method, P->opt.max_iter, w, &it, &E);
        total += it;
        const int better = status == CONVERGED || E < best_E;
        stale = better && !(E >= best_E * (1.0 - 1e-9)) ? 0 : stale + 1;
        if (better) {
            best_E = E;
            best_status = status;
            memcpy(q_out, q, sizeof(double) * n);
        }
        if (status == CONVERGED) break;
        if (status == TIMEOUT || past(P)) {
            best_status = TIMEOUT; /* the best point so far, not solved in time */
            break;
        }
        if (P->opt.patience > 0 && stale >= P->opt.patience && a < last) {
            best_status = NO_PROGRESS;
            break;
        }
    }
    if (best_status == CONVERGED && P->opt.use_posture) total += posture(P, Tt, wt, wt_user, q_out, w);
    if (fk_lanes(&P->chain, q_out, w->T, 1)) {
        for (int i = 0; i < 16; i++) w->T[i] = NAN;
    }
    const double E = residual(Tt, wt, w->T, w->e, w->r);
    double pe, re;
    errors(w->e, wt_user, &pe, &re);
    const int met = pe <= P->opt.tol_p && re <= P->opt.tol_r;
    if (met) best_status = CONVERGED; /* judged on the returned joints */
    else if (best_status == CONVERGED) best_status = STALLED;
    else if (far) best_status = UNREACHABLE;
    *status_out = best_status;
    *iters_out = total;
    *pe_out = pe;
    *re_out = re;
    *E_out = E;
}

/* Target k of the problem into row k of its outputs. */
static int solve_task(const void *job, ptrdiff_t k, void *scratch)
{
    const Problem *P = job;
    const int n = P->chain.n;
    solve_one(P, P->targets + 16 * k, P->weights + 6 * k, P->q0s + n * k, (long)k, scratch,
              P->q_out + n * k, P->st_out + k, P->it_out + k, P->pe_out + k, P->re_out + k,
              P->E_out + k);
    return 0;
}

/* ------------------------------------------------------------------ the C API */
const char *ik_options(const double *o, IKOptions *opt)
{
    const char *bad = NULL;
    if (!(o[0] == 0.0 || o[0] == 1.0 || o[0] == 2.0)) bad = "method (0 dls, 1 pinv, 2 transpose)";
    else if (!(isfinite(o[1]) && o[1] > 0.0)) bad = "eta (finite, > 0)";
    else if (!(isfinite(o[2]) && o[2] > 0.0)) bad = "tol_p (finite, > 0)";
    else if (!(isfinite(o[3]) && o[3] > 0.0)) bad = "tol_r (finite, > 0)";
    else if (!(o[4] >= 1.0 && o[4] <= MAX_BUDGET && o[4] == floor(o[4])))
        bad = "max_iter (an integer in [1, 1e9])";
    else if (!(isfinite(o[5]) && o[5] > 0.0)) bad = "posture gain (finite, > 0)";
    else if (!(o[6] == 0.0 || o[6] == 1.0)) bad = "use posture (0 or 1)";
    else if (!(o[7] >= 0.0 && o[7] <= MAX_BUDGET && o[7] == floor(o[7])))
        bad = "patience (an integer in [0, 1e9])";
    if (!bad)
        *opt = (Options){(int)o[0], o[1], o[2], o[3], (long)o[4], o[5], o[6] != 0.0, (long)o[7]};
    return bad;
}

int ik_solve_batch(const IKProblem *P)
{
    const int threads = P->N >= IK_PARALLEL_MIN ? kinchain_threads() : 1;
    return parallel_run(P, P->N, solve_task, work_bytes(P->chain.n), work_bind, threads);
}

static const IntConst IK_INTS[] = {{"IK_DLS", DLS},
                                   {"IK_PINV", PINV},
                                   {"IK_TRANSPOSE", TRANSPOSE},
                                   {"IK_CONVERGED", CONVERGED},
                                   {"IK_BUDGET", BUDGET},
                                   {"IK_STALLED", STALLED},
                                   {"IK_AT_LIMIT", AT_LIMIT},
                                   {"IK_UNREACHABLE", UNREACHABLE},
                                   {"IK_TIMEOUT", TIMEOUT},
                                   {"IK_NOT_ATTEMPTED", NOT_ATTEMPTED},
                                   {"IK_NO_PROGRESS", NO_PROGRESS},
                                   {"IK_NO_BRANCH", NO_BRANCH},
                                   {"IK_N_STATUS", N_STATUS},
                                   {"IK_N_OPTS", N_OPTS},
                                   {"IK_MAX_BUDGET", (int)MAX_BUDGET}};
/* IK_<METHOD>, IK_<STATUS>, IK_N_STATUS, IK_N_OPTS, IK_MAX_BUDGET */
const Constants IK_CONSTANTS = {IK_INTS, sizeof IK_INTS / sizeof IK_INTS[0], NULL, 0, NULL,
                                NULL, 0};

int ik_targets_ok(const double *t, ptrdiff_t N, double tol, double max_abs)
{
    for (ptrdiff_t k = 0; k < N; k++) {
        const double *m = t + 16 * k;
        for (int i = 0; i < 16; i++)
            if (!isfinite(m[i])) return 0;
        for (int i = 0; i < 3; i++) {
            if (!(fabs(m[4 * i + 3]) <= max_abs)) return 0;
            for (int j = 0; j < 3; j++) {
                const double s = m[i] * m[j] + m[4 + i] * m[4 + j] + m[8 + i] * m[8 + j];
                if (!(fabs(s - (i == j ? 1.0 : 0.0)) <= tol)) return 0;
            }
        }
        const double det = m[0] * (m[5] * m[10] - m[6] * m[9]) -
                           m[1] * (m[4] * m[10] - m[6] * m[8]) + m[2] * (m[4] * m[9] - m[5] * m[8]);
        if (!(det > 0.0) || !(fabs(m[12]) <= tol && fabs(m[13]) <= tol && fabs(m[14]) <= tol &&
                              fabs(m[15] - 1.0) <= tol))
            return 0;
    }
    return 1;
}

void ik_targets_copy(const double *t, ptrdiff_t N, double *o)
{
    memcpy(o, t, sizeof(double) * 16 * (size_t)N);
    for (ptrdiff_t k = 0; k < N; k++) {
        double *m = o + 16 * k;
        m[12] = m[13] = m[14] = 0.0;
        m[15] = 1.0;
    }
}
