"""Every closed-form answer of a 6-joint arm: the UR5's 8 branches, and the Puma's within limits.

A UR5 (three parallel axes) and a Puma 560 (spherical wrist) have up to 8 joint vectors for a
pose: shoulder left or right, elbow up or down, wrist flipped or not. kinchain finds the
geometry from the chain (not from the robot's name) and solves it by Paden-Kahan / IK-Geo
subproblems: ``kinchain.ik.solve_all(robot, T)`` returns every branch that reaches ``T``,
how many there are, and which lie within the joint limits; ``robot.ik(T, q0=...,
method="analytic")`` picks the one within the limits nearest ``q0`` (a tracking controller's
current configuration). Writes six_joint_branches.png (the 8 UR5 postures) into
$KINCHAIN_OUT.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import kinchain  # noqa: E402
from kinchain import plot  # noqa: E402

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))
np.set_printoptions(precision=1, suppress=True, linewidth=110)


def show(robot: kinchain.Robot, T: np.ndarray) -> kinchain.ik.IKBranches:
    every = kinchain.ik.solve_all(robot, T)
    print(f"{robot.name}: {every.geometry}\n  {every.count} branches reach the target:")
    for k, q in enumerate(every.q):
        if np.isnan(q).any():
            continue
        err = np.abs(robot.fk(q) - T).max()
        where = "within limits" if every.within_limits[k] else "outside the limits"
        print(f"  {k}: q = {np.rad2deg(q)} deg, FK error {err:.0e}, {where}")
    return every


def main() -> None:
    ur5 = kinchain.load("ur5")
    q_now = np.array([0.4, -1.3, 1.6, -0.9, 1.2, 0.3])
    T = ur5.fk(q_now + 0.02)  # the next pose of a path, a little way from q_now
    every = show(ur5, T)
    res = ur5.ik(T, q0=q_now, method="analytic")
    print(f"  ur5.ik(T, q0=q_now, method='analytic'): {res.message}, q = {np.rad2deg(res.q)} deg")
    print(f"  (the branch nearest q_now: it moved by {np.abs(res.q - q_now).max():.3f} rad)\n")

    puma = kinchain.load("puma560")
    show(puma, puma.fk(np.deg2rad([30, 40, -120, 20, 50, 10])))

    # ---- picture: the UR5's 8 postures for the one pose
    fig = Figure(figsize=(16, 8.5), layout="constrained")
    for k, q in enumerate(every.q):
        ax = fig.add_subplot(2, 4, k + 1, projection="3d")
        plot.draw_chain(ur5, q, ax, target=T, title=f"branch {k}")
        if k:
            ax.get_legend().remove()
    fig.suptitle("ur5: the 8 closed-form branches of one pose (kinchain.ik.solve_all)")
    fig.savefig(OUT / "six_joint_branches.png", dpi=80)
    print(f"wrote {OUT / 'six_joint_branches.png'}")


if __name__ == "__main__":
    main()
