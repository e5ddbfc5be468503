"""The contract of the C kernels, kinchain._ckernels: every function and constant the module
registers, its signature and its meaning (tests/test_ckernels_contract.py holds this file to
the compiled module). Sources in ``src/kinchain/_c``: the plain-C kernels and, in ``py/``,
their Python bindings; :mod:`kinchain._backend` is the one module that imports them.

Conventions of every function (arguments positional):

- ``params``: the packed chain of :func:`kinchain.chain.pack`, a read-only C-contiguous
  float64 vector of length ``24 + 38 n`` (``NJ`` = 26 numbers per joint, then a fast section
  of one 3x4 transform per joint); else a TypeError or ValueError.
- ``tparams``: a tree packed by :func:`kinchain.tree.pack`, ``[K, dof, then per tip: n, its n
  columns of q, its chain's params]`` (at most ``TREE_MAX_TIPS`` tips).
- Array arguments are C-contiguous, aligned, native float64 arrays of the shapes named (N:
  any size), else a TypeError naming the argument and the shape; ``fk``, ``frames``,
  ``jacobian``, ``jacobian_dot``, ``hessian``, ``manipulability_gradient`` and ``tree_fk``
  instead return None for joint values they do not take (not a
  finite, C-contiguous, native float64 array of shape (..., n) with at most
  ``MAX_JOINT_DIMS`` dimensions): the caller converts or explains.
- Units: m and rad; poses are 4x4 homogeneous transforms in the base frame.
- Batches of at least 2048 items (configurations, targets, matrices) run without the GIL;
  large batches use every thread (``threads()``): fk, frames, jacobian, the second-order
  kernels, tree_fk, tree_legs from 2048 items, check_branches from 512 targets, ik_solve
  from 8, six_r_* and srs_branches from 128 (without the GIL from there), search_1d_branches
  from 4 (likewise).
  ik_solve always runs without the GIL (its cancel flag is set by another thread).
"""

import numpy as np

LANES: int  # configurations evaluated at once by the SIMD kernels
NJ: int  # numbers per joint in params
MAX_JOINT_DIMS: int  # of joint values q (..., n): NPY_MAXDIMS - 2
CLAMP_REACH: float  # a closed-form branch's value this far beyond a limit is tried on it

def fk(params: np.ndarray, q: object, out: np.ndarray = ..., /) -> np.ndarray | None:
    """The end-effector poses (..., 4, 4) of q (..., n); with out (a writeable C-contiguous
    float64 array of the result's shape, else a ValueError) written into it and returned."""

def frames(params: np.ndarray, q: object, /) -> np.ndarray | None:
    """Every frame's pose (..., n + 1, 4, 4) of q (..., n), the base's first."""

def jacobian(
    params: np.ndarray,
    q: object,
    link: int = ...,
    point: np.ndarray = ...,
    local: bool = ...,
    /,
) -> np.ndarray | None:
    """The geometric Jacobian (..., 6, n), rows [v; omega], of the point (3,) (default the
    origin) of frame link (0..n, default n: the end effector), in the base frame or, local,
    in the link's."""

def jacobian_dot(params: np.ndarray, q: object, qd: object, /) -> np.ndarray | None:
    """The time derivative (..., 6, n) of the end effector's jacobian(params, q) along joint
    velocities qd (..., n) (of q's shape: else None, like a non-finite qd)."""

def hessian(params: np.ndarray, q: object, /) -> np.ndarray | None:
    """H (..., n, 6, n), H[..., k, :, :] = d jacobian(params, q) / d q_k (the end effector's,
    base frame); jacobian_dot(params, q, qd) = sum_k H[k] qd_k."""

def manipulability_gradient(params: np.ndarray, q: object, /) -> np.ndarray | None:
    """The gradient (..., n) of Yoshikawa's m = sqrt(det(J J^T)) (J^T J for n < 6) of the end
    effector's Jacobian: m <pinv(J)^T, H[k]>; 0 where an LDL^T pivot of J J^T (J^T J) is at
    most 1e-14 times its largest diagonal entry (a singularity, where m is 0 and not
    differentiable)."""

def rotation_defects(T: np.ndarray, tol: float = ..., /) -> np.ndarray | None:
    """Per matrix of T (N, m, m), m >= 3, of its top-left 3x3 block R: (N, 2) [max |R^T R -
    I|, det R]; with tol, None if every block passes (defect <= tol, det R > 0)."""

def rigid_defects(T: np.ndarray, tol: float = ..., /) -> np.ndarray | None:
    """Per transform of T (N, 4, 4): (N, 3), the rotation defects and max |last row - e4|;
    with tol, None if every transform passes."""

def threads() -> int:
    """Threads of large batches: KINCHAIN_NUM_THREADS or OMP_NUM_THREADS, else the
    processors online (or what set_threads set)."""

def set_threads(n: int, /) -> None:
    """Use n threads (1..256, else a ValueError) from now on."""

def planar_2r(
    x: np.ndarray, y: np.ndarray, l1: float, l2: float, /
) -> tuple[np.ndarray, np.ndarray]:
    """Both branches (N, 2, 2) of planar 2R arms reaching (x (N,), y (N,)), and reachable
    (N,) bool; NaN where out of reach."""

def quadruped_leg(
    p: np.ndarray, l1: float, l2: float, l3: float, hip: float, /
) -> tuple[np.ndarray, np.ndarray]:
    """Both branches (N, 2, 3) of the lecture's quadruped leg for foot targets p (N, 3), and
    reachable (N,) bool; NaN where out of reach."""

def euler_zyz(R: np.ndarray, /) -> np.ndarray:
    """Both ZYZ Euler solutions (N, 2, 3) (phi, theta, psi) of rotations R (N, 3, 3)
    (:func:`kinchain.rotations.euler_zyz_from_matrix`: branches, singular case)."""

def check_branches(
    params: np.ndarray,
    box: np.ndarray,
    raw: np.ndarray,
    poses: np.ndarray,
    weights: np.ndarray,
    q0: np.ndarray,
    tol_p: float,
    tol_r: float,
    /,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A closed form's branches raw (N, B, n), B <= 64, n <= 16, checked by FK against the
    targets poses (N, 4, 4) with weights (N, 6), and the chosen one (branches.c; the fit's
    numpy version is tests/reference.py's ``fit_checked``); box (4, n): the lower and
    upper limits in its first two rows. Returns (the branches fitted into the limits nearest
    q0 (N, B, n), hits (N, B) bool, within the limits (N, B) bool, q (N, n), status (N,)
    int64 (IK_*), position and rotation errors of q (N,))."""

def leg_branches(leg: np.ndarray, p: np.ndarray, /) -> np.ndarray:
    """The 4 branches (N, 4, 3) of a 3-joint leg (leg (LEG_NC,):
    :func:`kinchain.ik.geometry.pack_leg`) for foot targets p (N, 3) in the base frame, NaN
    out of reach."""

def tree_fk(tparams: np.ndarray, q: object, out: np.ndarray = ..., /) -> np.ndarray | None:
    """Every tip's pose (..., K, 4, 4) of q (..., dof), as fk (None for joint values it does
    not take, at most MAX_JOINT_DIMS - 1 dimensions; into out if given)."""

def tree_legs(
    tparams: np.ndarray,
    legs: np.ndarray,
    targets: np.ndarray,
    q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float,
    /,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The solve of a tree's legs, every tip a 3-joint leg: legs (K, LEG_NC), finite targets
    (N, K, 3) in the base frame, finite starts q0 (N or 1, dof), limits lower, upper (dof,).
    Per leg the solve of ``method="analytic"``: branches fitted into the limits nearest q0
    (``_c/limits.h``), reaching within tol m by the chain's FK, the in-limit one nearest q0
    chosen, else the start clamped; status IK_CONVERGED, IK_AT_LIMIT or IK_UNREACHABLE.
    Returns (q (N, dof), branches (N, K, 4, 3), status (N, K) int64, position error (N,
    K)); a non-finite q0: a ValueError."""

LEG_NC: int  # numbers of a packed 3-joint leg
CLOSED_FORM_SLACK: float  # the closed forms' relative slack on the workspace boundaries
TREE_MAX_TIPS: int

def ik_solve(
    params: np.ndarray,
    box: np.ndarray,
    reach: np.ndarray,
    targets: np.ndarray,
    weights: np.ndarray,
    q0s: np.ndarray,
    opts: np.ndarray,
    posture: np.ndarray,
    seed: int,
    first: int,
    last: int,
    deadline: float,
    cancel: np.ndarray,
    streams: np.ndarray | None,
    /,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Numerical IK of targets (N, 4, 4) with weights (N, 6) from q0s (N, n) (ik.c states
    the iteration). box (4, n) = [lower, upper, sampling low, sampling high]; reach (5,) =
    [position scale, centre (3), radius]; opts (IK_N_OPTS,) = [method code IK_DLS, IK_PINV
    or IK_TRANSPOSE, eta, tol_p, tol_r, max_iter, posture gain, use posture (0/1),
    patience]; posture (n,). Attempts first..last (0 <= first <= last <= IK_MAX_BUDGET) of
    each target; deadline in ``time.monotonic()`` seconds (0: none); cancel (1,) int64,
    cancel[0] != 0 set by another thread stops the call; target k's restarts are seeded by
    (seed, streams[k]), streams (N,) int64, None meaning k. Returns (q (N, n), status (N,)
    int64, iterations (N,) int64, position error (N,), rotation error (N,), E (N,)).
    Status codes are the IK_* constants, never mirrored: :mod:`kinchain.ik.result` reads
    them here."""

def ik_targets(
    T: np.ndarray, tol: float, max_abs: float, /
) -> tuple[np.ndarray, tuple[int, ...]] | None:
    """(a copy (N, 4, 4) of the poses T (..., 4, 4) with the last row exactly [0, 0, 0, 1],
    T's batch shape (...)), or None unless T is C-contiguous float64, finite, rigid within
    tol and its translations within +-max_abs (the caller then explains)."""

def six_r_branches(geometry: np.ndarray, params: np.ndarray, poses: np.ndarray, /) -> np.ndarray:
    """Every branch (N, 8, 6) of a 6R closed form for poses (N, 4, 4)
    (:mod:`kinchain.ik.six_joint`, whose numpy classes are the reference), polished by up to
    SIX_R_POLISH_STEPS damped Newton steps where within SIX_R_POLISH_TOL of its pose, NaN
    where none or where its FK misses the pose by more than SIX_R_EXACT_TOL (x the
    geometry's scale in m, and rad). geometry (SIX_R_SIZE,): the vector of
    :func:`kinchain.ik.six_joint.find`, its fields at SIX_R_LAYOUT[name] = (offset, size),
    code one of SIX_R_MEETING, SIX_R_SLIDE, SIX_R_PARALLEL, SIX_R_THREE,
    SIX_R_SPHERICAL_GENERAL, SIX_R_THREE_SKEW; params a 6-joint chain."""

def search_1d_branches(
    geometry: np.ndarray, params: np.ndarray, poses: np.ndarray, /
) -> np.ndarray:
    """Every branch (N, SEARCH_1D_BRANCHES, 6) found by the 1-D search of a 6R arm with only
    axes 5, 6 meeting (code SEARCH_1D_INTERSECTING) or only axes 2, 3 parallel
    (SEARCH_1D_PARALLEL), for poses (N, 4, 4): search_1d.c, the twin of
    tests/reference_search_1d.py's ``roots``. Each candidate is polished by up to
    SEARCH_1D_NEWTON_STEPS damped Newton steps where within SEARCH_1D_NEWTON_NEAR of its
    pose, kept where its FK then lies within SEARCH_1D_EXACT_TOL (x the geometry's scale in
    m, and rad; the 6R kernel's), those within SEARCH_1D_CLUSTER_TOL rad of an earlier one
    dropped; NaN-padded. geometry (SEARCH_1D_SIZE,): the vector of
    :func:`kinchain.ik.six_joint_1d.find`, fields at SEARCH_1D_LAYOUT[name] = (offset,
    size); params a 6-joint chain's."""

def six_r_solve(
    geometry: np.ndarray,
    params: np.ndarray,
    poses: np.ndarray,
    q0s: np.ndarray,
    box: np.ndarray,
    weights: np.ndarray,
    tol_position: float,
    tol_rotation: float,
    only_hits: bool,
    batch: tuple[int, ...],
    /,
) -> tuple[
    np.ndarray,
    np.ndarray | None,
    np.ndarray,
    np.ndarray,
    np.ndarray | None,
    np.ndarray | None,
    np.ndarray | None,
    np.ndarray | None,
    np.ndarray | None,
]:
    """six_r_branches, fitted, checked and chosen: the same branches, each revolute angle
    moved by the multiple of 2 pi nearest q0 that lies within the limits (a value within
    CLAMP_REACH beyond a limit onto it where the branch then still reaches: the semantics of
    tests/reference.py's ``fit_checked``). q0s (N | 1, 6) and weights (N | 1, 6), a row
    of one shared by all targets; box (3, 6) = [lower, upper, revolute (1/0)]; batch a tuple
    of sizes whose product is N. Returns (q (*batch, 8, 6), hits (*batch, 8) bool: the FK of
    the fitted branch within tol_position (m) and tol_rotation (rad) on the axes whose
    weight is > 0, inside (*batch, 8) bool: finite and within the limits, count (*batch)
    int64: hits per target, errors (*batch, 8, 2): [position (m), rotation (rad)] on those
    axes, NaN where no branch, then ``method="analytic"``'s choice as check_branches's:
    answer (N, 6), status (N,) int64, its position and rotation errors (N,)). With
    only_hits, q is read-only, NaN and inside False where not a hit; hits, errors and the
    answer None."""

def srs_branches(
    geometry: np.ndarray, params: np.ndarray, poses: np.ndarray, psi: np.ndarray, /
) -> tuple[np.ndarray, np.ndarray]:
    """(q (N, 8 K, 7), singular (N,) bool): every branch of an S-R-S 7R arm for poses (N, 4,
    4) at the arm angles psi (N, K), 1 <= K <= SRS_MAX_ANGLES (branch 8 a + b of psi[:, a];
    :mod:`kinchain.ik.srs`, whose numpy class is the reference and states the convention),
    polished by up to SRS_POLISH_STEPS damped Newton steps on the 7 joints where within
    SRS_POLISH_TOL, NaN where none or where its FK misses the pose by more than
    SRS_EXACT_TOL (x the geometry's scale in m, and rad); singular: the wrist centre on axis
    1 (its branches NaN) or the shoulder, elbow and wrist centre in line (q3 = 0).
    geometry (SRS_SIZE,): the vector of :func:`kinchain.ik.srs.find`, its fields at
    SRS_LAYOUT[name] = (offset, size); params a 7-joint chain."""

def srs_arm_angle(geometry: np.ndarray, params: np.ndarray, q: np.ndarray, /) -> np.ndarray:
    """The arm angle (N,) of finite configurations q (N, 7), NaN where undefined."""

# IK method codes and stop reasons (ik.c's enums, kinchain.h's Status)
IK_DLS: int
IK_PINV: int
IK_TRANSPOSE: int
IK_N_OPTS: int
IK_MAX_BUDGET: int  # iterations per attempt, attempts per target
IK_N_STATUS: int
IK_CONVERGED: int
IK_BUDGET: int
IK_STALLED: int
IK_AT_LIMIT: int
IK_UNREACHABLE: int
IK_TIMEOUT: int
IK_NOT_ATTEMPTED: int
IK_NO_PROGRESS: int
IK_NO_BRANCH: int
# 6R closed forms (six_r.c); SP_*: the subproblems' tolerances (kinchain.ik.subproblems),
# SP_IMAG_TOL, SP_DUP_TOL, SP_FLAT_TOL, SP_NEWTON_STEPS those of subproblems 5 and 6
# (six_r_quartic.h)
SIX_R_MEETING: int
SIX_R_SLIDE: int
SIX_R_PARALLEL: int
SIX_R_THREE: int
SIX_R_SPHERICAL_GENERAL: int
SIX_R_THREE_SKEW: int
SIX_R_SIZE: int
SIX_R_LAYOUT: dict[str, tuple[int, int]]
SIX_R_BRANCHES: int
SIX_R_EXACT_TOL: float
SIX_R_POLISH_TOL: float
SIX_R_POLISH_STEPS: int
SIX_R_POLISH_DAMPING: float
SIX_R_FREE_TOL: float
SP_TANGENT_TOL: float
SP_LS_TOL: float
SP_IMAG_TOL: float
SP_DUP_TOL: float
SP_FLAT_TOL: float
SP_NEWTON_STEPS: int
# S-R-S 7R arms at an arm angle (srs.c)
SRS_SIZE: int
SRS_LAYOUT: dict[str, tuple[int, int]]
SRS_MAX_ANGLES: int
SRS_EXACT_TOL: float
SRS_POLISH_TOL: float
SRS_POLISH_STEPS: int
SRS_POLISH_DAMPING: float
SRS_AXIS_TOL: float
SRS_LINE_TOL: float
SRS_REACH_TOL: float
# the 1-D search of 6R arms (search_1d.c); SEARCH_1D_GRID, _SPLITS, _SUB, _REFINE_STEPS,
# _PROBE_STEPS, _MATCH_TOL, _PROBE_RATIO are the numpy reference's too
SEARCH_1D_INTERSECTING: int
SEARCH_1D_PARALLEL: int
SEARCH_1D_SIZE: int
SEARCH_1D_LAYOUT: dict[str, tuple[int, int]]
SEARCH_1D_CANDIDATES: int
SEARCH_1D_BRANCHES: int
SEARCH_1D_NEWTON_STEPS: int
SEARCH_1D_NEWTON_NEAR: float
SEARCH_1D_EXACT_TOL: float
SEARCH_1D_DAMPING: float
SEARCH_1D_CLUSTER_TOL: float
SEARCH_1D_GRID: int
SEARCH_1D_SPLITS: int
SEARCH_1D_SUB: int
SEARCH_1D_REFINE_STEPS: int
SEARCH_1D_PROBE_STEPS: int
SEARCH_1D_MATCH_TOL: float
SEARCH_1D_PROBE_RATIO: float
SEARCH_1D_PROBE_SWING: float
SEARCH_1D_ISLAND_RATIO: float
SEARCH_1D_ISLAND_REACH: float
SEARCH_1D_ISLAND_STEPS: int
