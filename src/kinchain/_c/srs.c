/* Closed-form IK of S-R-S 7R arms at given arm angles, every branch, over batches: the C
 * twin of the numpy reference kinchain.ik.srs (the geometry, the arm angle's convention and
 * the singular targets are in its docstring; the tests hold this file to it).
 *
 * Per target and arm angle psi: the elbow circle of the wrist centre W (the circle's frame u,
 * v, w = u x v and its radius rho, shared by every psi of the target), the elbow E on it, then
 * one branch per lane (six_r_algebra.h's lanes and subproblems): lane b takes root b >> 2 of
 * subproblem 2 for q1, q2 (R_1 R_2 (E_0 - S) = E - S), root (b >> 1) & 1 for q3, q4 (R_3 R_4
 * (W_0 - E_0) = (R_1 R_2)^T (W - E)) and wrist solution b & 1 (kinchain.ik.decoupled's
 * wrist_angles). Then the FK of the 8 branches at once; a branch within POLISH of its pose
 * gets up to POLISH_STEPS damped Newton steps on its 7 joints (the minimum-norm step, none of
 * it along the self-motion: the arm angle moves by about the branch's error), and one whose
 * FK then misses by more than EXACT (x the geometry's scale in m, and rad) is NaN.
 *
 * Geometry vector g (SRS_SIZE doubles, packed once by kinchain.ik.srs.find): the S_* offsets
 * below, exported as SRS_LAYOUT. Targets are independent: batches of at least SRS_PARALLEL_MIN
 * targets are shared among the cores (parallel.h) in chunks of SRS_CHUNK.
 */
#include "kinchain.h"

#include "pose_error.h"
#include "six_r_algebra.h"

/* exported to Python (SRS_CONSTANTS); kinchain.ik.srs reads them there */
#define EXACT 1e-9        /* a branch's FK within this x scale (m) and rad, else NaN */
#define POLISH 1e-6       /* a branch this close gets Newton steps */
#define POLISH_STEPS 3
#define POLISH_DAMPING 1e-12
#define AXIS_TOL 1e-9     /* |h_1 x u| below this: the wrist centre on axis 1 */
#define LINE_TOL 1e-7     /* rho / scale below this: S, E, W in line */
#define REACH_TOL 1e-9    /* relative: |W - S| this far out of the elbow's range is on its rim */
#define SRS_CHUNK 32

enum SrsLayout {
    S_SCALE = 0, S_H = 1, S_S = 13, S_E0 = 16, S_W0 = 19, S_CEE = 22, S_WAXES = 25, S_WR0 = 34,
    S_WOFF = 43, S_F4 = 46, S_WN = 55, S_ELINK = 58, SRS_SIZE = 61
};

INLINE void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

typedef struct { /* the elbow circle of a target (kinchain.ik.srs's SRS.circle) */
    double W[3], u[3], v[3], w[3], x, rho;
    int on_axis; /* the wrist centre on axis 1: v undefined (NaN) */
} Circle;

/* The circle of the wrist centre W = p + R c_ee of pose P (4x4): u = (W - S) / r, x = (a^2 -
 * b^2 + r^2) / (2 r), rho = sqrt(a^2 - x^2) (NaN beyond REACH_TOL of the rim, 0 within
 * LINE_TOL x scale of the line), v = the unit part of h_1 normal to u. */
INLINE void circle(const double *g, const double *P, Circle *C)
{
    const double *S = g + S_S, *E0 = g + S_E0, *W0 = g + S_W0, *ce = g + S_CEE, *h1 = g + S_H;
    const double scale = g[S_SCALE];
    double d[3], a2 = 0.0, b2 = 0.0;
    for (int i = 0; i < 3; i++) {
        C->W[i] = P[4 * i + 3] + (P[4 * i] * ce[0] + P[4 * i + 1] * ce[1] + P[4 * i + 2] * ce[2]);
        d[i] = C->W[i] - S[i];
        a2 += (E0[i] - S[i]) * (E0[i] - S[i]);
        b2 += (W0[i] - E0[i]) * (W0[i] - E0[i]);
    }
    const double r = sqrt(dot3(d, d)), rr = r > 0.0 ? r : 1.0;
    for (int i = 0; i < 3; i++) C->u[i] = d[i] / rr;
    C->x = (a2 - b2 + r * r) / (2 * rr);
    const double rho2 = a2 - C->x * C->x, reach = 2 * sqrt(a2) * REACH_TOL * scale;
    double rho = rho2 >= -reach ? sqrt(rho2 > 0.0 ? rho2 : 0.0) : NAN;
    C->rho = rho <= LINE_TOL * scale ? 0.0 : rho;
    const double uh = dot3(C->u, h1);
    double vv[3];
    for (int i = 0; i < 3; i++) vv[i] = h1[i] - uh * C->u[i];
    const double n = sqrt(dot3(vv, vv));
    C->on_axis = n <= AXIS_TOL;
    const double inv = C->on_axis ? NAN : 1.0 / n;
    for (int i = 0; i < 3; i++) C->v[i] = vv[i] * inv;
    const double vu = dot3(C->v, C->u); /* near axis 1, vv's rounding is not normal to u */
    for (int i = 0; i < 3; i++) C->v[i] -= vu * C->u[i];
    const double nv = sqrt(dot3(C->v, C->v));
    for (int i = 0; i < 3; i++) C->v[i] /= nv;
    cross3(C->u, C->v, C->w);
}

/* lanes: o = R(k, -t) a */
INLINE void turn_back(const double *k, const double *t, const V3 *a, V3 *o)
{
    V m;
    for (int b = 0; b < BRANCHES; b++) m[b] = -t[b];
    v3_rotate(k, m, a, o);
}

/* the sines S and cosines C of -t in every lane */
INLINE void sincos_back(const double *t, double *S, double *C)
{
    V m;
    for (int b = 0; b < BRANCHES; b++) m[b] = -t[b];
    sincos_lanes(m, S, C);
}

/* Lane b's wrist solution b & 1 of its arm branch q1..q4 (S, C: the sines and cosines of
 * -q1..-q4): q5, q6, q7 (offsets removed, wrapped). G = R_rel R0^T with R_rel = (R_1 R_2 R_3
 * R_4 F4)^T R_t, applied to w3 and to the wrist normal n: G x = F4^T R(h4, -q4) ... R(h1,
 * -q1) K x, K = R_t R0^T. */
INLINE void wrist7(const double *g, const double *P, V S[4], V C[4], double *const q[7])
{
    const double *h = g + S_H, *w1 = g + S_WAXES, *w2 = w1 + 3, *w3 = w1 + 6, *n = g + S_WN;
    const double *R0 = g + S_WR0, *F4 = g + S_F4;
    double K[9], Kw[3], Kn[3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            K[3 * i + j] = P[4 * i] * R0[3 * j] + P[4 * i + 1] * R0[3 * j + 1] +
                           P[4 * i + 2] * R0[3 * j + 2];
    for (int i = 0; i < 3; i++) {
        Kw[i] = K[3 * i] * w3[0] + K[3 * i + 1] * w3[1] + K[3 * i + 2] * w3[2];
        Kn[i] = K[3 * i] * n[0] + K[3 * i + 1] * n[1] + K[3 * i + 2] * n[2];
    }
    V3 a, c, Gw, Gn, W3;
    for (int pass = 0; pass < 2; pass++) { /* G w3, then G n */
        v3_set(&a, pass ? Kn : Kw);
        for (int j = 0; j < 4; j++) {
            v3_turn(h + 3 * j, S[j], C[j], &a, &c);
            a = c;
        }
        v3_tmul(F4, &a, pass ? &Gn : &Gw);
    }
    v3_set(&W3, w3);
    const double mw1[3] = {-w1[0], -w1[1], -w1[2]};
    /* solution 0: sp2's root 1, solution 1: root 0; where the roots are one, both root 0 */
    V root1, one;
    for (int b = 0; b < BRANCHES; b++) root1[b] = (b & 1) ? 0.0 : 2.0;
    sp2(mw1, w2, &Gw, &W3, root1, q[4], q[5], one);
    turn_back(w1, q[4], &Gn, &a);
    turn_back(w2, q[5], &a, &c);
    v3_set(&a, n);
    sp1(w3, &a, &c, q[6]);
    for (int b = 0; b < BRANCHES; b++)
        q[4][b] -= g[S_WOFF], q[5][b] -= g[S_WOFF + 1], q[6][b] -= g[S_WOFF + 2];
    wrap_mod(q[4]);
    wrap_mod(q[5]);
    wrap_mod(q[6]);
}

/* The raw branches q (8, 7) of pose P at arm angle psi on circle C (NaN where none). */
INLINE void raw_branches(const double *g, const double *P, const Circle *C, double psi,
                         double q[8][7])
{
    const double *h = g + S_H, *S = g + S_S, *E0 = g + S_E0, *W0 = g + S_W0;
    const double c = cos(psi), s = sin(psi);
    double E[3], ES[3], E0S[3], WE[3], f[3];
    for (int i = 0; i < 3; i++) {
        E[i] = S[i] + C->x * C->u[i] + C->rho * (c * C->v[i] + s * C->w[i]);
        ES[i] = E[i] - S[i], E0S[i] = E0[i] - S[i], WE[i] = C->W[i] - E[i];
        f[i] = W0[i] - E0[i];
    }
    V t[7], root1, one, S4[4], C4[4];
    V3 a, b3, G, F;
    const double mh1[3] = {-h[0], -h[1], -h[2]}, mh3[3] = {-h[6], -h[7], -h[8]};
    v3_set(&a, ES);
    v3_set(&b3, E0S);
    roots_of(4, root1);
    sp2(mh1, h + 3, &a, &b3, root1, t[0], t[1], one); /* R_1 R_2 (E_0 - S) = E - S */
    v3_set(&a, WE);
    sincos_back(t[0], S4[0], C4[0]);
    sincos_back(t[1], S4[1], C4[1]);
    v3_turn(h, S4[0], C4[0], &a, &b3);
    v3_turn(h + 3, S4[1], C4[1], &b3, &G); /* (R_1 R_2)^T (W - E) */
    v3_set(&F, f);
    roots_of(2, root1);
    sp2(mh3, h + 9, &G, &F, root1, t[2], t[3], one);
    if (C->rho == 0.0) { /* in line: joint 3 turns with joint 5 about one line; q3 = 0 */
        sp1(h + 9, &F, &G, t[3]);
        for (int b = 0; b < BRANCHES; b++) t[2][b] = (b & 2) ? NAN : 0.0;
    }
    sincos_back(t[2], S4[2], C4[2]);
    sincos_back(t[3], S4[3], C4[3]);
    double *const qs[7] = {t[0], t[1], t[2], t[3], t[4], t[5], t[6]};
    wrist7(g, P, S4, C4, qs);
    for (int b = 0; b < BRANCHES; b++)
        for (int j = 0; j < 7; j++) q[b][j] = t[j][b];
}

/* Up to POLISH_STEPS steps dq = J^T (J J^T + POLISH_DAMPING I)^-1 e on branch q while its
 * error is within POLISH but above EXACT / 1000; returns the final error. */
static double polish(const Chain *ch, double scale, const double *P, double *q, double err,
                     double *e, double *axes)
{
    const JacOptions opt = {.link = 7, .local = 0, .point = {0.0, 0.0, 0.0}};
    for (int step = 0; step < POLISH_STEPS && err > EXACT / 1000 && err <= POLISH; step++) {
        double J[42], T[16], dq[7];
        if (jacobian_lanes(ch, q, J, 1, &opt, axes, T)) return NAN;
        dls_step(J, 7, POLISH_DAMPING, e, dq);
        for (int c = 0; c < 7; c++) q[c] += dq[c];
        if (fk_lanes(ch, q, T, 1)) return NAN;
        err = scaled_error(T, P, scale, e);
    }
    return err;
}

typedef SrsJob Job;

/* target k: the 8 K branches, exact or NaN */
CLONES static void solve_target(const Job *J, ptrdiff_t k, double *axes)
{
    const double *g = J->g, *P = J->poses + 16 * k, scale = g[S_SCALE];
    Circle C;
    circle(g, P, &C);
    J->bad[k] = (Flag)(C.on_axis || C.rho == 0.0);
    for (int a = 0; a < J->K; a++) {
        double q[8][7], T[8][16], e[6];
        int finite[BRANCHES];
        raw_branches(g, P, &C, J->psi[(ptrdiff_t)J->K * k + a], q);
        for (int b = 0; b < BRANCHES; b++) {
            finite[b] = 1;
            for (int j = 0; j < 7; j++) finite[b] &= isfinite(q[b][j]) != 0;
            for (int j = 0; j < 7; j++) q[b][j] = finite[b] ? q[b][j] : 0.0;
        }
        fk_lanes(&J->chain, &q[0][0], &T[0][0], BRANCHES);
        double *out = J->q + 56 * ((ptrdiff_t)J->K * k + a);
        for (int b = 0; b < BRANCHES; b++) {
            double err = scaled_error(T[b], P, scale, e);
            if (finite[b]) err = polish(&J->chain, scale, P, q[b], err, e, axes);
            const int ok = finite[b] && err <= EXACT;
            for (int j = 0; j < 7; j++) out[7 * b + j] = ok ? q[b][j] : NAN;
        }
    }
}

static int solve_task(const void *job, ptrdiff_t task, void *scratch)
{
    const Job *J = job;
    const ptrdiff_t first = (ptrdiff_t)task * SRS_CHUNK;
    const ptrdiff_t last = first + SRS_CHUNK < J->N ? first + SRS_CHUNK : J->N;
    for (ptrdiff_t k = first; k < last; k++) solve_target(J, k, scratch);
    return 0;
}

#define AXES_BYTES (sizeof(double) * 6 * LANES * 7)

_Static_assert(BRANCHES == SRS_BRANCHES, "six_r_algebra.h and kinchain.h agree");
const ptrdiff_t SRS_GEOMETRY = SRS_SIZE;

int srs_batch(const SrsJob *J)
{
    if (J->N < SRS_PARALLEL_MIN) {
        double axes[6 * LANES * 7];
        for (ptrdiff_t k = 0; k < J->N; k++) solve_target(J, k, axes);
        return 0;
    }
    return parallel_run(J, (J->N + SRS_CHUNK - 1) / SRS_CHUNK, solve_task, AXES_BYTES, NULL,
                        kinchain_threads());
}

/* the arm angle of each configuration (kinchain.ik.srs's SRS.angle) */
void srs_arm_angle_batch(const Chain *ch, const double *g, const double *q, ptrdiff_t N,
                         double *psi)
{
    const double *S = g + S_S, *El = g + S_ELINK;
    for (ptrdiff_t k = 0; k < N; k++) {
        double F[8 * 16], e[3], ve[3];
        if (frames_lanes(ch, q + 7 * k, F, 1)) {
            psi[k] = NAN;
            continue;
        }
        const double *F3 = F + 3 * 16;
        Circle C;
        circle(g, F + 7 * 16, &C);
        for (int i = 0; i < 3; i++)
            e[i] = (F3[4 * i] * El[0] + F3[4 * i + 1] * El[1] + F3[4 * i + 2] * El[2]) +
                   F3[4 * i + 3] - S[i];
        const double eu = dot3(e, C.u);
        for (int i = 0; i < 3; i++) e[i] -= eu * C.u[i];
        cross3(C.v, e, ve); /* psi = atan2(u . (v x e), v . e) */
        psi[k] = C.rho > 0.0 ? atan2(dot3(ve, C.u), dot3(C.v, e)) : NAN;
    }
}

/* The layout of the geometry vector ({name: (offset, size)}), its size and the tolerances. */
static const LayoutField SRS_FIELDS[] = {
    {"scale", S_SCALE, 1}, {"h", S_H, 12}, {"S", S_S, 3}, {"E0", S_E0, 3},
    {"W0", S_W0, 3}, {"center_ee", S_CEE, 3}, {"wrist_axes", S_WAXES, 9},
    {"wrist_R0", S_WR0, 9}, {"wrist_offsets", S_WOFF, 3}, {"F4", S_F4, 9},
    {"wrist_normal", S_WN, 3}, {"E_link", S_ELINK, 3}};
static const IntConst SRS_INTS[] = {
    {"SRS_SIZE", SRS_SIZE}, {"SRS_MAX_ANGLES", SRS_MAX_ANGLES},
    {"SRS_POLISH_STEPS", POLISH_STEPS}};
static const RealConst SRS_REALS[] = {
    {"SRS_EXACT_TOL", EXACT}, {"SRS_POLISH_TOL", POLISH},
    {"SRS_POLISH_DAMPING", POLISH_DAMPING}, {"SRS_AXIS_TOL", AXIS_TOL},
    {"SRS_LINE_TOL", LINE_TOL}, {"SRS_REACH_TOL", REACH_TOL}};
const Constants SRS_CONSTANTS = {
    SRS_INTS, sizeof SRS_INTS / sizeof SRS_INTS[0], SRS_REALS,
    sizeof SRS_REALS / sizeof SRS_REALS[0], "SRS_LAYOUT", SRS_FIELDS,
    sizeof SRS_FIELDS / sizeof SRS_FIELDS[0]};
