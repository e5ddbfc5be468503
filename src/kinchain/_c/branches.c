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
 * Batches of at least BRANCHES_PARALLEL_MIN targets are shared among the cores, without the
 * GIL. Every target is computed alone, so a batch gives the results of single calls.
 */
#include "kinchain.h"

#include "limits.h"
#include "parallel.h"
#include "pose_error.h"

#define BRANCHES_PARALLEL_MIN 512 /* targets: ~0.3 ms of work for 8 branches of 6 joints */
#define MAX_BRANCHES 64
#define MAX_JOINTS 16 /* closed forms have at most 7 */

typedef struct {
    Chain chain;
    int B;
    const double *raw, *poses, *weights, *q0, *lower, *upper; /* (N,B,n) (N,4,4) (N,6) (N,n) */
    double tol_p, tol_r;
    int revolute[MAX_JOINTS];
    double *sols;            /* (N, B, n) */
    npy_bool *hits, *inside; /* (N, B) */
    double *q, *pe, *re;     /* (N, n), (N,), (N,) */
    int64_t *status;         /* (N,) */
} Job;

/* |q - q0| (n joints) */
static double distance(const double *q, const double *q0, int n)
{
    double d2 = 0.0;
    for (int i = 0; i < n; i++) d2 += (q[i] - q0[i]) * (q[i] - q0[i]);
    return sqrt(d2);
}

/* the errors of the pose T against target k */
static void errors_of(const Job *J, npy_intp k, const double *T, double *pe, double *re)
{
    double e[6], r[6];
    residual(J->poses + 16 * k, J->weights + 6 * k, T, e, r);
    errors(e, J->weights + 6 * k, pe, re);
}

static int target_task(const void *arg, ptrdiff_t k, void *unused)
{
    (void)unused;
    const Job *J = arg;
    const int n = J->chain.n, B = J->B;
    const double *q0 = J->q0 + (npy_intp)n * k;
    double *S = J->sols + (npy_intp)n * B * k;
    double Q[MAX_BRANCHES * MAX_JOINTS], T[MAX_BRANCHES * 16], d[MAX_BRANCHES];
    double onto[MAX_BRANCHES * MAX_JOINTS];
    int finite[MAX_BRANCHES], in[MAX_BRANCHES], tried[MAX_BRANCHES];
    for (int b = 0; b < B; b++) { /* the fit, and the branches' FK inputs (0 for NaN) */
        const double *raw = J->raw + (npy_intp)n * (B * k + b);
        double *s = S + n * b, *on = onto + n * b;
        finite[b] = in[b] = tried[b] = 1;
        for (int i = 0; i < n; i++) {
            int ok = 0;
            finite[b] &= isfinite(raw[i]) != 0;
            s[i] = isfinite(raw[i]) ? fit_value(raw[i], q0[i], J->lower[i], J->upper[i],
                                                J->revolute[i], &ok, &on[i])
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
        J->hits[(npy_intp)B * k + b] = (npy_bool)hit;
        J->inside[(npy_intp)B * k + b] = (npy_bool)(finite[b] && in[b]);
        if (!finite[b]) continue;
        const double rank = branch_rank(hit, in[b], d[b]);
        if (rank < rank_best) {
            rank_best = rank;
            pick = b;
            best_pe = pe;
            best_re = re;
        }
    }
    double *q = J->q + (npy_intp)n * k;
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

/* check_branches(params, box (4, n), raw (N, B, n), poses (N, 4, 4), weights (N, 6),
 * q0 (N, n), tol_p, tol_r) -> (fitted branches (N, B, n), hits (N, B), inside (N, B),
 * q (N, n), status (N,), position error (N,), rotation error (N,)) */
PyObject *py_check_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 8) {
        PyErr_SetString(PyExc_TypeError,
                        "check_branches(params, box, raw, poses, weights, q0, tol_p, tol_r)");
        return NULL;
    }
    Job J = {0};
    if (parse_params(args[0], &J.chain)) return NULL;
    const int n = J.chain.n;
    const npy_intp box_dims[2] = {4, n}, raw_dims[3] = {-1, -1, n};
    const double *box = f64_array(args[1], "box", 2, box_dims);
    if (!box || !(J.raw = f64_array(args[2], "raw", 3, raw_dims))) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[2], 0);
    const npy_intp B = PyArray_DIM((PyArrayObject *)args[2], 1);
    const npy_intp pose_dims[3] = {N, 4, 4}, w_dims[2] = {N, 6}, q_dims[2] = {N, n};
    if (!(J.poses = f64_array(args[3], "poses", 3, pose_dims)) ||
        !(J.weights = f64_array(args[4], "weights", 2, w_dims)) ||
        !(J.q0 = f64_array(args[5], "q0", 2, q_dims)))
        return NULL;
    J.tol_p = PyFloat_AsDouble(args[6]);
    if (J.tol_p == -1.0 && PyErr_Occurred()) return NULL;
    J.tol_r = PyFloat_AsDouble(args[7]);
    if (J.tol_r == -1.0 && PyErr_Occurred()) return NULL;
    if (B < 1 || B > MAX_BRANCHES) {
        PyErr_Format(PyExc_ValueError, "raw must have 1 to %d branches, got %ld", MAX_BRANCHES,
                     (long)B);
        return NULL;
    }
    if (n > MAX_JOINTS) {
        PyErr_Format(PyExc_ValueError, "check_branches takes chains of at most %d joints, got %d",
                     MAX_JOINTS, n);
        return NULL;
    }
    J.B = (int)B;
    J.lower = box;
    J.upper = box + n;
    for (int i = 0; i < n; i++) J.revolute[i] = J.chain.p[12 + NJ * i + 24] == 0.0;
    const npy_intp sol_dims[3] = {N, B, n}, nb_dims[2] = {N, B}, one[1] = {N};
    PyObject *sols = PyArray_SimpleNew(3, sol_dims, NPY_DOUBLE);
    PyObject *hits = PyArray_SimpleNew(2, nb_dims, NPY_BOOL);
    PyObject *inside = PyArray_SimpleNew(2, nb_dims, NPY_BOOL);
    PyObject *q = PyArray_SimpleNew(2, q_dims, NPY_DOUBLE);
    PyObject *status = PyArray_SimpleNew(1, one, NPY_INT64);
    PyObject *pe = PyArray_SimpleNew(1, one, NPY_DOUBLE);
    PyObject *re = PyArray_SimpleNew(1, one, NPY_DOUBLE);
    if (!sols || !hits || !inside || !q || !status || !pe || !re) goto fail;
    J.sols = PyArray_DATA((PyArrayObject *)sols);
    J.hits = PyArray_DATA((PyArrayObject *)hits);
    J.inside = PyArray_DATA((PyArrayObject *)inside);
    J.q = PyArray_DATA((PyArrayObject *)q);
    J.status = PyArray_DATA((PyArrayObject *)status);
    J.pe = PyArray_DATA((PyArrayObject *)pe);
    J.re = PyArray_DATA((PyArrayObject *)re);
    PyThreadState *saved = gil_release(N);
    if (N >= BRANCHES_PARALLEL_MIN) {
        parallel_run(&J, N, target_task, 0, NULL, kinchain_threads());
    } else {
        for (npy_intp k = 0; k < N; k++) target_task(&J, k, NULL);
    }
    gil_restore(saved);
    return Py_BuildValue("(NNNNNNN)", sols, hits, inside, q, status, pe, re);
fail:
    Py_XDECREF(sols);
    Py_XDECREF(hits);
    Py_XDECREF(inside);
    Py_XDECREF(q);
    Py_XDECREF(status);
    Py_XDECREF(pe);
    Py_XDECREF(re);
    return NULL;
}
