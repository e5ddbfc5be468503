"""The lecture's 2-link planar arm: elbow up and elbow down, and a point out of reach.

From the law of cosines the lecture gets theta2 = +-acos((x^2 + y^2 - L1^2 - L2^2) / (2 L1 L2))
and theta1 = atan2(y, x) - atan2(L2 sin theta2, L1 + L2 cos theta2): two solutions, one per
elbow. ``kinchain.ik.planar_2r(x, y, L1, L2)`` returns both (branch 0 with theta2 >= 0); the
built-in ``planar2r`` robot (L1 = 0.5 m, L2 = 0.4 m, lengths overridable with
``kinchain.load("planar2r", L1=..., L2=...)``) checks them by FK. A point farther than
L1 + L2 gets NaN branches (as ``kinchain.ik.solve_all`` gives them), and
``robot.ik(..., method="analytic")`` reports it as a failed result. Writes planar_2r.png
(both elbows, the reachable annulus and the unreachable point) into $KINCHAIN_OUT.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import kinchain  # noqa: E402

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))
np.set_printoptions(precision=4, suppress=True)


def main() -> None:
    arm = kinchain.load("planar2r")
    L1, L2 = (row.a for row in arm.dh)
    print(f"{arm.name}: {arm.description}, L1 = {L1} m, L2 = {L2} m")
    print(f"  reachable: {abs(L1 - L2):.2f} m <= sqrt(x^2 + y^2) <= {L1 + L2:.2f} m\n")

    x, y = 0.6, 0.35
    sols = kinchain.ik.planar_2r(x, y, L1, L2)  # (2, 2): branch, (theta1, theta2)
    elbows = []
    for b, q in enumerate(sols):
        T = arm.fk(q)
        elbow = arm.frames(q)[1, :3, 3]
        # which side of the shoulder-to-target line the elbow is on
        side = "up" if x * elbow[1] - y * elbow[0] > 0 else "down"
        elbows.append(side)
        print(
            f"branch {b}: theta1 = {np.rad2deg(q[0]):8.3f} deg, "
            f"theta2 = {np.rad2deg(q[1]):8.3f} deg"
            f" (elbow {side}); FK -> ({T[0, 3]:.6f}, {T[1, 3]:.6f}), "
            f"error {np.hypot(T[0, 3] - x, T[1, 3] - y):.1e} m"
        )

    # The same through the Robot: every branch in .solutions, .q the in-limit one nearest q0.
    res = arm.ik([x, y, 0.0], method="analytic")
    print(f"\narm.ik([x, y, 0], method='analytic'): {res.message}, q = {np.rad2deg(res.q)} deg")
    print(f"  (nearest to home {np.rad2deg(arm.home)} deg; all branches in res.solutions)")

    far = (1.0, 0.5)
    none = kinchain.ik.planar_2r(*far, L1, L2)
    print(f"\nkinchain.ik.planar_2r{far}: out of reach, every branch NaN: {np.isnan(none).all()}")
    res = arm.ik([*far, 0.0], method="analytic")
    print(
        f"arm.ik({list(far)} + [0], method='analytic'): success={res.success}, "
        f"message {res.message!r}"
    )

    # ---- picture
    fig = Figure(figsize=(7, 6.5), layout="constrained")
    ax = fig.add_subplot()
    t = np.linspace(0, 2 * np.pi, 300)
    for r, style in ((L1 + L2, "-"), (abs(L1 - L2), "--")):
        ax.plot(r * np.cos(t), r * np.sin(t), style, color="0.6", lw=1)
    ax.fill((L1 + L2) * np.cos(t), (L1 + L2) * np.sin(t), color="0.93", label="reachable annulus")
    ax.fill(abs(L1 - L2) * np.cos(t), abs(L1 - L2) * np.sin(t), color="white")
    for q, side, colour in zip(sols, elbows, ("tab:blue", "tab:orange")):
        pts = arm.frames(q)[:, :2, 3]  # base, elbow, end effector
        label = f"elbow {side}: ({np.rad2deg(q[0]):.1f}, {np.rad2deg(q[1]):.1f}) deg"
        ax.plot(pts[:, 0], pts[:, 1], "o-", lw=3, ms=7, color=colour, label=label)
    ax.plot(x, y, "k*", ms=14, label=f"target ({x}, {y})")
    ax.plot(*far, "rx", ms=12, mew=3, label=f"{far}: out of reach")
    ax.set_aspect("equal")
    ax.set_xlim(-1.0, 1.2)
    ax.set_ylim(-1.0, 1.0)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(f"planar 2R arm, L1 = {L1} m, L2 = {L2} m: both IK branches", fontsize=10)
    path = OUT / "planar_2r.png"
    fig.savefig(path, dpi=100)
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
