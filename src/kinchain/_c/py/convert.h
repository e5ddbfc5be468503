/* The Python side of the kernels' C API (kinchain.h): Python.h and numpy are included here,
 * for the bindings only, with their shared argument conversion (convert.c). */
#ifndef KINCHAIN_CONVERT_H
#define KINCHAIN_CONVERT_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_22_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL kinchain_ARRAY_API
#ifndef KINCHAIN_MODULE_C
#define NO_IMPORT_ARRAY
#endif
#include <numpy/arrayobject.h>

#include "../kinchain.h"

/* Joint values q (..., n) have at most this many dimensions: the outputs add up to two,
 * frames (..., n + 1, 4, 4), and numpy arrays have at most NPY_MAXDIMS. */
#define MAX_JOINT_DIMS (NPY_MAXDIMS - 2)

/* Batches of at least NOGIL_MIN items (configurations, targets, matrices) are computed
 * without the GIL, so that other Python threads run meanwhile; smaller ones take at most
 * tens of microseconds. One rule for every binding: gil_release(N) ... gil_restore; a
 * kernel that goes parallel from fewer items releases it from there (gil_release_from). */
#define NOGIL_MIN 2048
static inline PyThreadState *gil_release_from(Py_ssize_t N, Py_ssize_t min)
{
    return N >= min ? PyEval_SaveThread() : NULL;
}
static inline PyThreadState *gil_release(Py_ssize_t N) { return gil_release_from(N, NOGIL_MIN); }
static inline void gil_restore(PyThreadState *saved)
{
    if (saved) PyEval_RestoreThread(saved);
}

/* obj is a C-contiguous, aligned, native float64 numpy array (no other check, no error). */
int is_f64(PyObject *obj);
/* obj is_f64 with ndim dimensions of sizes dims (-1: any size). Returns its data, or NULL
 * with a TypeError naming `what` and the expected shape. */
const double *f64_array(PyObject *obj, const char *what, int ndim, const npy_intp *dims);
/* The numbers args[0..n-1] into out; 0, or -1 with the error of the first that is none. */
int doubles(PyObject *const *args, int n, double *out);

/* params: C-contiguous float64 (24 + 38 n,). Sets ch; 0, or -1 with a Python error. */
int parse_params(PyObject *obj, Chain *ch);
/* tparams (Tree._params, kinchain.h's TreeModel): sets t; 0, or -1 with a Python error. */
int parse_tree(PyObject *obj, TreeModel *t);

/* Python's error of a kernel's status: a MemoryError for KERNEL_NO_MEMORY. Returns NULL. */
PyObject *kernel_error(int status);

/* The array a batch kernel writes, of shape dims (nd): `given` itself (a new reference) when
 * not NULL, if it is a writeable C-contiguous float64 array of exactly that shape (else a
 * ValueError, NULL), or a new float64 array (NULL on no memory). */
PyObject *result_array(PyObject *given, int nd, const npy_intp *dims);

/* What a batch binding returns after its kernel wrote `out` with `status`: out itself, or
 * (out released) None for KERNEL_NOT_FINITE (a non-finite joint value: the caller names it)
 * or the Python error of any other status. */
PyObject *batch_result(int status, PyObject *out);

/* A kernel family's constants as module attributes (the bindings' *_constants): 0, or -1
 * with a Python error. */
int add_constants(PyObject *m, const Constants *c);

#endif
