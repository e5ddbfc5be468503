/* The 1-D search of 6R arms with only axes 5, 6 meeting or only axes 2, 3 parallel, over
 * batches: the C twin of the numpy reference kinchain.ik.search_1d (the steps: grid, branch
 * continuation, brackets refined by regula falsi, near-zero minima probed, intervals where a
 * branch ends subdivided) and kinchain.ik.six_joint_1d (the two classes' errors by
 * subproblems 5 and 6, formulas and conventions in their docstrings; the tests hold this
 * file to them).
 *
 * Per target, one thread: the candidates (every joint of each zero found), up to
 * CANDIDATES, then each polished by Newton steps on the full pose, kept if its FK lies within
 * EXACT, merged (kinchain.ik.search_1d.finish): up to BRANCHES, NaN-padded.
 * Geometry vector g (S1D_SIZE doubles, packed by kinchain.ik.six_joint_1d.find): the L_*
 * offsets below, exported as SEARCH_1D_LAYOUT. Batches of at least S1D_PARALLEL_MIN targets
 * are shared among the cores (parallel.h), one target per task.
 */
#include "kinchain.h"

#include "pose_error.h"
#include "six_r_quartic.h"

/* exported to Python (SEARCH_1D_CONSTANTS) */
#define GRID 128          /* samples of the free joint over [-pi, pi) */
#define SPLITS 3          /* times an interval where a branch ends is subdivided */
#define SUB 8             /* into this many */
#define MATCH_TOL 0.5     /* rad: a slot continues as the nearest slot of the next sample */
#define REFINE_STEPS 10   /* regula falsi steps per bracket */
#define PROBE_RATIO 0.5   /* a minimum's parabola within this x |e| of 0 is probed */
#define PROBE_STEPS 6     /* parabolic steps per probed minimum */
#define PROBE_SWING 2.0   /* or a minimum's |e| within this x its larger change to a neighbour */
#define ISLAND_RATIO 2.0  /* a minimum of near^2 within this x its larger change: followed */
#define ISLAND_STEPS 6    /* samples per followed minimum of near^2 */
#define ISLAND_REACH 2.0  /* each twice as far as an arm of the minimum meets 0 */
#define CANDIDATES 64     /* per target, at most */
#define BRANCHES S1D_BRANCHES
#define EXACT 1e-9        /* a branch's FK within this x scale (m) and rad (six_r.c's EXACT) */
#define NEWTON_NEAR 1e-2  /* candidates this close (same units) get Newton steps */
#define S1D_NEWTON_STEPS 6
#define DAMPING 1e-12     /* of the Newton steps (six_r.c's POLISH_DAMPING) */
#define CLUSTER_TOL 1e-7  /* rad: branches this close on every joint are one */
#define SAME_TOL 1e-9     /* rad: candidates this close on every joint are one */
#define SLOTS 4

enum { TWO_INTERSECTING, TWO_PARALLEL };
enum Layout1D {
    L_CODE = 0, L_H = 1, L_P = 19, L_O = 37, L_R0 = 40, L_PT = 49, L_N = 52, L_COS56 = 55,
    L_S3 = 56, L_L23 = 57, L_SCALE = 58, S1D_SIZE = 59
};

typedef struct { /* the errors e and partial solutions P (k joints) of the slots at t, and
                   how near the subproblem is to more (trig_roots) */
    double t, e[SLOTS], P[SLOTS][4], near;
} Sample;

typedef struct { /* a target's data */
    const double *g;
    int k; /* joints per partial solution: 3 (q1-q3) or 4 (q2, th, q4, q6) */
    double w[3], Rh6[3], Rn6[3], x[3], R[9];
    double *out; /* CANDIDATES x 6 */
    int n;
} Target;

/* ------------------------------------------------------------------ vectors */
INLINE void cross3(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1], o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* R(k, t) v (Rodrigues) of c = cos t, s = sin t, into o (may alias v) */
INLINE void rot_cs(const double *k, double c, double s, const double *v, double *o)
{
    const double kv = dot3(k, v);
    double x[3];
    cross3(k, v, x);
    for (int i = 0; i < 3; i++) x[i] = v[i] * c + x[i] * s + k[i] * kv * (1.0 - c);
    o[0] = x[0], o[1] = x[1], o[2] = x[2];
}

/* R(k, t) v, into o (may alias v) */
INLINE void rot(const double *k, double t, const double *v, double *o)
{
    rot_cs(k, cos(t), sin(t), v, o);
}

/* R v, or R^T v (R row-major 3x3) */
INLINE void mat_vec(const double *R, const double *v, double *o, int transpose)
{
    for (int i = 0; i < 3; i++)
        o[i] = transpose ? R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2]
                         : R[3 * i] * v[0] + R[3 * i + 1] * v[1] + R[3 * i + 2] * v[2];
}

/* subproblem 1: t with R(k, t) p1 = p2 (subproblems.sp1) */
INLINE double sp1s(const double *k, const double *p1, const double *p2)
{
    double a[3], b[3], ab[3];
    cross3(k, p1, a);
    cross3(k, p2, b);
    cross3(a, b, ab);
    return atan2(dot3(k, ab), dot3(a, b));
}

INLINE void diff3(const double *a, const double *b, double *o)
{
    o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}

/* ------------------------------------------------------------------ the two classes */
/* axes 5, 6 meeting: subproblem 5 in (q1, q2, q3) at q4 = t, e = (R_04 h_5) . (R h_6) -
 * h_5 . h_6 (six_joint_1d.TwoIntersecting.errors) */
static void errors_meeting(const Target *T, double t, Sample *S)
{
    const double *g = T->g, *h = g + L_H, *p = g + L_P, *o = g + L_O;
    double p3[3], a[3], p0[3], p2[3], k1[3], mk2[3], hp0[3], mp2[3];
    const double ct = cos(t), st = sin(t);
    diff3(o, p + 9, a);
    rot_cs(h + 9, ct, st, a, p3);
    for (int i = 0; i < 3; i++) {
        p3[i] += p[9 + i] - p[6 + i];
        p0[i] = p[i] - p[3 + i], p2[i] = p[6 + i] - p[3 + i];
        k1[i] = -h[i], mk2[i] = -h[3 + i], hp0[i] = 2.0 * p0[i], mp2[i] = -2.0 * p2[i];
    }
    const double *k2 = h + 3, *k3 = h + 6, *W = T->w;
    const double d1 = dot3(k2, p2) - dot3(k2, p0);
    const double d2 = dot3(p2, p2) + dot3(p3, p3) - dot3(p0, p0) - dot3(W, W);
    const double *const hh[4] = {k2, mk2, hp0, mp2}, *const kk[4] = {k1, k3, k1, k3};
    const double *const pp[4] = {W, p3, W, p3};
    double r1[4], r3[4], h5[3];
    sp6_pair(hh, kk, pp, d1, d2, r1, r3, &S->near);
    rot_cs(h + 9, ct, st, h + 12, h5); /* R_4 h_5 */
    S->t = t;
    for (int s = 0; s < SLOTS; s++) {
        double x[3], y[3];
        const double c1 = cos(r1[s]), s1 = sin(r1[s]), c3 = cos(r3[s]), s3 = sin(r3[s]);
        rot_cs(k1, c1, s1, W, x);
        rot_cs(k3, c3, s3, p3, y);
        for (int i = 0; i < 3; i++) x[i] += p0[i], y[i] += p2[i];
        const double q2 = sp1s(k2, y, x);
        rot_cs(h + 6, c3, s3, h5, a);
        rot(h + 3, q2, a, a);
        rot_cs(h, c1, s1, a, a);
        const int ok = !isnan(r1[s]);
        S->e[s] = ok ? dot3(a, T->Rh6) - g[L_COS56] : NAN;
        S->P[s][0] = ok ? r1[s] : NAN, S->P[s][1] = ok ? q2 : NAN, S->P[s][2] = ok ? r3[s] : NAN;
    }
}

/* R_1^T R R_6^T v of (c1, s1) = (cos, sin) q1 and (c6, s6) of q6 */
INLINE void rest(const Target *T, double c1, double s1, double c6, double s6, const double *v,
                 double *o)
{
    const double *h = T->g + L_H;
    double a[3];
    rot_cs(h + 15, c6, -s6, v, a);
    mat_vec(T->R, a, o, 0);
    rot_cs(h, c1, -s1, o, o);
}

/* axes 2, 3 parallel: subproblem 6 in (q6, q4) at q1 = t, e = |v| - |p_3 - p_2|
 * (six_joint_1d.TwoParallel.errors) */
static void errors_parallel(const Target *T, double t, Sample *S)
{
    const double *g = T->g, *h = g + L_H, *p = g + L_P, *h2 = h + 3, *h4 = h + 9, *h5 = h + 12;
    double a[3], xr[3], b[3], m6[3], p56[3], p45[3], mh5[3], p41[3];
    const double ct = cos(t), st = sin(t);
    rot_cs(h, ct, st, h2, b);
    mat_vec(T->R, b, a, 1);
    rot_cs(h, ct, -st, T->x, xr);
    for (int i = 0; i < 3; i++) {
        m6[i] = -h[15 + i], mh5[i] = -h5[i];
        p56[i] = p[15 + i] - p[12 + i], p45[i] = p[12 + i] - p[9 + i], p41[i] = p[9 + i] - p[i];
    }
    diff3(xr, p41, b);
    const double d1 = dot3(b, h2);
    const double *const hh[4] = {a, h2, a, h2}, *const kk[4] = {m6, h4, m6, h4};
    const double *const pp[4] = {p56, p45, h5, mh5};
    double r6[4], r4[4];
    sp6_pair(hh, kk, pp, d1, 0.0, r6, r4, &S->near);
    S->t = t;
    for (int s = 0; s < SLOTS; s++) {
        double c[3], u[3], arm[3], v[3], p23[3];
        const double c4 = cos(r4[s]), s4 = sin(r4[s]), c6 = cos(r6[s]), s6 = sin(r6[s]);
        rot_cs(h4, c4, s4, h5, c);
        rest(T, ct, st, c6, s6, h5, u);
        const double th = sp1s(h2, c, u);
        rot_cs(h4, c4, s4, p45, arm);
        for (int i = 0; i < 3; i++) arm[i] += p[9 + i] - p[6 + i];
        rot(h2, th, arm, arm);
        rest(T, ct, st, c6, s6, p56, u);
        for (int i = 0; i < 3; i++) {
            v[i] = xr[i] - (p[3 + i] - p[i]) - arm[i] - u[i];
            p23[i] = p[6 + i] - p[3 + i];
        }
        const int ok = !isnan(r6[s]);
        S->e[s] = ok ? sqrt(dot3(v, v)) - g[L_L23] : NAN;
        S->P[s][0] = ok ? sp1s(h2, p23, v) : NAN, S->P[s][1] = ok ? th : NAN;
        S->P[s][2] = ok ? r4[s] : NAN, S->P[s][3] = ok ? r6[s] : NAN;
    }
}

/* the errors e(t) of every slot at t, by the class of the target */
INLINE void sample_errors(const Target *T, double t, Sample *S)
{
    if ((int)T->g[L_CODE] == TWO_PARALLEL) errors_parallel(T, t, S);
    else errors_meeting(T, t, S);
}

/* ------------------------------------------------------------------ the search */
/* the largest wrapped difference of two k-vectors of angles, inf where NaN */
INLINE double gap(const double *a, const double *b, int k)
{
    double d = 0.0;
    for (int j = 0; j < k; j++) {
        const double x = fabs(wrap1(a[j] - b[j]));
        if (isnan(x)) return INFINITY;
        d = x > d ? x : d;
    }
    return d;
}

/* the joints q (6) of partial solution P at t (six_joint_1d's complete) */
static void joints(const Target *T, double t, const double *P, double *q)
{
    const double *g = T->g, *h = g + L_H, *n = g + L_N;
    double a[3];
    if ((int)g[L_CODE] == TWO_PARALLEL) {
        rest(T, cos(t), sin(t), cos(P[3]), sin(P[3]), n, a);
        rot(h + 3, -P[1], a, a);
        rot(h + 9, -P[2], a, a);
        const double q5 = sp1s(h + 12, n, a);
        const double v[6] = {t, P[0], g[L_S3] * (P[1] - P[0]), P[2], q5, P[3]};
        memcpy(q, v, sizeof v);
        return;
    }
    double b[3];
    const double arm[4] = {P[0], P[1], P[2], t};
    memcpy(a, T->Rh6, sizeof a);
    memcpy(b, T->Rn6, sizeof b);
    for (int j = 0; j < 4; j++) rot(h + 3 * j, -arm[j], a, a), rot(h + 3 * j, -arm[j], b, b);
    const double q5 = sp1s(h + 12, h + 15, a);
    rot(h + 12, -q5, b, b);
    const double v[6] = {arm[0], arm[1], arm[2], arm[3], q5, sp1s(h + 15, n, b)};
    memcpy(q, v, sizeof v);
}

/* a candidate of target T, unless it is one already found (within SAME_TOL rad: the same
 * zero, found again on the interval past pi or by a probe) */
static void candidate(Target *T, double t, const double *P)
{
    double q[6];
    if (T->n >= CANDIDATES) return;
    joints(T, t, P, q);
    for (int c = 0; c < T->n; c++)
        if (gap(T->out + 6 * c, q, 6) <= SAME_TOL) return;
    memcpy(T->out + 6 * T->n++, q, sizeof q);
}

INLINE double sgn(double x) { return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : x == 0.0 ? 0.0 : NAN; }
INLINE int differ(double a, double b) { return !(sgn(a) == sgn(b)); } /* numpy's sign != */

/* the slot of S nearest guess within MATCH_TOL, or -1 */
static int nearest(const Sample *S, const double *guess, int k)
{
    int best = -1;
    double d = INFINITY;
    for (int s = 0; s < SLOTS; s++) {
        const double x = gap(S->P[s], guess, k);
        if (x < d) d = x, best = s;
    }
    return d <= MATCH_TOL ? best : -1;
}

/* guess = a + w wrap(b - a) */
INLINE void between(const double *a, const double *b, double w, int k, double *o)
{
    for (int j = 0; j < k; j++) o[j] = a[j] + w * wrap1(b[j] - a[j]);
}

/* regula falsi (Illinois) on the bracket, then its candidate (search_1d._refine) */
static void refine(Target *T, double lo, double hi, double e_lo, double e_hi, const double *P0,
                   const double *P1)
{
    const int k = T->k;
    double P_lo[4], P_hi[4], guess[4];
    memcpy(P_lo, P0, sizeof P_lo);
    memcpy(P_hi, P1, sizeof P_hi);
    int side = 0;
    for (int it = 0; it < REFINE_STEPS; it++) {
        const double den = e_hi - e_lo;
        double w = den != 0.0 ? -e_lo / den : 0.5;
        w = w < 0.0 ? 0.0 : w > 1.0 ? 1.0 : w;
        const double t = lo + w * (hi - lo);
        between(P_lo, P_hi, w, k, guess);
        Sample S;
        sample_errors(T, t, &S);
        const int s = nearest(&S, guess, k);
        if (s < 0) continue;
        const double e = S.e[s];
        if (!differ(e, e_lo)) {
            if (side < 0) e_hi *= 0.5;
            lo = t, e_lo = e, side = -1;
            memcpy(P_lo, S.P[s], sizeof P_lo);
        } else {
            if (side > 0) e_lo *= 0.5;
            hi = t, e_hi = e, side = 1;
            memcpy(P_hi, S.P[s], sizeof P_hi);
        }
    }
    if (side > 0) candidate(T, hi, P_hi);
    else candidate(T, lo, P_lo);
}

/* a near-zero minimum of |e| at slot s of sample g (its neighbours: slot sp of g - 1, slot
 * sn of g + 1), probed by successive parabolic interpolation (search_1d._minima, _probe) */
static void probe(Target *T, const Sample *S, int g, int s, int sp, int sn)
{
    const int k = T->k;
    const double e_m = S[g - 1].e[sp], e_0 = S[g].e[s], e_p = S[g + 1].e[sn];
    if (differ(e_m, e_0) || differ(e_p, e_0)) return;
    if (!(fabs(e_0) <= fabs(e_m) && fabs(e_0) <= fabs(e_p))) return;
    { /* the parabola e_0 + b x + a x^2 through the samples: near 0 at its vertex? */
        const double dm = S[g - 1].t - S[g].t, dp = S[g + 1].t - S[g].t;
        const double sm = (e_m - e_0) / dm, sq = (e_p - e_0) / dp, a = (sm - sq) / (dm - dp);
        const double b = sm - a * dm, vertex = e_0 - b * b / (4 * a);
        const double dm_e = fabs(e_m - e_0), dp_e = fabs(e_p - e_0);
        const double swing = dm_e > dp_e ? dm_e : dp_e;
        if (!(a != 0.0 && (differ(vertex, e_0) || fabs(vertex) <= PROBE_RATIO * fabs(e_0) ||
                           fabs(e_0) <= PROBE_SWING * swing)))
            return;
    }
    double tm = S[g - 1].t, em = e_m, t0 = S[g].t, e0 = e_0, tp = S[g + 1].t, ep = e_p;
    double Pm[4], P0[4], Pp[4], guess[4];
    memcpy(Pm, S[g - 1].P[sp], sizeof Pm);
    memcpy(P0, S[g].P[s], sizeof P0);
    memcpy(Pp, S[g + 1].P[sn], sizeof Pp);
    for (int it = 0; it < PROBE_STEPS; it++) {
        const double u = (t0 - tm) * (e0 - ep), w = (t0 - tp) * (e0 - em), den = u - w;
        if (den == 0.0) break;
        double tv = t0 - 0.5 * ((t0 - tm) * u - (t0 - tp) * w) / den;
        const double lo = tm < tp ? tm : tp, hi = tm < tp ? tp : tm;
        tv = tv < lo ? lo : tv > hi ? hi : tv;
        const int right = tv > t0;
        const double t_side = right ? tp : tm, e_side = right ? ep : em;
        const double *P_side = right ? Pp : Pm;
        const double span = t_side != t0 ? t_side - t0 : 1.0;
        double frac = (tv - t0) / span;
        frac = frac < 0.0 ? 0.0 : frac > 1.0 ? 1.0 : frac;
        between(P0, P_side, frac, k, guess);
        Sample V;
        sample_errors(T, tv, &V);
        const int v = nearest(&V, guess, k);
        if (v < 0) break;
        const double ev = V.e[v];
        if (differ(ev, e0)) { /* two zeros: either side of the vertex */
            refine(T, t0, tv, e0, ev, P0, V.P[v]);
            refine(T, tv, t_side, ev, e_side, V.P[v], P_side);
            return;
        }
        if (fabs(ev) < fabs(e0)) { /* the new middle; the old one bounds the other side */
            if (right) tm = t0, em = e0, memcpy(Pm, P0, sizeof Pm);
            else tp = t0, ep = e0, memcpy(Pp, P0, sizeof Pp);
            t0 = tv, e0 = ev;
            memcpy(P0, V.P[v], sizeof P0);
        } else if (right) {
            tp = tv, ep = ev, memcpy(Pp, V.P[v], sizeof Pp);
        } else {
            tm = tv, em = ev, memcpy(Pm, V.P[v], sizeof Pm);
        }
    }
    candidate(T, t0, P0); /* a tangency: Newton's steps decide */
}

/* branches that end (or begin) at a sample with both signs of e among them: two join
 * between the samples, and a zero lies on the way (search_1d._pairs) */
INLINE int joined(const int *end, const double *e)
{
    int pos = 0, neg = 0;
    for (int s = 0; s < SLOTS; s++) pos |= end[s] && e[s] > 0, neg |= end[s] && e[s] < 0;
    return pos && neg;
}

static void scan(Target *T, const double *ts, int K, int depth);

/* the samples (SUB + 5) of the interval [a, b] cut in SUB, one cut beyond each end and two
 * (search_1d._subdivided); the outermost replaced by before and after where given (else NAN) */
static void cut(double a, double b, double before, double after, double *sub)
{
    const double step = (b - a) / SUB;
    for (int i = 0; i < SUB + 5; i++) sub[i] = a + step * (i - 2);
    if (!isnan(before)) sub[0] = before;
    if (!isnan(after)) sub[SUB + 4] = after;
}

INLINE int slots(const Sample *S)
{
    int c = 0;
    for (int s = 0; s < SLOTS; s++) c += !isnan(S->e[s]);
    return c;
}

/* a local minimum of g = near^2 at sample j, the count of slots the same at j and both
 * neighbours, followed by up to ISLAND_STEPS samples past where an arm of its "V" meets 0,
 * bracketing the minimum, until one has another count of slots: then the bracket cut in
 * SUB, the sample nearest the one found replaced by it, scanned one level deeper
 * (search_1d._islands) */
static void island(Target *T, const Sample *S, int j, int depth)
{
    const int c0 = slots(&S[j]);
    if (slots(&S[j - 1]) != c0 || slots(&S[j + 1]) != c0) return;
    double tm = S[j - 1].t, t0 = S[j].t, tp = S[j + 1].t;
    double gm = S[j - 1].near * S[j - 1].near, g0 = S[j].near * S[j].near;
    double gp = S[j + 1].near * S[j + 1].near;
    if (!isfinite(gm + g0 + gp) || !(g0 <= gm && g0 <= gp)) return;
    const double swing = gm - g0 > gp - g0 ? gm - g0 : gp - g0;
    if (!(g0 <= ISLAND_RATIO * swing)) return;
    for (int it = 0; it < ISLAND_STEPS; it++) {
        double x;
        if (gp < gm) { /* the minimum lies on the side of the lower neighbour */
            x = t0 + ISLAND_REACH * (t0 - tm) * g0 / (gm - g0); /* past the left arm's zero */
            x = isnan(x) || x > tp ? tp : x;
            const double lo = t0 + 0.05 * (tp - t0), hi = tp - 0.05 * (tp - t0);
            x = x < lo ? lo : x > hi ? hi : x;
        } else {
            x = t0 - ISLAND_REACH * (tp - t0) * g0 / (gp - g0); /* past the right arm's zero */
            x = isnan(x) || x < tm ? tm : x;
            const double lo = tm + 0.05 * (t0 - tm), hi = t0 - 0.05 * (t0 - tm);
            x = x < lo ? lo : x > hi ? hi : x;
        }
        Sample X;
        sample_errors(T, x, &X);
        if (slots(&X) != c0) {
            double sub[SUB + 5];
            cut(tm, tp, NAN, NAN, sub);
            const double step = (tp - tm) / SUB;
            int i = (int)nearbyint((x - tm) / step);
            i = i < 1 ? 1 : i > SUB - 1 ? SUB - 1 : i;
            sub[i + 2] = x;
            scan(T, sub, SUB + 5, depth + 1);
            return;
        }
        const double gx = X.near * X.near;
        const int up = x > t0;
        if (gx < g0) { /* the new middle, the old one its bound on that side */
            if (up) tm = t0, gm = g0;
            else tp = t0, gp = g0;
            t0 = x, g0 = gx;
        } else if (up) {
            tp = x, gp = gx;
        } else {
            tm = x, gm = gx;
        }
    }
}

/* one pass over the K samples ts (search_1d._scan): brackets refined, minima probed,
 * intervals where a branch ends subdivided (at depth SPLITS: the ends' samples are
 * candidates), islands of new branches followed; below the top, the first and last two
 * intervals lie outside the interval subdivided: their sign changes count, but their
 * branch ends are another interval's */
static void scan(Target *T, const double *ts, int K, int depth)
{
    const int k = T->k;
    Sample S[GRID + 2];
    int nxt[GRID + 2][SLOTS], linked[GRID + 2][SLOTS], prev[GRID + 2][SLOTS];
    for (int j = 0; j < K; j++) sample_errors(T, ts[j], &S[j]);
    for (int j = 0; j < K; j++)
        for (int s = 0; s < SLOTS; s++) prev[j][s] = -1, linked[j][s] = 0, nxt[j][s] = 0;
    for (int j = 0; j + 1 < K; j++) {
        for (int s = 0; s < SLOTS; s++) {
            double d1 = INFINITY, d2 = INFINITY;
            int r1 = 0;
            for (int r = 0; r < SLOTS; r++) { /* numpy's argsort: the first of equals */
                const double d = gap(S[j].P[s], S[j + 1].P[r], k);
                if (d < d1) d2 = d1, d1 = d, r1 = r;
                else if (d < d2) d2 = d;
            }
            nxt[j][s] = r1;
            linked[j][s] = d1 <= MATCH_TOL && d2 > 2 * d1;
            if (linked[j][s]) prev[j + 1][r1] = s;
        }
    }
    const int pad = depth > 0 ? 2 : 0; /* intervals each side whose ends are another's */
    for (int j = 0; j + 1 < K; j++) {
        for (int s = 0; s < SLOTS; s++) {
            const int r = nxt[j][s];
            if (linked[j][s] && differ(S[j].e[s], S[j + 1].e[r]))
                refine(T, S[j].t, S[j + 1].t, S[j].e[s], S[j + 1].e[r], S[j].P[s], S[j + 1].P[r]);
        }
        if (j < pad || j + 1 + pad >= K) continue;
        int end[SLOTS], begin[SLOTS], broken = 0;
        for (int s = 0; s < SLOTS; s++) {
            end[s] = !isnan(S[j].e[s]) && !linked[j][s];
            begin[s] = !isnan(S[j + 1].e[s]) && prev[j + 1][s] < 0;
            broken |= end[s] || begin[s];
        }
        if (!broken) continue;
        if (depth < SPLITS) {
            double sub[SUB + 5];
            cut(S[j].t, S[j + 1].t, j >= 1 ? S[j - 1].t : NAN, j + 2 < K ? S[j + 2].t : NAN,
                sub);
            scan(T, sub, SUB + 5, depth + 1);
            continue;
        }
        if (joined(end, S[j].e))
            for (int s = 0; s < SLOTS; s++)
                if (end[s]) candidate(T, S[j].t, S[j].P[s]);
        if (joined(begin, S[j + 1].e))
            for (int s = 0; s < SLOTS; s++)
                if (begin[s]) candidate(T, S[j + 1].t, S[j + 1].P[s]);
    }
    for (int j = 1; j + 1 < K; j++)
        for (int s = 0; s < SLOTS; s++)
            if (linked[j][s] && prev[j][s] >= 0) probe(T, S, j, s, prev[j][s], nxt[j][s]);
    if (depth < SPLITS)
        for (int j = 1; j + 1 < K; j++) island(T, S, j, depth);
}

/* ------------------------------------------------------------------ polish and merge */
/* Up to S1D_NEWTON_STEPS damped steps dq = J^T (J J^T + DAMPING I)^-1 e on q while its error lies
 * in (EXACT / 1000, NEWTON_NEAR]; its final error (six_joint._exact) */
static double newton(const Chain *ch, double scale, const double *P, double *q, double *axes)
{
    const JacOptions opt = {.link = 6, .local = 0, .point = {0.0, 0.0, 0.0}};
    double T[16], e[6];
    if (fk_lanes(ch, q, T, 1)) return NAN;
    double err = scaled_error(T, P, scale, e);
    for (int step = 0; step < S1D_NEWTON_STEPS && err > EXACT / 1000 && err <= NEWTON_NEAR; step++) {
        double J[36], dq[6];
        if (jacobian_lanes(ch, q, J, 1, &opt, axes, T)) return NAN;
        dls_step(J, 6, DAMPING, e, dq);
        for (int c = 0; c < 6; c++) q[c] += dq[c];
        if (fk_lanes(ch, q, T, 1)) return NAN;
        err = scaled_error(T, P, scale, e);
    }
    return err;
}

/* the candidates of target T (wrapped), polished, those within EXACT kept, and of those
 * within CLUSTER_TOL of an earlier one only the first: into out (BRANCHES x 6, NaN-padded;
 * search_1d.finish) */
static void branches_of(Target *T, const Chain *ch, const double *P, double *out)
{
    double axes[6 * LANES * 6];
    int exact[CANDIDATES], kept = 0;
    for (int c = 0; c < 6 * BRANCHES; c++) out[c] = NAN;
    for (int c = 0; c < T->n; c++) {
        double *q = T->out + 6 * c;
        for (int j = 0; j < 6; j++) q[j] = wrap1(q[j]);
        exact[c] = newton(ch, T->g[L_SCALE], P, q, axes) <= EXACT;
        int first = exact[c];
        for (int d = 0; d < c && first; d++)
            first = !(exact[d] && gap(T->out + 6 * d, q, 6) <= CLUSTER_TOL);
        if (first && kept < BRANCHES) memcpy(out + 6 * kept++, q, 6 * sizeof(double));
    }
}

/* ------------------------------------------------------------------ batches */
typedef struct {
    const double *g, *poses;
    Chain chain;
    ptrdiff_t N;
    double *out;
} Job;

/* target i: its data, then the search from [-pi, pi + step] (the minima at -pi have
 * neighbours; the interval past pi repeats the first, and its zeros are merged) */
static void solve_target(const Job *J, ptrdiff_t i)
{
    const double *g = J->g, *P = J->poses + 16 * i, *R0 = g + L_R0, *pT = g + L_PT;
    double cand[6 * CANDIDATES];
    Target T = {.g = g, .k = (int)g[L_CODE] == TWO_PARALLEL ? 4 : 3, .out = cand, .n = 0};
    for (int r = 0; r < 3; r++) /* R = R_t R0^T */
        for (int c = 0; c < 3; c++)
            T.R[3 * r + c] = P[4 * r] * R0[3 * c] + P[4 * r + 1] * R0[3 * c + 1] +
                             P[4 * r + 2] * R0[3 * c + 2];
    double Rp[3];
    mat_vec(T.R, pT, Rp, 0);
    const double *h = g + L_H, *p = g + L_P;
    for (int r = 0; r < 3; r++) {
        T.w[r] = P[4 * r + 3] - Rp[r] - p[r];
        T.x[r] = T.w[r];
    }
    mat_vec(T.R, h + 15, T.Rh6, 0);
    mat_vec(T.R, g + L_N, T.Rn6, 0);
    const double step = 2 * PI_HI / GRID;
    double ts[GRID + 2];
    for (int j = 0; j < GRID + 2; j++) ts[j] = -PI_HI + step * j;
    scan(&T, ts, GRID + 2, 0);
    branches_of(&T, &J->chain, P, J->out + 6 * BRANCHES * i);
}

static int solve_task(const void *job, ptrdiff_t task, void *scratch)
{
    (void)scratch;
    solve_target(job, (ptrdiff_t)task);
    return 0;
}

const ptrdiff_t S1D_GEOMETRY = S1D_SIZE;

int search_1d_check(const Chain *ch, const double *g, double *code, int *lo, int *hi)
{
    *code = g[L_CODE];
    *lo = TWO_INTERSECTING;
    *hi = TWO_PARALLEL;
    const int c = (int)g[L_CODE];
    return ch->n == 6 && (c == TWO_INTERSECTING || c == TWO_PARALLEL) ? 0 : -1;
}

int search_1d_batch(const double *g, const Chain *ch, const double *poses, ptrdiff_t N,
                    double *out)
{
    const Job J = {.g = g, .poses = poses, .chain = *ch, .N = N, .out = out};
    if (J.N < S1D_PARALLEL_MIN) {
        for (ptrdiff_t i = 0; i < J.N; i++) solve_target(&J, i);
        return 0;
    }
    return parallel_run(&J, J.N, solve_task, 0, NULL, kinchain_threads());
}

static const IntConst S1D_INTS[] = {
    {"SEARCH_1D_INTERSECTING", TWO_INTERSECTING}, {"SEARCH_1D_PARALLEL", TWO_PARALLEL},
    {"SEARCH_1D_SIZE", S1D_SIZE}, {"SEARCH_1D_GRID", GRID}, {"SEARCH_1D_SPLITS", SPLITS},
    {"SEARCH_1D_SUB", SUB}, {"SEARCH_1D_REFINE_STEPS", REFINE_STEPS},
    {"SEARCH_1D_PROBE_STEPS", PROBE_STEPS}, {"SEARCH_1D_CANDIDATES", CANDIDATES},
    {"SEARCH_1D_ISLAND_STEPS", ISLAND_STEPS},
    {"SEARCH_1D_BRANCHES", BRANCHES}, {"SEARCH_1D_NEWTON_STEPS", S1D_NEWTON_STEPS}};
static const RealConst S1D_REALS[] = {
    {"SEARCH_1D_MATCH_TOL", MATCH_TOL}, {"SEARCH_1D_PROBE_RATIO", PROBE_RATIO},
    {"SEARCH_1D_PROBE_SWING", PROBE_SWING}, {"SEARCH_1D_ISLAND_RATIO", ISLAND_RATIO},
    {"SEARCH_1D_ISLAND_REACH", ISLAND_REACH},
    {"SEARCH_1D_EXACT_TOL", EXACT}, {"SEARCH_1D_NEWTON_NEAR", NEWTON_NEAR},
    {"SEARCH_1D_DAMPING", DAMPING}, {"SEARCH_1D_CLUSTER_TOL", CLUSTER_TOL}};
static const LayoutField S1D_FIELDS[] = {
    {"code", L_CODE, 1}, {"h", L_H, 18}, {"p", L_P, 18}, {"o", L_O, 3}, {"R0", L_R0, 9},
    {"pT", L_PT, 3}, {"n", L_N, 3}, {"cos56", L_COS56, 1}, {"s3", L_S3, 1},
    {"l23", L_L23, 1}, {"scale", L_SCALE, 1}};
const Constants SEARCH_1D_CONSTANTS = {
    S1D_INTS, sizeof S1D_INTS / sizeof S1D_INTS[0], S1D_REALS,
    sizeof S1D_REALS / sizeof S1D_REALS[0], "SEARCH_1D_LAYOUT", S1D_FIELDS,
    sizeof S1D_FIELDS / sizeof S1D_FIELDS[0]};
