"""6R arms within a hair of a closed-form class (kinchain.ik.near_class): a Puma 560 whose
wrist axes miss a common point by 1e-8 m to 1 cm, a UR5 whose axis 3 is tilted by 1e-8 to
1e-3 rad. Before, they fell into a 1-D search that degenerates there (all 40 of 40 reachable
poses of the Puma "unreachable" at 1e-8 m; 27 of 40 of the UR5 at 1e-8 rad)."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import benchmark_module
from kinchain.ik import near_class, solve_all

BENCH = benchmark_module("search_1d_6r")
SCORE = benchmark_module("branch_count")
DEG = np.pi / 180
PUMA = [(0.0, 90, 0.67183, -160, 160), (0.4318, 0, 0.0, -45, 225),
        (0.0203, -90, 0.15005, -225, 45), (0.0, 90, 0.4318, -110, 170),
        (0.0, -90, 0.0, -100, 100), (0.0, 0, 0.0, -266, 266)]  # fmt: skip
UR5 = [(0.0, 90, 0.089159), (-0.425, 0, 0.0), (-0.39225, 0, 0.0), (0.0, 90, 0.10915),
       (0.0, -90, 0.09465), (0.0, 0, 0.0823)]  # fmt: skip


def puma(offset: float, where: str) -> kinchain.Robot:
    """The Puma 560 (kinchain's table) with the wrist axes apart: ``a4`` (axes 4, 5 apart
    along their common normal) or ``d5`` (axis 6 moved along axis 5)."""
    rows = []
    for i, (a, alpha, d, lo, hi) in enumerate(PUMA):
        a += offset if (where, i) == ("a4", 3) else 0.0
        d += offset if (where, i) == ("d5", 4) else 0.0
        rows.append(
            kinchain.DHRow(f"j{i + 1}", "revolute", a, alpha * DEG, d, 0.0, lo * DEG, hi * DEG)
        )
    return kinchain.Robot.from_dh(rows, name=f"puma-{where}-{offset:g}")


def ur5(tilt: float) -> kinchain.Robot:
    """The UR5 with axis 3 tilted by ``tilt`` rad (DH alpha_2)."""
    rows = [
        kinchain.DHRow(f"j{i + 1}", "revolute", a, alpha * DEG + (tilt if i == 1 else 0.0), d,
                       0.0, -2 * np.pi, 2 * np.pi)
        for i, (a, alpha, d) in enumerate(UR5)
    ]  # fmt: skip
    return kinchain.Robot.from_dh(rows, name=f"ur5-tilt-{tilt:g}")


def _generating_found(robot: kinchain.Robot, seed: int, n: int = 40) -> tuple[np.ndarray, ...]:
    Q = np.random.default_rng(seed).uniform(robot.lower, robot.upper, (n, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    ok = np.isfinite(b.q).all(axis=-1)
    err = np.abs(robot.fk(np.where(ok[..., None], b.q, 0.0)) - T[:, None]).max(axis=(-1, -2))
    assert np.where(ok, err, 0.0).max() <= 1e-10
    gap = np.abs(np.angle(np.exp(1j * (b.q - Q[:, None])))).max(axis=-1)
    return np.nanmin(np.where(ok, gap, np.inf), axis=-1) < 1e-8, T, b


ARMS = [
    (puma, (1e-8, "a4")), (puma, (1e-6, "a4")), (puma, (1e-8, "d5")), (puma, (1e-6, "d5")),
    (puma, (1e-3, "a4")), (puma, (1e-2, "a4")), (puma, (1e-2, "d5")),
    (ur5, (1e-8,)), (ur5, (1e-6,)), (ur5, (1e-3,)),
]  # fmt: skip


@pytest.mark.parametrize(("make", "args"), ARMS, ids=lambda x: getattr(x, "__name__", str(x)))
def test_an_arm_near_a_class_finds_the_generating_branch_of_every_pose(make, args):
    robot = make(*args)
    found, T, b = _generating_found(robot, seed=0)
    assert b.geometry.startswith("6R near the class")
    assert found.all(), np.flatnonzero(~found)
    res = robot.ik(T, method="analytic")
    assert res.success.all(), set(res.message)


def test_the_margin_decides_whether_the_search_runs_too():
    """Within SEED_TOL the polished branches alone (the search only where their count is odd
    or 0); beyond it, the many-start search merged in, and said so in the geometry."""
    tiny, wide = puma(1e-8, "a4"), puma(1e-3, "a4")
    assert "start search" not in solve_all(tiny, tiny.fk(np.zeros(6))).geometry
    assert (
        f"{near_class.search.STARTS}-start search" in solve_all(wide, wide.fk(np.zeros(6))).geometry
    )


@pytest.mark.parametrize("robot", [puma(1e-2, "d5"), ur5(1e-3)], ids=lambda r: r.name)
def test_every_branch_of_a_many_start_search_is_found_near_a_class(robot):
    """The reference: 400 damped least-squares solves per pose without limits, exact ends
    clustered (an independent solver)."""
    T = robot.fk(np.random.default_rng(3).uniform(robot.lower, robot.upper, (6, 6)))
    b = solve_all(robot, T)
    for k in range(len(T)):
        ours = b.q[k][np.isfinite(b.q[k]).all(axis=-1)]
        for q in SCORE.distinct(BENCH.numerical(robot, T[k], 400, seed=k), 1e-6):
            assert np.abs(np.angle(np.exp(1j * (ours - q)))).max(axis=-1).min() < 1e-7, (k, q)
