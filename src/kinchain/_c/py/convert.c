/* The argument conversion shared by the bindings: numpy arrays to the kernels' pointers,
 * the packed chain and tree, the kernels' constants to module attributes. */
#include "convert.h"

#include <stdio.h>

int is_f64(PyObject *obj)
{
    if (!PyArray_Check(obj)) return 0;
    PyArrayObject *a = (PyArrayObject *)obj;
    return PyArray_TYPE(a) == NPY_DOUBLE && PyArray_IS_C_CONTIGUOUS(a) &&
           PyArray_ISBEHAVED_RO(a);
}

const double *f64_array(PyObject *obj, const char *what, int ndim, const npy_intp *dims)
{
    int ok = is_f64(obj) && PyArray_NDIM((PyArrayObject *)obj) == ndim;
    for (int d = 0; ok && d < ndim; d++)
        ok = dims[d] < 0 || PyArray_DIM((PyArrayObject *)obj, d) == dims[d];
    if (ok) return (const double *)PyArray_DATA((PyArrayObject *)obj);
    char shape[256] = "(";
    size_t used = 1;
    for (int d = 0; d < ndim && used < sizeof shape - 32; d++) {
        const char *sep = d + 1 < ndim ? ", " : ndim == 1 ? "," : "";
        used += dims[d] < 0 ? (size_t)snprintf(shape + used, sizeof shape - used, "N%s", sep)
                            : (size_t)snprintf(shape + used, sizeof shape - used, "%ld%s",
                                               (long)dims[d], sep);
    }
    snprintf(shape + used, sizeof shape - used, ")");
    PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 array of shape %s", what,
                 shape);
    return NULL;
}

int doubles(PyObject *const *args, int n, double *out)
{
    for (int i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(args[i]);
        if (out[i] == -1.0 && PyErr_Occurred()) return -1;
    }
    return 0;
}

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

int parse_tree(PyObject *obj, TreeModel *t)
{
    const npy_intp any[1] = {-1};
    const double *p = f64_array(obj, "tparams (Tree._params)", 1, any);
    if (!p) return -1;
    const npy_intp len = PyArray_DIM((PyArrayObject *)obj, 0);
    if (tree_unpack(p, len, t) == 0) return 0;
    PyErr_Format(PyExc_ValueError, "tparams of length %zd is not a packed tree", (Py_ssize_t)len);
    return -1;
}

PyObject *kernel_error(int status)
{
    if (status == KERNEL_NO_MEMORY) return PyErr_NoMemory();
    PyErr_Format(PyExc_SystemError, "a kernel failed with status %d", status);
    return NULL;
}

PyObject *result_array(PyObject *given, int nd, const npy_intp *dims)
{
    if (!given) return PyArray_SimpleNew(nd, (npy_intp *)dims, NPY_DOUBLE);
    PyArrayObject *g = (PyArrayObject *)given;
    int ok = is_f64(given) && PyArray_ISWRITEABLE(g) && PyArray_NDIM(g) == nd;
    for (int d = 0; ok && d < nd; d++) ok = PyArray_DIM(g, d) == dims[d];
    if (!ok)
        return PyErr_Format(PyExc_ValueError, "out must be a writeable C-contiguous float64 "
                                              "array of the result's shape");
    Py_INCREF(given);
    return given;
}

PyObject *batch_result(int status, PyObject *out)
{
    if (!status) return out;
    Py_DECREF(out);
    if (status != KERNEL_NOT_FINITE) return kernel_error(status);
    Py_RETURN_NONE;
}

int add_constants(PyObject *m, const Constants *c)
{
    for (size_t i = 0; i < c->n_ints; i++)
        if (PyModule_AddIntConstant(m, c->ints[i].name, c->ints[i].value)) return -1;
    for (size_t i = 0; i < c->n_reals; i++) {
        PyObject *v = PyFloat_FromDouble(c->reals[i].value);
        if (!v || PyModule_AddObject(m, c->reals[i].name, v)) {
            Py_XDECREF(v);
            return -1;
        }
    }
    if (!c->layout) return 0;
    PyObject *layout = PyDict_New();
    if (!layout) return -1;
    for (size_t i = 0; i < c->n_fields; i++) {
        PyObject *v = Py_BuildValue("(ii)", c->fields[i].offset, c->fields[i].size);
        if (!v || PyDict_SetItemString(layout, c->fields[i].name, v)) {
            Py_XDECREF(v);
            Py_DECREF(layout);
            return -1;
        }
        Py_DECREF(v);
    }
    if (PyModule_AddObject(m, c->layout, layout)) {
        Py_DECREF(layout);
        return -1;
    }
    return 0;
}
