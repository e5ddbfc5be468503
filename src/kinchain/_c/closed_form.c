/* Closed-form IK of the seed documents, every branch, over batches (kinchain.ik.analytic
 * validates the input and explains unreachable targets; the formulas are in its docstrings).
 * Unreachable targets give NaN joints and ok = False. */
#include "kinchain.h"

#define SLACK 1e-12      /* relative slack on the workspace boundary (rounding of the inputs) */
#define SINGULAR 1e-13   /* |sin theta| below which ZYZ Euler angles are singular */
#define PI 3.14159265358979323846

/* numpy's remainder (floored modulo, the sign of the divisor) */
static inline double floor_mod(double a, double b)
{
    double m = fmod(a, b);
    if (m != 0.0) {
        if ((b < 0.0) != (m < 0.0)) m += b;
    } else {
        m = copysign(0.0, b);
    }
    return m;
}

/* the angle a wrapped into (-pi, pi] (unchanged if it is there already) */
static inline double wrap(double a)
{
    return a > -PI && a <= PI ? a : PI - floor_mod(PI - a, 2.0 * PI);
}

/* numpy's maximum(x, 0): NaN stays NaN */
static inline double nonnegative(double x) { return x < 0.0 ? 0.0 : x; }

/* Inputs: C-contiguous float64 of `count` doubles; NULL with a TypeError otherwise. */
static double *f64_data(PyObject *obj, npy_intp count, const char *what)
{
    PyArrayObject *a = (PyArrayObject *)obj;
    if (!PyArray_Check(obj) || PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_IS_C_CONTIGUOUS(a) ||
        !PyArray_ISBEHAVED_RO(a) || PyArray_SIZE(a) != count) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 array of %zd values",
                     what, (Py_ssize_t)count);
        return NULL;
    }
    return (double *)PyArray_DATA(a);
}

static npy_intp leading(PyObject *obj)
{
    return PyArray_Check(obj) && PyArray_NDIM((PyArrayObject *)obj) >= 1
               ? PyArray_DIM((PyArrayObject *)obj, 0)
               : -1;
}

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
    const npy_intp N = leading(args[0]);
    const double *x = f64_data(args[0], N, "x"), *y = x ? f64_data(args[1], N, "y") : NULL;
    const double l1 = PyFloat_AsDouble(args[2]), l2 = PyFloat_AsDouble(args[3]);
    if (!y || PyErr_Occurred()) return NULL;
    PyObject *sols, *ok;
    if (new_branches(N, 2, &sols, &ok)) return NULL;
    double *out = PyArray_DATA((PyArrayObject *)sols);
    npy_bool *reach = PyArray_DATA((PyArrayObject *)ok);
    for (npy_intp k = 0; k < N; k++, out += 4) {
        const double c2 = (x[k] * x[k] + y[k] * y[k] - l1 * l1 - l2 * l2) / (2 * l1 * l2);
        reach[k] = fabs(c2) <= 1 + SLACK;
        const double t2 = reach[k] ? acos(c2 < -1.0 ? -1.0 : c2 > 1.0 ? 1.0 : c2) : NAN;
        const double base = atan2(y[k], x[k]);
        for (int b = 0; b < 2; b++) {
            const double t = b ? -t2 : t2;
            out[2 * b] = wrap(base - atan2(l2 * sin(t), l1 + l2 * cos(t)));
            out[2 * b + 1] = t;
        }
    }
    return Py_BuildValue("(NN)", sols, ok);
}

/* quadruped_leg(p (N, 3), l1, l2, l3, hip) -> (sols (N, 2, 3), ok (N,)) */
PyObject *py_quadruped_leg(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 5) return PyErr_Format(PyExc_TypeError, "quadruped_leg takes 5 arguments");
    const npy_intp N = leading(args[0]);
    const double *p = f64_data(args[0], 3 * N, "p");
    const double l1 = PyFloat_AsDouble(args[1]), l2 = PyFloat_AsDouble(args[2]);
    const double l3 = PyFloat_AsDouble(args[3]), hip = PyFloat_AsDouble(args[4]);
    if (!p || PyErr_Occurred()) return NULL;
    PyObject *sols, *ok;
    if (new_branches(N, 3, &sols, &ok)) return NULL;
    double *out = PyArray_DATA((PyArrayObject *)sols);
    npy_bool *reach = PyArray_DATA((PyArrayObject *)ok);
    for (npy_intp k = 0; k < N; k++, p += 3, out += 6) {
        const double x = -p[0], y = -p[1], z = -p[2]; /* the lecture's (x4, y4, z4) */
        const double rho2 = x * x + y * y - l1 * l1;
        double D = (x * x + y * y + z * z - l1 * l1 - l2 * l2 - l3 * l3) / (2 * l2 * l3);
        reach[k] = rho2 >= -SLACK * l1 * l1 && fabs(D) <= 1 + SLACK;
        if (!reach[k]) D = NAN;
        const double rho = hip * sqrt(nonnegative(rho2));
        const double s3 = sqrt(nonnegative(1 - D * D));
        const double t1 = wrap(-atan2(-y, x) - atan2(rho, -l1));
        const double lean = atan2(z, rho);
        for (int b = 0; b < 2; b++) {
            const double t3 = atan2(b ? -s3 : s3, D);
            out[3 * b] = t1;
            out[3 * b + 1] = wrap(lean - atan2(l3 * sin(t3), l2 + l3 * cos(t3)));
            out[3 * b + 2] = t3;
        }
    }
    return Py_BuildValue("(NN)", sols, ok);
}

/* euler_zyz(R (N, 3, 3)) -> (N, 2, 3): both ZYZ solutions (phi, theta, psi), see
 * kinchain.rotations.euler_zyz_from_matrix for the branches and the singular case. */
PyObject *py_euler_zyz(PyObject *self, PyObject *arg)
{
    (void)self;
    const npy_intp N = leading(arg);
    const double *R = f64_data(arg, 9 * N, "R");
    if (!R) return NULL;
    npy_intp dims[3] = {N, 2, 3};
    PyObject *sols = PyArray_SimpleNew(3, dims, NPY_DOUBLE);
    if (!sols) return NULL;
    double *out = PyArray_DATA((PyArrayObject *)sols);
    for (npy_intp k = 0; k < N; k++, R += 9, out += 6) {
        const double r11 = R[0], r12 = R[1], r13 = R[2], r21 = R[3], r22 = R[4], r23 = R[5];
        const double r31 = R[6], r32 = R[7], r33 = R[8];
        const double s = sqrt(0.5 * (r13 * r13 + r23 * r23 + r31 * r31 + r32 * r32));
        const double total = atan2(r21 - r12, r11 + r22); /* phi + psi */
        const double diff = atan2(-(r12 + r21), r22 - r11); /* phi - psi */
        const int upper = r33 >= 0.0;
        double phi, theta, psi;
        if (s < SINGULAR) {
            theta = upper ? 0.0 : PI;
            phi = upper ? total : diff;
            psi = 0.0;
        } else {
            theta = atan2(s, r33);
            phi = atan2(r23, r13);
            psi = wrap(upper ? total - phi : phi - diff);
        }
        out[0] = phi;
        out[1] = theta;
        out[2] = psi;
        if (s < SINGULAR) { /* both branches equal */
            out[3] = phi;
            out[4] = theta;
            out[5] = psi;
        } else {
            out[3] = wrap(phi + PI);
            out[4] = -theta;
            out[5] = wrap(psi + PI);
        }
    }
    return sols;
}
