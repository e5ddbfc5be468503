/* Python's planar_2r, quadruped_leg and euler_zyz (the kernels of closed_form.c); batches of
 * at least NOGIL_MIN targets run without the GIL. */
#include "bindings.h"

/* The outputs of a solver: both branches (N, 2, dof) and the reachable flags (N,). */
static int new_branches(npy_intp N, int dof, PyObject **sols, PyObject **ok)
{
    npy_intp dims[3] = {N, 2, dof};
    *sols = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    *ok = PyArray_SimpleNew(1, dims, NPY_BOOL);
    if (*sols && *ok) return 0;
    Py_XDECREF(*sols);
    Py_XDECREF(*ok);
    return -1;
}

/* planar_2r(x (N,), y (N,), l1, l2) -> (sols (N, 2, 2), ok (N,)) */
PyObject *py_planar_2r(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 4) return PyErr_Format(PyExc_TypeError, "planar_2r takes 4 arguments");
    const npy_intp any[1] = {-1};
    const double *x = f64_array(args[0], "planar_2r: x", 1, any);
    if (!x) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[0], 0);
    const double *y = f64_array(args[1], "planar_2r: y (as x)", 1, &N);
    double l[2];
    if (!y || doubles(args + 2, 2, l)) return NULL;
    PyObject *sols, *ok;
    if (new_branches(N, 2, &sols, &ok)) return NULL;
    double *out = PyArray_DATA((PyArrayObject *)sols);
    Flag *reach = PyArray_DATA((PyArrayObject *)ok);
    PyThreadState *gil = gil_release(N);
    planar_2r_batch(x, y, l[0], l[1], N, out, reach);
    gil_restore(gil);
    return Py_BuildValue("(NN)", sols, ok);
}

/* quadruped_leg(p (N, 3), l1, l2, l3, hip) -> (sols (N, 2, 3), ok (N,)) */
PyObject *py_quadruped_leg(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 5) return PyErr_Format(PyExc_TypeError, "quadruped_leg takes 5 arguments");
    const npy_intp shape[2] = {-1, 3};
    const double *p = f64_array(args[0], "quadruped_leg: p", 2, shape);
    double l[4]; /* l1, l2, l3, hip */
    if (!p || doubles(args + 1, 4, l)) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[0], 0);
    PyObject *sols, *ok;
    if (new_branches(N, 3, &sols, &ok)) return NULL;
    double *out = PyArray_DATA((PyArrayObject *)sols);
    Flag *reach = PyArray_DATA((PyArrayObject *)ok);
    PyThreadState *gil = gil_release(N);
    quadruped_leg_batch(p, l[0], l[1], l[2], l[3], N, out, reach);
    gil_restore(gil);
    return Py_BuildValue("(NN)", sols, ok);
}

/* euler_zyz(R (N, 3, 3)) -> (N, 2, 3): both ZYZ solutions (phi, theta, psi) */
PyObject *py_euler_zyz(PyObject *self, PyObject *arg)
{
    (void)self;
    const npy_intp shape[3] = {-1, 3, 3};
    const double *R = f64_array(arg, "euler_zyz: R", 3, shape);
    if (!R) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)arg, 0);
    npy_intp dims[3] = {N, 2, 3};
    PyObject *sols = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (!sols) return NULL;
    double *out = PyArray_DATA((PyArrayObject *)sols);
    PyThreadState *gil = gil_release(N);
    euler_zyz_batch(R, N, out);
    gil_restore(gil);
    return sols;
}
