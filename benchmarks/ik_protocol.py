"""The numerical-IK protocol: the same reachable targets for every solver, checked independently.

1. Targets: q uniform within the joint limits from a SAMPLING seed (``SAMPLING_SEED``),
   target = kinchain's FK(q) (kinchain's FK is verified against numpy and every peer first).
2. Every solver starts from the robot's home configuration and gets its OWN restart seed
   (``RESTART_SEEDS``), never the sampler's.
3. A solve counts as a success only if an INDEPENDENT FK of the returned joints is within
   ``POS_TOL`` m and ``ROT_TOL`` rad (full angle of R_ret^T R_target) of the target AND the
   joints are within the limits (no slack). The independent FK is the plain-numpy DH product
   (``dh_numpy.fk``) for kinchain, and kinchain's fk for the peers.
4. A "lie" is a solve the solver CLAIMED as successful that fails that check.

Times are wall times (perf_counter) per solve; for kinchain's batched call the time per target
is wall / N (that call uses all cores, the per-target loops use one).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import dh_numpy
import numpy as np
from timing import clock

SAMPLING_SEED = 20240917
RESTART_SEEDS = {"kinchain": 1, "pin": 2, "rtb": 3, "ikpy": 4}
POS_TOL = 1e-6  # m
ROT_TOL = 1e-6  # rad

# Pinocchio CLIK settings (the classic example, damped least squares on log6, full steps)
PIN_RESTARTS = 20
PIN_MAX_ITER = 50
PIN_EPS = 1e-10  # on |log6(oMf^-1 oMdes)|
PIN_DAMP = 1e-6
# RTB ik_LM settings; RTB's tol bounds E = 1/2 |e|^2, so 1e-14 means |e| < 1.4e-7
RTB_TOL = 1e-14
RTB_ILIMIT = 30
RTB_SLIMIT = 100
# ikpy
IKPY_RESTARTS = 10
IKPY_TOL = 1e-14


@dataclass
class Targets:
    Q: np.ndarray  # (N, n) sampled joints
    T: np.ndarray  # (N, 4, 4) targets


def sample_targets(robot, n: int, seed: int = SAMPLING_SEED) -> Targets:
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower, robot.upper
    Q = lo + (hi - lo) * rng.random((n, robot.dof))
    return Targets(Q, robot.fk(Q))


def rotation_angle(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Full angle of Ra^T Rb, (..., 3, 3) -> (...), accurate near 0 (atan2, not acos)."""
    M = np.swapaxes(Ra, -1, -2) @ Rb
    v = np.stack(
        [M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]],
        axis=-1,
    )
    s = 0.5 * np.linalg.norm(v, axis=-1)
    c = 0.5 * (np.trace(M, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)


def check(T_got: np.ndarray, T_target: np.ndarray, q: np.ndarray, lower, upper):
    """(ok (N,), position error (N,), rotation error (N,)) of poses T_got of joints q."""
    pe = np.linalg.norm(T_got[..., :3, 3] - T_target[..., :3, 3], axis=-1)
    re = rotation_angle(T_got[..., :3, :3], T_target[..., :3, :3])
    inside = np.all((q >= lower) & (q <= upper), axis=-1) & np.all(np.isfinite(q), axis=-1)
    ok = (pe <= POS_TOL) & (re <= ROT_TOL) & inside
    return ok, pe, re


@dataclass
class Outcome:
    solver: str
    n: int
    ok: np.ndarray  # independent check passed
    claimed: np.ndarray | None  # the solver's own success flag (None: it has none)
    times: np.ndarray | None  # per-target wall times (loops); None for a batched call
    batch_walls: list[float] | None = None  # wall time of each repeat of a batched call
    extra: dict = field(default_factory=dict)

    @property
    def success(self) -> float:
        return float(np.mean(self.ok))

    @property
    def lies(self) -> int | None:
        return None if self.claimed is None else int(np.sum(self.claimed & ~self.ok))

    @property
    def mean(self) -> float:
        if self.times is not None:
            return float(np.mean(self.times))
        return float(np.median(self.batch_walls)) / self.n

    @property
    def median(self) -> float | None:
        return None if self.times is None else float(np.median(self.times))


# ----------------------------------------------------------------------------- kinchain
def kinchain_batch(robot, tg: Targets, repeats: int) -> Outcome:
    """One batched call ``robot.ik(T_batch, seed=1)`` (all cores); time per target = wall/N,
    and how many cores it kept busy (process CPU time / wall time)."""
    seed = RESTART_SEEDS["kinchain"]
    # warm-up on the same batch (page cache, CPU frequency, kinchain's helper threads)
    robot.ik(tg.T, seed=seed)
    walls, cpus = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), clock()
        res = robot.ik(tg.T, seed=seed)
        walls.append(clock() - t0)
        cpus.append(time.process_time() - c0)
    tab = dh_numpy.DHTable.from_robot(robot)
    T_got = np.array([dh_numpy.fk(tab, q) for q in res.q])
    ok, pe, re = check(T_got, tg.T, res.q, robot.lower, robot.upper)
    return Outcome(
        "kinchain batch",
        len(tg.T),
        ok,
        np.asarray(res.success),
        None,
        walls,
        extra={
            "iterations": float(np.mean(res.iterations)),
            "cores busy (process CPU time / wall time of the batched call)": float(
                np.median(np.array(cpus) / np.array(walls))
            ),
        },
    )


def kinchain_loop(robot, tg: Targets, limit: int | None = None) -> Outcome:
    """A per-target loop of ``robot.ik(T, seed=1)`` (single-target latency)."""
    seed = RESTART_SEEDS["kinchain"]
    T = tg.T if limit is None else tg.T[:limit]
    robot.ik(T[0], seed=seed)
    tab = dh_numpy.DHTable.from_robot(robot)
    qs, claimed, times = [], [], []
    for Tt in T:
        t0 = clock()
        res = robot.ik(Tt, seed=seed)
        times.append(clock() - t0)
        qs.append(res.q)
        claimed.append(bool(res.success))
    q = np.array(qs)
    T_got = np.array([dh_numpy.fk(tab, x) for x in q])
    ok, _, _ = check(T_got, T, q, robot.lower, robot.upper)
    return Outcome("kinchain loop", len(T), ok, np.array(claimed), np.array(times))


# ----------------------------------------------------------------------------- Pinocchio
def pin_clik(robot, peer, tg: Targets) -> Outcome:
    """The classic Pinocchio CLIK: damped least squares on the log6 error of the 'ee' frame,
    full steps (DT = 1), joints clipped to the limits after each step, up to PIN_RESTARTS
    restarts uniform within the limits; claimed success = |log6| < PIN_EPS."""
    o = peer.objects
    pin, model, data, fid = o["pin"], o["model"], o["data"], o["fid"]
    lo, hi = np.array(robot.lower), np.array(robot.upper)
    n = robot.dof
    rng = np.random.default_rng(RESTART_SEEDS["pin"])
    LOCAL = pin.ReferenceFrame.LOCAL
    fkin, upd, log6, Jlog6, cfj, integ = (
        pin.forwardKinematics,
        pin.updateFramePlacement,
        pin.log6,
        pin.Jlog6,
        pin.computeFrameJacobian,
        pin.integrate,
    )
    oMf = data.oMf
    damp = PIN_DAMP * np.eye(6)
    solve, norm, clip = np.linalg.solve, np.linalg.norm, np.clip
    home = np.array(robot.home)

    def one(Tt):
        oMdes = pin.SE3(Tt)
        q = home.copy()
        iters = 0
        for attempt in range(PIN_RESTARTS + 1):
            if attempt:
                q = lo + (hi - lo) * rng.random(n)
            for _ in range(PIN_MAX_ITER):
                fkin(model, data, q)
                upd(model, data, fid)
                iMd = oMf[fid].actInv(oMdes)
                err = log6(iMd).vector
                if norm(err) < PIN_EPS:
                    return q, True, iters
                J = -Jlog6(iMd.inverse()) @ cfj(model, data, q, fid, LOCAL)
                v = -J.T @ solve(J @ J.T + damp, err)
                q = clip(integ(model, q, v), lo, hi)
                iters += 1
        return q, False, iters

    one(tg.T[0])
    qs, claimed, times, its = [], [], [], []
    for Tt in tg.T:
        t0 = clock()
        q, c, it = one(Tt)
        times.append(clock() - t0)
        qs.append(q)
        claimed.append(c)
        its.append(it)
    q = np.array(qs)
    ok, _, _ = check(robot.fk(q), tg.T, q, robot.lower, robot.upper)
    return Outcome(
        "Pinocchio CLIK",
        len(tg.T),
        ok,
        np.array(claimed),
        np.array(times),
        extra=dict(iterations=float(np.mean(its))),
    )


# ----------------------------------------------------------------------------- RTB
def rtb_lm(robot, peer, tg: Targets) -> Outcome:
    """``robot.ets().ik_LM(Tep, q0=home, tol=1e-14, ilimit=30, slimit=100, joint_limits=True)``
    (C++). This RTB's ik_LM has no ``seed`` argument: its restarts draw from Eigen's Random
    (std::rand) inside the extension, which Python cannot seed (it is deterministic per
    process), so RTB's restart stream is its own but not settable; RESTART_SEEDS["rtb"] is
    unused."""
    ets = peer.objects["ets"]
    q0 = np.array(robot.home)  # writable: the extension rejects read-only arrays
    ik = ets.ik_LM
    ik(
        np.array(tg.T[0]),
        q0=q0,
        ilimit=RTB_ILIMIT,
        slimit=RTB_SLIMIT,
        tol=RTB_TOL,
        joint_limits=True,
    )
    Ts = [np.array(T) for T in tg.T]
    qs, claimed, times, its, searches = [], [], [], [], []
    for Tt in Ts:
        t0 = clock()
        sol = ik(Tt, q0=q0, ilimit=RTB_ILIMIT, slimit=RTB_SLIMIT, tol=RTB_TOL, joint_limits=True)
        times.append(clock() - t0)
        qs.append(np.asarray(sol.q, dtype=float))
        claimed.append(bool(sol.success))
        its.append(sol.iterations)
        searches.append(sol.searches)
    q = np.array(qs)
    ok, _, _ = check(robot.fk(q), tg.T, q, robot.lower, robot.upper)
    return Outcome(
        "RTB ik_LM",
        len(tg.T),
        ok,
        np.array(claimed),
        np.array(times),
        extra=dict(iterations=float(np.mean(its)), searches=float(np.mean(searches))),
    )


# ----------------------------------------------------------------------------- ikpy
def ikpy_frame(robot, peer, tg: Targets, limit: int) -> Outcome:
    """``chain.inverse_kinematics_frame(T, initial_position, orientation_mode="all",
    tol=1e-14)`` from home, then up to IKPY_RESTARTS restarts uniform within the limits until
    ikpy's OWN forward kinematics meets the tolerances (that acceptance is what "claimed"
    means for ikpy, which has no success flag). Only the first ``limit`` targets (slow)."""
    chain, full = peer.objects["chain"], peer.objects["full"]
    lo, hi = np.array(robot.lower), np.array(robot.upper)
    rng = np.random.default_rng(RESTART_SEEDS["ikpy"])
    home = np.array(robot.home)
    T = tg.T[:limit]

    def own_ok(x, Tt):
        Tg = chain.forward_kinematics(x)
        return (
            np.linalg.norm(Tg[:3, 3] - Tt[:3, 3]) <= POS_TOL
            and rotation_angle(Tg[:3, :3], Tt[:3, :3]) <= ROT_TOL
        )

    def one(Tt):
        for attempt in range(IKPY_RESTARTS + 1):
            q0 = home if attempt == 0 else lo + (hi - lo) * rng.random(robot.dof)
            x = chain.inverse_kinematics_frame(
                Tt, initial_position=full(q0), orientation_mode="all", tol=IKPY_TOL
            )
            if own_ok(x, Tt):
                return x[1:-1], True, attempt
        return x[1:-1], False, attempt

    qs, claimed, times, att = [], [], [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for Tt in T:
            t0 = clock()
            q, c, a = one(Tt)
            times.append(clock() - t0)
            qs.append(q)
            claimed.append(c)
            att.append(a)
    q = np.array(qs)
    ok, _, _ = check(robot.fk(q), T, q, robot.lower, robot.upper)
    return Outcome(
        "ikpy",
        len(T),
        ok,
        np.array(claimed),
        np.array(times),
        extra=dict(restarts=float(np.mean(att))),
    )
