"""Pictures of serial chains with matplotlib (optional: ``pip install 'kinchain[plot]'``).

matplotlib is imported inside the functions only, so ``import kinchain`` never loads it;
figures are drawn on :class:`matplotlib.figure.Figure` objects and saved by the Agg
renderer, without pyplot or any global backend change. Lengths are in metres.

- :func:`draw_chain` / :func:`plot_chain`: links as lines between frame origins (through
  each joint's origin), joint axes as short arrows, RGB (x, y, z) triads at the base and
  the end effector, optionally a target pose (dashed triad) or point;
- :func:`ik_trace`, :func:`plot_convergence`, :func:`plot_ik`: error per iteration of the
  library's numerical IK (``robot.ik`` re-run with a growing iteration budget);
- :func:`plot_workspace`: end-effector positions of joint vectors sampled within limits;
- :func:`plot_reachability`: slices through a :mod:`kinchain.reach` map.

In a notebook, draw into a figure of your own and let the cell display it (no pyplot)::

    from matplotlib.figure import Figure
    fig = Figure(figsize=(6, 6))
    kinchain.plot.draw_chain(robot, q, fig.add_subplot(projection="3d"), target=T)
    fig

(examples/notebook_plot.py: two poses side by side). A ``Robot`` shows its DH table and
limits as HTML when it is a cell's last expression.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .errors import InputError, KinchainError
from .rotations import rotation_error

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .reach import ReachabilityMap
    from .robot import Robot
    from .tree import Tree

__all__ = [
    "chain_points",
    "draw_chain",
    "draw_convergence",
    "have_matplotlib",
    "ik_trace",
    "plot_chain",
    "plot_convergence",
    "plot_ik",
    "plot_reachability",
    "plot_workspace",
    "sample_joints",
]

RGB = ("tab:red", "tab:green", "tab:blue")


NEEDS_MATPLOTLIB = "plotting needs matplotlib: pip install 'kinchain[plot]'"


def have_matplotlib() -> bool:
    """Whether matplotlib (the ``plot`` extra) imports: the pictures can be drawn."""
    try:
        _figure_class()
    except KinchainError:
        return False
    return True


def _figure_class() -> type[Figure]:
    try:
        from matplotlib.figure import Figure
        from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers projection="3d")
    except ImportError:  # depends on the environment
        raise KinchainError(NEEDS_MATPLOTLIB) from None
    return Figure


def _figure(**kw: Any) -> Figure:
    return _figure_class()(**kw)


def _save(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` to ``path``, in the format its suffix names (``.png`` added when there
    is none); returns the path written."""
    path = Path(path)
    if not path.suffix:
        path = path.with_name(path.name + ".png")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    return path


def chain_points(robot: Robot, q: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polyline of the links ``(2 n + 1, 3)`` (frame 0, joint 1, frame 1, ..., frame n),
    joint origins ``(n, 3)`` and unit joint axes ``(n, 3)``, all in the base frame."""
    Ts = robot.frames(q)
    joint_frames = np.array([Ts[i] @ j.pre for i, j in enumerate(robot.joints)])
    pts = [Ts[0, :3, 3]]
    for i in range(robot.dof):
        pts += [joint_frames[i, :3, 3], Ts[i + 1, :3, 3]]
    return np.array(pts), joint_frames[:, :3, 3], joint_frames[:, :3, 2]


def _triad(ax: Any, T: np.ndarray, length: float, style: str = "-", label: str = "") -> np.ndarray:
    o = T[:3, 3]
    tips = []
    for k in range(3):
        tip = o + length * T[:3, k]
        ax.plot(*np.c_[o, tip], style, color=RGB[k], lw=2.2 if style == "-" else 1.6)
        tips.append(tip)
    if label:  # at the tip of the x axis (base, ee) or of the dashed z axis (target)
        ax.text(*(tips[2] if style != "-" else tips[0]), f" {label}", fontsize=8)
    return np.array(tips)


def _equal_3d(ax: Any, pts: np.ndarray) -> None:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    center, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 0.05) * 1.08
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def draw_chain(
    robot: Robot | Tree,
    q: ArrayLike,
    ax: Any = None,
    target: ArrayLike | None = None,
    title: str = "",
) -> Any:
    """Draw the chain at joint values ``q`` ``(dof,)`` on a 3-D axes (a new one if ``None``).

    ``target`` is an optional pose ``(4, 4)`` (drawn as a longer dashed triad) or position
    ``(3,)``; ``title`` goes above the joint values. A :class:`~kinchain.Tree` draws every
    tip's chain from its base at ``q`` ``(tree.dof,)``, each tip's triad labelled with its
    name; its ``target`` is one per tip, ``(n_tips, 4, 4)`` or ``(n_tips, 3)``. Returns the
    axes; the limits are a cube around everything drawn (equal aspect).
    """
    if ax is None:
        ax = _figure(figsize=(7, 7)).add_subplot(projection="3d")
    q = _validate.joints(q, robot.dof)
    if q.ndim != 1:
        raise InputError(f"q must be one configuration ({robot.dof},), got shape {q.shape}")
    chains = _chains(robot, q, target)
    T0 = robot.frames(q)[0]  # the base frame (a tree's chains start at their mounts)
    lines = [chain_points(r, qk) for r, qk, _, _ in chains]
    lines = [(np.vstack([T0[:3, 3], pts]), o, a) for pts, o, a in lines]  # from the base
    reach = [float(np.linalg.norm(pts - T0[:3, 3], axis=1).max()) for pts, _, _ in lines]
    size = max(*reach, 0.1)
    drawn = [_triad(ax, T0, 0.15 * size, label="base")]
    for k, ((r, qk, tip, t), line) in enumerate(zip(chains, lines)):
        drawn += _draw_one(ax, line, r.fk(qk), tip, t, size, legend=k == 0)
    for k, name in enumerate("xyz"):  # legend entries of the RGB triads
        ax.plot([], [], "-", color=RGB[k], label=f"{name} axis of a frame")
    _equal_3d(ax, np.vstack(drawn))
    ax.legend(loc="upper left", fontsize=7, framealpha=0.8)
    deg = np.round(np.where(np.array(robot.joint_kinds) == "revolute", np.rad2deg(q), q), 1) + 0.0
    qs = f"{robot.name}, q = [{', '.join(f'{v:.1f}' for v in deg)}] (deg / m)"
    ax.set_title(f"{title}\n{qs}" if title else qs, fontsize=9)
    return ax


def _chains(
    robot: Robot | Tree, q: np.ndarray, target: ArrayLike | None
) -> list[tuple[Robot, np.ndarray, str, np.ndarray | None]]:
    """(chain, its joint values, tip label, its target or None) of each chain drawn: the
    robot itself ("ee"), or each tip's chain of a tree."""
    from .tree import Tree

    if not isinstance(robot, Tree):
        return [(robot, q, "ee", None if target is None else np.asarray(target, dtype=float))]
    n = len(robot.tips)
    ts: list[np.ndarray | None] = [None] * n
    if target is not None:
        t = _validate.as_float_array(target, "target")
        if t.shape not in ((n, 3), (n, 4, 4)):
            raise InputError(
                f"target of tree {robot.name!r}: one per tip {list(robot.tips)}, shape "
                f"({n}, 3) or ({n}, 4, 4), got shape {t.shape}"
            )
        ts = list(t)
    chains = zip(robot.robots, robot.columns, robot.tips, ts)
    return [(r, q[cols], tip, t) for r, cols, tip, t in chains]


def _draw_one(
    ax: Any,
    line: tuple[np.ndarray, np.ndarray, np.ndarray],
    T_tip: np.ndarray,
    tip: str,
    target: np.ndarray | None,
    size: float,
    legend: bool,
) -> list[np.ndarray]:
    """One chain on ``ax``: its links, joints and joint axes (``line``: the polyline, joint
    origins and axes of :func:`chain_points`), its tip's triad labelled ``tip`` and its
    target; returns the points drawn. ``legend``: label the artists (the first chain)."""

    def label(text: str) -> str:
        return text if legend else "_nolegend_"

    pts, origins, axes = line
    ax.plot(*pts.T, "-", color="0.3", lw=3, solid_capstyle="round", label=label("links"))
    ax.scatter(
        *origins.T, color="tab:orange", s=28, depthshade=False, label=label("joints"), zorder=3
    )
    ax.quiver(
        *origins.T,
        *(0.12 * size * axes).T,
        color="tab:purple",
        arrow_length_ratio=0.35,
        lw=1.4,
        label=label("joint axes (+z)"),
    )
    drawn = [pts, origins + 0.12 * size * axes, _triad(ax, T_tip, 0.15 * size, label=tip)]
    if target is not None:
        t = target
        if t.shape == (4, 4):
            drawn.append(_triad(ax, t, 0.3 * size, style="--", label="target"))
            ax.plot([], [], "--", color="0.4", label=label("target frame (dashed)"))
            t = t[:3, 3]
        ax.scatter(*t, color="k", marker="x", s=60, depthshade=False, label=label("target"))
        drawn.append(t[None])
    return drawn


def plot_chain(
    robot: Robot | Tree,
    q: ArrayLike,
    path: str | Path,
    target: ArrayLike | None = None,
    title: str = "",
) -> Path:
    """Draw the chain (or tree) at ``q`` (see :func:`draw_chain`) into a picture file;
    returns the path written (``.png`` added when ``path`` has no suffix)."""
    fig = _figure(figsize=(7, 7))
    draw_chain(robot, q, fig.add_subplot(projection="3d"), target, title)
    return _save(fig, path)


def ik_trace(
    robot: Robot,
    target: ArrayLike,
    q0: ArrayLike | None = None,
    *,
    method: str = "dls",
    max_iter: int = 100,
    **options: Any,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
    """Errors per iteration of ``robot.ik(target, q0, method=method, restarts=0)``.

    The library's own solver is re-run with ``max_iter = 1, 2, ...`` from the same start
    (deterministic without restarts, so run k is the first k iterations of one run) until it
    stops by itself; entry 0 is the error at the start. Quadratic in the iterations, which
    is fine for a plot. Returns ``(q, position_errors, rotation_errors, final IKResult)``.
    """
    start = robot.home if q0 is None else np.asarray(q0, dtype=float)
    t = np.asarray(target, dtype=float)
    T0 = robot.fk(np.clip(start, robot.lower, robot.upper))
    pose = t.shape == (4, 4)
    pe = [float(np.linalg.norm((t[:3, 3] if pose else t) - T0[:3, 3]))]
    re = [float(rotation_error(T0[:3, :3], t[:3, :3])) if pose else 0.0]
    res = None
    for k in range(1, max_iter + 1):
        res = robot.ik(target, start, method=method, restarts=0, max_iter=k, **options)
        if int(res.iterations) < k:  # the solver stopped by itself after k - 1 iterations
            break
        pe.append(float(res.position_error))
        re.append(float(res.rotation_error))
        if bool(res.success):
            break
    assert res is not None
    return np.asarray(res.q), np.array(pe), np.array(re), res


def draw_convergence(ax: Any, errors: ArrayLike, title: str = "") -> Any:
    """Errors per iteration on a log scale: ``(K,)`` position or ``(K, 2)`` [position, rotation]."""
    e = np.asarray(errors, dtype=float)
    e = e[:, None] if e.ndim == 1 else e
    it = np.arange(e.shape[0])
    floor = 1e-16  # exact zeros cannot be shown on a log axis
    ax.semilogy(it, np.maximum(e[:, 0], floor), "o-", ms=3, label="position error [m]")
    if e.shape[1] > 1 and np.any(e[:, 1] > 0):
        ax.semilogy(it, np.maximum(e[:, 1], floor), "s-", ms=3, label="rotation error [rad]")
    ax.set_xlabel("iteration")
    ax.set_ylabel("error (log scale)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "IK convergence", fontsize=9)
    return ax


def plot_convergence(errors: ArrayLike, path: str | Path) -> Path:
    """Write :func:`draw_convergence` of ``errors`` to a PNG file; returns the path."""
    fig = _figure(figsize=(6, 4))
    draw_convergence(fig.add_subplot(), errors)
    return _save(fig, path)


def plot_ik(
    robot: Robot, q: ArrayLike, target: ArrayLike, errors: ArrayLike, path: str | Path, title: str
) -> Path:
    """The chain at the IK answer with its target (left) and the convergence (right)."""
    fig = _figure(figsize=(14, 6.5), layout="constrained")
    draw_chain(robot, q, fig.add_subplot(1, 2, 1, projection="3d"), target)
    draw_convergence(fig.add_subplot(1, 2, 2), errors, title)
    return _save(fig, path)


def sample_joints(robot: Robot, n: int, seed: int) -> np.ndarray:
    """``n`` joint vectors uniform within the limits (infinite ones read as +-pi or +-1 m)."""
    span = np.where(np.array(robot.joint_kinds) == "revolute", np.pi, 1.0)
    lo, hi = np.maximum(robot.lower, -span), np.minimum(robot.upper, span)
    lo = np.where(np.isfinite(robot.lower), robot.lower, lo)
    hi = np.where(np.isfinite(robot.upper), robot.upper, hi)
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, robot.dof))


def plot_workspace(robot: Robot, n: int, path: str | Path, seed: int = 0) -> Path:
    """Scatter the end-effector positions of ``n`` sampled joint vectors (one batched FK) in
    the three orthogonal projections x-y, x-z and y-z; colour is the third coordinate."""
    if n < 1:
        raise KinchainError(f"need at least one sample, got {n}")
    P = robot.fk(sample_joints(robot, n, seed))[:, :3, 3]
    base = robot.frames(robot.home)[0, :3, 3]
    fig = _figure(figsize=(15, 6), layout="constrained")
    lo, hi = np.minimum(P.min(0), base), np.maximum(P.max(0), base)
    center, half = (lo + hi) / 2, 0.55 * max(float((hi - lo).max()), 0.1)  # same scale in all
    for k, (i, j, d) in enumerate(((0, 1, 2), (0, 2, 1), (1, 2, 0))):
        ax = fig.add_subplot(1, 3, k + 1)
        flat = float(np.ptp(P[:, d])) < 1e-9 * half  # e.g. a planar arm: no depth to colour
        sc = ax.scatter(
            P[:, i],
            P[:, j],
            c=None if flat else P[:, d],
            s=1.5,
            alpha=0.5,
            cmap=None if flat else "viridis",
            rasterized=True,
            linewidths=0,
        )
        ax.plot(base[i], base[j], "k+", ms=12, mew=2, label="base")
        ax.set_xlim(center[i] - half, center[i] + half)
        ax.set_ylim(center[j] - half, center[j] + half)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{'xyz'[i]} [m]")
        ax.set_ylabel(f"{'xyz'[j]} [m]")
        same = f" ({'xyz'[d]} = {P[0, d]:.3g} m for all)" if flat else ""
        ax.set_title(f"{'xyz'[i]}-{'xyz'[j]} projection{same}", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        if not flat:
            fig.colorbar(
                sc,
                ax=ax,
                orientation="horizontal",
                shrink=0.8,
                label=f"{'xyz'[d]} [m] (out of the plane)",
            )
    fig.suptitle(
        f"{robot.name}: {n} end-effector positions, joints uniform within limits (seed {seed})"
    )
    return _save(fig, path)


def plot_reachability(rmap: ReachabilityMap, path: str | Path) -> Path:
    """Three slices through the centre of a reachability map (the first joint's origin):
    the x-y, x-z and y-z planes of voxels, coloured by the fraction of orientations reached
    (white: outside the reach ball or not done yet)."""
    res, C = rmap.resolution, rmap.centers
    origin = C[np.argmin(np.abs(C - C.mean(0)).sum(1))]  # the lattice point at the centre
    idx = np.rint((C - origin) / res).astype(int)
    k = int(np.abs(idx).max())
    fig = _figure(figsize=(16, 5.5), layout="constrained")
    for n, (i, j, d) in enumerate(((0, 1, 2), (0, 2, 1), (1, 2, 0))):
        ax = fig.add_subplot(1, 3, n + 1)
        img = np.full((2 * k + 1, 2 * k + 1), np.nan)
        on = idx[:, d] == 0
        img[idx[on, j] + k, idx[on, i] + k] = rmap.reachability[on]
        h = (k + 0.5) * res
        ext = (origin[i] - h, origin[i] + h, origin[j] - h, origin[j] + h)
        im = ax.imshow(img, origin="lower", extent=ext, vmin=0, vmax=1, cmap="viridis")
        ax.set_xlabel(f"{'xyz'[i]} [m]")
        ax.set_ylabel(f"{'xyz'[j]} [m]")
        ax.set_title(f"{'xyz'[i]}-{'xyz'[j]} slice, {'xyz'[d]} = {origin[d]:.3g} m", fontsize=10)
    fig.colorbar(im, ax=fig.axes, shrink=0.8, label="fraction of orientations reached")
    fig.suptitle(f"{rmap.robot}: reachability, {res:g} m voxels x {rmap.orientations} orientations")
    return _save(fig, path)
