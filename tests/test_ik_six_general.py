"""The 6R closed forms by subproblems 5 and 6: a spherical wrist after general axes 1-3, and
three parallel axes 2-4 with axes 5, 6 not meeting. Random arms of each class (on random
bases, with random tools): FK round trips of every branch, branch counts against a many-start
numerical solve and against IK-Geo's solver, singular and unreachable targets, batch against
single."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import benchmark_module, singular_on_joint3
from kinchain.ik import six_joint, solve_all

BENCH = benchmark_module("six_joint_ik")
CLASSES = {
    "spherical": (BENCH.spherical_general_arm, six_joint.SPHERICAL_GENERAL),
    "three-parallel": (BENCH.three_parallel_general_arm, six_joint.THREE_PARALLEL_GENERAL),
}
CASES = [(name, seed) for name in CLASSES for seed in (1, 2, 3)]


def _arm(name: str, seed: int):
    return CLASSES[name][0](seed)


def _wrapped(a: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * a)))


def _distinct(q: np.ndarray, tol: float = 1e-5) -> list[np.ndarray]:
    reps: list[np.ndarray] = []
    for row in q:
        if not any(_wrapped(row - r).max() < tol for r in reps):
            reps.append(row)
    return reps


@pytest.mark.parametrize(("name", "seed"), CASES)
def test_the_class_is_found_and_every_branch_round_trips(name, seed):
    robot = _arm(name, seed)
    Q = np.random.default_rng(seed).uniform(-np.pi, np.pi, (200, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    assert b.geometry == CLASSES[name][1]
    ok = np.isfinite(b.q).all(axis=-1)
    assert (ok.sum(axis=-1) == b.count).all() and (b.count % 2 == 0).all()
    assert b.count.max() <= 8 and b.count.min() >= 2
    err = np.abs(robot.fk(np.where(ok[..., None], b.q, 0.0)) - T[:, None]).max(axis=(-1, -2))
    assert err[ok].max() <= 1e-10
    near = np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1)
    assert near.max() < 1e-8  # the generating configuration is a branch
    assert (b.count == 8).any()  # the largest count occurs


@pytest.mark.parametrize(("name", "seed"), [(n, 4) for n in CLASSES] + [(n, 5) for n in CLASSES])
def test_branch_counts_equal_a_many_start_numerical_solve(name, seed):
    robot = _arm(name, seed).with_limits(np.full(6, -2 * np.pi), np.full(6, 2 * np.pi))
    rng = np.random.default_rng(seed + 30)
    Q = rng.uniform(-np.pi, np.pi, (3, 6))
    starts = rng.uniform(-np.pi, np.pi, (3, 400, 6))
    T = robot.fk(Q)
    num = robot.ik(np.broadcast_to(T[:, None], (3, 400, 4, 4)), q0=starts, method="dls",
                   max_iter=200, tol_position=1e-11, tol_rotation=1e-11)  # fmt: skip
    b = solve_all(robot, T)
    for k in range(3):
        found = _distinct(num.q[k][num.success[k]])
        closed = b.q[k][np.isfinite(b.q[k]).all(axis=-1)]
        assert len(found) == len(_distinct(closed)) == b.count[k], (k, len(found), b.count[k])
        for q in found:
            assert _wrapped(closed - q).max(axis=-1).min() < 1e-6


@pytest.mark.parametrize(("name", "seed"), CASES)
def test_branches_equal_ik_geos(name, seed):
    """IK-Geo's solver (ik-geo: ``spherical``, ``three_parallel``) on the same arm finds the
    same exact branches (its answers checked by FK to 1e-8: its own precision)."""
    pytest.importorskip("ik_geo")
    robot = _arm(name, seed)
    geo, R0 = BENCH.ik_geo_robot(robot)
    T = robot.fk(np.random.default_rng(seed + 40).uniform(-np.pi, np.pi, (40, 6)))
    b = solve_all(robot, T)
    same = 0
    for k in range(40):
        theirs = [
            q for q in BENCH.ik_geo_all(geo, R0, T[k]) if np.abs(robot.fk(q) - T[k]).max() < 1e-8
        ]
        ours = b.q[k][np.isfinite(b.q[k]).all(axis=-1)]
        same += len(theirs) == b.count[k]
        for q in theirs:
            assert _wrapped(ours - q).max(axis=-1).min() < 1e-7
    assert same >= 38  # most poses (a near-tangent pair may count differently)


def _arm_singular(robot, name, q: np.ndarray) -> np.ndarray:
    """q with joint 3 moved (bisection on a sign change) to where the arm loses rank: the
    position Jacobian of the wrist centre in joints 1-3 (spherical; the reach boundary, where
    two roots of subproblem 5 meet), the full Jacobian (three parallel)."""
    centre = np.zeros(3)
    if name == "spherical":
        from kinchain.ik.decoupled import find_wrist

        centre = find_wrist(robot.chain, 1e-9).center_ee

    def det(q3: np.ndarray) -> np.ndarray:
        Qs = np.repeat(q[None], len(q3), axis=0)
        Qs[:, 2] = q3
        if name == "spherical":
            return np.linalg.det(robot.jacobian(Qs, point=centre)[:, :3, :3])
        return np.linalg.det(robot.jacobian(Qs))

    return singular_on_joint3(q, det)


@pytest.mark.parametrize("name", list(CLASSES))
def test_singular_and_unreachable_targets_are_never_flagged_valid(name):
    robot = _arm(name, 6)
    rng = np.random.default_rng(16)
    Q = np.array([_arm_singular(robot, name, q) for q in rng.uniform(-np.pi, np.pi, (6, 6))])
    T = robot.fk(Q)
    b = solve_all(robot, T)
    ok = np.isfinite(b.q).all(axis=-1)
    err = np.abs(robot.fk(np.where(ok[..., None], b.q, 0.0)) - T[:, None]).max(axis=(-1, -2))
    assert (b.count >= 1).all() and err[ok].max() <= 1e-10  # every flagged branch is exact
    near = np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1)
    assert near.max() < 1e-5  # the singular configuration is found (half the digits)
    far = T.copy()
    far[:, :3, 3] += 10.0
    out = solve_all(robot, far)
    assert (out.count == 0).all() and np.isnan(out.q).all()
    res = robot.ik(far, method="analytic")
    assert not res.success.any()


@pytest.mark.parametrize("name", list(CLASSES))
def test_batched_equals_single_and_analytic_ik_reaches(name):
    robot = _arm(name, 7)
    Q = np.random.default_rng(17).uniform(-np.pi, np.pi, (5, 6))
    T = robot.fk(Q)
    batch = solve_all(robot, T)
    for k in range(5):
        np.testing.assert_allclose(solve_all(robot, T[k]).q, batch.q[k], rtol=0, atol=1e-12)
    res = robot.ik(T, method="analytic")
    assert res.success.all()
    assert np.abs(robot.fk(res.q) - T).max() <= 1e-10


SPECIAL = {  # DH (a, alpha, d) of joints 1-3; a spherical wrist after them
    # axes 1, 2 parallel (not meeting), axis 3 skew to 2: subproblem 5's first equation then
    # holds joint 3 alone
    "parallel-12": [(0.3, 0.0, 0.2), (0.4, 0.9, 0.1), (0.1, np.pi / 2, 0.05)],
    # axes 2, 3 meeting (a2 = 0), axes 1, 2 skew: joint 3's block of subproblem 6 is singular,
    # joint 1's is solved for instead
    "meeting-23": [(0.3, 0.7, 0.2), (0.0, 0.9, 0.3), (0.25, np.pi / 2, 0.05)],
}


@pytest.mark.parametrize("name", list(SPECIAL))
def test_special_arms_of_the_general_spherical_class(name):
    """Arms in neither older spherical class, with a degenerate pair among axes 1-3."""
    import kinchain

    rows = SPECIAL[name] + [(0.0, -np.pi / 2, 0.4), (0.0, np.pi / 2, 0.0), (0.0, 0.0, 0.1)]
    dh = [kinchain.DHRow(f"j{i}", "revolute", a, al, d, 0.0, -np.pi, np.pi)
          for i, (a, al, d) in enumerate(rows)]  # fmt: skip
    robot = kinchain.Robot.from_dh(dh, name=name)
    Q = np.random.default_rng(18).uniform(-np.pi, np.pi, (200, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    assert b.geometry == six_joint.SPHERICAL_GENERAL
    ok = np.isfinite(b.q).all(axis=-1)
    err = np.abs(robot.fk(np.where(ok[..., None], b.q, 0.0)) - T[:, None]).max(axis=(-1, -2))
    assert err[ok].max() <= 1e-10 and (b.count == 8).any()
    assert np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1).max() < 1e-8
    starts = np.random.default_rng(19).uniform(-np.pi, np.pi, (2, 400, 6))
    wide = robot.with_limits(np.full(6, -2 * np.pi), np.full(6, 2 * np.pi))
    num = wide.ik(np.broadcast_to(T[:2, None], (2, 400, 4, 4)), q0=starts, method="dls",
                   max_iter=200, tol_position=1e-11, tol_rotation=1e-11)  # fmt: skip
    for k in range(2):
        assert len(_distinct(num.q[k][num.success[k]])) == b.count[k]
