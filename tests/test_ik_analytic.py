"""Closed-form IK: every branch reproduces the target, unreachable targets raise."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import random_q
from kinchain.ik import planar_2r, quadruped_leg, spherical_wrist_zyz
from kinchain.rotations import matrix_from_euler_zyz


def test_planar_2r_both_elbows_reach_the_point():
    robot = kinchain.load("planar2r")
    Q = random_q(robot, 1000, seed=20)
    P = robot.fk(Q)[:, :3, 3]
    sols = planar_2r(P[:, 0], P[:, 1], 0.5, 0.4)
    assert sols.shape == (1000, 2, 2)
    assert np.all(sols[:, 0, 1] >= 0) and np.all(sols[:, 1, 1] <= 0)
    for b in range(2):
        assert np.abs(robot.fk(sols[:, b])[:, :3, 3] - P).max() < 1e-12
    # the sampled configuration is one of the two branches
    d = np.abs(np.angle(np.exp(1j * (sols - Q[:, None]))))
    assert np.all(d.max(axis=-1).min(axis=-1) < 1e-9)


def test_planar_2r_gives_nan_branches_outside_the_annulus():
    sols = planar_2r([0.3, 1.0, 0.05], [0.0, 0.0, 0.0], 0.5, 0.4)  # in, too far, too near
    assert np.isfinite(sols[0]).all() and np.isnan(sols[1:]).all()
    assert np.isnan(planar_2r(0.05, 0.0, 0.5, 0.4)).all()


def _same_branches(lecture, every):
    """The lecture's branches and solve_all's: NaN alike, equal modulo 2 pi to 1e-12."""
    assert np.array_equal(np.isnan(lecture), np.isnan(every))
    both = ~np.isnan(lecture)
    d = np.angle(np.exp(1j * (lecture[both] - every[both])))
    assert np.abs(d).max(initial=0.0) <= 1e-12


def test_planar_2r_gives_the_branches_solve_all_gives_reachable_or_not():
    robot = kinchain.load("planar2r")
    rng = np.random.default_rng(31)
    xy = np.concatenate([robot.fk(random_q(robot, 500, seed=32))[:, :2, 3],
                         rng.uniform(-1.2, 1.2, (2000, 2))])  # fmt: skip
    every = kinchain.ik.solve_all(robot, np.c_[xy, np.zeros(len(xy))])
    lecture = planar_2r(xy[:, 0], xy[:, 1], 0.5, 0.4)
    assert 0 < np.isnan(lecture).all(axis=(1, 2)).sum() < len(xy) - 500  # some out of reach
    _same_branches(lecture, every.q)
    one = kinchain.ik.solve_all(robot, [1.0, 0.5, 0.0])  # out of reach: NaN, no exception
    assert one.count == 0
    _same_branches(planar_2r(1.0, 0.5, 0.5, 0.4), one.q)


@pytest.mark.parametrize("lengths", [(0.0838, 0.2, 0.2), (0.05, 0.3, 0.25)])
def test_quadruped_leg_gives_solve_alls_lecture_hip_branches_reachable_or_not(lengths):
    L1, L2, L3 = lengths
    robot = kinchain.load("quadruped_leg", L1=L1, L2=L2, L3=L3)
    rng = np.random.default_rng(33)
    P = np.concatenate([robot.fk(random_q(robot, 500, seed=34))[:, :3, 3],
                        rng.uniform(-0.6, 0.6, (2000, 3)), [[0.01, 0.0, 0.0]]])  # fmt: skip
    every = kinchain.ik.solve_all(robot, P)
    lecture = quadruped_leg(P, L1, L2, L3)
    assert 0 < np.isnan(lecture).all(axis=(1, 2)).sum() < len(P) - 500  # some out of reach
    _same_branches(lecture, every.q[:, :2])  # the lecture's hip: solve_all's branches 0, 1
    assert np.isnan(lecture[-1]).all()  # closer to the hip axis than L1


@pytest.mark.parametrize(
    "l1, l2, near",
    [(0.5, 0.5, "folded"), (0.5, 0.5, "stretched"), (0.5, 0.4, "folded"), (0.3, 0.7, "stretched")],
)
def test_planar_2r_round_trips_to_rounding_near_folded_and_stretched(l1, l2, near):
    edge, inward = (abs(l1 - l2), 1.0) if near == "folded" else (l1 + l2, -1.0)
    r = edge + inward * np.array([0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 1e-1])
    r = r[r > 0]  # l1 = l2 folded: the target is the base itself only at r = 0, left out
    angle = np.linspace(-3.0, 3.0, 13)
    x, y = (np.outer(r, f(angle)).ravel() for f in (np.cos, np.sin))
    sols = planar_2r(x, y, l1, l2)
    for b in range(2):  # FK written out: an independent product of the two joints
        t1, t2 = sols[:, b, 0], sols[:, b, 1]
        px = l1 * np.cos(t1) + l2 * np.cos(t1 + t2)
        py = l1 * np.sin(t1) + l2 * np.sin(t1 + t2)
        assert np.hypot(px - x, py - y).max() <= 2e-15 * (l1 + l2)  # acos: 1e-9 folded


def test_planar_2r_boundary_is_reachable():
    sols = planar_2r(0.9, 0.0, 0.5, 0.4)
    np.testing.assert_allclose(sols, [[0.0, 0.0], [0.0, 0.0]], atol=1e-7)


@pytest.mark.parametrize("knee", [0, 1])
def test_quadruped_leg_round_trip_both_knees(knee):
    robot = kinchain.load("quadruped_leg")
    Q = random_q(robot, 2000, seed=21)
    Q = Q[(Q[:, 2] >= 0) if knee == 0 else (Q[:, 2] <= 0)]
    P = robot.fk(Q)[:, :3, 3]
    L1, L2, L3 = 0.0838, 0.2, 0.2
    sols = quadruped_leg(P, L1, L2, L3)
    assert sols.shape == (len(Q), 2, 3)
    for b in range(2):
        assert np.abs(robot.fk(sols[:, b])[:, :3, 3] - P).max() < 1e-12
    # IK(FK(q)) recovers q itself on the lecture's hip branch (the front one)
    front = np.abs(np.angle(np.exp(1j * (sols[:, knee] - Q)))).max(axis=-1) < 1e-9
    assert front.mean() > 0.4


def test_quadruped_leg_respects_overridden_lengths():
    robot = kinchain.load("quadruped_leg", L1=0.05, L2=0.3, L3=0.25)
    Q = random_q(robot, 200, seed=22)
    P = robot.fk(Q)[:, :3, 3]
    sols = quadruped_leg(P, 0.05, 0.3, 0.25)
    assert np.abs(robot.fk(sols[:, 0])[:, :3, 3] - P).max() < 1e-12


def test_quadruped_leg_gives_nan_branches_for_out_of_reach_feet():
    for foot in ([0.5, 0.5, -0.6], [0.01, 0.01, -0.3]):  # beyond the knee, inside L1
        assert np.isnan(quadruped_leg(foot, 0.0838, 0.2, 0.2)).all()


def test_spherical_wrist_recovers_minibot_joints_5_to_7():
    robot = kinchain.load("minibot7r")
    Q = random_q(robot, 500, seed=23)
    Ts = robot.frames(Q)
    R47 = np.swapaxes(Ts[:, 4, :3, :3], -1, -2) @ Ts[:, 7, :3, :3]
    sols = spherical_wrist_zyz(R47)
    assert sols.shape == (500, 2, 3)
    for b in range(2):
        assert np.abs(matrix_from_euler_zyz(sols[:, b]) - R47).max() < 1e-12
        full = np.concatenate([Q[:, :4], sols[:, b]], axis=1)
        assert np.abs(robot.fk(full) - Ts[:, 7]).max() < 1e-12


def test_spherical_wrist_singular_case_is_handled():
    R = matrix_from_euler_zyz([0.7, 0.0, 0.4])
    sols = spherical_wrist_zyz(R)
    assert np.isfinite(sols).all()
    np.testing.assert_allclose(sols[0], sols[1], atol=1e-12)
    np.testing.assert_allclose(matrix_from_euler_zyz(sols[0]), R, atol=1e-12)


def test_robot_analytic_ik_picks_nearest_branch_and_lists_all():
    robot = kinchain.load("planar2r")
    q = np.array([0.3, -0.8])
    p = robot.fk(q)[:3, 3]
    res = robot.ik(p, q0=q + 0.01, method="analytic")
    assert res.success and res.message == "converged"
    np.testing.assert_allclose(res.q, q, atol=1e-12)
    assert res.solutions.shape == (2, 2)


def test_robot_analytic_ik_reports_unreachable_without_raising():
    for name, p in (("planar2r", [2.0, 0.0, 0.0]), ("quadruped_leg", [0.0, 0.0, -1.0])):
        res = kinchain.load(name).ik(p, method="analytic")
        assert not res.success
        assert "unreachable" in res.message


def test_robot_analytic_ik_batch_with_one_unreachable_target_solves_the_rest():
    robot = kinchain.load("quadruped_leg")
    Q = random_q(robot, 50, seed=24)
    P = robot.fk(Q)[:, :3, 3]
    P[7] = [0.0, 0.0, -1.0]
    res = robot.ik(P, method="analytic")
    assert not res.success[7]
    assert res.success[np.arange(50) != 7].all()
    assert robot.within_limits(res.q).all()


def test_analytic_is_refused_for_robots_without_closed_form():
    with pytest.raises(kinchain.InputError, match="no closed-form IK"):
        kinchain.load("panda").ik(np.eye(4), method="analytic")


def test_planar_analytic_ik_reports_off_plane_targets_unreachable():
    res = kinchain.load("planar2r").ik([0.6, 0.35, 0.1], method="analytic")
    assert not res.success
    assert "unreachable" in res.message


def test_analytic_ik_with_every_branch_outside_the_limits_says_so():
    robot = kinchain.load("planar2r").with_limits([-0.1, -0.1], [0.1, 0.1])
    res = robot.ik([0.0, 0.6, 0.0], method="analytic")
    assert not res.success
    assert res.message == "stalled at a joint limit"
    assert robot.within_limits(res.q)


def test_solve_all_lists_the_reaching_branches_of_every_closed_form():
    arm = kinchain.load("planar2r")
    b = kinchain.ik.solve_all(arm, [0.6, 0.35, 0.0])
    assert b.count == 2 and b.q.shape == (2, 2) and b.within_limits.all()
    assert "planar 2R" in b.geometry and not b.q.flags.writeable
    off = kinchain.ik.solve_all(arm, [0.6, 0.35, 0.1])  # off the plane: no branch reaches it
    assert off.count == 0 and np.isnan(off.q).all()
    leg = kinchain.load("quadruped_leg")
    P = leg.fk(random_q(leg, 6, seed=25))[:, :3, 3].reshape(2, 3, 3)
    b = kinchain.ik.solve_all(leg, P)
    assert b.q.shape == (2, 3, 4, 3) and b.count.shape == (2, 3) and (b.count == 4).all()
    assert np.abs(leg.fk(b.q)[..., :3, 3] - P[..., None, :]).max() < 1e-12
    with pytest.raises(kinchain.InputError, match="no closed-form IK"):
        kinchain.ik.solve_all(kinchain.load("panda"), np.eye(4))


def _at_limits(robot: kinchain.Robot, n: int, seed: int, k: int) -> np.ndarray:
    """Configurations within the limits with k random joints each exactly at a limit."""
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, (n, robot.dof))
    for q in Q:
        j = rng.choice(robot.dof, k, replace=False)
        q[j] = np.where(rng.uniform(size=k) < 0.5, robot.lower[j], robot.upper[j])
    return Q


@pytest.mark.parametrize(
    ("robot", "k", "n"),
    [
        (kinchain.load("puma560"), 1, 3000),  # 3 "stalled at a joint limit" before
        (kinchain.load("puma560"), 2, 3000),  # 8 before
        (kinchain.load("quadruped_leg", L1=0.01, L2=0.5, L3=0.1), 1, 1300),  # 40 before
    ],
    ids=["puma-1", "puma-2", "lecture-leg"],
)
def test_targets_of_configurations_at_the_limits_are_reached_within_them(robot, k, n):
    """A closed form computes a branch at a limit a rounding beyond it (the lecture leg's
    folded knee 12 ulp): moved onto the limit, it still reaches, so it is the answer."""
    Q = _at_limits(robot, n, seed=k, k=k)
    T = robot.fk(Q)
    res = robot.ik(T if robot.dof == 6 else T[:, :3, 3], method="analytic")
    assert res.success.all(), set(res.message[~res.success])
    assert ((res.q >= robot.lower) & (res.q <= robot.upper)).all()
