"""Scoring searched 6R branches against a reference set (general_6r.py, search_1d_6r.py).

A branch of the reference counts as found when an implementation's answer lies within
``FOUND_TOL`` rad of it on every joint (angles compared wrapped); the rows report the time
per pose, the branches found per pose against the reference's, and the FK error of the
answers (median / worst).
"""

from __future__ import annotations

import numpy as np

from kinchain.rotations import wrap_angle

FOUND_TOL = 1e-3  # rad: an answer this close to a reference branch finds it
HEADER = (
    "| arm | implementation | one pose per call (median) | branches found per pose "
    "| FK error median / worst |\n|---|---|---|---|---|"
)


def distinct(qs, tol: float = 1e-6) -> list[np.ndarray]:
    """The answers ``qs``, wrapped, without those within ``tol`` rad of an earlier one."""
    found: list[np.ndarray] = []
    for q in qs:
        q = wrap_angle(np.asarray(q, dtype=float))
        if not any(np.abs(wrap_angle(q - f)).max() < tol for f in found):
            found.append(q)
    return found


def score(robot, T: np.ndarray, truth, answers) -> tuple[int, list[float]]:
    """(how many branches of ``truth`` the ``answers`` of pose T find, their FK errors)."""
    found = sum(
        bool(answers) and min(np.abs(wrap_angle(a - t)).max() for a in answers) < FOUND_TOL
        for t in truth
    )
    return found, [float(np.abs(robot.fk(a) - T).max()) for a in answers]


def row(name: str, impl: str, times, found: int, total: int, poses: int, errs) -> str:
    """One table row of an implementation on an arm."""
    e = np.array(errs) if errs else np.array([np.nan])
    return (
        f"| {name} | {impl} | {np.median(times) * 1e3:.3f} ms | "
        f"{found / poses:.2f} of {total / poses:.2f} ({100 * found / total:.1f}%) | "
        f"{np.median(e):.1e} / {e.max():.1e} |"
    )


def ik_geo_answers(geo, R0: np.ndarray):
    """T -> the answers of the ik-geo robot ``geo`` in kinchain's joint values (IK-Geo's end
    effector has R = I at q = 0, kinchain's ``R0``; ik-geo 1.0.3 takes R^T)."""

    def solve(T: np.ndarray) -> list[np.ndarray]:
        return [np.array(q) for q, _ in geo.get_ik((T[:3, :3] @ R0.T).T, T[:3, 3])]

    return solve
