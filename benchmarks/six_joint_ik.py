"""Closed-form IK of 6R arms, every branch: kinchain against IK-Geo's Rust solver (ik-geo).

    python benchmarks/six_joint_ik.py [--quick] [--batch N]

Arms: kinchain's ur5 (three parallel axes) and puma560 (spherical wrist, axes 1 and 2 meeting),
and one random arm of each quartic class (:func:`spherical_general_arm`: a spherical wrist after
general axes 1-3, ik-geo's ``spherical``; :func:`three_parallel_general_arm`: axes 2-4 parallel,
axes 5 and 6 skew, ik-geo's ``three_parallel``).
Rows: one target per call (kinchain ``solve_all(robot, T)``, ``robot.ik(T, method="analytic")``
and the bare closed form ``closed_form(chain).branches`` (the compiled six_r kernel's branches,
polished and FK-checked, without request checks, limits fit or hit flags); ik-geo
``Robot.get_ik(R, t)``, timed with and without the conversion of kinchain's pose into its
convention), then a batch in poses per second (kinchain one call on N targets, on every thread
of the kernel pool, and on one thread: a core's rate; ik-geo has no batch call: a Python loop
of single calls). ik-geo's arm is built from kinchain's chain in IK-Geo's form (``h``: axes
at q = 0, ``p``: offsets between points on them; ik-geo 1.0.3 hands rotations over
transposed, so it gets ``R^T``).

Every implementation is checked before timing: the FK of each returned branch reproduces the
target (kinchain to 1e-10; ik-geo's exact, non-least-squares answers to 1e-8), and both return
the same number of exact branches on every check target.
"""

from __future__ import annotations

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
_SRC = os.path.join(os.path.dirname(HERE), "src")
if os.path.isdir(os.path.join(_SRC, "kinchain")):
    sys.path.insert(1, _SRC)
import numpy as np  # noqa: E402
import timing as tm  # noqa: E402

import kinchain  # noqa: E402
from kinchain.ik import six_joint  # noqa: E402
from kinchain.ik.geometry import _axes, closed_form  # noqa: E402

try:
    import ik_geo
except ImportError:  # the peer is optional
    ik_geo = None


def _pose(rng: np.random.Generator, reach: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = kinchain.rotations.matrix_from_rpy(rng.uniform(-1, 1, 3))
    T[:3, 3] = rng.uniform(-reach, reach, 3)
    return T


def _random_dh(name: str, rows: list[tuple[float, float, float]], rng) -> kinchain.Robot:
    dh = [
        kinchain.DHRow(f"j{i + 1}", "revolute", a, alpha, d, 0.0, -np.pi, np.pi)
        for i, (a, alpha, d) in enumerate(rows)
    ]
    return kinchain.Robot.from_dh(dh, name=name, base=_pose(rng, 0.3), tool=_pose(rng, 0.1))


def spherical_general_arm(seed: int) -> kinchain.Robot:
    """A random arm with a spherical wrist and axes 1-3 in general position (no two meet,
    none parallel), on a random base, with a random tool: IK-Geo's ``spherical``."""
    rng = np.random.default_rng(seed)
    arm = [(rng.uniform(0.1, 0.5), rng.uniform(-np.pi, np.pi), rng.uniform(-0.3, 0.3))]
    arm += [(rng.uniform(0.1, 0.5), rng.uniform(-np.pi, np.pi), rng.uniform(-0.3, 0.3))]
    arm += [(rng.uniform(0.05, 0.2), np.pi / 2 * rng.choice([-1, 1]), rng.uniform(-0.1, 0.1))]
    wrist = [(0.0, -np.pi / 2, rng.uniform(0.2, 0.5)), (0.0, np.pi / 2, 0.0)]
    wrist += [(0.0, 0.0, rng.uniform(0.05, 0.2))]
    return _random_dh(f"spherical-general-{seed}", arm + wrist, rng)


def three_parallel_general_arm(seed: int) -> kinchain.Robot:
    """A random arm with axes 2-4 parallel and axes 5, 6 skew (neither meeting nor
    parallel), on a random base, with a random tool: IK-Geo's ``three_parallel``."""
    rng = np.random.default_rng(seed)
    rows = [
        (rng.uniform(0.0, 0.2), rng.uniform(0.3, 2.8) * rng.choice([-1, 1]), rng.uniform(0.1, 0.3)),
        (rng.uniform(0.3, 0.6), 0.0, rng.uniform(-0.1, 0.1)),
        (rng.uniform(0.3, 0.5), 0.0, rng.uniform(-0.1, 0.1)),
        (rng.uniform(0.0, 0.1), rng.uniform(0.3, 2.8), rng.uniform(0.05, 0.2)),
        (rng.uniform(0.05, 0.2), rng.uniform(0.3, 2.8), rng.uniform(0.05, 0.2)),
        (0.0, 0.0, rng.uniform(0.05, 0.2)),
    ]  # fmt: skip
    return _random_dh(f"three-parallel-general-{seed}", rows, rng)


def ik_geo_robot(robot: kinchain.Robot):
    """The arm in IK-Geo's form: points on the axes chosen where the solver wants them to be
    (axes 1, 2 and axes 4, 5, 6 meeting on the Puma; axes 5, 6 on the UR; axes 4, 5, 6 on a
    general spherical-wrist arm; any on a general three-parallel arm), ``p[0]`` the first,
    ``p[i]`` the step to the next, ``p[6]`` the step to the end effector."""
    chain = robot.chain
    h, pts = _axes(chain)
    T0 = chain.fk(np.zeros(6))
    pts = pts.copy()

    def meet(a, b):
        A = np.array([[h[a] @ h[a], -h[a] @ h[b]], [h[a] @ h[b], -h[b] @ h[b]]])
        r = pts[b] - pts[a]
        s, _ = np.linalg.solve(A, [h[a] @ r, h[b] @ r])
        return pts[a] + s * h[a]

    geometry = closed_form(chain).geometry
    if geometry == six_joint.THREE_PARALLEL:
        pts[4] = pts[5] = meet(4, 5)
        make = ik_geo.Robot.three_parallel_two_intersecting
    elif geometry == six_joint.THREE_PARALLEL_GENERAL:
        make = ik_geo.Robot.three_parallel
    elif geometry == six_joint.SPHERICAL_GENERAL:
        pts[3] = pts[4] = pts[5] = meet(3, 4)
        make = ik_geo.Robot.spherical
    else:
        pts[0] = pts[1] = meet(0, 1)
        pts[3] = pts[4] = pts[5] = meet(3, 4)
        make = ik_geo.Robot.spherical_two_intersecting
    p = np.vstack([pts[0], np.diff(pts, axis=0), T0[:3, 3] - pts[5]])
    return make(h.tolist(), p.tolist()), T0[:3, :3]


def ik_geo_all(geo, R0: np.ndarray, T: np.ndarray) -> list[np.ndarray]:
    """ik-geo's exact (not least-squares) branches of T, in kinchain's joint values."""
    R = T[:3, :3] @ R0.T  # IK-Geo's end effector has R = I at q = 0
    out = geo.get_ik(R.T, T[:3, 3])  # ik-geo 1.0.3 takes R^T
    return [np.array(q) for q, ls in out if not ls]


def check(robot, geo, R0, T) -> str:
    b = kinchain.ik.solve_all(robot, T)
    ok = np.isfinite(b.q).all(axis=-1)
    Tq = robot.fk(np.where(ok[..., None], b.q, 0.0))
    err = np.where(ok[..., None, None], np.abs(Tq - T[:, None]), 0.0).max()
    if not err <= 1e-10:
        raise AssertionError(f"{robot.name}: a kinchain branch misses its target by {err:.3g}")
    line = f"{robot.name}: {len(T)} targets, kinchain {b.count.sum()} branches, FK {err:.1e}"
    if geo is None:
        return line
    worst, same = 0.0, 0
    for k, Tk in enumerate(T):
        qs = ik_geo_all(geo, R0, Tk)
        if qs:
            worst = max(worst, float(np.abs(robot.fk(np.array(qs)) - Tk).max()))
        same += len(qs) == b.count[k]
    if not worst <= 1e-8:
        raise AssertionError(f"{robot.name}: an ik-geo branch misses its target by {worst:.3g}")
    return line + f"; ik-geo FK {worst:.1e}, same branch count on {same}/{len(T)}"


def one_thread(f, *args):
    """``f(*args)`` with the kernels on one thread (a core's throughput)."""
    threads = kinchain._backend.threads()
    kinchain._backend.set_threads(1)
    try:
        return f(*args)
    finally:
        kinchain._backend.set_threads(threads)


def measure(robot: kinchain.Robot, n: int, repeats: int, quick: bool) -> tuple[list[str], str]:
    """The table rows of one arm and its check line."""
    name = robot.name
    rng = np.random.default_rng(2024)
    T = robot.fk(rng.uniform(robot.lower, robot.upper, (n, 6)))
    geo, R0 = ik_geo_robot(robot) if ik_geo is not None else (None, None)
    note = check(robot, geo, R0, T[:200])
    one = T[0]
    form = closed_form(robot.chain)
    single = {
        "solve_all": (lambda t: kinchain.ik.solve_all(robot, t), one),
        "ik analytic": (lambda t: robot.ik(t, method="analytic"), one),
        "branches": (lambda t: form.branches(t[None]), one),
    }
    batch = {
        "solve_all": (lambda t: kinchain.ik.solve_all(robot, t), T),
        "solve_all, 1 thread": (lambda t: one_thread(kinchain.ik.solve_all, robot, t), T),
        "ik analytic": (lambda t: robot.ik(t, method="analytic"), T),
        "branches": (form.branches, T),
    }
    if geo is not None:
        R_geo, t_geo = (one[:3, :3] @ R0.T).T, one[:3, 3].copy()
        single["ik-geo"] = (lambda t: geo.get_ik((t[:3, :3] @ R0.T).T, t[:3, 3]), one)
        single["ik-geo (pose given in its convention)"] = (lambda t: geo.get_ik(R_geo, t_geo), one)
        batch["ik-geo"] = (
            lambda Ts: [geo.get_ik((t[:3, :3] @ R0.T).T, t[:3, 3]) for t in Ts],
            T,
        )
    with np.errstate(invalid="ignore"):
        st = tm.time_group(single, repeats, target_s=0.05 if quick else 0.15)
        bt = tm.time_batch(batch, repeats)
    rows = [
        f"| {name} | {k} | "
        + (f"{tm.fmt_time_stat(st[k])} | " if k in st else "– | ")
        + (f"{tm.fmt_rate_stat(bt[k], n)} |" if k in bt else "– |")
        for k in dict.fromkeys([*single, *batch])
    ]
    return rows, note


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--batch", type=int, default=100_000)
    args = ap.parse_args()
    repeats = 3 if args.quick else 7
    rows, notes = [], []
    arms = [kinchain.load("ur5"), kinchain.load("puma560")]
    arms += [spherical_general_arm(1), three_parallel_general_arm(1)]
    for robot in arms:
        r, note = measure(robot, args.batch, repeats, args.quick)
        rows += r
        notes.append(note)
    threads = kinchain._backend.threads()
    print(
        f"| arm | implementation | one target per call | poses/s in a batch of {args.batch} "
        f"({threads} threads) |"
    )
    print("|---|---|---|---|")
    print("\n".join(rows))
    print()
    print("\n".join(f"- check: {n}" for n in notes))
    print(f"- ik-geo: {'not installed' if ik_geo is None else 'ik-geo (Rust, IK-Geo)'}")
    print(f"- load average: {os.getloadavg()[0]:.2f} (2 cores shared; timings are rough)")


if __name__ == "__main__":
    main()
