/* Python's check_branches (the kernel of branches.c); batches of at least NOGIL_MIN targets
 * run without the GIL. */
#include "bindings.h"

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
    BranchCheck J = {0};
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
    if (B < 1 || B > CHECK_MAX_BRANCHES) {
        PyErr_Format(PyExc_ValueError, "raw must have 1 to %d branches, got %ld",
                     CHECK_MAX_BRANCHES, (long)B);
        return NULL;
    }
    if (n > CHECK_MAX_JOINTS) {
        PyErr_Format(PyExc_ValueError, "check_branches takes chains of at most %d joints, got %d",
                     CHECK_MAX_JOINTS, n);
        return NULL;
    }
    J.B = (int)B;
    J.N = N;
    J.lower = box;
    J.upper = box + n;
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
    check_branches_batch(&J);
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
