"""What the ``kinchain`` commands print about their results: a pose (matrix, position,
quaternion, ZYZ and RPY angles), a Jacobian with its rank, singular values and dexterity
(:mod:`kinchain.measures`), and an IK result."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import measures
from .. import rotations as rot
from ..chain import JointModel
from ..robot import Robot
from .util import _clean, _joint_table, _mat, _name_width, _scale, _unit, _vec

SINGULAR_TOL = 1e-3  # smallest singular value below which a configuration is "near singular"
RANK_TOL = 1e-9  # tolerance of numpy's matrix_rank


def _pose(T: np.ndarray, deg: bool) -> dict[str, Any]:
    f, R = (180.0 / np.pi if deg else 1.0), T[:3, :3]
    zyz, rpy = rot.euler_zyz_from_matrix(R) * f, rot.rpy_from_matrix(R) * f
    quat = rot.quat_from_matrix(R)
    return {"T": T, "position": T[:3, 3], "quaternion_wxyz": quat, "euler_zyz": zyz, "rpy": rpy}


def _print_pose(T: np.ndarray, deg: bool, name: str = "T_base_ee") -> None:
    p, u = _pose(T, deg), _unit(deg)
    print(f"{name} =\n{_mat(T)}\nposition [m]:              {_vec(p['position'])}")
    print(f"quaternion (w, x, y, z):   {_vec(p['quaternion_wxyz'])}")
    print(f"ZYZ (phi, theta, psi) [{u}], R = Rz(phi) Ry(theta) Rz(psi):")
    print(f"  branch 1 (sin theta >= 0): {_vec(p['euler_zyz'][0])}")
    print(f"  branch 2 (sin theta <= 0): {_vec(p['euler_zyz'][1])}")
    print(f"RPY (roll, pitch, yaw) [{u}], R = Rz(yaw) Ry(pitch) Rx(roll): {_vec(p['rpy'])}")


def _limit_rows(joints: JointModel, deg: bool) -> list[tuple[Any, ...]]:
    """The rows ``(number from 1, name, kind, lower, upper, home)`` of a robot's or a tree's
    joints, in the user's units (``--deg``), for :func:`_print_joint_rows`."""
    lims = np.c_[joints.lower, joints.upper, joints.home] / _scale(joints, deg)[:, None]
    nk = zip(joints.joint_names, joints.joint_kinds)
    return [(i, n, k, *v) for i, ((n, k), v) in enumerate(zip(nk, lims), 1)]


def _print_joint_rows(
    cols: tuple[str, ...], rows: list[tuple[Any, ...]], tips: list[str] | None = None
) -> None:
    """The joint table of ``show``: rows ``(index, name, kind, *numbers)`` (None prints
    ``-``) under ``#, name, kind, *cols``, the name column as wide as the longest name;
    ``tips`` (a tree's: the tips whose chains hold each joint) last."""
    w = _name_width([r[1] for r in rows])
    head = f"  {'#':>2} {'name':<{w}} {'kind':<9}" + "".join(f"{c:>11}" for c in cols)
    print(head + ("  tips" if tips is not None else ""))
    for k, (i, n, kind, *v) in enumerate(rows):
        num = "".join(f"{'-':>11}" if x is None else f"{x:11.4f}" for x in v)
        print(f"  {i:>2} {n:<{w}} {kind:<9}{num}" + (f"  {tips[k]}" if tips is not None else ""))


def _jac_report(J: np.ndarray) -> dict[str, Any]:
    s = np.linalg.svd(J, compute_uv=False)
    return {
        "rank": int(np.linalg.matrix_rank(J, tol=RANK_TOL)),
        "singular_values": s,
        "condition_number": float(measures.condition(J)),
        "manipulability": float(measures.manipulability(J)),
        "manipulability_formula": "sqrt(det(J J^T))" if J.shape[1] >= 6 else "sqrt(det(J^T J))",
        "near_singularity": bool(s[-1] < SINGULAR_TOL),
        "singularity_threshold": SINGULAR_TOL,
    }


def _print_jac(J: np.ndarray, names: tuple[str, ...]) -> None:
    r = _jac_report(J)
    print("      " + " ".join(f"{n[:10]:>10}" for n in names))
    for lab, row in zip(("vx", "vy", "vz", "wx", "wy", "wz"), J):
        print(f"  {lab}  " + " ".join(f"{x:10.6f}" for x in _clean(row, 6)))
    print(f"rank: {r['rank']} of {min(J.shape)} (numpy matrix_rank, tol {RANK_TOL:g})")
    print(f"singular values: {_vec(r['singular_values'])}")
    print(f"condition number: {r['condition_number']:.6g}")
    print(f"manipulability {r['manipulability_formula']}: {r['manipulability']:.6g}")
    verdict = "NEAR A SINGULARITY" if r["near_singularity"] else "not near a singularity"
    smin = r["singular_values"][-1]
    print(f"{verdict} (smallest singular value {smin:.3g}, threshold {SINGULAR_TOL:g})")


def _ik_lines(robot: Robot, res: Any, deg: bool, table: bool = True) -> str:
    q = _joint_table(robot, res.q, deg) if table else f"q (deg): {_vec(np.rad2deg(res.q), 4)}"
    return (
        f"success: {bool(res.success)} ({res.message}), iterations: {int(res.iterations)}\n"
        f"position error: {float(res.position_error):.3g} m, "
        f"rotation error: {float(res.rotation_error):.3g} rad\n{q}"
    )
