/* Forward kinematics, frames and Jacobians of batches (..., n), and the rigidity checks of
 * transforms, for Python (the functions of kinchain._ckernels; see chain.h for the math).
 *
 * Batches of at least NOGIL_MIN items run without the GIL (kinchain.h), those of at least
 * PARALLEL_MIN configurations on all cores (parallel.h). A kernel returns None for joint
 * values it does not take: not a C-contiguous, aligned, native float64 array of shape
 * (..., n) with at most MAX_JOINT_DIMS dimensions, or not finite. The Python layer
 * (kinchain.robot) then converts the input, or raises an InputError naming what is wrong.
 */
#include "kinchain.h"

#include <stdlib.h>

#include "chain.h"
#include "parallel.h"

#define PARALLEL_MIN 2048 /* configurations: ~80 us of FK on one core; waking the helpers: 20-100 us */
#define TASK 256          /* configurations per work item */

/* ------------------------------------------------------------------ batch drivers */
enum Kind { FK, FRAMES, JACOBIAN };

typedef struct {
    enum Kind kind;
    Chain chain;
    const double *q; /* (N, n) */
    double *out;     /* (N, out_size) */
    Py_ssize_t out_size;
    JacOptions jac;
    Py_ssize_t N; /* configurations */
} Job;

/* Configurations [k0, k1) in blocks of LANES; 0, or -1 on a non-finite joint value. */
CLONES static int run_range(const Job *job, Py_ssize_t k0, Py_ssize_t k1, double *axes)
{
    const int n = job->chain.n;
    for (Py_ssize_t k = k0; k < k1; k += LANES) {
        const int W = k1 - k >= LANES ? LANES : (int)(k1 - k);
        const double *q = job->q + k * n;
        double *out = job->out + k * job->out_size;
        int bad;
        if (job->kind == FK)
            bad = W == LANES ? fk_lanes(&job->chain, q, out, LANES)
                             : fk_lanes(&job->chain, q, out, W);
        else if (job->kind == FRAMES)
            bad = W == LANES ? frames_lanes(&job->chain, q, out, LANES)
                             : frames_lanes(&job->chain, q, out, W);
        else
            bad = W == LANES ? jacobian_lanes(&job->chain, q, out, LANES, &job->jac, axes, NULL)
                             : jacobian_lanes(&job->chain, q, out, W, &job->jac, axes, NULL);
        if (bad) return -1;
    }
    return 0;
}

/* Work item t of a batch: configurations [t TASK, (t + 1) TASK). */
static int batch_task(const void *arg, ptrdiff_t t, void *axes)
{
    const Job *job = arg;
    const Py_ssize_t k1 = (t + 1) * TASK < job->N ? (t + 1) * TASK : job->N;
    return run_range(job, t * TASK, k1, axes);
}

/* All job->N configurations, on all cores from PARALLEL_MIN on. 0, -1 (non-finite), -2
 * (memory). */
static int run(const Job *job)
{
    const Py_ssize_t N = job->N;
    const size_t scratch = sizeof(double) * 6 * LANES * (size_t)job->chain.n;
    const int threads = N >= PARALLEL_MIN ? kinchain_threads() : 1;
    int status;
    PyThreadState *gil = gil_release(N);
    if (threads == 1) { /* no allocation for the usual small robot: single calls stay lean */
        double small[6 * LANES * 8];
        double *axes = scratch <= sizeof small ? small : malloc(scratch);
        status = axes ? run_range(job, 0, N, axes) : -2;
        if (axes != small) free(axes);
    } else {
        status = parallel_run(job, (N + TASK - 1) / TASK, batch_task, scratch, NULL, threads);
    }
    gil_restore(gil);
    return status;
}

/* ------------------------------------------------------------------ Python interface */
int parse_params(PyObject *obj, Chain *ch)
{
    const npy_intp any[1] = {-1};
    if (!f64_array(obj, "params (Robot._params)", 1, any)) return -1;
    Py_ssize_t len = PyArray_DIM((PyArrayObject *)obj, 0);
    if (len < 62 || (len - 24) % 38 != 0) {
        PyErr_Format(PyExc_ValueError, "params of length %zd is not a packed chain", len);
        return -1;
    }
    ch->p = (const double *)PyArray_DATA((PyArrayObject *)obj);
    ch->n = (int)((len - 24) / 38);
    return 0;
}

/* The joint values, if a C-contiguous, aligned, native-endian float64 array (..., n) of at
 * most MAX_JOINT_DIMS dimensions: else NULL (no error). */
static PyArrayObject *fast_joints(PyObject *obj, int n)
{
    if (!is_f64(obj)) return NULL;
    PyArrayObject *a = (PyArrayObject *)obj;
    const int nd = PyArray_NDIM(a);
    return nd >= 1 && nd <= MAX_JOINT_DIMS && PyArray_DIM(a, nd - 1) == n ? a : NULL;
}

/* The kernel's result (..., tail) for joints Q (..., n): a new array, or `given` (when not
 * NULL: a writeable C-contiguous float64 array of exactly that shape, else a ValueError). */
static PyObject *evaluate(Job *job, PyArrayObject *Q, const npy_intp *tail, int ntail,
                          PyObject *given)
{
    npy_intp dims[NPY_MAXDIMS];
    int nd = PyArray_NDIM(Q) - 1;
    job->N = 1;
    for (int d = 0; d < nd; d++) {
        dims[d] = PyArray_DIM(Q, d);
        job->N *= dims[d];
    }
    job->out_size = 1;
    for (int d = 0; d < ntail; d++) {
        dims[nd + d] = tail[d];
        job->out_size *= tail[d];
    }
    PyObject *out;
    if (given) {
        PyArrayObject *g = (PyArrayObject *)given;
        int ok = is_f64(given) && PyArray_ISWRITEABLE(g) && PyArray_NDIM(g) == nd + ntail;
        for (int d = 0; ok && d < nd + ntail; d++) ok = PyArray_DIM(g, d) == dims[d];
        if (!ok)
            return PyErr_Format(PyExc_ValueError,
                                "out must be a writeable C-contiguous float64 array of the "
                                "result's shape");
        Py_INCREF(given);
        out = given;
    } else {
        out = PyArray_SimpleNew(nd + ntail, dims, NPY_DOUBLE);
        if (!out) return NULL;
    }
    job->q = (const double *)PyArray_DATA(Q);
    job->out = (double *)PyArray_DATA((PyArrayObject *)out);
    int status = run(job);
    if (status) {
        Py_DECREF(out);
        if (status == -2) return PyErr_NoMemory();
        Py_RETURN_NONE; /* a non-finite joint value: the caller names it */
    }
    return out;
}

PyObject *py_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Job job = {.kind = FK};
    (void)self;
    if (nargs != 2 && nargs != 3)
        return PyErr_Format(PyExc_TypeError, "fk(params, q[, out]) takes 2 or 3 arguments");
    if (parse_params(args[0], &job.chain)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], job.chain.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[2] = {4, 4};
    return evaluate(&job, Q, tail, 2, nargs == 3 ? args[2] : NULL);
}

PyObject *py_frames(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Job job = {.kind = FRAMES};
    (void)self;
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "frames(params, q) takes 2 arguments");
    if (parse_params(args[0], &job.chain)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], job.chain.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[3] = {job.chain.n + 1, 4, 4};
    return evaluate(&job, Q, tail, 3, NULL);
}

/* jacobian(params, q[, link, point, local]): defaults n (end effector), origin, base frame */
PyObject *py_jacobian(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Job job = {.kind = JACOBIAN};
    (void)self;
    if (nargs != 2 && nargs != 5)
        return PyErr_Format(PyExc_TypeError,
                            "jacobian(params, q[, link, point, local]) takes 2 or 5 arguments");
    if (parse_params(args[0], &job.chain)) return NULL;
    job.jac.link = job.chain.n;
    if (nargs == 5) {
        long link = PyLong_AsLong(args[2]);
        if (link == -1 && PyErr_Occurred()) return NULL;
        if (link < 0 || link > job.chain.n)
            return PyErr_Format(PyExc_ValueError, "link %ld is not a frame 0..%d", link,
                                job.chain.n);
        job.jac.link = (int)link;
        const npy_intp three[1] = {3};
        const double *point = f64_array(args[3], "point", 1, three);
        if (!point) return NULL;
        for (int d = 0; d < 3; d++) job.jac.point[d] = point[d];
        job.jac.local = PyObject_IsTrue(args[4]);
        if (job.jac.local < 0) return NULL;
    }
    PyArrayObject *Q = fast_joints(args[1], job.chain.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[2] = {6, job.chain.n};
    return evaluate(&job, Q, tail, 2, NULL);
}

/* rotation_defects(T (N, m, m), m >= 3, C-contiguous float64): per matrix, of its top-left
 * 3x3 block R, [max |R^T R - I|, det R]. rigid_defects(T (N, 4, 4)): also max |row 3 - e4|.
 * With a tolerance tol >= 0: None if every matrix passes (defects <= tol, det R > 0). */
static PyObject *defects(PyObject *obj, int rigid, double tol)
{
    const npy_intp shape[3] = {-1, rigid ? 4 : -1, rigid ? 4 : -1};
    const double *t = f64_array(obj, rigid ? "rigid_defects: T" : "rotation_defects: T", 3, shape);
    if (!t) return NULL;
    PyArrayObject *T = (PyArrayObject *)obj;
    const npy_intp N = PyArray_DIM(T, 0), m = PyArray_DIM(T, 1);
    if (m < 3 || PyArray_DIM(T, 2) != m)
        return PyErr_Format(PyExc_TypeError, "rotation_defects: T must be (N, m, m), m >= 3");
    npy_intp dims[2] = {N, rigid ? 3 : 2};
    PyObject *out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!out) return NULL;
    double *o = (double *)PyArray_DATA((PyArrayObject *)out);
    int pass = tol >= 0.0;
    PyThreadState *gil = gil_release(N);
    for (npy_intp k = 0; k < N; k++, t += m * m, o += dims[1]) {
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
    gil_restore(gil);
    if (pass) {
        Py_DECREF(out);
        Py_RETURN_NONE;
    }
    return out;
}

static PyObject *defects_args(PyObject *const *args, Py_ssize_t nargs, int rigid)
{
    if (nargs != 1 && nargs != 2)
        return PyErr_Format(PyExc_TypeError, "defects(T[, tol]) takes 1 or 2 arguments");
    double tol = nargs == 2 ? PyFloat_AsDouble(args[1]) : -1.0;
    if (tol == -1.0 && PyErr_Occurred()) return NULL;
    return defects(args[0], rigid, tol);
}

PyObject *py_rotation_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return defects_args(args, nargs, 0);
}
PyObject *py_rigid_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return defects_args(args, nargs, 1);
}

PyObject *py_threads(PyObject *self, PyObject *unused)
{
    (void)self;
    (void)unused;
    return PyLong_FromLong(kinchain_threads());
}

PyObject *py_set_threads(PyObject *self, PyObject *arg)
{
    (void)self;
    long n = PyLong_AsLong(arg);
    if (n == -1 && PyErr_Occurred()) return NULL;
    if (n < 1 || n > MAX_THREADS)
        return PyErr_Format(PyExc_ValueError, "threads must be >= 1 and <= %d, got %ld",
                            MAX_THREADS, n);
    kinchain_set_threads((int)n);
    Py_RETURN_NONE;
}
