/* Python's srs_branches and srs_arm_angle (the kernels of srs.c); batches of at least
 * SRS_PARALLEL_MIN targets, those the kernel shares among the cores, run without the GIL. */
#include "bindings.h"

/* The geometry (SRS_GEOMETRY,) and the 7-joint chain into J; 0, or -1 with an error. */
static int parse_geometry(PyObject *const *args, SrsJob *J, const char *who)
{
    const npy_intp d_g[1] = {SRS_GEOMETRY};
    J->g = f64_array(args[0], who, 1, d_g);
    if (!J->g || parse_params(args[1], &J->chain)) return -1;
    if (J->chain.n != 7) {
        PyErr_Format(PyExc_ValueError, "%s needs a 7-joint chain, got %d joints", who,
                     J->chain.n);
        return -1;
    }
    return 0;
}

/* srs_branches(geometry, params, poses (N, 4, 4), psi (N, K)) -> (q (N, 8 K, 7), singular
 * (N,) bool); K in 1..SRS_MAX_ANGLES, branch 8 a + b of angle psi[:, a] */
PyObject *py_srs_branches(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 4) return PyErr_Format(PyExc_TypeError, "srs_branches takes 4 arguments");
    SrsJob J;
    memset(&J, 0, sizeof J);
    if (parse_geometry(args, &J, "srs_branches: geometry")) return NULL;
    const npy_intp d_T[3] = {-1, 4, 4};
    if (!(J.poses = f64_array(args[2], "srs_branches: poses", 3, d_T))) return NULL;
    J.N = PyArray_DIM((PyArrayObject *)args[2], 0);
    const npy_intp d_psi[2] = {J.N, -1};
    if (!(J.psi = f64_array(args[3], "srs_branches: psi", 2, d_psi))) return NULL;
    const npy_intp K = PyArray_DIM((PyArrayObject *)args[3], 1);
    if (K < 1 || K > SRS_MAX_ANGLES)
        return PyErr_Format(PyExc_ValueError, "srs_branches: 1 to %d arm angles per target, "
                            "got %ld", SRS_MAX_ANGLES, (long)K);
    J.K = (int)K;
    const npy_intp dq[3] = {J.N, SRS_BRANCHES * K, 7}, d1[1] = {J.N};
    PyObject *q = PyArray_SimpleNew(3, dq, NPY_DOUBLE);
    PyObject *bad = PyArray_SimpleNew(1, d1, NPY_BOOL);
    if (!q || !bad) goto fail;
    J.q = PyArray_DATA((PyArrayObject *)q);
    J.bad = PyArray_DATA((PyArrayObject *)bad);
    PyThreadState *gil = gil_release_from(J.N, SRS_PARALLEL_MIN);
    const int status = srs_batch(&J);
    gil_restore(gil);
    if (status) {
        kernel_error(status);
        goto fail;
    }
    return Py_BuildValue("(NN)", q, bad);
fail:
    Py_XDECREF(q);
    Py_XDECREF(bad);
    return NULL;
}

/* srs_arm_angle(geometry, params, q (N, 7)) -> psi (N,): the arm angle of each
 * configuration (kinchain.ik.srs's SRS.angle), NaN where undefined; q finite */
PyObject *py_srs_arm_angle(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) return PyErr_Format(PyExc_TypeError, "srs_arm_angle takes 3 arguments");
    SrsJob J;
    memset(&J, 0, sizeof J);
    if (parse_geometry(args, &J, "srs_arm_angle: geometry")) return NULL;
    const npy_intp d_q[2] = {-1, 7};
    const double *q = f64_array(args[2], "srs_arm_angle: q", 2, d_q);
    if (!q) return NULL;
    const npy_intp N = PyArray_DIM((PyArrayObject *)args[2], 0), d1[1] = {N};
    PyObject *out = PyArray_SimpleNew(1, d1, NPY_DOUBLE);
    if (!out) return NULL;
    srs_arm_angle_batch(&J.chain, J.g, q, N, PyArray_DATA((PyArrayObject *)out));
    return out;
}

/* SRS_LAYOUT, the geometry's size and the tolerances */
int srs_constants(PyObject *m) { return add_constants(m, &SRS_CONSTANTS); }
