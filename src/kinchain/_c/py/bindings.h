/* The functions of kinchain._ckernels (py/bind_*.c), registered by module.c, and the
 * constants each binding family adds to the module. */
#ifndef KINCHAIN_BINDINGS_H
#define KINCHAIN_BINDINGS_H

#include "convert.h"

/* bind_kinematics.c */
PyObject *py_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_frames(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_jacobian(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_jacobian_dot(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_hessian(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_manipulability_gradient(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_rotation_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_rigid_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_threads(PyObject *self, PyObject *unused);
PyObject *py_set_threads(PyObject *self, PyObject *arg);
int chain_constants(PyObject *m);

/* bind_closed_form.c */
PyObject *py_planar_2r(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_quadruped_leg(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_euler_zyz(PyObject *self, PyObject *arg);

/* bind_branches.c */
PyObject *py_check_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);

/* bind_tree.c */
PyObject *py_tree_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_leg_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_tree_legs(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int leg_constants(PyObject *m);

/* bind_ik.c */
PyObject *py_ik_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_ik_targets(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int ik_constants(PyObject *m);

/* bind_six_r.c */
PyObject *py_six_r_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_six_r_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int six_r_constants(PyObject *m);

/* bind_srs.c */
PyObject *py_srs_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_srs_arm_angle(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int srs_constants(PyObject *m);

/* bind_search_1d.c */
PyObject *py_search_1d_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int search_1d_constants(PyObject *m);

#endif
