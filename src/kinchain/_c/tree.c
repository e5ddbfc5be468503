/* Forward kinematics of every tip of a tree in one call (kinchain.tree.Tree.fk).
 *
 * Each tip's chain runs the serial FK of chain.h (fk_lanes_strided) on its columns of q,
 * gathered LANES configurations at a time, and writes its pose into the tip's slot of the
 * output (..., K, 4, 4): a single stance costs one Python call for all the tips, and a batch
 * is bit-for-bit the single calls. Batches of at least PARALLEL_MIN tip poses run on all
 * cores (parallel.h). py/bind_tree.c is its Python side.
 */
#include "kinchain.h"

#include <stdlib.h>

#define PARALLEL_MIN 2048 /* tip poses: ~60 us on one core; waking the helpers: 20-100 us */
#define TASK 256          /* stances per work item */

int tree_unpack(const double *p, ptrdiff_t len, TreeModel *t)
{
    ptrdiff_t at = 2;
    int ok = len >= 2 && p[0] >= 1 && p[0] <= TREE_MAX_TIPS && p[1] >= 1 && p[1] <= 1e6 &&
             p[0] == (int)p[0] && p[1] == (int)p[1];
    t->tips = ok ? (int)p[0] : 0;
    t->dof = ok ? (int)p[1] : 0;
    t->widest = 0;
    for (int k = 0; ok && k < t->tips; k++) {
        ok = at < len && p[at] >= 1 && p[at] <= 1e6 && p[at] == (int)p[at];
        const int n = ok ? (int)p[at] : 0;
        ok = ok && len - at - 1 >= n + 24 + 38 * (ptrdiff_t)n;
        for (int i = 0; ok && i < n; i++) {
            const double c = p[at + 1 + i];
            ok = c >= 0 && c < t->dof && c == (int)c;
        }
        if (!ok) break;
        t->cols[k] = p + at + 1;
        t->chain[k].p = p + at + 1 + n;
        t->chain[k].n = n;
        t->widest = n > t->widest ? n : t->widest;
        at += 1 + n + 24 + 38 * (ptrdiff_t)n;
    }
    t->lanes = NULL;
    if (ok && at < len && p[at] == 1.0) { /* the tips as lanes */
        const int n = t->chain[0].n;
        ok = t->tips <= LANES && t->widest == n &&
             len - at - 1 == n + LANES * (2 * (ptrdiff_t)n + 12 * (n + 1));
        for (int k = 1; ok && k < t->tips; k++) ok = t->chain[k].n == n;
        t->lanes = ok ? p + at + 1 : NULL;
        at = ok ? len : at;
    } else if (ok && at < len && p[at] == 0.0) {
        at++;
    }
    return ok && at == len ? 0 : -1;
}

/* One stance, its tips as lanes (t->lanes): every tip's pose into out (K, 4, 4); 0, or -1
 * on a non-finite joint value. The serial FK of chain.h with a transform per lane. */
INLINE int stance_lanes(const TreeModel *t, const double *q, double *out, const int W)
{
    const int n = t->chain[0].n;
    const double *kinds = t->lanes, *cols = kinds + n, *off = cols + n * LANES;
    const double *M = off + n * LANES;
    double T[12][LANES], v[LANES], s[LANES], c[LANES];
    for (int r = 0; r < 12; r++)
        for (int b = 0; b < W; b++) T[r][b] = M[r * LANES + b];
    for (int i = 0; i < n; i++) {
        for (int b = 0; b < W; b++) v[b] = q[(int)cols[i * LANES + b]] + off[i * LANES + b];
        if (kinds[i] == 0.0) {
            if (lanes_sincos(v, s, c, W)) return -1;
            for (int b = 0; b < W; b++)
                for (int row = 0; row < 3; row++) {
                    const double t0 = T[4 * row][b], t1 = T[4 * row + 1][b];
                    T[4 * row][b] = c[b] * t0 + s[b] * t1;
                    T[4 * row + 1][b] = c[b] * t1 - s[b] * t0;
                }
        } else {
            if (lanes_finite(v, W)) return -1;
            for (int b = 0; b < W; b++)
                for (int row = 0; row < 3; row++) T[4 * row + 3][b] += v[b] * T[4 * row + 2][b];
        }
        const double *A = M + 12 * LANES * (i + 1); /* T = T @ A, A per lane */
        for (int b = 0; b < W; b++)
            for (int row = 0; row < 3; row++) {
                const double a0 = T[4 * row][b], a1 = T[4 * row + 1][b];
                const double a2 = T[4 * row + 2][b], a3 = T[4 * row + 3][b];
                T[4 * row][b] = a0 * A[b] + a1 * A[4 * LANES + b] + a2 * A[8 * LANES + b];
                T[4 * row + 1][b] =
                    a0 * A[LANES + b] + a1 * A[5 * LANES + b] + a2 * A[9 * LANES + b];
                T[4 * row + 2][b] =
                    a0 * A[2 * LANES + b] + a1 * A[6 * LANES + b] + a2 * A[10 * LANES + b];
                T[4 * row + 3][b] =
                    a0 * A[3 * LANES + b] + a1 * A[7 * LANES + b] + a2 * A[11 * LANES + b] + a3;
            }
    }
    lanes_store(out, 16, T, t->tips);
    return 0;
}

/* stance_lanes on 8 lanes (fewer tips too: gcc leaves 4 lanes' sines and cosines scalar
 * under AVX-512), or LANES: literal widths, so that the loops vectorise */
CLONES static int stance_fk(const TreeModel *t, const double *q, double *out)
{
    if (t->tips <= 8) return stance_lanes(t, q, out, 8);
    return stance_lanes(t, q, out, LANES);
}

typedef struct {
    const TreeModel *tree;
    const double *q; /* (N, dof) */
    double *out;     /* (N, K, 4, 4) */
    ptrdiff_t N;
} FkJob;

/* Stances [k0, k1), LANES at a time; qk: scratch of LANES * widest. 0, or -1 (non-finite). */
CLONES static int fk_range(const FkJob *job, ptrdiff_t k0, ptrdiff_t k1, double *qk)
{
    const TreeModel *t = job->tree;
    const ptrdiff_t stride = 16 * t->tips;
    for (ptrdiff_t s = k0; s < k1; s += LANES) {
        const int W = k1 - s >= LANES ? LANES : (int)(k1 - s);
        for (int k = 0; k < t->tips; k++) {
            const int n = t->chain[k].n;
            const double *cols = t->cols[k];
            for (int b = 0; b < W; b++)
                for (int i = 0; i < n; i++) qk[b * n + i] = job->q[(s + b) * t->dof + (int)cols[i]];
            double *out = job->out + s * stride + 16 * k;
            const int bad = W == LANES ? fk_lanes_strided(&t->chain[k], qk, out, stride, LANES)
                                       : fk_lanes_strided(&t->chain[k], qk, out, stride, W);
            if (bad) return -1;
        }
    }
    return 0;
}

static int fk_task(const void *arg, ptrdiff_t task, void *qk)
{
    const FkJob *job = arg;
    const ptrdiff_t k1 = (task + 1) * TASK < job->N ? (task + 1) * TASK : job->N;
    return fk_range(job, task * TASK, k1, qk);
}

int tree_fk_batch(const TreeModel *tree, const double *q, ptrdiff_t N, double *out)
{
    FkJob job = {tree, q, out, N};
    const size_t scratch = sizeof(double) * LANES * (size_t)tree->widest;
    const int threads = job.N * tree->tips >= PARALLEL_MIN ? kinchain_threads() : 1;
    if (tree->lanes && job.N == 1) return stance_fk(tree, job.q, job.out);
    if (threads == 1) {
        double small[LANES * 16];
        double *qk = scratch <= sizeof small ? small : malloc(scratch);
        const int status = qk ? fk_range(&job, 0, job.N, qk) : KERNEL_NO_MEMORY;
        if (qk != small) free(qk);
        return status;
    }
    return parallel_run(&job, (job.N + TASK - 1) / TASK, fk_task, scratch, NULL, threads);
}
