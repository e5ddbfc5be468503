/* Python's six_r_branches and six_r_solve (the kernels of six_r.c); batches of at least
 * SIX_R_PARALLEL_MIN targets, those the kernel shares among the cores, run without the GIL. */
#include "bindings.h"

/* The geometry g (SIX_R_GEOMETRY,), the chain (6 joints) and the poses (N, 4, 4) into J. */
static int parse_common(PyObject *const *args, SixRJob *J)
{
    memset(J, 0, sizeof *J);
    const npy_intp d_g[1] = {SIX_R_GEOMETRY}, d_T[3] = {-1, 4, 4};
    J->g = f64_array(args[0], "six_r: geometry", 1, d_g);
    if (!J->g || parse_params(args[1], &J->chain)) return -1;
    double code;
    if (six_r_check(J, &code)) {
        PyErr_Format(PyExc_ValueError, "six_r: needs a 6-joint chain and a geometry code in "
                     "0..%d, got %d joints and code %g", SIX_R_CODES - 1, J->chain.n, code);
        return -1;
    }
    J->poses = f64_array(args[2], "six_r: poses", 3, d_T);
    if (!J->poses) return -1;
    J->N = PyArray_DIM((PyArrayObject *)args[2], 0);
    return 0;
}

/* six_r_batch with the GIL released when the kernel goes parallel; 0, or -1 with an error */
static int run(const SixRJob *J)
{
    PyThreadState *gil = gil_release_from(J->N, SIX_R_PARALLEL_MIN);
    const int status = six_r_batch(J);
    gil_restore(gil);
    if (status) kernel_error(status);
    return status;
}

static PyObject *new_q(npy_intp N, double **data)
{
    const npy_intp dims[3] = {N, SIX_R_BRANCHES, 6};
    PyObject *q = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (q) *data = PyArray_DATA((PyArrayObject *)q);
    return q;
}

/* six_r_branches(geometry, params, poses (N, 4, 4)) -> q (N, 8, 6), NaN where none */
PyObject *py_six_r_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) return PyErr_Format(PyExc_TypeError, "six_r_branches takes 3 arguments");
    SixRJob J;
    if (parse_common(args, &J)) return NULL;
    PyObject *q = new_q(J.N, &J.q);
    if (!q) return NULL;
    if (run(&J)) {
        Py_DECREF(q);
        return NULL;
    }
    return q;
}

/* Rows of (N, 6) or (1, 6) shared: their data and step (6 or 0), or NULL with an error. */
static const double *rows6(PyObject *obj, const char *what, npy_intp N, ptrdiff_t *step)
{
    const npy_intp any[2] = {-1, 6};
    const double *d = f64_array(obj, what, 2, any);
    if (!d) return NULL;
    const npy_intp M = PyArray_DIM((PyArrayObject *)obj, 0);
    if (M != N && M != 1) {
        PyErr_Format(PyExc_TypeError, "%s must have N = %ld rows or 1, got %ld", what, (long)N,
                     (long)M);
        return NULL;
    }
    *step = M == 1 ? 0 : 6;
    return d;
}

/* The dimensions batch + tail of an output: nd, or -1 with an error unless batch is a tuple
 * of sizes whose product is N. */
static int out_dims(PyObject *batch, npy_intp N, const npy_intp *tail, int ntail, npy_intp *dims)
{
    if (!PyTuple_Check(batch) || PyTuple_GET_SIZE(batch) > NPY_MAXDIMS - 2) {
        PyErr_SetString(PyExc_TypeError, "six_r_solve: batch must be a tuple of sizes");
        return -1;
    }
    const int nb = (int)PyTuple_GET_SIZE(batch);
    npy_intp total = 1;
    for (int i = 0; i < nb; i++) {
        dims[i] = PyLong_AsSsize_t(PyTuple_GET_ITEM(batch, i));
        if (dims[i] < 0) {
            if (!PyErr_Occurred())
                PyErr_SetString(PyExc_ValueError, "six_r_solve: batch sizes must be >= 0");
            return -1;
        }
        total *= dims[i];
    }
    if (total != N) {
        PyErr_Format(PyExc_ValueError, "six_r_solve: batch holds %ld targets, poses %ld",
                     (long)total, (long)N);
        return -1;
    }
    for (int i = 0; i < ntail; i++) dims[nb + i] = tail[i];
    return nb + ntail;
}

/* six_r_solve(geometry, params, poses (N, 4, 4), q0s (N | 1, 6), box (3, 6), weights
 * (N | 1, 6), tol_position, tol_rotation, only_hits, batch) -> (q (*batch, 8, 6), hits
 * (*batch, 8) or None, inside (*batch, 8), count (*batch), errors (*batch, 8, 2) or None,
 * answer (N, 6), status (N,), its position and rotation errors (N,); the last four None
 * with only_hits); batch: a tuple of sizes whose product is N. errors: [position (m),
 * rotation (rad)] on the weighted axes of each fitted branch, NaN where none. The answer is
 * method="analytic"'s choice (pose_error.h: branch_rank, clamped_start). With only_hits, q
 * is read-only, NaN where not a hit, inside False there, hits and errors None. */
PyObject *py_six_r_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 10) return PyErr_Format(PyExc_TypeError, "six_r_solve takes 10 arguments");
    SixRJob J;
    if (parse_common(args, &J)) return NULL;
    const npy_intp d_box[2] = {3, 6};
    J.q0s = rows6(args[3], "six_r_solve: q0s", J.N, &J.q0_step);
    const double *box = J.q0s ? f64_array(args[4], "six_r_solve: box", 2, d_box) : NULL;
    J.weights = box ? rows6(args[5], "six_r_solve: weights", J.N, &J.w_step) : NULL;
    if (!J.weights) return NULL;
    J.tol_p = PyFloat_AsDouble(args[6]);
    if (J.tol_p == -1.0 && PyErr_Occurred()) return NULL;
    J.tol_r = PyFloat_AsDouble(args[7]);
    if (J.tol_r == -1.0 && PyErr_Occurred()) return NULL;
    const int only_hits = PyObject_IsTrue(args[8]);
    if (only_hits < 0) return NULL;
    const npy_intp tail[2] = {SIX_R_BRANCHES, 6};
    npy_intp dq[NPY_MAXDIMS], d8[NPY_MAXDIMS];
    const int nq = out_dims(args[9], J.N, tail, 2, dq);
    if (nq < 0) return NULL;
    memcpy(d8, dq, sizeof(npy_intp) * (size_t)(nq - 1));
    J.lower = box, J.upper = box + 6, J.revolute = box + 12;
    J.fit = 1, J.only_hits = only_hits;
    PyObject *q = PyArray_SimpleNew(nq, dq, NPY_DOUBLE);
    if (only_hits) Py_INCREF(Py_None);
    PyObject *hits = only_hits ? Py_None : PyArray_SimpleNew(nq - 1, d8, NPY_BOOL);
    PyObject *inside = PyArray_SimpleNew(nq - 1, d8, NPY_BOOL);
    PyObject *count = PyArray_SimpleNew(nq - 2, d8, NPY_INT64);
    d8[nq - 1] = 2;
    if (only_hits) Py_INCREF(Py_None);
    PyObject *errors = only_hits ? Py_None : PyArray_SimpleNew(nq, d8, NPY_DOUBLE);
    const npy_intp d_pick[2] = {J.N, 6}, d_one[1] = {J.N};
    PyObject *pick = only_hits ? Py_None : PyArray_SimpleNew(2, d_pick, NPY_DOUBLE);
    PyObject *status = only_hits ? Py_None : PyArray_SimpleNew(1, d_one, NPY_INT64);
    PyObject *pick_pe = only_hits ? Py_None : PyArray_SimpleNew(1, d_one, NPY_DOUBLE);
    PyObject *pick_re = only_hits ? Py_None : PyArray_SimpleNew(1, d_one, NPY_DOUBLE);
    if (only_hits) {
        Py_INCREF(Py_None);
        Py_INCREF(Py_None);
        Py_INCREF(Py_None);
        Py_INCREF(Py_None);
    }
    if (!q || !hits || !inside || !count || !errors || !pick || !status || !pick_pe ||
        !pick_re)
        goto fail;
    if (!only_hits) {
        J.pick = PyArray_DATA((PyArrayObject *)pick);
        J.status = PyArray_DATA((PyArrayObject *)status);
        J.pick_pe = PyArray_DATA((PyArrayObject *)pick_pe);
        J.pick_re = PyArray_DATA((PyArrayObject *)pick_re);
    }
    J.errors = only_hits ? NULL : PyArray_DATA((PyArrayObject *)errors);
    J.q = PyArray_DATA((PyArrayObject *)q);
    J.hits = only_hits ? NULL : PyArray_DATA((PyArrayObject *)hits);
    J.inside = PyArray_DATA((PyArrayObject *)inside);
    J.count = PyArray_DATA((PyArrayObject *)count);
    if (run(&J)) goto fail;
    if (only_hits) PyArray_CLEARFLAGS((PyArrayObject *)q, NPY_ARRAY_WRITEABLE);
    return Py_BuildValue("(NNNNNNNNN)", q, hits, inside, count, errors, pick, status, pick_pe,
                         pick_re);
fail:
    Py_XDECREF(q);
    Py_XDECREF(hits);
    Py_XDECREF(inside);
    Py_XDECREF(count);
    Py_XDECREF(errors);
    Py_XDECREF(pick);
    Py_XDECREF(status);
    Py_XDECREF(pick_pe);
    Py_XDECREF(pick_re);
    return NULL;
}

/* The geometry codes, SIX_R_LAYOUT, the geometry's size and the tolerances */
int six_r_constants(PyObject *m) { return add_constants(m, &SIX_R_CONSTANTS); }
