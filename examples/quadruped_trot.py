"""The lecture's quadruped trotting: foot paths and body motion, joints by the closed form.

``kinchain.load_tree("quadruped")`` is four copies of the lecture's leg on an A1-sized trunk
(hips and joint limits from Unitree A1's URDF). A trot moves the diagonal pairs of legs
together: right-front with left-hind, then left-front with right-hind. Each foot is on the
ground (still, in the world) for half of the cycle and swings forward over a half-ellipse
for the other half, while the body moves forward at a constant speed, bobs and rolls a
little. The whole motion is one call: ``tree.ik(feet_world, base=T_world_body,
method="analytic")`` solves every foot of every sample by the leg's closed form, choosing
for each foot the in-limit branch nearest home (the knees keep A1's direction). FK of the
answers is checked against the foot paths. Writes quadruped_trot.png into $KINCHAIN_OUT,
and quadruped_trot.gif (an animation) when pillow is installed.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import kinchain  # noqa: E402
from kinchain.plot import chain_points  # noqa: E402
from kinchain.rotations import matrix_from_rpy  # noqa: E402

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))
np.set_printoptions(precision=4, suppress=True)

SPEED = 0.4  # body speed along x [m/s]
PERIOD = 0.5  # one gait cycle [s]
LIFT = 0.06  # swing height [m]
HEIGHT = 0.28  # body height above the ground [m]
CYCLES = 2
SAMPLES = 120
PHASE = {"FR_foot": 0.0, "FL_foot": 0.5, "RR_foot": 0.5, "RL_foot": 0.0}  # trot: diagonals
COLOURS = ("tab:red", "tab:blue", "tab:blue", "tab:red")  # a diagonal pair, one colour
STYLES = ("-", "--", "-", "--")  # left legs dashed


def body_poses(t: np.ndarray) -> np.ndarray:
    """T_world_body (n, 4, 4): forward at SPEED, bobbing twice and rolling once a cycle."""
    w = 2 * np.pi / PERIOD
    T = np.tile(np.eye(4), (t.size, 1, 1))
    rpy = np.stack([0.03 * np.sin(w * t), np.zeros_like(t), np.zeros_like(t)], axis=-1)
    T[:, :3, :3] = matrix_from_rpy(rpy)
    T[:, :3, 3] = np.stack([SPEED * t, np.zeros_like(t), HEIGHT + 0.01 * np.cos(2 * w * t)], -1)
    return T


def foot_paths(t: np.ndarray, neutral: np.ndarray) -> np.ndarray:
    """World positions (n, 4, 3) of the feet: stance (still on the ground) for half of the
    cycle, then a half-ellipse swing over one stride; at mid-stance a foot is at its
    ``neutral`` place under the body."""
    stride = SPEED * PERIOD  # the body moves one stride per cycle, a foot as much per swing
    P = np.empty((t.size, len(PHASE), 3))
    for k, offset in enumerate(PHASE.values()):
        cycle = t / PERIOD + offset
        n, u = np.floor(cycle), cycle % 1.0  # completed cycles, phase within this one
        swing = u >= 0.5
        s = np.where(swing, (u - 0.5) / 0.5, 0.0)  # 0 -> 1 along the swing
        done = n + np.where(swing, 0.5 - 0.5 * np.cos(np.pi * s), 0.0)  # strides so far
        x0 = neutral[k, 0] + stride * (0.25 - offset)  # under its hip at mid-stance
        P[:, k, 0] = x0 + stride * done
        P[:, k, 1] = neutral[k, 1]
        P[:, k, 2] = LIFT * np.sin(np.pi * s)
    return P


def main() -> None:
    tree = kinchain.load_tree("quadruped")
    print(tree)
    print(f"  joints {tree.joint_names[:3]} ... ({tree.dof}), frames {len(tree.links)}")
    t = np.linspace(0.0, CYCLES * PERIOD, SAMPLES, endpoint=False)
    bodies = body_poses(t)
    neutral = tree.fk(tree.home)[:, :3, 3] * [1, 1, 0]  # under the feet at home, on the ground
    feet = foot_paths(t, neutral)  # (SAMPLES, 4, 3) in the world

    start = time.perf_counter()
    res = tree.ik(feet, base=bodies, method="analytic")  # every foot of every sample
    took = time.perf_counter() - start
    err = np.linalg.norm(tree.fk(res.q, base=bodies)[..., :3, 3] - feet, axis=-1)
    print(
        f"closed-form IK of {SAMPLES} samples x 4 feet in one call: {took * 1e3:.1f} ms, "
        f"success rate {res.success_rate:.2f}, FK error max {err.max():.1e} m"
    )
    print(f"  branches per foot: {[s.shape for s in res.solutions]}")
    assert res.success_rate == 1.0 and err.max() < 1e-12 and tree.within_limits(res.q).all()
    jump = np.rad2deg(np.abs(np.diff(res.q, axis=0)).max())
    print(f"  largest joint step between samples {jump:.2f} deg (one branch throughout)")
    lo, hi = np.rad2deg(res.q.min(axis=0)), np.rad2deg(res.q.max(axis=0))
    for name, a, b in list(zip(tree.joint_names, lo, hi))[:3]:
        print(f"  {name:<18} {a:8.2f} .. {b:8.2f} deg")

    # ---- picture: three instants of a cycle, foot heights, and the front legs' joints
    fig = Figure(figsize=(13, 7), layout="constrained")
    grid = fig.add_gridspec(2, 3, height_ratios=(1, 1.4))
    per_cycle = SAMPLES // CYCLES
    for col, i in enumerate((per_cycle // 4, per_cycle // 2, 3 * per_cycle // 4)):
        side = fig.add_subplot(grid[0, col])
        draw_side(side, tree, res.q[i], bodies[i])
        for k in range(len(tree.tips)):
            side.plot(feet[:, k, 0], feet[:, k, 2], color=COLOURS[k], lw=0.6, alpha=0.5)
        side.axhline(0.0, color="0.4", lw=1)
        side.set_xlim(-0.45, 0.65)
        side.set_ylim(-0.02, 0.36)
        side.set_aspect("equal")
        side.set_xlabel("x, forward [m]")
        side.set_ylabel("z, up [m]")
        swinging = [tip for k, tip in enumerate(tree.tips) if feet[i, k, 2] > 0]
        side.set_title(f"t = {t[i]:.3f} s, swinging: {', '.join(swinging) or 'none'}", fontsize=9)
    grid_low = grid[1, :].subgridspec(1, 2)
    ax = fig.add_subplot(grid_low[0])
    for k, tip in enumerate(tree.tips):
        ax.plot(t, feet[:, k, 2] * 100, STYLES[k], color=COLOURS[k], label=tip)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("foot height [cm]")
    ax.set_title("diagonal pairs swing together (left legs dashed)", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    ax = fig.add_subplot(grid_low[1])
    for i, name in enumerate(tree.joint_names[:6]):
        ax.plot(t, np.rad2deg(res.q[:, i]), label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint angle [deg]")
    ax.set_title(f"front legs' joints (closed form); FK error max {err.max():.1e} m", fontsize=10)
    ax.set_ylim(-140, 180)  # room for the legend
    ax.legend(fontsize=7, ncol=3, loc="upper center")
    ax.grid(True, alpha=0.3)
    path = OUT / "quadruped_trot.png"
    fig.savefig(path, dpi=90)
    print(f"wrote {path}")
    write_gif(tree, res.q, bodies, feet)


def draw_side(ax, tree: kinchain.Tree, q: np.ndarray, body: np.ndarray) -> None:
    """The trunk (a bar between the right hips) and the legs, in the world's x-z plane; the
    left legs dashed (they are behind the right ones)."""
    hips = []
    for k, tip in enumerate(tree.tips):
        robot, cols = tree.robot_and_columns(tip)
        pts = chain_points(robot, q[cols])[0] @ body[:3, :3].T + body[:3, 3]
        ax.plot(pts[:, 0], pts[:, 2], STYLES[k], marker="o", color=COLOURS[k], lw=2, ms=3)
        hips.append(pts[0])
    ax.plot([hips[0][0], hips[2][0]], [hips[0][2], hips[2][2]], "k-", lw=5)


def write_gif(tree: kinchain.Tree, Q: np.ndarray, bodies: np.ndarray, feet: np.ndarray) -> None:
    """An animation of the trot, when pillow (matplotlib's PillowWriter) is installed."""
    try:
        import PIL  # noqa: F401
        from matplotlib.animation import FuncAnimation, PillowWriter
    except ImportError:
        print("pillow is not installed: no GIF")
        return
    fig = Figure(figsize=(6, 3), layout="constrained")
    ax = fig.add_subplot()

    def frame(i: int) -> None:
        ax.clear()
        draw_side(ax, tree, Q[i], bodies[i])
        ax.plot(feet[: i + 1, :, 0], feet[: i + 1, :, 2], "k:", lw=0.5)
        ax.axhline(0.0, color="0.4", lw=1)
        ax.set_xlim(-0.45, 1.1)
        ax.set_ylim(-0.02, 0.35)
        ax.set_aspect("equal")
        ax.set_title(f"t = {i * PERIOD * CYCLES / len(Q):.2f} s", fontsize=9)

    path = OUT / "quadruped_trot.gif"
    FuncAnimation(fig, frame, frames=range(0, len(Q), 3)).save(
        path, writer=PillowWriter(fps=10), dpi=60
    )
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
