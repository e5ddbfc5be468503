"""The one seam between kinchain's Python layer and its compiled kernels.

Every other module reaches the kernels through the names below; none imports
:mod:`kinchain._ckernels` itself. A second backend (JAX, a GPU) plugs in here, by giving
these names the same contract; :mod:`kinchain._reference` is the plain-numpy version of FK,
frames, the Jacobian and one IK step, and the tests hold the kernels to it.

Contract (sources in ``src/kinchain/_c``, arguments positional):

- ``params``: the packed chain of :func:`kinchain.chain.pack`, a read-only C-contiguous
  float64 vector of length ``24 + 38 n`` (``NJ`` = 26 numbers per joint, then a fast section
  of one 3x4 transform per joint).
- ``fk(params, q)`` -> ``(..., 4, 4)``; ``frames(params, q)`` -> ``(..., n + 1, 4, 4)``;
  ``jacobian(params, q[, link, point (3,), local])`` -> ``(..., 6, n)``, rows [v; omega].
  ``q`` must be a finite, C-contiguous, aligned, native float64 array ``(..., n)`` with at
  most 62 dimensions; anything else returns ``None`` (the caller converts or explains).
  ``fk(params, q, out)`` writes into ``out`` (a writeable C-contiguous float64 array of the
  result's shape, else a ValueError) and returns it.
- ``rigid_defects(T (N, 4, 4)[, tol])`` -> ``(N, 3)`` [max |R^T R - I|, det R, max |last row
  - e4|]; ``rotation_defects(R (N, m, m)[, tol])`` -> ``(N, 2)``; with ``tol``, ``None`` when
  every transform passes.
- ``planar_2r(x (N,), y (N,), l1, l2)``, ``quadruped_leg(p (N, 3), l1, l2, l3, hip)`` ->
  (branches ``(N, 2, dof)``, reachable ``(N,)`` bool), NaN where out of reach;
  ``euler_zyz(R (N, 3, 3))`` -> ``(N, 2, 3)``.
- ``check_branches(params, box (4, n), raw (N, B, n), poses (N, 4, 4), weights (N, 6), q0
  (N, n), tol_p, tol_r)`` -> (branches fitted into the limits nearest q0 ``(N, B, n)``, hits
  ``(N, B)`` bool, within the limits ``(N, B)`` bool, q ``(N, n)``, status ``(N,)`` int64,
  position and rotation errors of q ``(N,)``): a closed form's branches checked by FK
  against the targets and the chosen one (``branches.c``; the fit's numpy version is
  :func:`kinchain._reference.fit_checked`).
- ``leg_branches(leg (LEG_NC,), p (N, 3))`` -> ``(N, 4, 3)``: the 4 branches of a 3-joint
  leg (``leg``: :func:`kinchain.ik.geometry.pack_leg`) for foot targets ``p`` in the base
  frame, NaN out of reach; ``CLOSED_FORM_SLACK``: the relative slack on the boundaries.
- ``tparams``: a tree packed by :func:`kinchain.tree.pack`, ``[K, dof, then per tip: n,
  its n columns of q, its chain's params]`` (at most ``TREE_MAX_TIPS`` tips).
  ``tree_fk(tparams, q[, out])`` -> ``(..., K, 4, 4)``, as ``fk`` (``None`` for joint values
  it does not take, at most ``MAX_JOINT_DIMS - 1`` dimensions).
- ``tree_legs(tparams, legs (K, LEG_NC), targets (N, K, 3), q0 (N or 1, dof), lower (dof,),
  upper (dof,), tol)`` -> ``(q (N, dof), branches (N, K, 4, 3), status (N, K) int64,
  position error (N, K))``: every tip a 3-joint leg, finite targets in the base frame and
  finite starts; per leg the solve of ``method="analytic"`` (branches fitted into the limits
  nearest q0 (``_c/limits.h``), reaching within ``tol`` m by the chain's FK, the
  in-limit one nearest q0 chosen, else the start clamped; status ``IK_CONVERGED``,
  ``IK_AT_LIMIT`` or ``IK_UNREACHABLE``).
- ``ik_solve(params, box (4, n), reach (5,), targets (N, 4, 4), weights (N, 6), q0s (N, n),
  opts (IK_N_OPTS,), posture (n,), seed, first, last, deadline, cancel (1,) int64, streams
  (N,) int64 or None)`` ->
  ``(q (N, n), status (N,) int64, iterations (N,) int64, position error (N,), rotation error
  (N,), E (N,))``. ``box`` = [lower, upper, sampling low, sampling high]; ``reach`` =
  [position scale, centre (3), radius]; ``opts`` = [method code, eta, tol_p, tol_r,
  max_iter, posture gain, use posture (0/1), patience]; attempts ``first..last`` of each
  target; ``deadline`` in ``time.monotonic()`` seconds (0: none); ``cancel[0] != 0`` set by
  another thread stops the call; target k's restarts are seeded by (seed, ``streams[k]``),
  ``streams`` None meaning k. Status codes are the ``IK_*`` constants, never mirrored:
  :mod:`kinchain.ik.result` reads them here.
- ``ik_targets(T (..., 4, 4), tol, max_abs)`` -> ``((N, 4, 4), batch)``: a copy with the
  last row exactly [0, 0, 0, 1] and T's batch shape ``(...)``, or ``None`` unless T is
  C-contiguous float64, finite, rigid within ``tol`` and its translations within
  ``+-max_abs`` (the caller then explains).
- ``six_r_branches(geometry (SIX_R_SIZE,), params, poses (N, 4, 4))`` -> ``(N, 8, 6)``:
  every branch of a 6R closed form (:mod:`kinchain.ik.six_joint`, whose numpy classes are
  the reference), polished by up to ``SIX_R_POLISH_STEPS`` damped Newton steps where within
  ``SIX_R_POLISH_TOL`` of its pose, NaN where none or where its FK misses the pose by more
  than ``SIX_R_EXACT_TOL`` (x the geometry's scale in m, and rad). ``geometry``: the vector
  of :func:`kinchain.ik.six_joint.find`, its fields at ``SIX_R_LAYOUT[name] = (offset,
  size)``, ``code`` one of ``SIX_R_MEETING``, ``SIX_R_SLIDE``, ``SIX_R_PARALLEL``,
  ``SIX_R_THREE``, ``SIX_R_SPHERICAL_GENERAL``, ``SIX_R_THREE_SKEW``; ``params`` a 6-joint
  chain.
- ``six_r_solve(geometry, params, poses, q0s (N | 1, 6), box (3, 6), weights (N | 1, 6),
  tol_position, tol_rotation, only_hits, batch)`` -> ``(q (*batch, 8, 6), hits (*batch, 8)
  bool, inside (*batch, 8) bool, count (*batch) int64, errors (*batch, 8, 2), answer (N,
  6), status (N,) int64, its position and rotation errors (N,))``: the answer is
  ``method="analytic"``'s choice, as ``check_branches``'s; ``batch`` a
  tuple of sizes whose product is N, a row of one (q0s, weights) shared by all targets: the
  same branches, each revolute angle moved by the multiple of 2 pi nearest q0 that lies
  within the limits (a value within ``CLAMP_REACH`` beyond a limit onto it where the branch
  then still reaches: the semantics of :func:`kinchain._reference.fit_checked`), ``box`` =
  [lower, upper, revolute (1/0)];
  ``hits``: the FK of the fitted branch within tol_position (m) and tol_rotation (rad) on
  the axes whose weight is > 0; ``inside``: finite and within the limits; ``count``: hits per
  target; ``errors``: [position (m), rotation (rad)] errors on those axes, NaN where no
  branch. ``only_hits``: q read-only, NaN and inside False where not a hit, hits, errors
  and the answer None. Arrays as for ``ik_solve``, else a TypeError; batches of >= 128
  targets use every thread. ``SP_TANGENT_TOL``, ``SP_LS_TOL``: the subproblems' tolerances
  (:mod:`kinchain.ik.subproblems`); ``SP_IMAG_TOL``, ``SP_DUP_TOL``, ``SP_FLAT_TOL``,
  ``SP_NEWTON_STEPS``: those of subproblems 5 and 6 (``six_r_quartic.h``).
- ``srs_branches(geometry (SRS_SIZE,), params, poses (N, 4, 4), psi (N, K))`` -> ``(q (N,
  8 K, 7), singular (N,) bool)``: every branch of an S-R-S 7R arm at the arm angles ``psi[:,
  a]`` (branch ``8 a + b``; :mod:`kinchain.ik.srs`, whose numpy class is the reference and
  states the convention), ``1 <= K <= SRS_MAX_ANGLES``, polished by up to
  ``SRS_POLISH_STEPS`` damped Newton steps on the 7 joints where within ``SRS_POLISH_TOL``,
  NaN where none or where its FK misses the pose by more than ``SRS_EXACT_TOL`` (x the
  geometry's scale in m, and rad); ``singular``: the wrist centre on axis 1 (its branches
  NaN) or the shoulder, elbow and wrist centre in line (q3 = 0). ``geometry``: the vector of
  :func:`kinchain.ik.srs.find`, its fields at ``SRS_LAYOUT[name] = (offset, size)``;
  ``params`` a 7-joint chain. ``srs_arm_angle(geometry, params, q (N, 7))`` -> ``(N,)``:
  the arm angle of finite configurations, NaN where undefined. Arrays as for ``ik_solve``,
  else a TypeError; batches of >= 128 targets use every thread.
- ``search_1d_branches(geometry (SEARCH_1D_SIZE,), params, poses (N, 4, 4))`` -> ``(N,
  SEARCH_1D_BRANCHES, 6)``: every branch found by the 1-D search of a 6R arm with only axes
  5, 6 meeting (``code`` ``SEARCH_1D_INTERSECTING``) or only axes 2, 3 parallel
  (``SEARCH_1D_PARALLEL``), ``search_1d.c``, the twin of :func:`kinchain.ik.search_1d.roots`:
  each candidate polished by up to ``SEARCH_1D_NEWTON_STEPS`` damped Newton steps where within
  ``SEARCH_1D_NEWTON_NEAR`` of its pose, kept where its FK then lies within
  ``SEARCH_1D_EXACT_TOL`` (x the geometry's scale in m, and rad; the 6R kernel's), those within
  ``SEARCH_1D_CLUSTER_TOL`` rad of an earlier one dropped; NaN-padded. ``geometry``: the vector
  of :func:`kinchain.ik.six_joint_1d.find`, fields at ``SEARCH_1D_LAYOUT[name] = (offset,
  size)``; ``params`` a 6-joint chain's. The search's constants ``SEARCH_1D_GRID``,
  ``_SPLITS``, ``_SUB``, ``_REFINE_STEPS``, ``_PROBE_STEPS``, ``_MATCH_TOL``,
  ``_PROBE_RATIO`` are the numpy reference's too.
- ``threads()``, ``set_threads(n)``: threads used by large batches.
"""

from __future__ import annotations

from . import _ckernels as _C

LANES: int = _C.LANES
NJ: int = _C.NJ
MAX_JOINT_DIMS: int = _C.MAX_JOINT_DIMS  # of joint values q (..., n)
CLAMP_REACH: float = _C.CLAMP_REACH  # a branch's value this far beyond a limit: tried on it

fk = _C.fk
frames = _C.frames
jacobian = _C.jacobian
rigid_defects = _C.rigid_defects
rotation_defects = _C.rotation_defects
planar_2r = _C.planar_2r
quadruped_leg = _C.quadruped_leg
euler_zyz = _C.euler_zyz
check_branches = _C.check_branches
leg_branches = _C.leg_branches
LEG_NC: int = _C.LEG_NC
CLOSED_FORM_SLACK: float = _C.CLOSED_FORM_SLACK
tree_fk = _C.tree_fk
tree_legs = _C.tree_legs
TREE_MAX_TIPS: int = _C.TREE_MAX_TIPS
ik_solve = _C.ik_solve
ik_targets = _C.ik_targets
six_r_branches = _C.six_r_branches
six_r_solve = _C.six_r_solve
srs_branches = _C.srs_branches
srs_arm_angle = _C.srs_arm_angle
search_1d_branches = _C.search_1d_branches
threads = _C.threads
set_threads = _C.set_threads

# IK method codes and stop reasons (ik.c's enums)
IK_DLS: int = _C.IK_DLS
IK_PINV: int = _C.IK_PINV
IK_TRANSPOSE: int = _C.IK_TRANSPOSE
IK_N_OPTS: int = _C.IK_N_OPTS
IK_MAX_BUDGET: int = _C.IK_MAX_BUDGET  # iterations per attempt, attempts per target
IK_N_STATUS: int = _C.IK_N_STATUS
IK_CONVERGED: int = _C.IK_CONVERGED
IK_BUDGET: int = _C.IK_BUDGET
IK_STALLED: int = _C.IK_STALLED
IK_AT_LIMIT: int = _C.IK_AT_LIMIT
IK_UNREACHABLE: int = _C.IK_UNREACHABLE
IK_TIMEOUT: int = _C.IK_TIMEOUT
IK_NOT_ATTEMPTED: int = _C.IK_NOT_ATTEMPTED
IK_NO_PROGRESS: int = _C.IK_NO_PROGRESS
IK_NO_BRANCH: int = _C.IK_NO_BRANCH

# 6R closed forms (six_r.c)
SIX_R_MEETING: int = _C.SIX_R_MEETING
SIX_R_SLIDE: int = _C.SIX_R_SLIDE
SIX_R_PARALLEL: int = _C.SIX_R_PARALLEL
SIX_R_THREE: int = _C.SIX_R_THREE
SIX_R_SPHERICAL_GENERAL: int = _C.SIX_R_SPHERICAL_GENERAL
SIX_R_THREE_SKEW: int = _C.SIX_R_THREE_SKEW
SIX_R_SIZE: int = _C.SIX_R_SIZE
SIX_R_LAYOUT: dict[str, tuple[int, int]] = _C.SIX_R_LAYOUT
SIX_R_BRANCHES: int = _C.SIX_R_BRANCHES
SIX_R_EXACT_TOL: float = _C.SIX_R_EXACT_TOL
SIX_R_POLISH_TOL: float = _C.SIX_R_POLISH_TOL
SIX_R_POLISH_STEPS: int = _C.SIX_R_POLISH_STEPS
SIX_R_POLISH_DAMPING: float = _C.SIX_R_POLISH_DAMPING
SIX_R_FREE_TOL: float = _C.SIX_R_FREE_TOL
SP_TANGENT_TOL: float = _C.SP_TANGENT_TOL
SP_LS_TOL: float = _C.SP_LS_TOL
SP_IMAG_TOL: float = _C.SP_IMAG_TOL
SP_DUP_TOL: float = _C.SP_DUP_TOL
SP_FLAT_TOL: float = _C.SP_FLAT_TOL
SP_NEWTON_STEPS: int = _C.SP_NEWTON_STEPS

# S-R-S 7R arms at an arm angle (srs.c)
SRS_SIZE: int = _C.SRS_SIZE
SRS_LAYOUT: dict[str, tuple[int, int]] = _C.SRS_LAYOUT
SRS_MAX_ANGLES: int = _C.SRS_MAX_ANGLES
SRS_EXACT_TOL: float = _C.SRS_EXACT_TOL
SRS_POLISH_TOL: float = _C.SRS_POLISH_TOL
SRS_POLISH_STEPS: int = _C.SRS_POLISH_STEPS
SRS_POLISH_DAMPING: float = _C.SRS_POLISH_DAMPING
SRS_AXIS_TOL: float = _C.SRS_AXIS_TOL
SRS_LINE_TOL: float = _C.SRS_LINE_TOL
SRS_REACH_TOL: float = _C.SRS_REACH_TOL
# the 1-D search of 6R arms with two intersecting or two parallel axes (search_1d.c)
SEARCH_1D_INTERSECTING: int = _C.SEARCH_1D_INTERSECTING
SEARCH_1D_PARALLEL: int = _C.SEARCH_1D_PARALLEL
SEARCH_1D_SIZE: int = _C.SEARCH_1D_SIZE
SEARCH_1D_LAYOUT: dict[str, tuple[int, int]] = _C.SEARCH_1D_LAYOUT
SEARCH_1D_CANDIDATES: int = _C.SEARCH_1D_CANDIDATES
SEARCH_1D_BRANCHES: int = _C.SEARCH_1D_BRANCHES
SEARCH_1D_NEWTON_STEPS: int = _C.SEARCH_1D_NEWTON_STEPS
SEARCH_1D_NEWTON_NEAR: float = _C.SEARCH_1D_NEWTON_NEAR
SEARCH_1D_EXACT_TOL: float = _C.SEARCH_1D_EXACT_TOL
SEARCH_1D_DAMPING: float = _C.SEARCH_1D_DAMPING
SEARCH_1D_CLUSTER_TOL: float = _C.SEARCH_1D_CLUSTER_TOL
SEARCH_1D_GRID: int = _C.SEARCH_1D_GRID
SEARCH_1D_SPLITS: int = _C.SEARCH_1D_SPLITS
SEARCH_1D_SUB: int = _C.SEARCH_1D_SUB
SEARCH_1D_REFINE_STEPS: int = _C.SEARCH_1D_REFINE_STEPS
SEARCH_1D_PROBE_STEPS: int = _C.SEARCH_1D_PROBE_STEPS
SEARCH_1D_MATCH_TOL: float = _C.SEARCH_1D_MATCH_TOL
SEARCH_1D_PROBE_RATIO: float = _C.SEARCH_1D_PROBE_RATIO
SEARCH_1D_PROBE_SWING: float = _C.SEARCH_1D_PROBE_SWING
SEARCH_1D_ISLAND_RATIO: float = _C.SEARCH_1D_ISLAND_RATIO
SEARCH_1D_ISLAND_REACH: float = _C.SEARCH_1D_ISLAND_REACH
SEARCH_1D_ISLAND_STEPS: int = _C.SEARCH_1D_ISLAND_STEPS
