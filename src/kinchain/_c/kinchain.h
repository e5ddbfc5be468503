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

/* Why an IK solve stopped (ik.c, leg.c, branches.c); exported to Python by ik.c's ik_constants. */
enum Status { CONVERGED, BUDGET, STALLED, AT_LIMIT, UNREACHABLE, TIMEOUT, NOT_ATTEMPTED,
              NO_PROGRESS, NO_BRANCH, N_STATUS };

/* rad or m: a closed-form branch's value this far beyond a joint limit is tried on it, and
 * kept there where the branch still reaches its target (limits.h); exported as CLAMP_REACH */
#define CLAMP_REACH 1e-6

/* Joint values q (..., n) have at most this many dimensions: the outputs add up to two,
 * frames (..., n + 1, 4, 4), and numpy arrays have at most NPY_MAXDIMS. */
#define MAX_JOINT_DIMS (NPY_MAXDIMS - 2)

/* Batches of at least NOGIL_MIN items (configurations, targets, matrices) are computed
 * without the GIL, so that other Python threads run meanwhile; smaller ones take at most
 * tens of microseconds. One rule for every kernel: gil_release(N) ... gil_restore. */
#define NOGIL_MIN 2048
static inline PyThreadState *gil_release(Py_ssize_t N)
{
    return N >= NOGIL_MIN ? PyEval_SaveThread() : NULL;
}
static inline void gil_restore(PyThreadState *saved)
{
    if (saved) PyEval_RestoreThread(saved);
}

/* module.c: the one check of array arguments. obj is a C-contiguous, aligned, native
 * float64 numpy array (no other check, no error). */
int is_f64(PyObject *obj);
/* Constants and geometry layouts as module attributes (the kernels' *_constants): 0, or -1
 * with a Python error. A layout is a dict {field: (offset, size)} of a packed vector. */
typedef struct {
    const char *name;
    int value;
} IntConst;
typedef struct {
    const char *name;
    double value;
} RealConst;
typedef struct {
    const char *name;
    int offset, size;
} LayoutField;
int add_ints(PyObject *m, const IntConst *c, size_t n);
int add_reals(PyObject *m, const RealConst *c, size_t n);
int add_layout(PyObject *m, const char *name, const LayoutField *f, size_t n);
/* obj is_f64 with ndim dimensions of sizes dims (-1: any size). Returns its data, or NULL
 * with a TypeError naming `what` and the expected shape. */
const double *f64_array(PyObject *obj, const char *what, int ndim, const npy_intp *dims);

/* params: C-contiguous float64 (24 + 38 n,). Sets ch; 0, or -1 with a Python error. */
int parse_params(PyObject *obj, Chain *ch);

/* A tree's chains, from its packed vector `tparams` (kinchain.tree.pack):
 *   [K, dof, then per tip k: n_k, its n_k columns of q, its chain's params (24 + 38 n_k),
 *    then 0, or 1 and the tips as lanes: when K <= LANES and every chain has the same n
 *    joints of the same kinds, kinds (n), then lane-major tables with lane b = tip b (tip 0
 *    repeated on the lanes >= K): columns (n, LANES), offsets (n, LANES), fast section
 *    (n + 1, 12, LANES)]
 * Tip k's joint i is q[cols[k][i]]. parse_tree sets t: 0, or -1 with a Python error. */
#define TREE_MAX_TIPS 256
typedef struct {
    int tips, dof, widest; /* widest: the largest n_k */
    Chain chain[TREE_MAX_TIPS];
    const double *cols[TREE_MAX_TIPS];
    const double *lanes; /* the tips as lanes, or NULL */
} TreeModel;
int parse_tree(PyObject *obj, TreeModel *t);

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

/* branches.c */
PyObject *py_check_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
/* tree.c */
PyObject *py_tree_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs);

/* leg.c */
PyObject *py_leg_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_tree_legs(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int leg_constants(PyObject *m);

/* ik.c */
PyObject *py_ik_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_ik_targets(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int ik_constants(PyObject *m);

/* six_r.c */
PyObject *py_six_r_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_six_r_solve(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int six_r_constants(PyObject *m);

/* srs.c */
PyObject *py_srs_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
PyObject *py_srs_arm_angle(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int srs_constants(PyObject *m);
/* search_1d.c */
PyObject *py_search_1d_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs);
int search_1d_constants(PyObject *m);

#endif
