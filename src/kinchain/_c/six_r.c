/* Closed-form IK of 6-joint arms, every branch, over batches: the C twin of the numpy
 * reference kinchain.ik.six_joint (the formulas, their conventions and the geometries are in
 * its docstrings; the tests hold this file to it).
 *
 * Per target: the raw branches of the geometry by Paden-Kahan subproblems 1-4 (IK-Geo's
 * forms; subproblems 5 and 6, a quartic, for a general arm before a spherical wrist and for
 * three parallel axes before skew axes 5, 6), both spherical-wrist solutions of each arm
 * branch (kinchain.ik.decoupled's wrist_angles); six_r_solve fits each revolute angle into
 * the limits nearest q0 (limits.h); then the FK of the 8 branches at once (the lanes of
 * chain.h), so the check is of the values returned; a branch within POLISH of its pose gets
 * up to POLISH_STEPS damped Newton steps, and one whose FK then misses by more than EXACT (x
 * the geometry's scale in metres, and rad) is NaN; six_r_solve flags those within the
 * tolerances (hits) and within the limits (inside).
 *
 * Geometry vector g (SIX_R_SIZE doubles, packed once at detection by kinchain.ik.six_joint.find):
 * the layout of the G_* offsets of six_r_algebra.h, exported as SIX_R_LAYOUT. Targets are
 * independent: batches of at least SIX_R_PARALLEL_MIN targets are shared among the cores
 * (parallel.h) in chunks of SIX_R_CHUNK.
 */
#include "kinchain.h"

#include "limits.h"
#include "pose_error.h"
#include "six_r_algebra.h"

/* The constants here and in six_r_algebra.h are exported to Python (SIX_R_CONSTANTS). */
#define EXACT 1e-9       /* a branch's FK within this x scale (m) and rad, else NaN */
#define POLISH 1e-6      /* a branch this close gets Newton steps */
#define POLISH_STEPS 3
#define POLISH_DAMPING 1e-12
#define SIX_R_CHUNK 32
#define SQRT8 2.8284271247461903 /* 2 sqrt(2) */

/* the rotation block of a 4x4 pose, row-major 3x3 */
INLINE void block(const double *T, double *R)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) R[3 * i + j] = T[4 * i + j];
}

/* ------------------------------------------------------------------ the checks */
/* error of pose T (4x4) against the target P: e = [p_P - p_T; R_T v], v the rotation vector
 * of R_T^T R_P (body_rotvec): position, and base-frame rotation vector of R_P R_T^T */
INLINE void pose_error(const double *T, const double *P, double *e)
{
    double v[3];
    body_rotvec(T, P, v);
    for (int i = 0; i < 3; i++) {
        e[i] = P[4 * i + 3] - T[4 * i + 3];
        e[3 + i] = T[4 * i] * v[0] + T[4 * i + 1] * v[1] + T[4 * i + 2] * v[2];
    }
}

/* |R^T R_t - I|_F = 2 sqrt(2) sin(theta / 2), theta the angle of R^T R_t (T, P 4x4): the
 * rotation error without a logarithm; a monotonic function of theta on [0, pi]. */
INLINE double rot_gap(const double *T, const double *P)
{
    double f = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const double m = T[i] * P[j] + T[4 + i] * P[4 + j] + T[8 + i] * P[8 + j];
            const double d = i == j ? m - 1.0 : m;
            f += d * d;
        }
    return sqrt(f);
}

/* the angle theta of a rot_gap */
INLINE double angle_of(double gap)
{
    const double s = gap / SQRT8;
    return 2.0 * asin(s < 1.0 ? s : 1.0);
}

/* rot_gap of an angle theta (rad); every rotation is within theta >= pi */
static double gap_of(double theta) { return theta >= PI_HI ? INFINITY : SQRT8 * sin(0.5 * theta); }

typedef struct { /* a branch's error: position / scale, and rot_gap */
    double p, r;
} Err;

INLINE Err error_of(const double *T, const double *P, double scale)
{
    double d = 0.0;
    for (int i = 0; i < 3; i++) d += (P[4 * i + 3] - T[4 * i + 3]) * (P[4 * i + 3] - T[4 * i + 3]);
    return (Err){sqrt(d) / scale, rot_gap(T, P)};
}

/* error within tol (scaled m, rad), its rot_gap gap */
INLINE int within(Err e, double tol, double gap) { return e.p <= tol && e.r <= gap; }

typedef struct { /* the thresholds of exact_branches, as rot_gap */
    double rough, polish, exact;
} Gaps;

/* rough: not exact to 1/1000 of EXACT, but within POLISH */
INLINE int rough(Err e, const Gaps *G)
{
    return !within(e, EXACT / 1000, G->rough) && within(e, POLISH, G->polish);
}

/* Up to POLISH_STEPS steps dq = J^T (J J^T + POLISH_DAMPING I)^-1 e on the rough branch q
 * (e: the position and base-frame rotation-vector errors), while rough; T its pose. Returns
 * the final error, T its pose. */
static Err polish(const Chain *ch, double scale, const double *P, double *q, Err err,
                  double *T, double *axes, const Gaps *G)
{
    const JacOptions opt = {.link = 6, .local = 0, .point = {0.0, 0.0, 0.0}};
    for (int step = 0; step < POLISH_STEPS && rough(err, G); step++) {
        double J[36], e[6], dq[6];
        if (jacobian_lanes(ch, q, J, 1, &opt, axes, T)) return (Err){NAN, NAN};
        pose_error(T, P, e);
        dls_step(J, 6, POLISH_DAMPING, e, dq);
        for (int c = 0; c < 6; c++) q[c] += dq[c];
        if (fk_lanes(ch, q, T, 1)) return (Err){NAN, NAN};
        err = error_of(T, P, scale);
    }
    return err;
}

typedef struct { /* one call, shared by all targets: SixRJob and its gaps */
    Chain chain;
    const double *g, *poses, *q0s, *lower, *upper, *revolute, *weights;
    ptrdiff_t N, q0_step, w_step; /* rows of q0s and weights: 6 per target, or 0 (shared) */
    double tol_p, tol_r;
    Gaps gaps;
    double gap_r; /* rot_gap of tol_r */
    int fit, only_hits;
    double *q;
    Flag *hits, *inside;
    double *errors; /* (N, 8, 2), or NULL */
    int64_t *count;
    double *pick, *pick_pe, *pick_re; /* the chosen answer (N, 6), its errors: or NULL */
    int64_t *status;                  /* (N,) */
} Job;

/* The position error ep (m) and the rot_gap er of the pose t against P. */
INLINE void pose_gap(const double *t, const double *P, double *ep, double *er)
{
    double d = 0.0;
    for (int i = 0; i < 3; i++) {
        const double e = P[4 * i + 3] - t[4 * i + 3];
        d += e * e;
    }
    *ep = sqrt(d);
    *er = rot_gap(t, P);
}

/* Of the 8 poses T against P: the position errors ep (m) and rot_gaps er. */
INLINE void errors_lanes(double T[8][16], const double *P, double *ep, double *er)
{
    for (int b = 0; b < BRANCHES; b++) pose_gap(T[b], P, &ep[b], &er[b]);
}

/* branch q (6,) fitted into the limits nearest q0 (limits.h), onto (6,) its values moved
 * onto the limits they lie within CLAMP_REACH beyond (NaN where none); returns whether it
 * lies within */
INLINE int fit(const Job *J, const double *q0, double *q, double *onto)
{
    int inside = 1;
    for (int j = 0; j < 6; j++) {
        int ok;
        q[j] = fit_value(q[j], q0[j], J->lower[j], J->upper[j], J->revolute[j] != 0.0, &ok,
                         &onto[j]);
        inside &= ok;
    }
    return inside;
}

/* The errors of the pose T against P on the axes of the weights w: with every axis weighted
 * (every), the position error (m) and the rot_gap; else the norms of the weighted components
 * of the position and of the base-frame rotation vector. */
INLINE void weighted_errors(const double *T, const double *P, const double *w, int every,
                            double *pe, double *re)
{
    if (every) {
        pose_gap(T, P, pe, re);
        return;
    }
    double v[3], p = 0.0, a2 = 0.0;
    body_rotvec(T, P, v);
    for (int a = 0; a < 3; a++) {
        const double d = T[4 * a + 3] - P[4 * a + 3];
        const double r = T[4 * a] * v[0] + T[4 * a + 1] * v[1] + T[4 * a + 2] * v[2];
        p += w[a] > 0.0 ? d * d : 0.0;
        a2 += w[3 + a] > 0.0 ? r * r : 0.0;
    }
    *pe = sqrt(p);
    *re = sqrt(a2);
}

/* The branches of target P into q (NaN where none): raw, then (when q0 is not NULL) fitted
 * into the limits nearest q0, with inside (8,) saying which lie within and onto their values
 * moved onto the limits (fit), then polished and kept where exact. Their poses into T (the FK of the values returned), their position
 * errors (m) into ep and rot_gaps into er. Fitting before the FK check checks the values
 * returned in one FK pass; a polished branch is fitted again (and its FK redone if that moved
 * it: a polish step that crossed a limit by more than its slack). */
INLINE void exact_branches(const Job *J, const double *P, const double *q0, double q[8][6],
                           int *inside, double onto[8][6], double T[8][16], double *axes,
                           double *ep, double *er)
{
    const double *g = J->g;
    double Rt[9];
    block(P, Rt);
    const int code = (int)g[G_CODE];
    if (code == THREE) three(g, P, Rt, q);
    else if (code == PARALLEL) parallel(g, P, Rt, q);
    else if (code == SPHERICAL_GENERAL) spherical_general(g, P, Rt, q);
    else if (code == THREE_SKEW) three_skew(g, P, Rt, q);
    else meeting(g, P, Rt, q);
    int finite[BRANCHES];
    for (int b = 0; b < BRANCHES; b++) {
        finite[b] = 1;
        for (int j = 0; j < 6; j++) finite[b] &= isfinite(q[b][j]) != 0;
        if (q0) inside[b] = finite[b] && fit(J, q0, q[b], onto[b]);
        for (int j = 0; j < 6; j++) q[b][j] = finite[b] ? q[b][j] : 0.0;
    }
    fk_lanes(&J->chain, &q[0][0], &T[0][0], BRANCHES);
    errors_lanes(T, P, ep, er);
    for (int b = 0; b < BRANCHES; b++) {
        Err err = {ep[b] / g[G_SCALE], er[b]};
        if (finite[b] && rough(err, &J->gaps)) {
            err = polish(&J->chain, g[G_SCALE], P, q[b], err, T[b], axes, &J->gaps);
            double before[6];
            memcpy(before, q[b], sizeof before);
            if (q0) inside[b] = fit(J, q0, q[b], onto[b]);
            if (q0 && memcmp(before, q[b], sizeof before) != 0) {
                if (fk_lanes(&J->chain, q[b], T[b], 1)) err = (Err){NAN, NAN};
                else err = error_of(T[b], P, g[G_SCALE]);
            }
            pose_gap(T[b], P, &ep[b], &er[b]); /* of the polished branch */
        }
        if (!(finite[b] && within(err, EXACT, J->gaps.exact)))
            for (int j = 0; j < 6; j++) q[b][j] = NAN;
    }
}

/* target k: its branches (fitted, flagged when J->fit) into the outputs */
CLONES static void solve_target(const Job *J, ptrdiff_t k, double *axes)
{
    const double *P = J->poses + 16 * k;
    double q[8][6], T[8][16], pe[BRANCHES], re[BRANCHES], onto[8][6];
    int inside[BRANCHES];
    const double *q0 = J->fit ? J->q0s + J->q0_step * k : NULL;
    exact_branches(J, P, q0, q, inside, onto, T, axes, pe, re);
    double *out = J->q + 48 * k;
    if (!J->fit) {
        memcpy(out, q, sizeof q);
        return;
    }
    const double *w = J->weights + J->w_step * k;
    const int every = w[0] > 0.0 && w[1] > 0.0 && w[2] > 0.0 && w[3] > 0.0 && w[4] > 0.0 &&
                      w[5] > 0.0;
    if (!every) /* some axes free: the norms of the constrained components (base frame) */
        for (int b = 0; b < BRANCHES; b++) weighted_errors(T[b], P, w, 0, &pe[b], &re[b]);
    for (int b = 0; b < BRANCHES; b++) { /* out of the limits by a rounding: tried on them */
        int tried = !inside[b] && isfinite(q[b][0]);
        for (int j = 0; j < 6; j++) tried &= !isnan(onto[b][j]);
        double Tc[16], pc, rc;
        if (!tried || fk_lanes(&J->chain, onto[b], Tc, 1)) continue;
        weighted_errors(Tc, P, w, every, &pc, &rc);
        if (pc <= J->tol_p && (every ? rc <= J->gap_r : rc <= J->tol_r)) {
            memcpy(q[b], onto[b], sizeof q[b]);
            inside[b] = 1, pe[b] = pc, re[b] = rc;
        }
    }
    int64_t count = 0;
    double rank_best = INFINITY;
    int pick = -1;
    for (int b = 0; b < BRANCHES; b++) {
        int finite = 1;
        for (int j = 0; j < 6; j++) finite &= isfinite(q[b][j]) != 0;
        const int turn = every ? re[b] <= J->gap_r : re[b] <= J->tol_r;
        const int hit = finite && pe[b] <= J->tol_p && turn;
        if (J->pick && finite) { /* the choice of method="analytic" (pose_error.h) */
            double d2 = 0.0;
            for (int j = 0; j < 6; j++) d2 += (q[b][j] - q0[j]) * (q[b][j] - q0[j]);
            const double rank = branch_rank(hit, inside[b], sqrt(d2));
            if (rank < rank_best) rank_best = rank, pick = b;
        }
        if (J->errors) {
            J->errors[16 * k + 2 * b] = finite ? pe[b] : NAN;
            J->errors[16 * k + 2 * b + 1] = finite ? (every ? angle_of(re[b]) : re[b]) : NAN;
        }
        const int in = inside[b] && finite && (hit || !J->only_hits);
        count += hit;
        if (J->hits) J->hits[8 * k + b] = (Flag)hit;
        J->inside[8 * k + b] = (Flag)in;
        for (int j = 0; j < 6; j++) out[6 * b + j] = hit || !J->only_hits ? q[b][j] : NAN;
    }
    J->count[k] = count;
    if (!J->pick) return;
    double *answer = J->pick + 6 * k;
    if (pick >= 0 && rank_best < 1.0) {
        memcpy(answer, q[pick], sizeof q[pick]);
        J->pick_pe[k] = pe[pick];
        J->pick_re[k] = every ? angle_of(re[pick]) : re[pick];
        J->status[k] = CONVERGED;
        return;
    }
    clamped_start(&J->chain, q0, J->lower, J->upper, P, w, answer, &J->pick_pe[k],
                  &J->pick_re[k]);
    J->status[k] = pick >= 0 && rank_best < 2.0 ? AT_LIMIT : UNREACHABLE;
}

static int solve_task(const void *job, ptrdiff_t task, void *scratch)
{
    const Job *J = job;
    const ptrdiff_t first = (ptrdiff_t)task * SIX_R_CHUNK;
    const ptrdiff_t last = first + SIX_R_CHUNK < J->N ? first + SIX_R_CHUNK : J->N;
    for (ptrdiff_t k = first; k < last; k++) solve_target(J, k, scratch);
    return 0;
}

#define AXES_BYTES (sizeof(double) * 6 * LANES * 6)

/* every target of the job, on the thread pool when the batch is large */
static int run(const Job *J)
{
    const ptrdiff_t tasks = (J->N + SIX_R_CHUNK - 1) / SIX_R_CHUNK;
    if (J->N < SIX_R_PARALLEL_MIN) {
        double axes[6 * LANES * 6];
        for (ptrdiff_t k = 0; k < J->N; k++) solve_target(J, k, axes);
        return 0;
    }
    return parallel_run(J, tasks, solve_task, AXES_BYTES, NULL, kinchain_threads());
}

_Static_assert(BRANCHES == SIX_R_BRANCHES, "six_r_algebra.h and kinchain.h agree");
const ptrdiff_t SIX_R_GEOMETRY = SIX_R_SIZE;
const int SIX_R_CODES = N_GEOMETRIES;

int six_r_check(const SixRJob *J, double *code)
{
    *code = J->g[G_CODE];
    return J->chain.n == 6 && *code >= 0 && *code < N_GEOMETRIES ? 0 : -1;
}

int six_r_batch(const SixRJob *in)
{
    const Job J = {
        .chain = in->chain, .g = in->g, .poses = in->poses, .q0s = in->q0s,
        .lower = in->lower, .upper = in->upper, .revolute = in->revolute,
        .weights = in->weights, .N = in->N, .q0_step = in->q0_step, .w_step = in->w_step,
        .tol_p = in->tol_p, .tol_r = in->tol_r,
        .gaps = {gap_of(EXACT / 1000), gap_of(POLISH), gap_of(EXACT)},
        .gap_r = in->fit ? gap_of(in->tol_r) : 0.0, .fit = in->fit,
        .only_hits = in->only_hits, .q = in->q, .hits = in->hits, .inside = in->inside,
        .errors = in->errors, .count = in->count, .pick = in->pick, .pick_pe = in->pick_pe,
        .pick_re = in->pick_re, .status = in->status};
    return run(&J);
}

/* The geometry codes, the layout of the geometry vector ({name: (offset, size)}), its size
 * and the tolerances. */
static const IntConst SIX_R_INTS[] = {
    {"SIX_R_MEETING", MEETING}, {"SIX_R_SLIDE", SLIDE}, {"SIX_R_PARALLEL", PARALLEL},
    {"SIX_R_THREE", THREE}, {"SIX_R_SPHERICAL_GENERAL", SPHERICAL_GENERAL},
    {"SIX_R_THREE_SKEW", THREE_SKEW}, {"SIX_R_SIZE", SIX_R_SIZE},
    {"SIX_R_BRANCHES", BRANCHES}, {"SIX_R_POLISH_STEPS", POLISH_STEPS},
    {"SP_NEWTON_STEPS", NEWTON_STEPS}};
static const RealConst SIX_R_REALS[] = {
    {"SIX_R_EXACT_TOL", EXACT}, {"SIX_R_POLISH_TOL", POLISH},
    {"SIX_R_POLISH_DAMPING", POLISH_DAMPING}, {"SIX_R_FREE_TOL", FREE},
    {"SP_TANGENT_TOL", TANGENT}, {"SP_LS_TOL", LS}, {"SP_IMAG_TOL", IMAG_TOL},
    {"SP_DUP_TOL", DUP_TOL}, {"SP_FLAT_TOL", FLAT_TOL}};
static const LayoutField SIX_R_FIELDS[] = {
    {"code", G_CODE, 1}, {"scale", G_SCALE, 1}, {"h", G_H, 18}, {"p", G_P, 18},
    {"o", G_O, 3}, {"c", G_C, 3}, {"center_ee", G_CEE, 3}, {"wrist_axes", G_WAXES, 9},
    {"wrist_R0", G_WR0, 9}, {"wrist_offsets", G_WOFF, 3}, {"F3", G_F3, 9},
    {"wrist_normal", G_WP, 3}, {"R0", G_R0, 9}, {"p6T", G_P6T, 3}, {"s3", G_S3, 1},
    {"s4", G_S4, 1}, {"v", G_V, 3}};
const Constants SIX_R_CONSTANTS = {
    SIX_R_INTS, sizeof SIX_R_INTS / sizeof SIX_R_INTS[0],
    SIX_R_REALS, sizeof SIX_R_REALS / sizeof SIX_R_REALS[0],
    "SIX_R_LAYOUT", SIX_R_FIELDS, sizeof SIX_R_FIELDS / sizeof SIX_R_FIELDS[0]};
