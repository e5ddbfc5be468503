"""Type stub of the C kernels (sources in src/kinchain/_c). fk, frames and jacobian return
None for joint values they do not take (not a finite, C-contiguous, native float64 array of
shape (..., n))."""

import numpy as np

LANES: int
MAX_JOINT_DIMS: int  # of joint values q (..., n): NPY_MAXDIMS - 2

def fk(params: np.ndarray, q: object, out: np.ndarray = ..., /) -> np.ndarray | None: ...
def frames(params: np.ndarray, q: object, /) -> np.ndarray | None: ...
def jacobian(
    params: np.ndarray,
    q: object,
    link: int = ...,
    point: np.ndarray = ...,
    local: bool = ...,
    /,
) -> np.ndarray | None: ...
def rotation_defects(T: np.ndarray, tol: float = ..., /) -> np.ndarray | None: ...
def rigid_defects(T: np.ndarray, tol: float = ..., /) -> np.ndarray | None: ...
def threads() -> int: ...
def set_threads(n: int, /) -> None: ...
def planar_2r(
    x: np.ndarray, y: np.ndarray, l1: float, l2: float, /
) -> tuple[np.ndarray, np.ndarray]: ...
def quadruped_leg(
    p: np.ndarray, l1: float, l2: float, l3: float, hip: float, /
) -> tuple[np.ndarray, np.ndarray]: ...
def euler_zyz(R: np.ndarray, /) -> np.ndarray: ...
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
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
def leg_branches(leg: np.ndarray, p: np.ndarray, /) -> np.ndarray: ...
def tree_fk(tparams: np.ndarray, q: object, out: np.ndarray = ..., /) -> np.ndarray | None: ...
def tree_legs(
    tparams: np.ndarray,
    legs: np.ndarray,
    targets: np.ndarray,
    q0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float,
    /,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...

LEG_NC: int
CLOSED_FORM_SLACK: float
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
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
def ik_targets(
    T: np.ndarray, tol: float, max_abs: float, /
) -> tuple[np.ndarray, tuple[int, ...]] | None: ...
def six_r_branches(
    geometry: np.ndarray, params: np.ndarray, poses: np.ndarray, /
) -> np.ndarray: ...
def search_1d_branches(
    geometry: np.ndarray, params: np.ndarray, poses: np.ndarray, /
) -> np.ndarray: ...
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
]: ...
def srs_branches(
    geometry: np.ndarray, params: np.ndarray, poses: np.ndarray, psi: np.ndarray, /
) -> tuple[np.ndarray, np.ndarray]: ...
def srs_arm_angle(geometry: np.ndarray, params: np.ndarray, q: np.ndarray, /) -> np.ndarray: ...

NJ: int
CLAMP_REACH: float
IK_DLS: int
IK_PINV: int
IK_TRANSPOSE: int
IK_N_OPTS: int
IK_MAX_BUDGET: int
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
