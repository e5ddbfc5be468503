/* kinchain._ckernels: compiled forward kinematics, frames and Jacobians of the chain model.
 *
 * Every robot compiles to one flat float64 vector `params` (layout in kinchain/_kernels.py,
 * NJ = 26 numbers per joint, a fast section of one fixed 3x4 product per joint). These
 * kernels evaluate LANES configurations at once: each quantity is an array over the lanes,
 * so that the compiler turns every loop over the lanes into SIMD instructions (AVX-512:
 * one instruction per quantity for 8 configurations). One configuration is the same code
 * with one lane, so a batch gives bit-for-bit the results of single calls.
 *
 * sin and cos: Cody-Waite reduction by pi/2 in three parts and Taylor polynomials on
 * [-pi/4, pi/4] (the remainders are below 1e-18), branch-free so that they vectorise;
 * error about 1 ulp. Arguments beyond +-1e6 rad use the C library instead. No fast-math,
 * no FMA contraction (-ffp-contract=off): results do not depend on the instruction set.
 *
 * Batches of at least PARALLEL_MIN configurations run on all cores (OpenMP), without the
 * GIL. A kernel returns None for joint values it does not take: not a C-contiguous, aligned
 * float64 array of shape (..., n), or not finite. The Python layer (kinchain.robot) then
 * converts the input, or raises an InputError naming what is wrong.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_22_API_VERSION
#include <numpy/arrayobject.h>

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define NJ 26
#define LANES 8
#define PARALLEL_MIN 256
#define BLOCKS_PER_TASK 32 /* 256 configurations per OpenMP work item */
#define TRIG_BIG 1.0e6

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define CLONES
#endif
#define INLINE static inline __attribute__((always_inline))

/* ------------------------------------------------------------------ sin and cos */
static const double PIO2_1 = 0x1.921fb54400000p+0;  /* pi/2 = PIO2_1 + PIO2_2 + PIO2_3 */
static const double PIO2_2 = 0x1.0b4611a600000p-34; /* (33 + 33 + 53 bits) */
static const double PIO2_3 = 0x1.3198a2e037073p-69;
static const double INV_PIO2 = 0x1.45f306dc9c883p-1;
static const double SHIFTER = 0x1.8p52; /* x + SHIFTER - SHIFTER rounds x to an integer */

/* sin, cos of x for |x| <= TRIG_BIG: k = round(2x/pi), r = x - k pi/2, quadrant k mod 4. */
INLINE void poly_sincos(double x, double *s, double *c)
{
    double t = x * INV_PIO2 + SHIFTER;
    double k = t - SHIFTER;
    uint64_t bits;
    memcpy(&bits, &t, sizeof bits);
    uint64_t quadrant = bits & 3u; /* the low mantissa bits of t hold k (two's complement) */
    double r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    double r2 = r * r;
    double sp = r + r * r2 *
        (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
         r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800.0 + r2 * (-1.0 / 1307674368000.0 +
         r2 * (1.0 / 355687428096000.0 + r2 * (-1.0 / 121645100408832000.0)))))))));
    double cp = 1.0 - 0.5 * r2 + r2 * r2 *
        (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
         r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200.0 + r2 * (1.0 / 20922789888000.0 +
         r2 * (-1.0 / 6402373705728000.0 + r2 * (1.0 / 2432902008176640000.0)))))))));
    double so = (quadrant & 1u) ? cp : sp;
    double co = (quadrant & 1u) ? sp : cp;
    *s = (quadrant & 2u) ? -so : so;
    *c = ((quadrant + 1u) & 2u) ? -co : co;
}

/* ------------------------------------------------------------------ lane arithmetic */
typedef struct {
    const double *p; /* params */
    int n;           /* joints */
} Chain;

#define FAST(ch) ((ch)->p + 12 + NJ * (ch)->n)

/* T[:, b] = M (one 3x4 transform for every lane) */
INLINE void lanes_load(double T[12][LANES], const double *M, int W)
{
    for (int r = 0; r < 12; r++)
        for (int b = 0; b < W; b++) T[r][b] = M[r];
}

/* T = T @ M, M a fixed 3x4 transform (homogeneous) */
INLINE void lanes_mul(double T[12][LANES], const double *M, int W)
{
    for (int b = 0; b < W; b++) {
        for (int row = 0; row < 3; row++) {
            double a0 = T[4 * row][b], a1 = T[4 * row + 1][b], a2 = T[4 * row + 2][b];
            double a3 = T[4 * row + 3][b];
            T[4 * row][b] = a0 * M[0] + a1 * M[4] + a2 * M[8];
            T[4 * row + 1][b] = a0 * M[1] + a1 * M[5] + a2 * M[9];
            T[4 * row + 2][b] = a0 * M[2] + a1 * M[6] + a2 * M[10];
            T[4 * row + 3][b] = a0 * M[3] + a1 * M[7] + a2 * M[11] + a3;
        }
    }
}

/* T = T @ Rz(q + offset) (revolute) or T @ Tz(q + offset) (prismatic) for joint i, with the
 * joint values of lane b at q[b * qs + i]. Returns 0, or -1 on a non-finite joint value. */
INLINE int lanes_joint(double T[12][LANES], const Chain *ch, int i, const double *q,
                       Py_ssize_t qs, int W)
{
    const double *J = ch->p + 12 + NJ * i;
    const double offset = J[25];
    double v[LANES], s[LANES], c[LANES];
    int odd = 0;
    for (int b = 0; b < W; b++) v[b] = q[b * qs + i] + offset;
    if (J[24] == 0.0) {
        for (int b = 0; b < W; b++) {
            poly_sincos(v[b], &s[b], &c[b]);
            odd |= !(fabs(v[b]) <= TRIG_BIG);
        }
        if (odd) {
            for (int b = 0; b < W; b++) {
                if (fabs(v[b]) <= TRIG_BIG) continue;
                if (!isfinite(v[b])) return -1;
                s[b] = sin(v[b]);
                c[b] = cos(v[b]);
            }
        }
        for (int b = 0; b < W; b++) {
            for (int row = 0; row < 3; row++) {
                double t0 = T[4 * row][b], t1 = T[4 * row + 1][b];
                T[4 * row][b] = c[b] * t0 + s[b] * t1;
                T[4 * row + 1][b] = c[b] * t1 - s[b] * t0;
            }
        }
    } else {
        for (int b = 0; b < W; b++) odd |= !(fabs(v[b]) <= DBL_MAX);
        if (odd) return -1;
        for (int b = 0; b < W; b++) {
            T[3][b] += v[b] * T[2][b];
            T[7][b] += v[b] * T[6][b];
            T[11][b] += v[b] * T[10][b];
        }
    }
    return 0;
}

/* out[b * stride + 0..15] = T[:, b] as a homogeneous 4x4 */
INLINE void lanes_store(double *out, Py_ssize_t stride, double T[12][LANES], int W)
{
    for (int b = 0; b < W; b++) {
        double *o = out + b * stride;
        for (int r = 0; r < 12; r++) o[r] = T[r][b];
        o[12] = 0.0;
        o[13] = 0.0;
        o[14] = 0.0;
        o[15] = 1.0;
    }
}

/* ------------------------------------------------------------------ the three kernels */
/* Arguments of a Jacobian: the point (in frame `link`) and the frame of the rows. */
typedef struct {
    int link;
    int local;
    double point[3];
} JacOptions;

/* End-effector pose: the fast section, one product per joint. */
INLINE int fk_lanes(const Chain *ch, const double *q, double *out, int W)
{
    double T[12][LANES];
    const double *M = FAST(ch);
    lanes_load(T, M, W);
    for (int i = 0; i < ch->n; i++) {
        if (lanes_joint(T, ch, i, q + 0, ch->n, W)) return -1;
        lanes_mul(T, M + 12 * (i + 1), W);
    }
    lanes_store(out, 16, T, W);
    return 0;
}

/* Frames 0..n: base, then pre_i @ J_i @ post_i per joint. */
INLINE int frames_lanes(const Chain *ch, const double *q, double *out, int W)
{
    double T[12][LANES];
    const Py_ssize_t stride = 16 * (ch->n + 1);
    lanes_load(T, ch->p, W);
    lanes_store(out, stride, T, W);
    for (int i = 0; i < ch->n; i++) {
        const double *J = ch->p + 12 + NJ * i;
        lanes_mul(T, J, W);
        if (lanes_joint(T, ch, i, q, ch->n, W)) return -1;
        lanes_mul(T, J + 12, W);
        lanes_store(out + 16 * (i + 1), stride, T, W);
    }
    return 0;
}

/* Geometric Jacobian (6, n), rows [v; omega], of `point` in frame `link`. Column i is
 * [z_i x (p - o_i); z_i] (revolute) or [z_i; 0] (prismatic), z_i and o_i the axis of joint i
 * and its origin (report eqs. (3)-(4)); zero for joints after `link`. `local` expresses
 * both rows in frame `link`. `axes` is scratch of 6 * n * LANES doubles. */
INLINE int jacobian_lanes(const Chain *ch, const double *q, double *out, int W,
                          const JacOptions *opt, double *axes)
{
    const int n = ch->n, link = opt->link;
    double T[12][LANES];
    const double *fast = FAST(ch);
    lanes_load(T, link == n ? fast : ch->p, W);
    for (int i = 0; i < link; i++) {
        const double *J = ch->p + 12 + NJ * i;
        if (link != n) lanes_mul(T, J, W);
        double *a = axes + 6 * LANES * i;
        for (int b = 0; b < W; b++) {
            a[b] = T[2][b];
            a[LANES + b] = T[6][b];
            a[2 * LANES + b] = T[10][b];
            a[3 * LANES + b] = T[3][b];
            a[4 * LANES + b] = T[7][b];
            a[5 * LANES + b] = T[11][b];
        }
        if (lanes_joint(T, ch, i, q, n, W)) return -1;
        lanes_mul(T, link == n ? fast + 12 * (i + 1) : J + 12, W);
    }
    for (int i = link; i < n; i++) { /* later joints: finiteness only, zero columns */
        for (int b = 0; b < W; b++) {
            if (!isfinite(q[b * n + i])) return -1;
        }
    }
    const double x = opt->point[0], y = opt->point[1], z = opt->point[2];
    double px[LANES], py[LANES], pz[LANES];
    for (int b = 0; b < W; b++) {
        px[b] = T[3][b] + T[0][b] * x + T[1][b] * y + T[2][b] * z;
        py[b] = T[7][b] + T[4][b] * x + T[5][b] * y + T[6][b] * z;
        pz[b] = T[11][b] + T[8][b] * x + T[9][b] * y + T[10][b] * z;
    }
    const Py_ssize_t stride = 6 * n;
    for (int i = 0; i < n; i++) {
        if (i >= link) {
            for (int b = 0; b < W; b++)
                for (int r = 0; r < 6; r++) out[b * stride + r * n + i] = 0.0;
            continue;
        }
        const double *a = axes + 6 * LANES * i;
        const int revolute = ch->p[12 + NJ * i + 24] == 0.0;
        for (int b = 0; b < W; b++) {
            double zx = a[b], zy = a[LANES + b], zz = a[2 * LANES + b];
            double vx, vy, vz, wx, wy, wz;
            if (revolute) {
                double dx = px[b] - a[3 * LANES + b];
                double dy = py[b] - a[4 * LANES + b];
                double dz = pz[b] - a[5 * LANES + b];
                vx = zy * dz - zz * dy;
                vy = zz * dx - zx * dz;
                vz = zx * dy - zy * dx;
                wx = zx;
                wy = zy;
                wz = zz;
            } else {
                vx = zx;
                vy = zy;
                vz = zz;
                wx = wy = wz = 0.0;
            }
            double *o = out + b * stride + i;
            if (opt->local) { /* R^T v, R^T w */
                o[0] = T[0][b] * vx + T[4][b] * vy + T[8][b] * vz;
                o[n] = T[1][b] * vx + T[5][b] * vy + T[9][b] * vz;
                o[2 * n] = T[2][b] * vx + T[6][b] * vy + T[10][b] * vz;
                o[3 * n] = T[0][b] * wx + T[4][b] * wy + T[8][b] * wz;
                o[4 * n] = T[1][b] * wx + T[5][b] * wy + T[9][b] * wz;
                o[5 * n] = T[2][b] * wx + T[6][b] * wy + T[10][b] * wz;
            } else {
                o[0] = vx;
                o[n] = vy;
                o[2 * n] = vz;
                o[3 * n] = wx;
                o[4 * n] = wy;
                o[5 * n] = wz;
            }
        }
    }
    return 0;
}

/* ------------------------------------------------------------------ batch drivers */
enum Kind { FK, FRAMES, JACOBIAN };

typedef struct {
    enum Kind kind;
    Chain chain;
    const double *q; /* (N, n) */
    double *out;     /* (N, out_size) */
    Py_ssize_t out_size;
    JacOptions jac;
} Job;

/* Configurations [k0, k1) in blocks of LANES; 0, or -1 on a non-finite joint value. */
CLONES static int run_range(const Job *job, Py_ssize_t k0, Py_ssize_t k1, double *axes)
{
    const int n = job->chain.n;
    for (Py_ssize_t k = k0; k < k1; k += LANES) {
        const int W = k1 - k >= LANES ? LANES : (int)(k1 - k);
        const double *q = job->q + k * n;
        double *out = job->out + k * job->out_size;
        int bad;
        if (job->kind == FK)
            bad = W == LANES ? fk_lanes(&job->chain, q, out, LANES)
                             : fk_lanes(&job->chain, q, out, W);
        else if (job->kind == FRAMES)
            bad = W == LANES ? frames_lanes(&job->chain, q, out, LANES)
                             : frames_lanes(&job->chain, q, out, W);
        else
            bad = W == LANES ? jacobian_lanes(&job->chain, q, out, LANES, &job->jac, axes)
                             : jacobian_lanes(&job->chain, q, out, W, &job->jac, axes);
        if (bad) return -1;
    }
    return 0;
}

/* All N configurations, on all cores from PARALLEL_MIN on. 0, -1 (non-finite), -2 (memory). */
static int run(const Job *job, Py_ssize_t N)
{
    const Py_ssize_t scratch = 6 * LANES * (Py_ssize_t)job->chain.n;
    int status = 0;
    if (N < PARALLEL_MIN) {
        double small[6 * LANES * 8];
        double *axes = scratch <= (Py_ssize_t)(sizeof small / sizeof small[0])
                           ? small
                           : malloc(sizeof(double) * scratch);
        if (!axes) return -2;
        status = run_range(job, 0, N, axes);
        if (axes != small) free(axes);
        return status;
    }
    const Py_ssize_t task = (Py_ssize_t)LANES * BLOCKS_PER_TASK;
    const Py_ssize_t tasks = (N + task - 1) / task;
    Py_BEGIN_ALLOW_THREADS
#pragma omp parallel
    {
        double *axes = malloc(sizeof(double) * scratch);
#pragma omp for schedule(dynamic, 1)
        for (Py_ssize_t t = 0; t < tasks; t++) {
            int failed;
#pragma omp atomic read
            failed = status;
            if (failed) continue; /* an error stops the work (OpenMP loops cannot break) */
            Py_ssize_t k1 = (t + 1) * task < N ? (t + 1) * task : N;
            int s = axes ? run_range(job, t * task, k1, axes) : -2;
            if (s) {
#pragma omp atomic write
                status = s;
            }
        }
        free(axes);
    }
    Py_END_ALLOW_THREADS
    return status;
}

/* ------------------------------------------------------------------ Python interface */
/* params: C-contiguous float64 (24 + 38 n,). Sets ch; 0 or -1 with a Python error. */
static int parse_params(PyObject *obj, Chain *ch)
{
    if (!PyArray_CheckExact(obj) || PyArray_TYPE((PyArrayObject *)obj) != NPY_DOUBLE ||
        PyArray_NDIM((PyArrayObject *)obj) != 1 ||
        !PyArray_IS_C_CONTIGUOUS((PyArrayObject *)obj)) {
        PyErr_SetString(PyExc_TypeError, "params must be a 1-D float64 array (Robot._params)");
        return -1;
    }
    Py_ssize_t len = PyArray_DIM((PyArrayObject *)obj, 0);
    if (len < 62 || (len - 24) % 38 != 0) {
        PyErr_Format(PyExc_ValueError, "params of length %zd is not a packed chain", len);
        return -1;
    }
    ch->p = (const double *)PyArray_DATA((PyArrayObject *)obj);
    ch->n = (int)((len - 24) / 38);
    return 0;
}

/* The joint values, if a C-contiguous, aligned, native-endian float64 array (..., n): else
 * NULL (no error). */
static PyArrayObject *fast_joints(PyObject *obj, int n)
{
    if (!PyArray_Check(obj)) return NULL;
    PyArrayObject *a = (PyArrayObject *)obj;
    int nd = PyArray_NDIM(a);
    if (PyArray_TYPE(a) != NPY_DOUBLE || nd < 1 || PyArray_DIM(a, nd - 1) != n ||
        !PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISBEHAVED_RO(a) || nd > NPY_MAXDIMS - 2)
        return NULL;
    return a;
}

static PyObject *evaluate(Job *job, PyArrayObject *Q, const npy_intp *tail, int ntail)
{
    npy_intp dims[NPY_MAXDIMS];
    int nd = PyArray_NDIM(Q) - 1;
    Py_ssize_t N = 1;
    for (int d = 0; d < nd; d++) {
        dims[d] = PyArray_DIM(Q, d);
        N *= dims[d];
    }
    job->out_size = 1;
    for (int d = 0; d < ntail; d++) {
        dims[nd + d] = tail[d];
        job->out_size *= tail[d];
    }
    PyObject *out = PyArray_SimpleNew(nd + ntail, dims, NPY_DOUBLE);
    if (!out) return NULL;
    job->q = (const double *)PyArray_DATA(Q);
    job->out = (double *)PyArray_DATA((PyArrayObject *)out);
    int status = run(job, N);
    if (status) {
        Py_DECREF(out);
        if (status == -2) return PyErr_NoMemory();
        Py_RETURN_NONE; /* a non-finite joint value: the caller names it */
    }
    return out;
}

static PyObject *py_fk(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Job job = {.kind = FK};
    (void)self;
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "fk(params, q) takes 2 arguments");
    if (parse_params(args[0], &job.chain)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], job.chain.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[2] = {4, 4};
    return evaluate(&job, Q, tail, 2);
}

static PyObject *py_frames(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Job job = {.kind = FRAMES};
    (void)self;
    if (nargs != 2) return PyErr_Format(PyExc_TypeError, "frames(params, q) takes 2 arguments");
    if (parse_params(args[0], &job.chain)) return NULL;
    PyArrayObject *Q = fast_joints(args[1], job.chain.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[3] = {job.chain.n + 1, 4, 4};
    return evaluate(&job, Q, tail, 3);
}

/* jacobian(params, q[, link, point, local]): defaults n (end effector), origin, base frame */
static PyObject *py_jacobian(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Job job = {.kind = JACOBIAN};
    (void)self;
    if (nargs != 2 && nargs != 5)
        return PyErr_Format(PyExc_TypeError,
                            "jacobian(params, q[, link, point, local]) takes 2 or 5 arguments");
    if (parse_params(args[0], &job.chain)) return NULL;
    job.jac.link = job.chain.n;
    if (nargs == 5) {
        long link = PyLong_AsLong(args[2]);
        if (link == -1 && PyErr_Occurred()) return NULL;
        if (link < 0 || link > job.chain.n)
            return PyErr_Format(PyExc_ValueError, "link %ld is not a frame 0..%d", link,
                                job.chain.n);
        job.jac.link = (int)link;
        PyArrayObject *P = (PyArrayObject *)args[3];
        if (!PyArray_Check(args[3]) || PyArray_TYPE(P) != NPY_DOUBLE || PyArray_NDIM(P) != 1 ||
            PyArray_DIM(P, 0) != 3 || !PyArray_ISBEHAVED_RO(P))
            return PyErr_Format(PyExc_TypeError, "point must be a float64 array of shape (3,)");
        for (int d = 0; d < 3; d++) job.jac.point[d] = *(double *)PyArray_GETPTR1(P, d);
        job.jac.local = PyObject_IsTrue(args[4]);
        if (job.jac.local < 0) return NULL;
    }
    PyArrayObject *Q = fast_joints(args[1], job.chain.n);
    if (!Q) Py_RETURN_NONE;
    const npy_intp tail[2] = {6, job.chain.n};
    return evaluate(&job, Q, tail, 2);
}

/* rotation_defects(T (N, m, m), m >= 3, C-contiguous float64): per matrix, of its top-left
 * 3x3 block R, [max |R^T R - I|, det R]. rigid_defects(T (N, 4, 4)): also max |row 3 - e4|. */
static PyObject *defects(PyObject *obj, int rigid)
{
    PyArrayObject *T = (PyArrayObject *)obj;
    if (!PyArray_Check(obj) || PyArray_TYPE(T) != NPY_DOUBLE || PyArray_NDIM(T) != 3 ||
        !PyArray_IS_C_CONTIGUOUS(T) || !PyArray_ISBEHAVED_RO(T) || PyArray_DIM(T, 1) < 3 ||
        PyArray_DIM(T, 1) != PyArray_DIM(T, 2) || (rigid && PyArray_DIM(T, 1) != 4))
        return PyErr_Format(PyExc_TypeError,
                            rigid ? "rigid_defects needs a C-contiguous float64 (N, 4, 4) array"
                                  : "rotation_defects needs a C-contiguous float64 (N, m, m) "
                                    "array, m >= 3");
    const npy_intp N = PyArray_DIM(T, 0), m = PyArray_DIM(T, 1);
    npy_intp dims[2] = {N, rigid ? 3 : 2};
    PyObject *out = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!out) return NULL;
    const double *t = (const double *)PyArray_DATA(T);
    double *o = (double *)PyArray_DATA((PyArrayObject *)out);
    for (npy_intp k = 0; k < N; k++, t += m * m, o += dims[1]) {
        double worst = 0.0;
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) {
                double s = t[i] * t[j] + t[m + i] * t[m + j] + t[2 * m + i] * t[2 * m + j];
                double e = fabs(s - (i == j ? 1.0 : 0.0));
                worst = e > worst || isnan(e) ? e : worst;
            }
        }
        o[0] = worst;
        o[1] = t[0] * (t[m + 1] * t[2 * m + 2] - t[m + 2] * t[2 * m + 1]) -
               t[1] * (t[m] * t[2 * m + 2] - t[m + 2] * t[2 * m]) +
               t[2] * (t[m] * t[2 * m + 1] - t[m + 1] * t[2 * m]);
        if (rigid) {
            const double *r = t + 3 * m;
            double e = fabs(r[0]);
            e = fmax(e, fabs(r[1]));
            e = fmax(e, fabs(r[2]));
            e = fmax(e, fabs(r[3] - 1.0));
            o[2] = e;
        }
    }
    return out;
}

static PyObject *py_rotation_defects(PyObject *self, PyObject *arg)
{
    (void)self;
    return defects(arg, 0);
}
static PyObject *py_rigid_defects(PyObject *self, PyObject *arg)
{
    (void)self;
    return defects(arg, 1);
}

static PyObject *py_threads(PyObject *self, PyObject *unused)
{
    (void)self;
    (void)unused;
#ifdef _OPENMP
    return PyLong_FromLong(omp_get_max_threads());
#else
    return PyLong_FromLong(1);
#endif
}

static PyMethodDef methods[] = {
    {"fk", (PyCFunction)(void (*)(void))py_fk, METH_FASTCALL,
     "fk(params, q (..., n)) -> (..., 4, 4), or None unless q is finite C-contiguous float64"},
    {"frames", (PyCFunction)(void (*)(void))py_frames, METH_FASTCALL,
     "frames(params, q (..., n)) -> (..., n + 1, 4, 4), or None (see fk)"},
    {"jacobian", (PyCFunction)(void (*)(void))py_jacobian, METH_FASTCALL,
     "jacobian(params, q (..., n)[, link, point (3,), local]) -> (..., 6, n), or None"},
    {"rotation_defects", py_rotation_defects, METH_O,
     "rotation_defects(T (N, m, m)) -> (N, 2): [max |R^T R - I|, det R] of each 3x3 block"},
    {"rigid_defects", py_rigid_defects, METH_O,
     "rigid_defects(T (N, 4, 4)) -> (N, 3): rotation defects and max |last row - e4|"},
    {"threads", py_threads, METH_NOARGS,
     "threads() -> the number of threads of large batches (OpenMP; OMP_NUM_THREADS sets it)"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_ckernels",
    .m_doc = "Compiled forward kinematics, frames and Jacobians of kinchain's chain model.",
    .m_size = -1,
    .m_methods = methods,
};

PyMODINIT_FUNC PyInit__ckernels(void)
{
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    if (PyModule_AddIntConstant(m, "PARALLEL_MIN", PARALLEL_MIN) ||
        PyModule_AddIntConstant(m, "LANES", LANES)) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
