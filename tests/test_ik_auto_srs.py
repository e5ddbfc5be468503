"""``method="auto"`` on S-R-S 7R arms: the closed form at the arm angle of q0, else at a few
arm angles around it (ik/srs_auto.py), the numerical solver for what is left: exact answers
within the limits, batched equal to single, the branch nearest q0, unreachable targets still
failures, and the numerical solver where the closed form does not apply."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from kinchain.ik import Redundancy, arm_angle, solve_all, srs_auto

ARMS = ["minibot7r", "iiwa14"]


def _wrapped(a):
    return np.abs(np.angle(np.exp(1j * a)))


def _random(robot, n, seed, shrink=1.0):
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower * shrink, robot.upper * shrink, (n, 7))


def _nearest(robot, T, q0, psi):
    """The in-limit branch nearest q0 among solve_all's at the arm angles psi (N, K)."""
    best, dist = np.full(q0.shape, np.nan), np.full(len(q0), np.inf)
    for a in range(psi.shape[1]):
        b = solve_all(robot, T, q0, redundancy=Redundancy.arm_angle(psi[:, a]))
        d = np.where(b.within_limits, np.linalg.norm(b.q - q0[:, None], axis=-1), np.inf)
        k = np.argmin(d, axis=1)
        dk = d[np.arange(len(q0)), k]
        near = dk < dist
        best[near], dist[near] = b.q[np.arange(len(q0)), k][near], dk[near]
    return best


@pytest.mark.parametrize("name", ARMS)
def test_auto_answers_in_closed_form_exactly_and_within_the_limits(name):
    robot = kinchain.load(name)
    Q = _random(robot, 400, 21)
    T = robot.fk(Q)
    q0 = _random(robot, 400, 22)
    res = robot.ik(T, q0)
    assert res.success.all()
    closed = res.iterations == 0
    assert closed.mean() >= 0.95  # the numerical solver answers the rest
    assert np.abs(robot.fk(res.q[closed]) - T[closed]).max() <= 1e-10
    assert res.position_error[closed].max() <= 1e-12 and res.rotation_error[closed].max() <= 1e-12
    assert robot.within_limits(res.q).all()


@pytest.mark.parametrize("name", ARMS)
def test_auto_picks_the_in_limit_branch_nearest_q0_at_its_arm_angle(name):
    robot = kinchain.load(name)
    Q = _random(robot, 100, 23)
    T = robot.fk(Q)
    res = robot.ik(T, Q)  # q0 an answer: it is the answer
    assert (res.iterations == 0).all()
    assert _wrapped(res.q - Q).max() <= 1e-10
    q0 = np.clip(Q + np.random.default_rng(24).normal(0, 0.02, Q.shape), robot.lower, robot.upper)
    res = robot.ik(T, q0)  # near an answer: the branch nearest q0 at q0's arm angle
    want = _nearest(robot, T, q0, arm_angle(robot, q0)[:, None])
    first = np.isfinite(want).all(axis=-1)  # an in-limit branch at q0's arm angle
    assert first.mean() >= 0.9 and (res.iterations[first] == 0).all()
    np.testing.assert_allclose(res.q[first], want[first], atol=1e-12)
    # near the answer Q, but for targets near a singularity (a wrist nearly aligned)
    assert (_wrapped(res.q[first] - Q[first]).max(axis=-1) < 0.2).mean() >= 0.9


def test_where_q0s_arm_angle_has_no_in_limit_branch_the_angles_around_it_are_tried():
    robot = kinchain.load("iiwa14")
    Q = _random(robot, 60, 25, 0.6)
    T = robot.fk(Q)
    psi = arm_angle(robot, Q)
    flip = solve_all(robot, T, redundancy=Redundancy.arm_angle(psi + np.pi))
    q0 = flip.q[:, 0]  # the elbow on the other side: its branches are far from Q
    assert np.isfinite(q0).all()
    narrow = [robot.with_limits(np.maximum(robot.lower, q - 1.0), np.minimum(robot.upper, q + 1.0))
              for q in Q]  # fmt: skip
    psi0 = arm_angle(robot, q0)
    tried = 0
    for k, arm in enumerate(narrow):
        at_psi0 = solve_all(arm, T[k], q0[k], redundancy=Redundancy.arm_angle(psi0[k]))
        if at_psi0.within_limits.any():
            continue
        res = arm.ik(T[k], q0[k], restarts=3)
        assert res.success and arm.within_limits(res.q)
        if res.iterations == 0:  # found at one of the angles around psi0, the nearest q0
            tried += 1
            got = _wrapped(arm_angle(arm, res.q) - psi0[k] - srs_auto.AROUND).min()
            assert got <= 1e-9
            want = _nearest(arm, T[k : k + 1], q0[k : k + 1], (psi0[k] + srs_auto.AROUND)[None])
            np.testing.assert_allclose(res.q, want[0], atol=1e-12)
    assert tried >= 10


def test_a_stretched_start_has_no_arm_angle_and_the_spread_of_angles_is_tried():
    robot = kinchain.load("iiwa14")
    assert np.isnan(arm_angle(robot, robot.home))  # home: stretched
    Q = _random(robot, 200, 26)
    T = robot.fk(Q)
    res = robot.ik(T)
    assert res.success.all() and (res.iterations == 0).mean() >= 0.95
    closed = res.iterations == 0
    got = arm_angle(robot, res.q[closed])
    on = np.minimum(_wrapped(got), _wrapped(got[:, None] - srs_auto.SPREAD).min(axis=1))
    assert on.max() <= 1e-9  # psi = 0 first, then the spread


@pytest.mark.parametrize("name", ARMS)
def test_auto_batched_equals_single_calls(name):
    robot = kinchain.load(name)
    T = robot.fk(_random(robot, 200, 27))  # above the kernels' parallel thresholds
    q0 = _random(robot, 200, 28)
    batch = robot.ik(T, q0)
    for k in range(0, 200, 13):
        one = robot.ik(T[k], q0[k])
        np.testing.assert_array_equal(one.q, batch.q[k])
        assert one.status == batch.status[k] and one.iterations == batch.iterations[k]


def test_an_unreachable_target_is_still_a_failure():
    robot = kinchain.load("iiwa14")
    T = robot.fk(robot.home)
    T[:3, 3] = [3.0, 0.0, 0.5]
    res = robot.ik(T, restarts=5)
    assert not res.success and res.iterations > 0 and "unreachable" in res.message
    assert robot.within_limits(res.q)


def test_targets_the_closed_form_does_not_take_go_to_the_numerical_solver():
    robot = kinchain.load("minibot7r")
    T = robot.fk(_random(robot, 20, 29))
    W = np.ones((20, 6))
    W[::2, 3:] = 0.0  # position-only rows: the arm angle's closed form needs every axis
    res = robot.ik(T, weights=W)
    assert res.success.all()
    assert (res.iterations[::2] > 0).all() and (res.iterations[1::2] == 0).all()
    assert robot.ik(T[:, :3, 3]).iterations.min() > 0  # positions alone: numerical
    assert robot.ik(T, closed_form=False).iterations.min() > 0
    assert robot.ik(T, posture=robot.home).iterations.min() > 0  # a null-space preference


def test_a_target_with_no_arm_angle_goes_to_the_numerical_solver():
    from test_ik_seven_joint import UNLIMITED, _wrist_on_axis_1

    robot = kinchain.load("iiwa14").with_limits(*UNLIMITED)
    Q = np.random.default_rng(30).uniform(-1.5, 1.5, (5, 7))
    T = _wrist_on_axis_1(robot, robot.fk(Q), 0.0)  # the wrist centre on axis 1: NaN branches
    res = robot.ik(T)
    assert res.success.all() and (res.iterations > 0).all()
    assert np.abs(robot.fk(res.q) - T).max() <= 1e-5
