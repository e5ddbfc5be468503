"""Batch IK: a 20 x 20 grid of targets solved in one call, and where the Panda can reach them.

Every kinchain function takes batches; ``robot.ik`` accepts targets of shape (..., 4, 4) and
solves them in parallel on all cores, returning results of the batch's shape. This script
asks the Panda (built-in DH model, flange frame) to reach a horizontal 20 x 20 grid of points
at z = 0.3 m with the flange pointing straight down, in one ``robot.ik`` call with the default
solver (damped least squares with seeded random restarts), then the same grid as
position-only targets (orientation free). It prints the success maps, the reasons of the
failures and the timing, checks every claimed success by FK, and writes batch_ik.png into
$KINCHAIN_OUT.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap, LogNorm  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

import kinchain  # noqa: E402
from kinchain.ik.result import MESSAGES  # noqa: E402
from kinchain.rotations import rotation_error  # noqa: E402

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))
N = 20
HEIGHT = 0.3  # m, the plane of the grid
SPAN = 0.95  # m, the grid covers [-SPAN, SPAN]^2


def grid_targets() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    xs = np.linspace(-SPAN, SPAN, N)
    X, Y = np.meshgrid(xs, xs, indexing="xy")  # row i = one y, column j = one x
    T = np.tile(np.diag([1.0, -1.0, -1.0, 1.0]), (N, N, 1, 1))  # z of the flange down
    T[..., 0, 3], T[..., 1, 3], T[..., 2, 3] = X, Y, HEIGHT
    return xs, X, T


def ascii_map(success: np.ndarray) -> str:
    """One line per grid row, +y at the top; '#' solved, '.' not."""
    return "\n".join("  " + "".join("#" if s else "." for s in row) for row in success[::-1])


def timed_ik(robot: kinchain.Robot, targets: np.ndarray) -> tuple[kinchain.ik.IKResult, float]:
    robot.ik(targets.reshape(-1, *targets.shape[2:])[:2])  # compile / warm up the kernels
    t0 = time.perf_counter()
    res = robot.ik(targets)
    return res, time.perf_counter() - t0


def main() -> None:
    robot = kinchain.load("panda")
    xs, X, T = grid_targets()
    print(f"{robot.name}: {N} x {N} targets on z = {HEIGHT} m, x, y in [-{SPAN}, {SPAN}] m")

    res, dt = timed_ik(robot, T)  # ONE call: T has shape (20, 20, 4, 4)
    print(f"\nfull poses, flange pointing down: robot.ik(T) with T.shape = {T.shape}")
    print(f"  -> res.q.shape = {res.q.shape}, success rate {res.success_rate:.3f}")
    print(
        f"  {dt * 1e3:.0f} ms for {T.shape[0] * T.shape[1]} targets "
        f"({dt / res.success.size * 1e3:.2f} ms per target, {os.cpu_count()} cores)"
    )
    reasons, counts = np.unique(res.message, return_counts=True)
    for r, c in zip(reasons, counts):
        print(f"  {c:4d} x {r}")
    print(ascii_map(res.success))
    Tq = robot.fk(res.q)  # check every claimed success independently
    pe = np.linalg.norm(Tq[..., :3, 3] - T[..., :3, 3], axis=-1)
    re = rotation_error(Tq[..., :3, :3], T[..., :3, :3])
    assert np.all((pe[res.success] <= 1e-6) & (re[res.success] <= 1e-6))
    assert robot.within_limits(res.q).all()  # answers stay within the limits, even failures

    P = T[..., :3, 3]
    res_p, dt_p = timed_ik(robot, P)  # positions (20, 20, 3): the orientation is free
    print(f"\nposition only: robot.ik(P) with P.shape = {P.shape}")
    print(f"  success rate {res_p.success_rate:.3f}, {dt_p * 1e3:.0f} ms")
    print(ascii_map(res_p.success))

    # ---- picture: the status of every target, and the iterations of the solved ones
    fig = Figure(figsize=(15, 5.8), layout="constrained")
    extent = (xs[0] - 0.05, xs[-1] + 0.05, xs[0] - 0.05, xs[-1] + 0.05)
    colours = ["tab:green", "tab:orange", "tab:red", "tab:purple", "0.3", "0.6", "0.8", "tab:brown"]
    cmap = ListedColormap(colours[: len(MESSAGES)])
    for k, (r, name) in enumerate(((res, "pose, flange down"), (res_p, "position only"))):
        ax = fig.add_subplot(1, 3, k + 1)
        status = np.asarray(r.status)
        ax.imshow(status, origin="lower", extent=extent, cmap=cmap, vmin=-0.5,
                  vmax=len(MESSAGES) - 0.5)  # fmt: skip
        ax.plot(0, 0, "k+", ms=14, mew=2)
        handles = [
            Patch(color=colours[c], label=f"{MESSAGES[c]} ({np.sum(status == c)})")
            for c in np.unique(status)
        ]
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13), fontsize=8)
        ax.set_title(f"{name}: {r.success_rate:.0%} solved (+ = base)", fontsize=10)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
    ax = fig.add_subplot(1, 3, 3)
    its = np.where(res.success, res.iterations, np.nan)
    im = ax.imshow(its, origin="lower", extent=extent, cmap="viridis", norm=LogNorm())
    fig.colorbar(im, ax=ax, label="iterations, restarts included (log scale)", shrink=0.8)
    ax.set_title(f"pose targets: iterations ({dt * 1e3:.0f} ms in total)", fontsize=10)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.suptitle(f"{robot.name}: one batched robot.ik call on a {N} x {N} grid at z = {HEIGHT} m")
    path = OUT / "batch_ik.png"
    fig.savefig(path, dpi=100)
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main()
