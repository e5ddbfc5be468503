/* The C API of the kernels of kinchain._ckernels: plain C, no Python.
 *
 * A kernel takes pointers to C-contiguous float64 data, sizes and structs, writes into
 * outputs its caller allocated, and returns a status: 0, KERNEL_NOT_FINITE (a non-finite
 * input that the kernel does not take) or KERNEL_NO_MEMORY (a thread's scratch could not be
 * allocated). Shapes and values the caller checks are named at each function. Large batches
 * run on the pool of parallel.h (the kernel decides from the batch size); the Python bindings
 * (py/) check and convert the arguments, allocate the outputs, release the GIL and raise.
 */
#ifndef KINCHAIN_H
#define KINCHAIN_H

#include <stddef.h>
#include <stdint.h>

#include "chain.h"
#include "parallel.h"

#define KERNEL_NOT_FINITE (-1)
#define KERNEL_NO_MEMORY (-2)

/* Why an IK solve stopped (ik.c, leg.c, branches.c, six_r.c); exported as IK_<NAME>. */
enum Status { CONVERGED, BUDGET, STALLED, AT_LIMIT, UNREACHABLE, TIMEOUT, NOT_ATTEMPTED,
              NO_PROGRESS, NO_BRANCH, N_STATUS };

/* rad or m: a closed-form branch's value this far beyond a joint limit is tried on it, and
 * kept there where the branch still reaches its target (limits.h); exported as CLAMP_REACH */
#define CLAMP_REACH 1e-6

/* A flag of a boolean output: one byte, 0 or 1 (numpy's bool). */
typedef unsigned char Flag;

/* A kernel family's constants, by the names the Python module shows them: integers, reals
 * and the layout {field: (offset, size)} of a packed vector (layout NULL: none). */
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
typedef struct {
    const IntConst *ints;
    size_t n_ints;
    const RealConst *reals;
    size_t n_reals;
    const char *layout;
    const LayoutField *fields;
    size_t n_fields;
} Constants;

/* ------------------------------------------------------------------ kinematics.c */
/* The batch of N configurations q (N, n) of chain ch into out (N, out_size): FK (4, 4),
 * FRAMES (n + 1, 4, 4) or JACOBIAN (6, n) with jac (NULL otherwise); of the end effector
 * (second_order.c): JACOBIAN_DOT (6, n) along joint velocities qd (N, n) (NULL otherwise),
 * HESSIAN (n, 6, n) and MANIPULABILITY_GRADIENT (n,). 0, KERNEL_NOT_FINITE (q or qd) or
 * KERNEL_NO_MEMORY. */
enum ChainKind { CHAIN_FK, CHAIN_FRAMES, CHAIN_JACOBIAN, CHAIN_JACOBIAN_DOT, CHAIN_HESSIAN,
                 CHAIN_MANIPULABILITY_GRADIENT };
int chain_batch(enum ChainKind kind, const Chain *ch, const JacOptions *jac, const double *q,
                const double *qd, ptrdiff_t N, double *out, ptrdiff_t out_size);

/* ------------------------------------------------------------------ second_order.c */
/* Scratch (doubles) of second_order_lanes for n joints. */
#define SECOND_ORDER_SCRATCH(n) (LANES * (25 * (n) + 36))
/* A second-order kind (above) of W <= LANES configurations q (W, n) (and qd (W, n) for
 * JACOBIAN_DOT) into out (W, out_size). 0, or -1 on a non-finite q or qd. */
int second_order_lanes(enum ChainKind kind, const Chain *ch, const double *q,
                       const double *qd, double *out, int W, double *scratch);

/* Per matrix of T (N, m, m), m >= 3, of its top-left 3x3 block R: out (N, 2) [max |R^T R - I|,
 * det R], rigid (m = 4): out (N, 3), also max |last row - e4|. Returns 1 if tol >= 0 and every
 * matrix passes (defects <= tol, det R > 0), else 0. */
int transform_defects(const double *T, ptrdiff_t N, ptrdiff_t m, int rigid, double tol,
                      double *out);

/* ------------------------------------------------------------------ closed_form.c */
/* Both branches of planar 2R arms (out (N, 2, 2)), of the lecture's quadruped leg (out
 * (N, 2, 3)), and both ZYZ Euler solutions of rotations R (N, 3, 3) (out (N, 2, 3)); reach
 * (N,) flags the reachable targets. */
void planar_2r_batch(const double *x, const double *y, double l1, double l2, ptrdiff_t N,
                     double *out, Flag *reach);
void quadruped_leg_batch(const double *p, double l1, double l2, double l3, double hip,
                         ptrdiff_t N, double *out, Flag *reach);
void euler_zyz_batch(const double *R, ptrdiff_t N, double *out);

/* ------------------------------------------------------------------ tree.c */
/* A tree's chains, from its packed vector `tparams` (kinchain.tree.pack):
 *   [K, dof, then per tip k: n_k, its n_k columns of q, its chain's params (24 + 38 n_k),
 *    then 0, or 1 and the tips as lanes: when K <= LANES and every chain has the same n
 *    joints of the same kinds, kinds (n), then lane-major tables with lane b = tip b (tip 0
 *    repeated on the lanes >= K): columns (n, LANES), offsets (n, LANES), fast section
 *    (n + 1, 12, LANES)]
 * Tip k's joint i is q[cols[k][i]]. */
#define TREE_MAX_TIPS 256
typedef struct {
    int tips, dof, widest; /* widest: the largest n_k */
    Chain chain[TREE_MAX_TIPS];
    const double *cols[TREE_MAX_TIPS];
    const double *lanes; /* the tips as lanes, or NULL */
} TreeModel;
/* t from tparams (len,): 0, or -1 if it is not a packed tree. */
int tree_unpack(const double *tparams, ptrdiff_t len, TreeModel *t);
/* Every tip's pose of N stances q (N, dof) into out (N, K, 4, 4). 0, KERNEL_NOT_FINITE or
 * KERNEL_NO_MEMORY. */
int tree_fk_batch(const TreeModel *t, const double *q, ptrdiff_t N, double *out);

/* ------------------------------------------------------------------ leg.c */
#define LEG_NC 36     /* numbers of a packed 3-joint leg (geometry.pack_leg) */
#define LEG_BRANCHES 4
/* The 4 branches (N, 4, 3) of leg (LEG_NC,) for foot targets p (N, 3). */
void leg_branches_batch(const double *leg, const double *p, ptrdiff_t N, double *out);
typedef struct {
    const TreeModel *tree; /* every tip a 3-joint leg */
    const double *legs;    /* (K, LEG_NC) */
    const double *targets; /* (N, K, 3), base frame */
    const double *q0;      /* (N, dof), or one row for all (q0_stride 0) */
    ptrdiff_t q0_stride;
    const double *lower, *upper; /* (dof,) */
    double tol;
    double *q;       /* (N, dof) */
    double *sols;    /* (N, K, 4, 3) */
    int64_t *status; /* (N, K) */
    double *pe;      /* (N, K) */
    ptrdiff_t N;
} LegsJob;
/* The whole solve of a tree's legs (leg.c). 0, KERNEL_NOT_FINITE (q0) or KERNEL_NO_MEMORY. */
int tree_legs_batch(const LegsJob *job);
extern const Constants LEG_CONSTANTS;

/* ------------------------------------------------------------------ branches.c */
#define CHECK_MAX_BRANCHES 64
#define CHECK_MAX_JOINTS 16 /* closed forms have at most 7 */
typedef struct {
    Chain chain; /* n <= CHECK_MAX_JOINTS */
    int B;       /* branches per target, 1..CHECK_MAX_BRANCHES */
    ptrdiff_t N; /* targets */
    const double *raw, *poses, *weights, *q0, *lower, *upper; /* (N,B,n) (N,4,4) (N,6) (N,n) */
    double tol_p, tol_r;
    double *sols;        /* (N, B, n) */
    Flag *hits, *inside; /* (N, B) */
    double *q, *pe, *re; /* (N, n), (N,), (N,) */
    int64_t *status;     /* (N,) */
} BranchCheck;
void check_branches_batch(const BranchCheck *job);

/* ------------------------------------------------------------------ ik.c */
#define IK_N_OPTS 8
#define IK_MAX_BUDGET 1e9 /* iterations per attempt and attempts per target */
typedef struct {
    int method;
    double eta, tol_p, tol_r;
    long max_iter;
    double gain;
    int use_posture;
    long patience;
} IKOptions;
/* The options o (IK_N_OPTS,) = [method, eta, tol_p, tol_r, max_iter, posture gain, use
 * posture, patience], each checked before it is cast: NULL, or what is invalid in them. */
const char *ik_options(const double *o, IKOptions *opt);
typedef struct { /* the problem, shared by all targets */
    Chain chain;
    ptrdiff_t N;  /* targets */
    const double *lower, *upper, *slo, *shi, *posture;
    double scale;     /* multiplier of the residual's position rows */
    double reach[4];  /* centre (3) and radius of a ball holding every reachable position */
    long first, last; /* attempts made by this call, 0 <= first <= last <= IK_MAX_BUDGET */
    IKOptions opt;
    uint64_t seed;
    const int64_t *streams; /* (N,): the stream number of each target's restarts; NULL: k */
    double deadline; /* seconds on the monotonic clock (Python's time.monotonic); 0: none */
    const int64_t *cancel; /* non-zero: stop now (read atomically, written by another thread) */
    const double *targets, *weights, *q0s;  /* (N, 4, 4), (N, 6), (N, n) */
    double *q_out, *pe_out, *re_out, *E_out; /* (N, n), (N,), (N,), (N,) */
    int64_t *st_out, *it_out;                /* (N,), (N,) */
} IKProblem;
/* Every target of P (ik.c). 0, or KERNEL_NO_MEMORY. */
int ik_solve_batch(const IKProblem *P);
/* Whether the N poses T (N, 4, 4) are finite, rigid within tol (orthonormal rotation blocks
 * with det > 0, last rows [0, 0, 0, 1]) and their translations within +-max_abs. */
int ik_targets_ok(const double *T, ptrdiff_t N, double tol, double max_abs);
/* out (N, 4, 4): T with its last rows exactly [0, 0, 0, 1]. */
void ik_targets_copy(const double *T, ptrdiff_t N, double *out);
extern const Constants IK_CONSTANTS;

/* ------------------------------------------------------------------ six_r.c */
#define SIX_R_PARALLEL_MIN 128 /* targets: ~200 us of work; waking the helpers costs 20-100 us */
extern const ptrdiff_t SIX_R_GEOMETRY; /* numbers of the geometry vector */
extern const int SIX_R_CODES;          /* geometry codes 0..SIX_R_CODES - 1 */
#define SIX_R_BRANCHES 8               /* branches per target */
typedef struct { /* one call, shared by all targets */
    Chain chain;
    const double *g, *poses, *q0s, *lower, *upper, *revolute, *weights;
    ptrdiff_t N, q0_step, w_step; /* rows of q0s and weights: 6 per target, or 0 (shared) */
    double tol_p, tol_r;
    int fit, only_hits; /* fit: six_r_solve (q0s, box, weights, tolerances), else branches */
    double *q;          /* (N, 8, 6) */
    Flag *hits, *inside; /* (N, 8); hits NULL with only_hits */
    double *errors;      /* (N, 8, 2), or NULL */
    int64_t *count;      /* (N,) */
    double *pick, *pick_pe, *pick_re; /* the chosen answer (N, 6), its errors: or NULL */
    int64_t *status;                  /* (N,) */
} SixRJob;
/* 0 if J's chain has 6 joints and its geometry's code is one of SIX_R_CODES, else -1; *code:
 * the code. */
int six_r_check(const SixRJob *J, double *code);
/* Every target of J. 0, or KERNEL_NO_MEMORY. */
int six_r_batch(const SixRJob *J);
extern const Constants SIX_R_CONSTANTS;

/* ------------------------------------------------------------------ srs.c */
#define SRS_PARALLEL_MIN 128 /* targets: ~0.3 ms of work; waking the helpers costs 20-100 us */
#define SRS_MAX_ANGLES 8     /* arm angles per target and call */
#define SRS_BRANCHES 8       /* branches per arm angle */
extern const ptrdiff_t SRS_GEOMETRY; /* numbers of the geometry vector */
typedef struct { /* one call, shared by all targets */
    Chain chain; /* 7 joints */
    const double *g, *poses, *psi; /* (SRS_GEOMETRY,), (N, 4, 4), (N, K) */
    ptrdiff_t N;
    int K;      /* arm angles per target, 1..SRS_MAX_ANGLES */
    double *q;  /* (N, 8 K, 7) */
    Flag *bad;  /* (N,) */
} SrsJob;
/* Every target's 8 K branches, exact or NaN. 0, or KERNEL_NO_MEMORY. */
int srs_batch(const SrsJob *J);
/* The arm angle psi (N,) of each configuration q (N, 7), NaN where undefined. */
void srs_arm_angle_batch(const Chain *ch, const double *g, const double *q, ptrdiff_t N,
                         double *psi);
extern const Constants SRS_CONSTANTS;

/* ------------------------------------------------------------------ search_1d.c */
#define S1D_PARALLEL_MIN 4 /* targets: each ~100 us of work */
#define S1D_BRANCHES 16    /* a 6R arm has at most 16 answers of a pose */
extern const ptrdiff_t S1D_GEOMETRY; /* numbers of the geometry vector */
/* 0 if the chain has 6 joints and the code of g is one of the searched geometries, else -1
 * with *code the code and lo, hi the codes allowed. */
int search_1d_check(const Chain *ch, const double *g, double *code, int *lo, int *hi);
/* Every branch (N, S1D_BRANCHES, 6) found of the poses (N, 4, 4), NaN-padded. 0, or
 * KERNEL_NO_MEMORY. */
int search_1d_batch(const double *g, const Chain *ch, const double *poses, ptrdiff_t N,
                    double *out);
extern const Constants SEARCH_1D_CONSTANTS;

#endif
