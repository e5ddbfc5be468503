"""Second-order kinematics: kinchain vs Pinocchio vs Robotics Toolbox, per configuration.

    python benchmarks/second_order.py [--quick] [--robots panda ur5]

Rows per robot (the arm built from kinchain's DH table by peers.py, checked against kinchain
to 1e-10 before anything is timed): the Jacobian (the yardstick), ``jacobian_dot(q, qd)``,
``hessian(q)`` and ``manipulability_gradient(q)``, for one configuration (a loop of single
calls) and per configuration of a batch of 100,000 (kinchain: one call; the peers take one
configuration per call, so their batch column is a Python loop over 2,000 of them).

Peers: Pinocchio ``computeJointJacobiansTimeVariation`` + ``updateFramePlacements`` +
``getFrameJacobianTimeVariation(LOCAL_WORLD_ALIGNED)`` (its J_dot); RTB ``ets.hessian0``
(C++) and ``DHRobot.jacob0_dot`` and ``DHRobot.jacobm`` (Python over numpy); ``DHRobot.hessian0`` is
checked too, not timed. The last column
is kinchain's time over its own ``robot.jacobian(q)`` in the same run.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "src"))

import dh_numpy  # noqa: E402
import numpy as np  # noqa: E402
import peers  # noqa: E402
import timing as tm  # noqa: E402

import kinchain  # noqa: E402

CHECK_TOL = 1e-10
BATCH = 100_000
PEER_BATCH = 2_000
KINDS = ("jacobian", "jacobian_dot", "hessian", "manipulability_gradient")


def pinocchio_jacobian_dot(robot) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """J_dot(q, qd) (6, dof) by Pinocchio, of the arm peers.py builds from robot's DH table."""
    tab = dh_numpy.DHTable.from_robot(robot)
    objects = peers.build_pinocchio(tab, robot.lower, robot.upper).objects
    model, data, fid, pin = (objects[k] for k in ("model", "data", "fid", "pin"))
    variation, place, get = (
        pin.computeJointJacobiansTimeVariation,
        pin.updateFramePlacements,
        pin.getFrameJacobianTimeVariation,
    )
    LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def jacobian_dot(q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        variation(model, data, q, qd)
        place(model, data)
        return get(model, data, fid, LWA)

    return jacobian_dot


def rtb_second_order(robot) -> dict[str, Callable]:
    """RTB's hessian (ets.hessian0, C++), jacobian_dot (DHRobot.jacob0_dot) and
    manipulability gradient (DHRobot.jacobm, dof >= 6) of peers.py's arm."""
    tab = dh_numpy.DHTable.from_robot(robot)
    dh, et = peers.build_rtb(tab, robot.lower, robot.upper, PEER_BATCH)
    arm, ets = dh.objects["robot"], et.objects["ets"]
    out = {
        "hessian": ets.hessian0,
        "dh_hessian": arm.hessian0,
        "jacobian_dot": arm.jacob0_dot,
    }
    if robot.dof >= 6:  # jacobm inverts J J^T
        out["manipulability_gradient"] = lambda q: arm.jacobm(q).ravel()
    return out


def check(robot, pin_jdot, rtb: dict[str, Callable], Q: np.ndarray, Qd: np.ndarray) -> None:
    """Every peer's answer equals kinchain's to CHECK_TOL on Q, Qd (else an AssertionError)."""
    for q, qd in zip(Q, Qd):
        ours = {
            "jacobian_dot": robot.jacobian_dot(q, qd),
            "hessian": robot.hessian(q),
            "manipulability_gradient": robot.manipulability_gradient(q),
        }
        theirs = {"pin jacobian_dot": pin_jdot(q, qd)}
        for kind, f in rtb.items():
            theirs[f"rtb {kind}"] = f(q, qd) if kind == "jacobian_dot" else f(q)
        for label, value in theirs.items():
            kind = label.split()[1].removeprefix("dh_")
            err = float(np.abs(value - ours[kind]).max())
            assert err <= CHECK_TOL, f"{robot.name}: {label} differs from kinchain by {err:.3g}"


def bench(name: str, repeats: int) -> list[str]:
    robot = kinchain.load(name)
    rng = np.random.default_rng(0)
    Q = rng.uniform(np.maximum(robot.lower, -2), np.minimum(robot.upper, 2), (BATCH, robot.dof))
    Qd = rng.normal(size=Q.shape)
    q, qd = Q[0].copy(), Qd[0].copy()
    pin_jdot, rtb = pinocchio_jacobian_dot(robot), rtb_second_order(robot)
    check(robot, pin_jdot, rtb, Q[:20], Qd[:20])
    ours: dict[str, Callable] = {
        "jacobian": lambda a: robot.jacobian(a[0]),
        "jacobian_dot": lambda a: robot.jacobian_dot(a[0], a[1]),
        "hessian": lambda a: robot.hessian(a[0]),
        "manipulability_gradient": lambda a: robot.manipulability_gradient(a[0]),
    }
    one = tm.time_group({k: (f, (q, qd)) for k, f in ours.items()}, repeats)
    many = tm.time_batch({k: (f, (Q, Qd)) for k, f in ours.items()}, repeats)
    peer_one: dict[str, tuple[Callable, object]] = {
        "pin jacobian_dot": (lambda a: pin_jdot(a[0], a[1]), (q, qd))
    }
    for kind, f in rtb.items():
        if kind == "dh_hessian":  # checked, not timed: ets.hessian0 is RTB's fast one
            continue
        g = (lambda a, f=f: f(a[0], a[1])) if kind == "jacobian_dot" else (lambda a, f=f: f(a[0]))
        peer_one[f"rtb {kind}"] = (g, (q, qd))
    p_one = tm.time_group(peer_one, repeats, max_calls=2_000)
    sub = list(zip(Q[:PEER_BATCH], Qd[:PEER_BATCH]))
    p_many = tm.time_batch(
        {k: (lambda items, g=g: [g(a) for a in items], sub) for k, (g, _) in peer_one.items()},
        max(3, repeats // 3),
    )
    rows = []
    for kind in KINDS:
        t1, tb = one[kind].median, many[kind].median / BATCH
        pin = p_one.get(f"pin {kind}")
        rt = p_one.get(f"rtb {kind}")
        cells = [
            f"{name} {kind}",
            tm.fmt_time_stat(one[kind]),
            tm.fmt_time(tb),
            tm.fmt_time(pin.median) if pin else "-",
            tm.fmt_time(p_many[f"pin {kind}"].median / PEER_BATCH) if pin else "-",
            tm.fmt_time(rt.median) if rt else "-",
            tm.fmt_time(p_many[f"rtb {kind}"].median / PEER_BATCH) if rt else "-",
            f"{t1 / one['jacobian'].median:.2f} / {tb / (many['jacobian'].median / BATCH):.2f}",
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="5 repeats instead of 15")
    parser.add_argument("--robots", nargs="+", default=["panda", "ur5"])
    args = parser.parse_args(argv)
    repeats = 5 if args.quick else 15
    print(
        "| row | kinchain, 1 config | kinchain, per config of 100,000 | Pinocchio, 1 | "
        "Pinocchio, per config (loop) | RTB, 1 | RTB, per config (loop) | kinchain / its "
        "jacobian (1 / batch) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name in args.robots:
        for row in bench(name, repeats):
            print(row, flush=True)
    print(f"\nkinchain threads: {kinchain._backend.threads()}; peers checked to {CHECK_TOL:g}.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
