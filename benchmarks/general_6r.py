"""Every branch of a general 6R arm (no closed form): kinchain's many-start search against
IK-Geo's 2-D search (ik-geo ``Robot.gen_six_dof``), and both against a complete reference.

    python benchmarks/general_6r.py [--quick]

Arms: random DH 6R arms (a in [0.05, 0.4] m, alpha in [-pi, pi], d in [-0.3, 0.3] m; numpy
seeds 100..), none with intersecting or parallel axes. Poses: FK of uniform joint vectors
(seed 7). The reference set of each pose is a 2,048-start search (its own seed), clustered;
a branch counts as found by an implementation when one of its answers lies within 1e-3 rad
of it on every joint. ik-geo's answers are scored as returned (its search leaves them about
1e-5 off; kinchain's are refined to 1e-12). Rows: per-pose time (one pose per call, median of
the poses), the branches found per pose against the reference's, and the FK error of the
answers (median and worst).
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
from kinchain import DHRow  # noqa: E402
from kinchain.ik import search  # noqa: E402
from kinchain.ik.geometry import _axes  # noqa: E402

try:
    import ik_geo
except ImportError:  # the peer is optional
    ik_geo = None

REFERENCE_STARTS = 2048


def general_arm(seed: int) -> kinchain.Robot:
    rng = np.random.default_rng(seed)
    rows = [
        DHRow(
            f"j{i}",
            "revolute",
            rng.uniform(0.05, 0.4),
            rng.uniform(-np.pi, np.pi),
            rng.uniform(-0.3, 0.3),
            0.0,
            -np.pi,
            np.pi,
        )  # fmt: skip
        for i in range(6)
    ]
    return kinchain.Robot.from_dh(rows, name=f"random 6R (seed {seed})")


def reference(robot: kinchain.Robot, T: np.ndarray) -> list[np.ndarray]:
    """The distinct answers of REFERENCE_STARTS damped least-squares solves of T."""
    Q0 = np.random.default_rng(99).uniform(-np.pi, np.pi, (REFERENCE_STARTS, 6))
    res = robot.ik(np.broadcast_to(T, (REFERENCE_STARTS, 4, 4)), Q0, method="dls",
                   max_iter=60, tol_position=1e-11, tol_rotation=1e-11)  # fmt: skip
    return bc.distinct(res.q[res.success], 1e-6)


def ik_geo_solver(robot: kinchain.Robot):
    """(ik-geo's general 6R solver of the arm, T -> its answers in kinchain's joint values)."""
    h, p = _axes(robot.chain)
    T0 = robot.fk(np.zeros(6))
    P = np.vstack([p[0], np.diff(p, axis=0), T0[:3, 3] - p[5]])
    return bc.ik_geo_answers(ik_geo.Robot.gen_six_dof(h.tolist(), P.tolist()), T0[:3, :3])


def measure(seed: int, poses: int) -> list[str]:
    robot = general_arm(seed)
    Ts = robot.fk(np.random.default_rng(7).uniform(-np.pi, np.pi, (poses, 6)))
    truth = [reference(robot, T) for T in Ts]
    impls = {"kinchain solve_all (search)": None}
    if ik_geo is not None:
        impls["ik-geo gen_six_dof (2-D search)"] = ik_geo_solver(robot)
    rows = []
    for name, geo in impls.items():
        times, found, errs = [], 0, []
        for T, tr in zip(Ts, truth):
            t0 = time.perf_counter()
            if geo is None:
                b = kinchain.ik.solve_all(robot, T)
                answers = [q for q in b.q if np.isfinite(q).all()]
            else:
                answers = geo(T)
            times.append(time.perf_counter() - t0)
            f, e = bc.score(robot, T, tr, answers)
            found += f
            errs += e
        total = sum(len(t) for t in truth)
        rows.append(bc.row(robot.name, name, times, found, total, poses, errs))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    arms, poses = (1, 10) if args.quick else (3, 30)
    print(bc.HEADER)
    for a in range(arms):
        print("\n".join(measure(100 + a, poses)), flush=True)
    print()
    print(f"- reference: a {REFERENCE_STARTS}-start search per pose")
    print(f"- kinchain: {search.STARTS} starts")
    print(f"- ik-geo: {'not installed' if ik_geo is None else 'ik-geo (Rust, IK-Geo)'}")
    print(f"- load average: {os.getloadavg()[0]:.2f} (2 cores shared; timings are rough)")


if __name__ == "__main__":
    main()
