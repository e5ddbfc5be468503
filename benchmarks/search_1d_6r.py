"""6R arms with only two intersecting or two parallel axes: kinchain's 1-D search against its
general many-start search and IK-Geo's 1-D search (ik-geo ``two_intersecting`` /
``two_parallel``), all against a many-start reference.

    python benchmarks/search_1d_6r.py [--quick]

Arms: random DH arms on random bases with random tools, of each class
(:func:`two_intersecting_arm`: axes 5 and 6 meeting, no other pair meeting or parallel;
:func:`two_parallel_arm`: axes 2 and 3 parallel, none meeting). Poses: FK of uniform joint
vectors (seed 7). The reference set of each pose: the branches of a ``REFERENCE_STARTS``-start
damped least-squares search (its own seed) and kinchain's answers, each checked by FK to
1e-10, clustered to 1e-6 rad. A branch counts as found when one answer lies within 1e-3 rad
of it on every joint (ik-geo's answers are scored as returned: its search leaves them about
1e-4 off). Rows: per-pose time (one pose per call, median), the branches found per pose
against the reference's, and the FK error of the answers (median / worst).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
_SRC = os.path.join(os.path.dirname(HERE), "src")
if os.path.isdir(os.path.join(_SRC, "kinchain")):
    sys.path.insert(0, _SRC)
import branch_count as bc  # noqa: E402
import numpy as np  # noqa: E402

import kinchain  # noqa: E402
from kinchain.ik import search  # noqa: E402
from kinchain.ik.geometry import _axes  # noqa: E402

try:
    import ik_geo
except ImportError:  # the peer is optional
    ik_geo = None

REFERENCE_STARTS = 1024


def _pose(rng: np.random.Generator, reach: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = kinchain.rotations.matrix_from_rpy(rng.uniform(-1, 1, 3))
    T[:3, 3] = rng.uniform(-reach, reach, 3)
    return T


def _arm(name: str, rows: list[tuple[float, float, float]], rng) -> kinchain.Robot:
    dh = [
        kinchain.DHRow(f"j{i + 1}", "revolute", a, alpha, d, 0.0, -np.pi, np.pi)
        for i, (a, alpha, d) in enumerate(rows)
    ]
    return kinchain.Robot.from_dh(dh, name=name, base=_pose(rng, 0.3), tool=_pose(rng, 0.1))


def _twist(rng) -> float:
    return float(rng.uniform(0.3, 2.8) * rng.choice([-1, 1]))


def two_intersecting_arm(seed: int) -> kinchain.Robot:
    """Axes 5 and 6 meeting (DH a_5 = 0), every other pair skew: IK-Geo's
    ``two_intersecting`` (a Kinova-like offset wrist)."""
    rng = np.random.default_rng(seed)
    rows = [
        (rng.uniform(0.05, 0.3), _twist(rng), rng.uniform(0.1, 0.3)),
        (rng.uniform(0.2, 0.5), _twist(rng), rng.uniform(-0.2, 0.2)),
        (rng.uniform(0.05, 0.3), _twist(rng), rng.uniform(-0.2, 0.2)),
        (rng.uniform(0.05, 0.2), _twist(rng), rng.uniform(0.1, 0.4)),
        (0.0, _twist(rng), rng.uniform(-0.1, 0.1)),
        (0.0, 0.0, rng.uniform(0.05, 0.2)),
    ]
    return _arm(f"two-intersecting-{seed}", rows, rng)


def two_parallel_arm(seed: int) -> kinchain.Robot:
    """Axes 2 and 3 parallel (DH alpha_2 = 0), every other pair skew: IK-Geo's
    ``two_parallel``."""
    rng = np.random.default_rng(seed)
    rows = [
        (rng.uniform(0.05, 0.3), _twist(rng), rng.uniform(0.1, 0.3)),
        (rng.uniform(0.3, 0.6), 0.0, rng.uniform(-0.2, 0.2)),
        (rng.uniform(0.05, 0.3), _twist(rng), rng.uniform(-0.2, 0.2)),
        (rng.uniform(0.05, 0.2), _twist(rng), rng.uniform(0.1, 0.4)),
        (rng.uniform(0.05, 0.2), _twist(rng), rng.uniform(-0.1, 0.1)),
        (0.0, 0.0, rng.uniform(0.05, 0.2)),
    ]
    return _arm(f"two-parallel-{seed}", rows, rng)


def numerical(robot: kinchain.Robot, T: np.ndarray, starts: int, seed: int = 99) -> np.ndarray:
    """The converged ends (k, 6) of ``starts`` damped least-squares solves of pose T, from
    uniform starts, without limits, to 1e-11."""
    wide = robot.with_limits(np.full(6, -4 * np.pi), np.full(6, 4 * np.pi))
    Q0 = np.random.default_rng(seed).uniform(-np.pi, np.pi, (starts, 6))
    res = wide.ik(np.broadcast_to(T, (starts, 4, 4)), Q0, method="dls", max_iter=100,
                  tol_position=1e-11, tol_rotation=1e-11)  # fmt: skip
    return res.q[res.success]


def ik_geo_solver(robot: kinchain.Robot):
    """ik-geo's 1-D search of the arm's class, T -> its answers in kinchain's joint values;
    points on the axes chosen as it wants them (axes 5, 6 meeting in one point)."""
    h, p = _axes(robot.chain)
    T0 = robot.fk(np.zeros(6))
    p = p.copy()
    if np.linalg.norm(np.cross(h[1], h[2])) < 1e-9:
        make = ik_geo.Robot.two_parallel
    else:
        A = np.array([[h[4] @ h[4], -h[4] @ h[5]], [h[4] @ h[5], -h[5] @ h[5]]])
        s, _ = np.linalg.solve(A, [h[4] @ (p[5] - p[4]), h[5] @ (p[5] - p[4])])
        p[4] = p[5] = p[4] + s * h[4]
        make = ik_geo.Robot.two_intersecting
    P = np.vstack([p[0], np.diff(p, axis=0), T0[:3, 3] - p[5]])
    return bc.ik_geo_answers(make(h.tolist(), P.tolist()), T0[:3, :3])


def _exact(robot, T, qs, tol) -> list[np.ndarray]:
    return [q for q in qs if np.abs(robot.fk(q) - T).max() <= tol]


def measure(robot: kinchain.Robot, poses: int) -> list[str]:
    Ts = robot.fk(np.random.default_rng(7).uniform(-np.pi, np.pi, (poses, 6)))
    impls = {
        "kinchain solve_all (1-D search)": lambda T: kinchain.ik.solve_all(robot, T).q,
        "kinchain general search (96 starts)": lambda T: search.branches(robot.chain, T[None])[0],
    }
    if ik_geo is not None:
        impls["ik-geo (1-D search)"] = ik_geo_solver(robot)
    answers: dict[str, list] = {k: [] for k in impls}
    times: dict[str, list] = {k: [] for k in impls}
    for T in Ts:
        for name, f in impls.items():
            t0 = time.perf_counter()
            out = f(T)
            times[name].append(time.perf_counter() - t0)
            answers[name].append([q for q in out if np.isfinite(q).all()])
    truth = []
    for k, T in enumerate(Ts):
        pool = _exact(robot, T, numerical(robot, T, REFERENCE_STARTS), 1e-10)
        for name in impls:
            if not name.startswith("ik-geo"):
                pool += _exact(robot, T, answers[name][k], 1e-10)
        truth.append(bc.distinct(pool, 1e-6))
    total = sum(len(t) for t in truth)
    rows = []
    for name in impls:
        found, errs = 0, []
        for k, T in enumerate(Ts):
            f, e = bc.score(robot, T, truth[k], answers[name][k])
            found += f
            errs += e
        rows.append(bc.row(robot.name, name, times[name], found, total, poses, errs))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    arms, poses = (1, 10) if args.quick else (3, 30)
    print(bc.HEADER)
    for make in (two_intersecting_arm, two_parallel_arm):
        for a in range(arms):
            print("\n".join(measure(make(1 + a), poses)), flush=True)
    print()
    print(f"- reference: a {REFERENCE_STARTS}-start search per pose, with every exact answer "
          "of the implementations")  # fmt: skip
    print(f"- ik-geo: {'not installed' if ik_geo is None else 'ik-geo 1.0.3 (Rust, IK-Geo)'}")
    print(f"- load average: {os.getloadavg()[0]:.2f} (2 cores shared; timings are rough)")


if __name__ == "__main__":
    main()
