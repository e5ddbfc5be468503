"""The one seam between kinchain's Python layer and its compiled kernels.

Every other module reaches the kernels through the names below; none imports
:mod:`kinchain._ckernels` itself. A second backend (JAX, a GPU) plugs in here, by giving
these names the same contract; tests/reference.py is the plain-numpy version of FK,
frames, the Jacobian and one IK step, and the tests hold the kernels to it.

The contract, each function's signature and meaning and each constant, is
``kinchain/_ckernels.pyi`` (tests/test_ckernels_contract.py holds it to the compiled module).
"""

from __future__ import annotations

import kinchain._ckernels as _C

LANES: int = _C.LANES
NJ: int = _C.NJ
MAX_JOINT_DIMS: int = _C.MAX_JOINT_DIMS  # of joint values q (..., n)
CLAMP_REACH: float = _C.CLAMP_REACH  # a branch's value this far beyond a limit: tried on it

fk = _C.fk
frames = _C.frames
jacobian = _C.jacobian
jacobian_dot = _C.jacobian_dot
hessian = _C.hessian
manipulability_gradient = _C.manipulability_gradient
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
