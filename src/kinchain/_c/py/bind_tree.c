/* Python's tree_fk, leg_branches and tree_legs (the kernels of tree.c and leg.c); batches of
 * at least NOGIL_MIN stances (tree_fk) or leg solves run without the GIL. */
#include "bindings.h"

/* tree_fk(tparams, q (..., dof)[, out]) -> (..., K, 4, 4), into out if given (a writeable
 * C-contiguous float64 array of that shape, else a ValueError); None unless q is a finite,
 * C-contiguous, aligned, native float64 array (..., dof) of at most MAX_JOINT_DIMS - 1
 * dimensions. */
PyObject *py_tree_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2 && nargs != 3)
        return PyErr_Format(PyExc_TypeError, "tree_fk(tparams, q[, out]) takes 2 or 3 arguments");
    TreeModel tree;
    if (parse_tree(args[0], &tree)) return NULL;
    if (!is_f64(args[1])) Py_RETURN_NONE;
    PyArrayObject *Q = (PyArrayObject *)args[1];
    const int nd = PyArray_NDIM(Q) - 1; /* batch dimensions */
    if (nd < 0 || nd + 1 > MAX_JOINT_DIMS - 1 || PyArray_DIM(Q, nd) != tree.dof) Py_RETURN_NONE;
    npy_intp dims[NPY_MAXDIMS], N = 1;
    for (int d = 0; d < nd; d++) N *= dims[d] = PyArray_DIM(Q, d);
    dims[nd] = tree.tips;
    dims[nd + 1] = dims[nd + 2] = 4;
    PyObject *out = result_array(nargs == 3 ? args[2] : NULL, nd + 3, dims);
    if (!out) return NULL;
    PyThreadState *gil = gil_release(N);
    const int status = tree_fk_batch(&tree, PyArray_DATA(Q), N,
                                     PyArray_DATA((PyArrayObject *)out));
    gil_restore(gil);
    return batch_result(status, out);
}

/* leg_branches(leg (LEG_NC,), p (N, 3)) -> (N, 4, 3) */
PyObject *py_leg_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "leg_branches takes 2 arguments");
    const npy_intp nc[1] = {LEG_NC}, shape[2] = {-1, 3};
    const double *L = f64_array(args[0], "leg_branches: leg", 1, nc);
    const double *p = L ? f64_array(args[1], "leg_branches: p", 2, shape) : NULL;
    if (!p) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[1], 0);
    npy_intp dims[3] = {N, LEG_BRANCHES, 3};
    PyObject *sols = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (!sols) return NULL;
    PyThreadState *gil = gil_release(N);
    leg_branches_batch(L, p, N, PyArray_DATA((PyArrayObject *)sols));
    gil_restore(gil);
    return sols;
}

/* tree_legs(tparams, legs (K, LEG_NC), targets (N, K, 3), q0 (N or 1, dof), lower (dof,),
 * upper (dof,), tol) -> (q (N, dof), branches (N, K, 4, 3), status (N, K) int64,
 * position error (N, K)); see leg.c */
PyObject *py_tree_legs(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 7) return PyErr_Format(PyExc_TypeError, "tree_legs takes 7 arguments");
    TreeModel tree;
    if (parse_tree(args[0], &tree)) return NULL;
    for (int k = 0; k < tree.tips; k++)
        if (tree.chain[k].n != 3)
            return PyErr_Format(PyExc_ValueError, "tree_legs: tip %d has %d joints, not 3", k,
                                tree.chain[k].n);
    const npy_intp K = tree.tips, dof = tree.dof;
    const npy_intp lshape[2] = {K, LEG_NC}, tshape[3] = {-1, K, 3}, lim[1] = {dof};
    LegsJob job = {.tree = &tree};
    job.legs = f64_array(args[1], "tree_legs: legs", 2, lshape);
    job.targets = job.legs ? f64_array(args[2], "tree_legs: targets", 3, tshape) : NULL;
    if (!job.targets) return NULL;
    job.N = PyArray_DIM((PyArrayObject *)args[2], 0);
    const npy_intp q0shape[2] = {-1, dof};
    job.q0 = f64_array(args[3], "tree_legs: q0", 2, q0shape);
    if (!job.q0) return NULL;
    const npy_intp rows = PyArray_DIM((PyArrayObject *)args[3], 0);
    if (rows != job.N && rows != 1)
        return PyErr_Format(PyExc_TypeError, "tree_legs: q0 must have 1 or N rows");
    job.q0_stride = rows == 1 ? 0 : dof;
    job.lower = f64_array(args[4], "tree_legs: lower", 1, lim);
    job.upper = job.lower ? f64_array(args[5], "tree_legs: upper", 1, lim) : NULL;
    if (!job.upper) return NULL;
    job.tol = PyFloat_AsDouble(args[6]);
    if (job.tol == -1.0 && PyErr_Occurred()) return NULL;
    npy_intp qd[2] = {job.N, dof}, sd[4] = {job.N, K, LEG_BRANCHES, 3};
    PyObject *q = PyArray_SimpleNew(2, qd, NPY_DOUBLE);
    PyObject *sols = PyArray_SimpleNew(4, sd, NPY_DOUBLE);
    PyObject *status = PyArray_SimpleNew(2, sd, NPY_INT64);
    PyObject *pe = PyArray_SimpleNew(2, sd, NPY_DOUBLE);
    if (!q || !sols || !status || !pe) {
        Py_XDECREF(q);
        Py_XDECREF(sols);
        Py_XDECREF(status);
        Py_XDECREF(pe);
        return NULL;
    }
    job.q = PyArray_DATA((PyArrayObject *)q);
    job.sols = PyArray_DATA((PyArrayObject *)sols);
    job.status = PyArray_DATA((PyArrayObject *)status);
    job.pe = PyArray_DATA((PyArrayObject *)pe);
    PyThreadState *gil = gil_release(job.N * K);
    const int bad = tree_legs_batch(&job);
    gil_restore(gil);
    if (bad) {
        Py_DECREF(q);
        Py_DECREF(sols);
        Py_DECREF(status);
        Py_DECREF(pe);
        return bad == KERNEL_NOT_FINITE
                   ? PyErr_Format(PyExc_ValueError, "tree_legs: q0 must be finite")
                   : kernel_error(bad);
    }
    return Py_BuildValue("(NNNN)", q, sols, status, pe);
}

/* LEG_NC, TREE_MAX_TIPS and CLOSED_FORM_SLACK */
int leg_constants(PyObject *m) { return add_constants(m, &LEG_CONSTANTS); }
