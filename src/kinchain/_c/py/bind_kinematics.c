/* Python's fk, frames, jacobian, jacobian_dot, hessian, manipulability_gradient,
 * rotation_defects, rigid_defects, threads and set_threads (the kernels of kinematics.c,
 * second_order.c and parallel.c).
 *
 * Batches of at least NOGIL_MIN items run without the GIL. fk, frames, jacobian and the
 * second-order kernels return None for joint values (and joint velocities) the kernels do
 * not take: not a C-contiguous, aligned, native float64
 * array of shape (..., n) with at most MAX_JOINT_DIMS dimensions, or not finite. The Python
 * layer (kinchain.robot) then converts the input, or raises an InputError naming what is
 * wrong.
 */
#include "bindings.h"

/* The joint values, if a C-contiguous, aligned, native-endian float64 array (..., n) of at
 * most MAX_JOINT_DIMS dimensions: else NULL (no error). */
static PyArrayObject *fast_joints(PyObject *obj, int n)
{
    if (!is_f64(obj)) return NULL;
    PyArrayObject *a = (PyArrayObject *)obj;
    const int nd = PyArray_NDIM(a);
    return nd >= 1 && nd <= MAX_JOINT_DIMS && PyArray_DIM(a, nd - 1) == n ? a : NULL;
}

/* The kernel's result (..., tail) for joints Q (..., n): a new array, or `given` (when not
 * NULL: a writeable C-contiguous float64 array of exactly that shape, else a ValueError). */
static PyObject *evaluate(enum ChainKind kind, const Chain *ch, const JacOptions *jac,
                          PyArrayObject *Q, const double *qd, const npy_intp *tail, int ntail,
                          PyObject *given)
{
    npy_intp dims[NPY_MAXDIMS];
    int nd = PyArray_NDIM(Q) - 1;
    npy_intp N = 1, out_size = 1;
    for (int d = 0; d < nd; d++) {
        dims[d] = PyArray_DIM(Q, d);
        N *= dims[d];
    }
    for (int d = 0; d < ntail; d++) {
        dims[nd + d] = tail[d];
        out_size *= tail[d];
    }
    PyObject *out = result_array(given, nd + ntail, dims);
    if (!out) return NULL;
    PyThreadState *gil = gil_release(N);
    int status = chain_batch(kind, ch, jac, (const double *)PyArray_DATA(Q), qd, N,
                             (double *)PyArray_DATA((PyArrayObject *)out), out_size);
    gil_restore(gil);
    return batch_result(status, out);
}

PyObject *py_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Chain ch;
    (void)self;
    if (nargs != 2 && nargs != 3)
        return PyErr_Format(PyExc_TypeError, "fk(params, q[, out]) takes 2 or 3 arguments");
    if (parse_params(args[0], &ch)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], ch.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[2] = {4, 4};
    return evaluate(CHAIN_FK, &ch, NULL, Q, NULL, tail, 2, nargs == 3 ? args[2] : NULL);
}

PyObject *py_frames(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Chain ch;
    (void)self;
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "frames(params, q) takes 2 arguments");
    if (parse_params(args[0], &ch)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], ch.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[3] = {ch.n + 1, 4, 4};
    return evaluate(CHAIN_FRAMES, &ch, NULL, Q, NULL, tail, 3, NULL);
}

/* jacobian(params, q[, link, point, local]): defaults n (end effector), origin, base frame */
PyObject *py_jacobian(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Chain ch;
    JacOptions jac = {0};
    (void)self;
    if (nargs != 2 && nargs != 5)
        return PyErr_Format(PyExc_TypeError,
                            "jacobian(params, q[, link, point, local]) takes 2 or 5 arguments");
    if (parse_params(args[0], &ch)) return NULL;
    jac.link = ch.n;
    if (nargs == 5) {
        long link = PyLong_AsLong(args[2]);
        if (link == -1 && PyErr_Occurred()) return NULL;
        if (link < 0 || link > ch.n)
            return PyErr_Format(PyExc_ValueError, "link %ld is not a frame 0..%d", link, ch.n);
        jac.link = (int)link;
        const npy_intp three[1] = {3};
        const double *point = f64_array(args[3], "point", 1, three);
        if (!point) return NULL;
        for (int d = 0; d < 3; d++) jac.point[d] = point[d];
        jac.local = PyObject_IsTrue(args[4]);
        if (jac.local < 0) return NULL;
    }
    PyArrayObject *Q = fast_joints(args[1], ch.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[2] = {6, ch.n};
    return evaluate(CHAIN_JACOBIAN, &ch, &jac, Q, NULL, tail, 2, NULL);
}

/* jacobian_dot(params, q, qd): qd of q's shape, else None */
PyObject *py_jacobian_dot(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Chain ch;
    (void)self;
    if (nargs != 3)
        return PyErr_Format(PyExc_TypeError, "jacobian_dot(params, q, qd) takes 3 arguments");
    if (parse_params(args[0], &ch)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], ch.n), *Qd = fast_joints(args[2], ch.n);
    if (!Q || !Qd || !PyArray_SAMESHAPE(Q, Qd)) Py_RETURN_NONE;
    const npy_intp tail[2] = {6, ch.n};
    return evaluate(CHAIN_JACOBIAN_DOT, &ch, NULL, Q, (const double *)PyArray_DATA(Qd), tail, 2,
                    NULL);
}

PyObject *py_hessian(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Chain ch;
    (void)self;
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "hessian(params, q) takes 2 arguments");
    if (parse_params(args[0], &ch)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], ch.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[3] = {ch.n, 6, ch.n};
    return evaluate(CHAIN_HESSIAN, &ch, NULL, Q, NULL, tail, 3, NULL);
}

PyObject *py_manipulability_gradient(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Chain ch;
    (void)self;
    if (nargs != 2)
        return PyErr_Format(PyExc_TypeError,
                            "manipulability_gradient(params, q) takes 2 arguments");
    if (parse_params(args[0], &ch)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], ch.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[1] = {ch.n};
    return evaluate(CHAIN_MANIPULABILITY_GRADIENT, &ch, NULL, Q, NULL, tail, 1, NULL);
}

/* rotation_defects(T (N, m, m), m >= 3), rigid_defects(T (N, 4, 4)) [, tol]: the defects of
 * transform_defects, or None if tol is given and every matrix passes. */
static PyObject *defects(PyObject *obj, int rigid, double tol)
{
    const npy_intp shape[3] = {-1, rigid ? 4 : -1, rigid ? 4 : -1};
    const double *t = f64_array(obj, rigid ? "rigid_defects: T" : "rotation_defects: T", 3, shape);
    if (!t) return NULL;
    PyArrayObject *T = (PyArrayObject *)obj;
    const npy_intp N = PyArray_DIM(T, 0), m = PyArray_DIM(T, 1);
    if (m < 3 || PyArray_DIM(T, 2) != m)
        return PyErr_Format(PyExc_TypeError, "rotation_defects: T must be (N, m, m), m >= 3");
    npy_intp dims[2] = {N, rigid ? 3 : 2};
    PyObject *out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!out) return NULL;
    PyThreadState *gil = gil_release(N);
    const int pass =
        transform_defects(t, N, m, rigid, tol, (double *)PyArray_DATA((PyArrayObject *)out));
    gil_restore(gil);
    if (pass) {
        Py_DECREF(out);
        Py_RETURN_NONE;
    }
    return out;
}

static PyObject *defects_args(PyObject *const *args, Py_ssize_t nargs, int rigid)
{
    if (nargs != 1 && nargs != 2)
        return PyErr_Format(PyExc_TypeError, "defects(T[, tol]) takes 1 or 2 arguments");
    double tol = nargs == 2 ? PyFloat_AsDouble(args[1]) : -1.0;
    if (tol == -1.0 && PyErr_Occurred()) return NULL;
    return defects(args[0], rigid, tol);
}

PyObject *py_rotation_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return defects_args(args, nargs, 0);
}
PyObject *py_rigid_defects(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    return defects_args(args, nargs, 1);
}

PyObject *py_threads(PyObject *self, PyObject *unused)
{
    (void)self;
    (void)unused;
    return PyLong_FromLong(kinchain_threads());
}

PyObject *py_set_threads(PyObject *self, PyObject *arg)
{
    (void)self;
    long n = PyLong_AsLong(arg);
    if (n == -1 && PyErr_Occurred()) return NULL;
    if (n < 1 || n > MAX_THREADS)
        return PyErr_Format(PyExc_ValueError, "threads must be >= 1 and <= %d, got %ld",
                            MAX_THREADS, n);
    kinchain_set_threads((int)n);
    Py_RETURN_NONE;
}

/* The chain model's constants: LANES, NJ, MAX_JOINT_DIMS and CLAMP_REACH. */
int chain_constants(PyObject *m)
{
    static const IntConst ints[] = {
        {"LANES", LANES}, {"NJ", NJ}, {"MAX_JOINT_DIMS", MAX_JOINT_DIMS}};
    static const RealConst reals[] = {{"CLAMP_REACH", CLAMP_REACH}};
    static const Constants c = {ints, 3, reals, 1, NULL, NULL, 0};
    return add_constants(m, &c);
}
