"""Decoupled IK (report IV-A): wrist-center position IK, then the spherical wrist in closed form.

For a chain whose last three joints are revolute with axes through one point c (the wrist
center), the target fixes c: ``o_c = o_t + R_t c_ee`` (on minibot-7R ``c_ee = (0, 0, -d7)``,
so ``o_c = o_t - d7 R_t z``). Joints 1..n-3 are found by the numerical solver on the
position of c alone (its Jacobian is the report's J_w), then the wrist joints from
``R_{n-3}^T R_t`` by Paden-Kahan subproblems 2 and 1 (two branches; for minibot-7R these are
the ZYZ angles of :func:`kinchain.ik.spherical_wrist_zyz`).
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from .. import transforms as tf
from ..chain import Chain
from ..errors import NoSphericalWristError
from ..rotations import rotvec_from_matrix, wrap_angle
from . import numeric, options, subproblems
from .registry import Solver, get, register
from .request import POSITION_AXES, IKRequest
from .result import CONVERGED, STALLED, UNREACHABLE, IKResult, make_result

WRIST_TOL = 1e-9  # relative: the wrist axes meet within 1e-9 x (1 m + the chain's span)


@dataclasses.dataclass(frozen=True)
class Wrist:
    """Geometry of a spherical wrist: center in the arm's last frame and in the tool frame,
    axes of the wrist joints in the arm's last frame at zero wrist angles, and that rotation;
    ``arm`` is the chain of the joints before the wrist, ending at the wrist center."""

    center_arm: np.ndarray
    center_ee: np.ndarray
    axes: np.ndarray  # (3, 3), rows omega_1..3
    R0: np.ndarray
    offsets: np.ndarray
    arm: Chain


@functools.lru_cache(maxsize=256)
def find_wrist(chain: Chain, tol: float = WRIST_TOL) -> Wrist:
    """Detect a spherical wrist from the geometry, or raise NoSphericalWristError saying why."""
    n = chain.dof
    m = n - 3
    kinds = [j.kind for j in chain.joints]
    if n < 3 or any(k != "revolute" for k in kinds[m:]):
        raise NoSphericalWristError(
            f"robot {chain.name!r} has no spherical wrist: its last three joints must be "
            "revolute with intersecting axes"
        )
    rng = np.random.default_rng(0)
    centers = []
    for q in [chain.home] + list(rng.uniform(-1, 1, (3, n))):
        Ts = chain.frames(np.ascontiguousarray(q, dtype=np.float64))
        lines = [Ts[i] @ chain.joints[i].pre for i in range(m, n)]
        P = [np.eye(3) - np.outer(L[:3, 2], L[:3, 2]) for L in lines]
        c = np.linalg.lstsq(sum(P), sum(Pi @ L[:3, 3] for Pi, L in zip(P, lines)), rcond=None)[0]
        miss = max(np.linalg.norm(Pi @ (c - L[:3, 3])) for Pi, L in zip(P, lines))
        scale = 1.0 + np.linalg.norm(Ts[-1, :3, 3] - Ts[0, :3, 3])
        if miss > tol * scale:
            raise NoSphericalWristError(
                f"robot {chain.name!r} has no spherical wrist: the axes of its last three "
                f"joints miss a common point by {miss:.3g} m"
            )
        centers.append((tf.inverse(Ts[m]) @ np.r_[c, 1])[:3])
        centers.append((tf.inverse(Ts[-1]) @ np.r_[c, 1])[:3])
    # wrist axes in frame m at zero wrist angles: R(theta) = e^{w1 t1} e^{w2 t2} e^{w3 t3} R0
    R = np.eye(3)
    axes = []
    for j in chain.joints[m:]:
        R = R @ j.pre[:3, :3]
        axes.append(R[:, 2].copy())
        R = R @ j.post[:3, :3]
    R0 = R @ chain.tool[:3, :3]
    ax = np.array(axes)
    if abs(ax[0] @ ax[1]) > 1 - 1e-9 or abs(ax[1] @ ax[2]) > 1 - 1e-9:
        raise NoSphericalWristError(
            f"robot {chain.name!r}: consecutive wrist axes are parallel; not a spherical wrist"
        )
    offsets = np.array([j.offset for j in chain.joints[m:]])
    arm = Chain(f"{chain.name}[arm]", chain.joints[:m], chain.base, tf.trans(*centers[0]))
    return Wrist(centers[0], centers[1], ax, R0, offsets, arm)


def wrist_angles(wrist: Wrist, R_rel: np.ndarray) -> np.ndarray:
    """Both wrist solutions (N, 2, 3) (joint angles theta = q + offset) for R_rel (N, 3, 3).

    With ``G = R_rel R0^T = e^{w1 t1} e^{w2 t2} e^{w3 t3}``: ``e^{w2 t2} w3 = e^{-w1 t1} G w3``
    gives (t1, t2) (subproblem 2), then ``e^{w3 t3} p = e^{-w2 t2} e^{-w1 t1} G p`` for a ``p``
    normal to w3 gives t3 (subproblem 1). Where the two solutions of subproblem 2 are one
    (the wrist singular, or the least-squares case) both branches hold it."""
    w1, w2, w3 = wrist.axes
    G = R_rel @ wrist.R0.T
    t1, t2, _ = subproblems.sp2(-w1, w2, G @ w3, w3)
    t1, t2 = t1[..., ::-1], t2[..., ::-1]  # branch 0: the intermediate axis on the w1 x w2 side
    one = np.isnan(t1[..., 0])
    t1[..., 0] = np.where(one, t1[..., 1], t1[..., 0])
    t2[..., 0] = np.where(one, t2[..., 1], t2[..., 0])
    one = np.isnan(t1[..., 1])
    t1[..., 1] = np.where(one, t1[..., 0], t1[..., 1])
    t2[..., 1] = np.where(one, t2[..., 0], t2[..., 1])
    p3 = np.cross(w3, [1.0, 0.0, 0.0])
    if np.linalg.norm(p3) < 0.5:
        p3 = np.cross(w3, [0.0, 1.0, 0.0])
    p3 /= np.linalg.norm(p3)
    v = subproblems.rotate(w2, -t2, subproblems.rotate(w1, -t1, (G @ p3)[..., None, :]))
    t3, _ = subproblems.sp1(w3, p3, v)
    return np.stack([t1, t2, t3], axis=-1)


def _fit_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Shift angles by multiples of 2 pi into the limits where possible (else leave as is)."""
    for shift in (2 * np.pi, -2 * np.pi):
        moved = q + shift
        q = np.where(
            (q < lower) | (q > upper), np.where((moved >= lower) & (moved <= upper), moved, q), q
        )
    return q


@dataclasses.dataclass(frozen=True)
class DecoupledOptions(options.Tolerances):
    method = "decoupled"
    position_method: str = options.option(
        "dls",
        options.one_of("position_method", ("auto", "dls", "pinv", "transpose")),
        "the report's M for the wrist-center stage",
    )
    max_iter: int | None = options.option(
        None,
        lambda v, dof: None if v is None else options.count("max_iter", 1)(v, dof),
        "iterations per wrist-center attempt (default: the position method's)",
    )
    restarts: int = options.option(50, options.count("restarts", 0), "random arm postures to try")
    seed: int = options.option(0, options.seed, "seed of the restarts")


def solve(chain: Chain, req: IKRequest) -> IKResult:
    """Report IV-A on any chain with a spherical wrist, for full-pose targets."""
    o = req.options
    assert isinstance(o, DecoupledOptions)
    if chain.dof < 4:
        raise NoSphericalWristError(
            f"robot {chain.name!r} has no spherical wrist after an arm: the decoupled IK needs "
            "at least 4 joints, the last three revolute with intersecting axes (a chain that "
            "is only a spherical wrist has method='analytic')"
        )
    wrist = find_wrist(chain)
    poses, batch = req.poses, req.batch
    m = chain.dof - 3
    arm = wrist.arm
    o_c = poses[:, :3, 3] + poses[:, :3, :3] @ wrist.center_ee
    start = req.q0
    N = poses.shape[0]
    arm_options = {"tol_position": o.tol_position, "restarts": 0, "seed": o.seed}
    if o.max_iter is not None:
        arm_options["max_iter"] = o.max_iter
    stage = get(o.position_method).options(**arm_options)
    q = np.tile(chain.home, (N, 1))
    status = np.full(N, STALLED)
    iters = np.zeros(N, dtype=np.int64)
    todo = np.arange(N)
    lo, hi = chain.lower[m:], chain.upper[m:]
    rng = np.random.default_rng(o.seed)
    box, _ = numeric.kernel_bounds(arm)
    for round_ in range(o.restarts + 1):
        # round 0 starts at q0; later rounds from random arm postures (another wrist-center
        # solution on the redundant arm's self-motion may put the wrist within its limits)
        qs = start[todo, :m] if round_ == 0 else rng.uniform(box[2], box[3], (todo.size, m))
        targets = np.zeros((todo.size, 4, 4))
        targets[:] = np.eye(4)
        targets[:, :3, 3] = o_c[todo]
        W = np.ascontiguousarray(np.broadcast_to(POSITION_AXES, (todo.size, 6)))
        sub = IKRequest(targets, W, np.ascontiguousarray(qs), (todo.size,), True, stage)
        qa, st, it, _, _, _ = numeric.run(arm, sub)
        iters[todo] += it
        R_m = chain.frames(np.ascontiguousarray(np.c_[qa, np.zeros((todo.size, 3))]))[:, m, :3, :3]
        R_rel = np.swapaxes(R_m, -1, -2) @ poses[todo, :3, :3]
        theta = wrist_angles(wrist, R_rel) - wrist.offsets
        theta = _fit_limits(wrap_angle(theta), lo, hi)
        inside = np.all((theta >= lo) & (theta <= hi), axis=-1)
        dist = np.linalg.norm(theta - start[todo, None, m:], axis=-1) + np.where(inside, 0, np.inf)
        k = np.argmin(dist, axis=1)
        qw = np.take_along_axis(theta, k[:, None, None], axis=1)[:, 0]
        qw = np.clip(qw, lo, hi)
        q[todo] = np.c_[qa, qw]
        good = (st == CONVERGED) & np.isfinite(dist[np.arange(len(k)), k])
        status[todo[good]] = CONVERGED
        todo = todo[~good]
        if todo.size == 0:
            break
    T = chain.fk(q)
    pe = np.linalg.norm(T[:, :3, 3] - poses[:, :3, 3], axis=-1)
    re = np.linalg.norm(
        rotvec_from_matrix(np.swapaxes(T[:, :3, :3], -1, -2) @ poses[:, :3, :3]), axis=-1
    )
    ok = (status == CONVERGED) & (pe <= o.tol_position) & (re <= o.tol_rotation)
    rch = numeric.kernel_bounds(chain)[1]  # [scale, centre (3), radius]
    far = np.linalg.norm(poses[:, :3, 3] - rch[1:4], axis=-1) > rch[4] + o.tol_position
    status = np.where(ok, CONVERGED, np.where(far, UNREACHABLE, STALLED))
    return make_result(q, status, iters, pe, re, batch)


register(
    Solver(
        "decoupled",
        "report IV-A: wrist center by the numerical solver, then the spherical wrist in "
        "closed form (chains with a spherical wrist; full poses)",
        DecoupledOptions,
        solve,
        weights=False,
        positions=False,
        rank=40,
    )
)
