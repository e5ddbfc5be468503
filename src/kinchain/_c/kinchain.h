/* Declarations shared by the C sources of the extension module kinchain._ckernels. */
#ifndef KINCHAIN_H
#define KINCHAIN_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_22_API_VERSION
#define PY_ARRAY_UNIQUE_SYMBOL kinchain_ARRAY_API
#ifndef KINCHAIN_MODULE_C
#define NO_IMPORT_ARRAY
#endif
#include <numpy/arrayobject.h>

#include "chain.h"

/* params: C-contiguous float64 (24 + 38 n,). Sets ch; 0, or -1 with a Python error. */
int parse_params(PyObject *obj, Chain *ch);

/* kinematics.c */
PyObject *py_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_frames(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_jacobian(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_rotation_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_rigid_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_threads(PyObject *self, PyObject *unused);
PyObject *py_set_threads(PyObject *self, PyObject *arg);

/* closed_form.c */
PyObject *py_planar_2r(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_quadruped_leg(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_euler_zyz(PyObject *self, PyObject *arg);

/* ik.c */
PyObject *py_ik_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_ik_targets(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int ik_constants(PyObject *m);

#endif
