"""Differential kinematics: x_dot = J q_dot and its damped inverse (lecture, "Jacobian").

``joint_rates`` solves ``q_dot = J^T (J J^T + lambda^2 I)^-1 xi`` (damped least squares),
which equals ``J^+ xi`` far from singularities and stays bounded near them: the joint speed
is at most ``|xi| / (2 lambda)``. ``move_linear`` is a resolved-rate loop that drives the end
effector along a straight Cartesian line while holding its orientation, within the limits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from . import _validate
from .errors import InputError
from .rotations import rotvec_from_matrix

if TYPE_CHECKING:
    from .robot import Robot

__all__ = ["LinearMotion", "joint_rates", "move_linear"]


def joint_rates(
    robot: Robot, q: ArrayLike, twist: ArrayLike, *, damping: float = 1e-3
) -> np.ndarray:
    """Joint rates ``(..., dof)`` for end-effector twists ``(..., 6)`` [v; omega], base frame.

    ``damping`` is lambda (m or rad); 0 gives the plain pseudo-inverse (unbounded at
    singularities).
    """
    if not isinstance(damping, (int, float, np.integer, np.floating)) or isinstance(damping, bool):
        raise InputError(f"damping must be a finite number >= 0, got {damping!r}")
    if not (np.isfinite(damping) and damping >= 0):
        raise InputError(f"damping must be a finite number >= 0, got {damping!r}")
    J = robot.jacobian(q)
    xi = _validate.vectors(twist, 6, "twist")
    try:
        batch = np.broadcast_shapes(J.shape[:-2], xi.shape[:-1])
    except ValueError:
        raise InputError(
            f"twist batch {xi.shape[:-1]} does not broadcast with the q batch {J.shape[:-2]}"
        ) from None
    J = np.broadcast_to(J, batch + J.shape[-2:])
    xi = np.broadcast_to(xi, batch + (6,))
    if damping == 0.0:
        return np.einsum("...ij,...j->...i", np.linalg.pinv(J), xi)
    A = J @ np.swapaxes(J, -1, -2) + damping**2 * np.eye(6)
    y = np.linalg.solve(A, xi[..., None])[..., 0]
    return np.einsum("...ji,...j->...i", J, y)


@dataclass(frozen=True)
class LinearMotion:
    """A resolved-rate trajectory: joints ``(steps + 1, dof)`` and end-effector positions."""

    q: np.ndarray
    positions: np.ndarray
    max_deviation: float  # largest distance (m) of the end effector from the ideal line
    reached: bool  # final position within tolerance of the goal


def move_linear(
    robot: Robot,
    q0: ArrayLike,
    goal: ArrayLike,
    *,
    steps: int = 200,
    gain: float = 1.0,
    damping: float = 1e-3,
    tol: float = 1e-6,
    settle: int = 50,
    max_step: float = 0.05,
) -> LinearMotion:
    """Move the end effector from ``fk(q0)`` to position ``goal`` (3,) along a straight line.

    Each step asks for the twist that moves to the next point of the line and corrects the
    position and orientation drift (``gain`` per step), maps it to joint rates with
    :func:`joint_rates`, scales the joint step down to at most ``max_step`` (rad or m) per
    joint, and clamps the joints to the limits. ``settle`` extra steps at the goal remove
    the remaining error. A goal out of reach ends with ``reached=False``.
    """
    q = _validate.joints(q0, robot.dof, "q0").copy()
    if q.ndim != 1:
        raise InputError(f"q0 must be one configuration of shape ({robot.dof},), got {q.shape}")
    p_goal = _validate.vectors(goal, 3, "goal")
    if p_goal.shape != (3,):
        raise InputError(f"goal must be one position of shape (3,), got {p_goal.shape}")
    if isinstance(steps, (int, np.integer)) and not isinstance(steps, bool) and steps < 1:
        raise InputError(f"steps must be >= 1, got {steps}")
    steps = _validate.integer(steps, "steps", 1, 1_000_000)
    settle = _validate.integer(settle, "settle", 0, 1_000_000)
    gain = _validate.real(gain, "gain", positive=True)
    tol = _validate.real(tol, "tol", positive=True)
    max_step = _validate.real(max_step, "max_step", positive=True)
    T0 = robot.fk(q)
    p0, R0 = T0[:3, 3].copy(), T0[:3, :3].copy()
    qs, ps = [q.copy()], [p0]
    for k in range(1, steps + 1 + settle):
        s = min(k / steps, 1.0)
        want = p0 + s * (p_goal - p0)
        T = robot.fk(q)
        v = want - T[:3, 3]
        w = rotvec_from_matrix(R0 @ T[:3, :3].T)
        dq = joint_rates(robot, q, gain * np.r_[v, w], damping=damping)
        biggest = float(np.max(np.abs(dq)))
        if biggest > max_step:
            dq *= max_step / biggest
        q = np.clip(q + dq, robot.lower, robot.upper)
        qs.append(q.copy())
        ps.append(robot.fk(q)[:3, 3])
    P = np.array(ps)
    d = p_goal - p0
    L = float(np.linalg.norm(d))
    rel = P - p0
    if L > 0:
        along = np.clip(rel @ d / L**2, 0, 1)[:, None] * d
        dev = float(np.max(np.linalg.norm(rel - along, axis=1)))
    else:
        dev = float(np.max(np.linalg.norm(rel, axis=1)))
    return LinearMotion(np.array(qs), P, dev, bool(np.linalg.norm(P[-1] - p_goal) <= tol))
