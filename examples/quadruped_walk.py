"""A quadruped leg walking one step cycle with the lecture's closed-form leg IK.

The lecture "Robot Perception and Control" gives the DH table of a quadruped's right-front
leg (hip abduction, hip, knee; lengths L1, L2, L3) and a closed-form IK with a +- sign that
chooses the knee direction. kinchain loads that leg as ``kinchain.load("quadruped_leg")``
and solves it with ``kinchain.ik.quadruped_leg(p, L1, L2, L3)``, which returns both knee
branches for a batch of foot positions p in the leg's base frame.

In that frame (docs/conventions.md) the hip and knee axes are parallel to x0, the hip offset
L1 points along +x0, and at zero angles the leg hangs along -y0; so the foot walks in the
y0-z0 plane: z0 forward, y0 up. The step path: a straight stance stroke (the foot pushes back
along the ground while the body moves forward) and a half-ellipse swing that lifts the foot
and brings it forward again. Every sample is solved in one batched call, one knee branch is
kept for the whole cycle (the one with the knee angle <= 0, like the home pose), and FK of
the answers is compared with the path. Writes quadruped_walk.png into $KINCHAIN_OUT.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import kinchain  # noqa: E402
from kinchain.plot import chain_points  # noqa: E402

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))
np.set_printoptions(precision=4, suppress=True)

STEP = 0.16  # stride length along z0 [m]
HEIGHT = 0.06  # swing height [m]
GROUND = -0.30  # foot height y0 during stance [m] (the hip is at y0 = 0)
SAMPLES = 80


def step_path(x: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Foot positions (n, 3) of one cycle and the phase in [0, 1): stance, then swing."""
    phase = np.linspace(0.0, 1.0, n, endpoint=False)
    P = np.empty((n, 3))
    P[:, 0] = x
    stance = phase < 0.5
    u = phase[stance] / 0.5  # 0 -> 1 along the stance stroke
    P[stance, 1] = GROUND
    P[stance, 2] = STEP / 2 - STEP * u
    u = (phase[~stance] - 0.5) / 0.5  # 0 -> 1 along the swing
    P[~stance, 1] = GROUND + HEIGHT * np.sin(np.pi * u)
    P[~stance, 2] = -STEP / 2 * np.cos(np.pi * u)
    return P, phase


def main() -> None:
    leg = kinchain.load("quadruped_leg")
    L1, L2, L3 = (row.a for row in leg.dh if row.kind != "fixed")
    print(f"{leg.name}: {leg.description}")
    print(f"  joints {leg.joint_names}, L1 = {L1} m, L2 = {L2} m, L3 = {L3} m")
    print(f"  foot at home {np.rad2deg(leg.home)} deg: {leg.fk(leg.home)[:3, 3]} m\n")

    # the foot a little outboard of the hip offset, so the abduction joint works too
    P, phase = step_path(L1 + 0.02, SAMPLES)
    branches = kinchain.ik.quadruped_leg(P, L1, L2, L3)  # (SAMPLES, 2, 3): both knees
    print(f"closed-form IK of {SAMPLES} foot positions in one call -> {branches.shape}")
    for b, name in enumerate(("knee >= 0", "knee <= 0")):
        q = branches[:, b]
        err = np.linalg.norm(leg.fk(q)[:, :3, 3] - P, axis=-1).max()
        jump = np.rad2deg(np.abs(np.diff(q, axis=0)).max())
        print(
            f"  branch {b} ({name}): FK round-trip error max {err:.2e} m, "
            f"within limits: {bool(leg.within_limits(q).all())}, largest step {jump:.2f} deg"
        )
    KNEE = 1  # keep one knee direction for the whole cycle (the home pose has knee -90 deg)
    Q = branches[:, KNEE]
    err = np.linalg.norm(leg.fk(Q)[:, :3, 3] - P, axis=-1)
    assert err.max() < 1e-12 and leg.within_limits(Q).all()
    lo, hi = np.rad2deg(Q.min(axis=0)), np.rad2deg(Q.max(axis=0))
    for name, a, b in zip(leg.joint_names, lo, hi):
        print(f"  {name:<14} {a:7.2f} .. {b:7.2f} deg over the cycle")

    # Robot.ik(method="analytic") gives all four branches (2 hip x 2 knee solutions) and picks
    # the in-limit branch nearest q0 (default: home): the same knee as ours here.
    res = leg.ik(P, method="analytic")
    print(
        f"\nleg.ik(P, method='analytic'): success rate {res.success_rate:.2f}, "
        f"solutions {res.solutions.shape}, same as branch {KNEE}: {np.allclose(res.q, Q)}"
    )

    # the out-of-reach check: a foot 0.5 m below the hip (L2 + L3 = 0.4 m)
    none = kinchain.ik.quadruped_leg([L1, -0.5, 0.0], L1, L2, L3)
    print(f"a foot out of reach: every branch NaN: {np.isnan(none).all()}")

    # ---- picture: side view (z0 forward, y0 up) of the path and the leg at a few phases
    fig = Figure(figsize=(12, 5.5), layout="constrained")
    ax = fig.add_subplot(1, 2, 1)
    ax.plot(P[:, 2], P[:, 1], "k-", lw=1.2, label="foot path (stance + swing)")
    shown = range(0, SAMPLES, SAMPLES // 8)
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, len(shown)))
    for k, colour in zip(shown, colours):
        pts = chain_points(leg, Q[k])[0]  # polyline through the frame and joint origins
        label = f"phase {phase[k]:.2f}"
        ax.plot(pts[:, 2], pts[:, 1], "o-", color=colour, lw=2.5, ms=4, label=label)
    other = chain_points(leg, branches[0, 1 - KNEE])[0]
    ax.plot(other[:, 2], other[:, 1], "--", color="0.5", lw=1.5, label="other knee branch, phase 0")
    ax.plot(0, 0, "k+", ms=14, mew=2)
    ax.annotate("hip", (0, 0), textcoords="offset points", xytext=(6, 6))
    ax.set_aspect("equal")
    ax.set_xlabel("z0, forward [m]")
    ax.set_ylabel("y0, up [m]")
    ax.set_title(f"{leg.name}: side view, knee branch {KNEE} (knee <= 0)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    ax = fig.add_subplot(1, 2, 2)
    for i, name in enumerate(leg.joint_names):
        ax.plot(phase, np.rad2deg(Q[:, i]), label=name)
    ax.axvspan(0.5, 1.0, color="0.9", label="swing")
    ax.set_xlabel("phase of the step cycle")
    ax.set_ylabel("joint angle [deg]")
    ax.set_title(f"joint angles; FK round-trip error max {err.max():.1e} m", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    path = OUT / "quadruped_walk.png"
    fig.savefig(path, dpi=100)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
