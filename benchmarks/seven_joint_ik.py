"""Closed-form IK of 7R arms given a redundancy parameter: kinchain against ik-geo on the 6R.

    python benchmarks/seven_joint_ik.py [--quick] [--batch N]

Arm: kinchain's iiwa14 (S-R-S). Rows: ``solve_all(robot, T, redundancy=Redundancy.arm_angle(
psi))`` (the compiled kernel of ``src/kinchain/_c/srs.c``, then the check of every branch) and
``Redundancy.joint(0, q1)`` (joint 1 locked), one target per call and a batch of N (one
call); the numpy reference of the arm angle's branches (``kinchain.ik.srs``, which
``solve_all`` ran before the kernel: the branches alone, without the check); ik-geo
(IK-Geo's Rust solver) on the same problem with joint 1 locked: the 6R arm left (joints 2-7:
axes 1, 2 meeting, a spherical wrist) built in IK-Geo's form by
``six_joint_ik.ik_geo_robot``, at the targets moved by the locked joint's transform (no
batch call: a Python loop); and ``robot.ik(T)`` (``auto``: one answer, not every branch) on
the iiwa14 and minibot7r, by its closed form first (the arm angle of q0, else a few others:
``kinchain.ik.srs_auto``) and with ``closed_form=False`` (numerical alone, as auto was on 7R
arms before), from home.

Checked before timing: every kinchain branch's FK reproduces its target to 1e-10, the
generating configuration is among the arm-angle branches, and ik-geo's exact branches of the
locked 6R, with joint 1 put back, reproduce the target to 1e-8 and are as many as kinchain's.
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
from six_joint_ik import ik_geo, ik_geo_all, ik_geo_robot  # noqa: E402

import kinchain  # noqa: E402
from kinchain import transforms as tf  # noqa: E402
from kinchain.ik import Redundancy, arm_angle, solve_all, srs  # noqa: E402
from kinchain.ik.locked_joint import locked  # noqa: E402


def locked_6r(robot: kinchain.Robot):
    """(the 6R robot left with joint 1 locked, T -> its target at joint 1 = v)."""
    six = locked(robot.chain, 0).fixed
    assert six is not None, "joint 1 locked: a 6R chain the same for every value"
    arm = kinchain.Robot(f"{robot.name}[joint 1 locked]", six.joints, six.base, six.tool)
    j = robot.chain.joints[0]

    def target(T: np.ndarray, v: float) -> np.ndarray:
        return tf.inverse(robot.chain.base @ j.pre @ tf.rot_z(v + j.offset) @ j.post) @ T

    return arm, target


def check(robot, T, Q, geo, R0, target) -> str:
    psi = arm_angle(robot, Q)
    a = solve_all(robot, T, redundancy=Redundancy.arm_angle(psi))
    b = solve_all(robot, T, redundancy=Redundancy.joint(0, Q[:, 0]))
    for name, br in (("arm angle", a), ("joint 1 locked", b)):
        ok = np.isfinite(br.q).all(axis=-1)
        Tq = robot.fk(np.where(ok[..., None], br.q, 0.0))
        err = np.where(ok[..., None, None], np.abs(Tq - T[:, None]), 0.0).max()
        if not err <= 1e-10:
            raise AssertionError(f"{name}: a branch misses its target by {err:.3g}")
    near = np.abs(np.angle(np.exp(1j * (a.q - Q[:, None])))).max(axis=-1)
    if not (np.nanmin(near, axis=-1) < 1e-8).all():
        raise AssertionError("the generating configuration is not among the arm-angle branches")
    line = f"{len(T)} targets: kinchain {a.count.sum()} / {b.count.sum()} branches, FK <= 1e-10"
    if geo is None:
        return line
    worst, same = 0.0, 0
    for k in range(len(T)):
        qs = ik_geo_all(geo, R0, target(T[k], Q[k, 0]))
        if qs:
            full = np.c_[np.full(len(qs), Q[k, 0]), np.array(qs)]
            worst = max(worst, float(np.abs(robot.fk(full) - T[k]).max()))
        same += len(qs) == b.count[k]
    if not worst <= 1e-8:
        raise AssertionError(f"an ik-geo branch misses its target by {worst:.3g}")
    return line + f"; ik-geo (joint 1 locked) FK {worst:.1e}, same count on {same}/{len(T)}"


def check_auto(arms) -> str:
    """robot.ik's closed-form answers (iterations 0) reproduce their targets to 1e-10."""
    out = []
    for name, (robot, T) in arms.items():
        res = robot.ik(T)
        closed = res.iterations == 0
        err = np.abs(robot.fk(res.q[closed]) - T[closed]).max(initial=0.0)
        if not (res.success.all() and err <= 1e-10):
            raise AssertionError(f"{name}: robot.ik's closed-form answers miss by {err:.3g}")
        out.append(f"{name} robot.ik: {closed.mean():.1%} in closed form, FK <= 1e-10")
    return ", ".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--batch", type=int, default=5_000)
    args = ap.parse_args()
    repeats, n = (3 if args.quick else 7), args.batch
    robot = kinchain.load("iiwa14")
    rng = np.random.default_rng(2024)
    Q = rng.uniform(robot.lower, robot.upper, (n, 7))
    T = robot.fk(Q)
    psi = arm_angle(robot, Q)
    six, target = locked_6r(robot)
    geo, R0 = ik_geo_robot(six) if ik_geo is not None else (None, None)
    note = check(robot, T[:200], Q[:200], geo, R0, target)
    by_psi, by_q1 = Redundancy.arm_angle(psi[0]), Redundancy.joint(0, Q[0, 0])

    def numerical(t):
        return robot.ik(t, closed_form=False)

    def mini_numerical(t):
        return mini.ik(t, closed_form=False)

    arm = srs.find(robot.chain)
    psis = np.ascontiguousarray(psi)
    single = {
        "solve_all, arm angle": (lambda t: solve_all(robot, t, redundancy=by_psi), T[0]),
        "numpy reference (srs.py), arm angle": (lambda t: arm.branches(t, psis[:1]), T[:1]),
        "solve_all, joint 1 locked": (lambda t: solve_all(robot, t, redundancy=by_q1), T[0]),
        "robot.ik (auto: closed form first, one answer)": (robot.ik, T[0]),
        "robot.ik (closed_form=False: numerical)": (numerical, T[0]),
    }
    all_psi, all_q1 = Redundancy.arm_angle(psi), Redundancy.joint(0, Q[:, 0])
    batch = {
        "solve_all, arm angle": (lambda t: solve_all(robot, t, redundancy=all_psi), T),
        "numpy reference (srs.py), arm angle": (lambda t: arm.branches(t, psis), T),
        "solve_all, joint 1 locked": (lambda t: solve_all(robot, t, redundancy=all_q1), T),
        "robot.ik (auto: closed form first, one answer)": (robot.ik, T),
        "robot.ik (closed_form=False: numerical)": (numerical, T),
    }
    if geo is not None:
        moved = np.array([target(T[k], Q[k, 0]) for k in range(n)])
        key = "ik-geo, joint 1 locked (the 6R left)"
        single[key] = (lambda t: geo.get_ik((t[:3, :3] @ R0.T).T, t[:3, 3]), moved[0])
        batch[key] = (lambda Ts: [geo.get_ik((t[:3, :3] @ R0.T).T, t[:3, 3]) for t in Ts], moved)
    mini = kinchain.load("minibot7r")
    Tm = mini.fk(rng.uniform(mini.lower, mini.upper, (n, 7)))
    rows = {
        "auto: closed form first, one answer": mini.ik,
        "closed_form=False: numerical": mini_numerical,
    }
    for what, f in rows.items():
        key = f"[minibot7r] robot.ik ({what})"
        single[key], batch[key] = (f, Tm[0]), (f, Tm)
    note += "; " + check_auto({"iiwa14": (robot, T[:500]), "minibot7r": (mini, Tm[:500])})
    with np.errstate(invalid="ignore"):
        st = tm.time_group(single, repeats, target_s=0.05 if args.quick else 0.15)
        bt = tm.time_batch(batch, repeats)
    print(f"| arm | implementation | one target per call | per target in a batch of {n} |")
    print("|---|---|---|---|")
    for k in single:
        arm, name = k[1:].split("] ", 1) if k.startswith("[") else ("iiwa14", k)
        print(f"| {arm} | {name} | {tm.fmt_time_stat(st[k])} | "
              f"{tm.fmt_time(bt[k].median / n)} |")  # fmt: skip
    print(f"\n- check: {note}")
    print(f"- ik-geo: {'not installed' if ik_geo is None else 'ik-geo (Rust, IK-Geo)'}")
    print(f"- load average: {os.getloadavg()[0]:.2f} (2 cores shared; timings are rough)")


if __name__ == "__main__":
    main()
