/* Python's ik_solve and ik_targets (the kernels of ik.c). ik_solve always runs without the
 * GIL: the cancel flag is set by another Python thread while the call runs. */
#include "bindings.h"

/* ik_solve(params, box (4, n), reach (5,), targets (N, 4, 4), weights (N, 6), q0s (N, n),
 *          opts (IK_N_OPTS,), posture (n,), seed, first, last, deadline, cancel (1,) int64,
 *          streams (N,) int64 or None)
 * box = [lower, upper, sampling low, sampling high]; reach = [scale, centre (3), radius];
 * attempts first..last (0 <= first <= last <= 1e9) of each target; deadline in seconds of
 * the monotonic clock, 0 for none; cancel[0] != 0, set by another thread while the call
 * runs, stops it as the deadline does; streams[k] numbers target k's restart stream (None:
 * k, its row; a subset of a batch passes its rows' numbers in the whole). Returns (q (N, n),
 * status (N,) int64, iterations (N,) int64, position error (N,), rotation error (N,),
 * E (N,)). */
PyObject *py_ik_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    IKProblem P;
    if (nargs != 14) return PyErr_Format(PyExc_TypeError, "ik_solve takes 14 arguments");
    if (parse_params(args[0], &P.chain)) return NULL;
    const int n = P.chain.n;
    if (!PyArray_Check(args[3]) || PyArray_NDIM((PyArrayObject *)args[3]) != 3)
        return PyErr_Format(PyExc_TypeError, "ik_solve: targets must be (N, 4, 4)");
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[3], 0);
    const npy_intp d_box[2] = {4, n}, d_reach[1] = {5}, d_T[3] = {N, 4, 4}, d_w[2] = {N, 6},
                   d_q0[2] = {N, n}, d_opt[1] = {IK_N_OPTS}, d_n[1] = {n};
    const double *box = f64_array(args[1], "box", 2, d_box);
    const double *reach = box ? f64_array(args[2], "reach", 1, d_reach) : NULL;
    const double *targets = reach ? f64_array(args[3], "targets", 3, d_T) : NULL;
    const double *weights = targets ? f64_array(args[4], "weights", 2, d_w) : NULL;
    const double *q0s = weights ? f64_array(args[5], "q0s", 2, d_q0) : NULL;
    const double *opts = q0s ? f64_array(args[6], "opts", 1, d_opt) : NULL;
    P.posture = opts ? f64_array(args[7], "posture", 1, d_n) : NULL;
    if (!P.posture) return NULL;
    const char *bad = ik_options(opts, &P.opt);
    if (bad) return PyErr_Format(PyExc_ValueError, "ik_solve: opts holds an invalid %s", bad);
    if (!(isfinite(reach[0]) && reach[0] > 0.0))
        return PyErr_Format(PyExc_ValueError, "ik_solve: the position scale must be finite, > 0");
    const unsigned long long seed = PyLong_AsUnsignedLongLong(args[8]);
    if (seed == (unsigned long long)-1 && PyErr_Occurred()) return NULL;
    const long long first = PyLong_AsLongLong(args[9]);
    if (first == -1 && PyErr_Occurred()) return NULL;
    const long long last = PyLong_AsLongLong(args[10]);
    if (last == -1 && PyErr_Occurred()) return NULL;
    if (!(0 <= first && first <= last && last <= (long long)IK_MAX_BUDGET))
        return PyErr_Format(PyExc_ValueError, "ik_solve: need 0 <= first <= last <= 1e9 attempts");
    P.deadline = PyFloat_AsDouble(args[11]);
    if (P.deadline == -1.0 && PyErr_Occurred()) return NULL;
    PyArrayObject *cancel = (PyArrayObject *)args[12];
    if (!PyArray_Check(args[12]) || PyArray_TYPE(cancel) != NPY_INT64 ||
        PyArray_SIZE(cancel) != 1 || !PyArray_ISBEHAVED(cancel))
        return PyErr_Format(PyExc_TypeError, "ik_solve: cancel must be a writable int64 array "
                            "of one element");
    P.cancel = (const int64_t *)PyArray_DATA(cancel);
    P.streams = NULL;
    if (args[13] != Py_None) {
        PyArrayObject *streams = (PyArrayObject *)args[13];
        if (!PyArray_Check(args[13]) || PyArray_TYPE(streams) != NPY_INT64 ||
            PyArray_NDIM(streams) != 1 || PyArray_DIM(streams, 0) != N ||
            !PyArray_IS_C_CONTIGUOUS(streams))
            return PyErr_Format(PyExc_TypeError, "ik_solve: streams must be None or a "
                                "C-contiguous int64 array of shape (N,)");
        P.streams = (const int64_t *)PyArray_DATA(streams);
    }
    P.N = N;
    P.lower = box, P.upper = box + n, P.slo = box + 2 * n, P.shi = box + 3 * n;
    P.scale = reach[0];
    memcpy(P.reach, reach + 1, sizeof P.reach);
    P.seed = seed;
    P.first = (long)first, P.last = (long)last;

    npy_intp dq[2] = {N, n};
    PyArrayObject *q = (PyArrayObject *)PyArray_SimpleNew(2, dq, NPY_DOUBLE);
    PyArrayObject *st = (PyArrayObject *)PyArray_SimpleNew(1, dq, NPY_INT64);
    PyArrayObject *it = (PyArrayObject *)PyArray_SimpleNew(1, dq, NPY_INT64);
    PyArrayObject *pe = (PyArrayObject *)PyArray_SimpleNew(1, dq, NPY_DOUBLE);
    PyArrayObject *re = (PyArrayObject *)PyArray_SimpleNew(1, dq, NPY_DOUBLE);
    PyArrayObject *E = (PyArrayObject *)PyArray_SimpleNew(1, dq, NPY_DOUBLE);
    if (!q || !st || !it || !pe || !re || !E) goto fail;
    P.targets = targets;
    P.weights = weights;
    P.q0s = q0s;
    P.q_out = PyArray_DATA(q);
    P.pe_out = PyArray_DATA(pe);
    P.re_out = PyArray_DATA(re);
    P.E_out = PyArray_DATA(E);
    P.st_out = PyArray_DATA(st);
    P.it_out = PyArray_DATA(it);
    int status;
    Py_BEGIN_ALLOW_THREADS
    status = ik_solve_batch(&P);
    Py_END_ALLOW_THREADS
    if (status) {
        kernel_error(status);
        goto fail;
    }
    return Py_BuildValue("(NNNNNN)", q, st, it, pe, re, E);
fail:
    Py_XDECREF(q);
    Py_XDECREF(st);
    Py_XDECREF(it);
    Py_XDECREF(pe);
    Py_XDECREF(re);
    Py_XDECREF(E);
    return NULL;
}

/* IK_<METHOD>, IK_<STATUS>, IK_N_STATUS, IK_N_OPTS, IK_MAX_BUDGET */
int ik_constants(PyObject *m) { return add_constants(m, &IK_CONSTANTS); }

/* ik_targets(T (..., 4, 4), tol, max_abs) -> ((N, 4, 4), batch): a copy of the poses with the
 * last row exactly [0, 0, 0, 1] and T's batch shape (...), if T is a C-contiguous native
 * float64 array of poses that ik_targets_ok takes; else None (no error: the caller
 * explains). */
PyObject *py_ik_targets(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) return PyErr_Format(PyExc_TypeError, "ik_targets takes 3 arguments");
    const double tol = PyFloat_AsDouble(args[1]);
    if (tol == -1.0 && PyErr_Occurred()) return NULL;
    const double max_abs = PyFloat_AsDouble(args[2]);
    if (max_abs == -1.0 && PyErr_Occurred()) return NULL;
    PyArrayObject *T = (PyArrayObject *)args[0];
    const int nd = PyArray_Check(args[0]) ? PyArray_NDIM(T) : 0;
    if (nd < 2 || PyArray_TYPE(T) != NPY_DOUBLE || PyArray_DIM(T, nd - 1) != 4 ||
        PyArray_DIM(T, nd - 2) != 4 || !PyArray_IS_C_CONTIGUOUS(T) || !PyArray_ISBEHAVED_RO(T))
        Py_RETURN_NONE;
    const npy_intp N = PyArray_SIZE(T) / 16;
    const double *t = (const double *)PyArray_DATA(T);
    if (!ik_targets_ok(t, N, tol, max_abs)) Py_RETURN_NONE;
    const npy_intp dims[3] = {N, 4, 4};
    PyArrayObject *out = (PyArrayObject *)PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (!out) return NULL;
    ik_targets_copy(t, N, PyArray_DATA(out));
    PyObject *batch = PyTuple_New(nd - 2);
    for (int d = 0; batch && d < nd - 2; d++) {
        PyObject *size = PyLong_FromSsize_t(PyArray_DIM(T, d));
        if (!size) Py_CLEAR(batch);
        else PyTuple_SET_ITEM(batch, d, size);
    }
    if (!batch) {
        Py_DECREF(out);
        return NULL;
    }
    return Py_BuildValue("(NN)", out, batch);
}
