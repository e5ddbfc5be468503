"""The self-motion of a 7-joint arm in closed form: sweep the iiwa's arm angle, one pose fixed.

A 7R arm has a one-parameter family of configurations for each pose. On an S-R-S arm (the
iiwa, minibot-7R: spherical shoulder and wrist) the parameter is the arm angle psi, the
elbow's rotation about the shoulder-wrist line (convention: docs/ik.md, "7R arms: the
redundancy parameter"). ``kinchain.ik.solve_all(robot, T, redundancy=Redundancy.arm_angle(
psi))`` with ``psi`` of shape ``(S,)`` returns the 8 branches at every angle in one call:
8 closed loops of configurations, the pose unchanged along each. This script follows the
loop of a configuration, finds the arm angles at which it stays within the joint limits, and
picks the one farthest from them. Writes seven_joint_self_motion.png into $KINCHAIN_OUT.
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
from kinchain.ik import Redundancy, arm_angle, solve_all  # noqa: E402

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))


def main() -> None:
    iiwa = kinchain.load("iiwa14")
    q = np.array([0.3, 0.8, -0.4, -1.2, 0.5, 0.9, -0.2])
    T = iiwa.fk(q)
    psi = np.linspace(-np.pi, np.pi, 721)
    loops = solve_all(iiwa, T, redundancy=Redundancy.arm_angle(psi))  # (721, 8, 7)
    err = np.abs(iiwa.fk(loops.q) - T).max()
    print(f"{loops.geometry}\n  {loops.q.shape[0]} arm angles x 8 branches, FK error {err:.0e}")

    # the loop through q: the branch that holds q at q's own arm angle
    at = int(np.argmin(np.abs(psi - arm_angle(iiwa, q))))
    b = int(np.argmin(np.abs(loops.q[at] - q).max(axis=-1)))
    loop, inside = loops.q[:, b], loops.within_limits[:, b]
    print(f"  q's arm angle {float(arm_angle(iiwa, q)):.3f} rad, branch {b}")
    margin = np.min(np.minimum(loop - iiwa.lower, iiwa.upper - loop), axis=-1)
    best = int(np.argmax(np.where(inside, margin, -np.inf)))
    print(f"  within the limits for {inside.mean():.0%} of the arm angles;")
    print(f"  farthest from them at psi = {psi[best]:.3f} rad ({np.rad2deg(margin[best]):.1f} deg)")

    # ---- picture: the arm at four arm angles, the elbow's circle, the joints along the loop
    fig = Figure(figsize=(15, 6.5), layout="constrained")
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    for k in (best, (best + 180) % 720, (best + 360) % 720, (best + 540) % 720):
        plot.draw_chain(iiwa, loop[k], ax, target=T, title="")
    elbow = iiwa.frames(loop)[:, 3, :3, 3]  # DH frame 3 is on the elbow
    (line,) = ax.plot(*elbow.T, color="tab:red", lw=2, label="the elbow over the self-motion")
    ax.get_legend().remove()
    ax.legend(handles=[line], loc="upper left")
    ax.set_title(f"iiwa14: one pose, branch {b} at four arm angles")
    ax2 = fig.add_subplot(1, 2, 2)
    deg = np.rad2deg(loop)
    deg[1:][np.abs(np.diff(deg, axis=0)) > 180] = np.nan  # no line across a wrap at +-180
    for j in range(7):
        ax2.plot(psi, deg[:, j], label=f"q{j + 1}")
    ax2.fill_between(psi, -180, 180, where=~inside, color="0.85", label="outside the limits")
    ax2.axvline(psi[best], color="k", ls="--", lw=1, label="farthest from the limits")
    ax2.set(xlabel="arm angle psi (rad)", ylabel="joint angle (deg)", ylim=(-180, 180))
    ax2.set_title("the joints along the self-motion (solve_all, 721 arm angles, one call)")
    ax2.legend(fontsize=8, ncol=3)
    fig.savefig(OUT / "seven_joint_self_motion.png", dpi=80)
    print(f"wrote {OUT / 'seven_joint_self_motion.png'}")


if __name__ == "__main__":
    main()
