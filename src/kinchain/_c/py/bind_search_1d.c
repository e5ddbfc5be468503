/* Python's search_1d_branches (the kernel of search_1d.c); batches of at least
 * S1D_PARALLEL_MIN targets, those the kernel shares among the cores, run without the GIL. */
#include "bindings.h"

/* search_1d_branches(geometry (S1D_GEOMETRY,), params, poses (N, 4, 4)) -> (N, 16, 6) */
PyObject *py_search_1d_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) return PyErr_Format(PyExc_TypeError, "search_1d_branches takes 3 arguments");
    const npy_intp d_g[1] = {S1D_GEOMETRY}, d_T[3] = {-1, 4, 4};
    Chain ch;
    const double *g = f64_array(args[0], "search_1d: geometry", 1, d_g);
    if (!g || parse_params(args[1], &ch)) return NULL;
    double code;
    int lo, hi;
    if (search_1d_check(&ch, g, &code, &lo, &hi))
        return PyErr_Format(PyExc_ValueError, "search_1d: needs a 6-joint chain and a geometry "
                            "code %d or %d, got %d joints and code %g", lo, hi, ch.n, code);
    const double *poses = f64_array(args[2], "search_1d: poses", 3, d_T);
    if (!poses) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[2], 0);
    const npy_intp dims[3] = {N, S1D_BRANCHES, 6};
    PyObject *out = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (!out) return NULL;
    PyThreadState *gil = gil_release_from(N, S1D_PARALLEL_MIN);
    const int status = search_1d_batch(g, &ch, poses, N, PyArray_DATA((PyArrayObject *)out));
    gil_restore(gil);
    if (status) {
        Py_DECREF(out);
        return kernel_error(status);
    }
    return out;
}

/* the search's codes, SEARCH_1D_LAYOUT, its size and its steps and tolerances */
int search_1d_constants(PyObject *m) { return add_constants(m, &SEARCH_1D_CONSTANTS); }
