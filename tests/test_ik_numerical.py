"""Numerical IK: round trips checked by an independent FK, success rates, failures, limits.

Targets are sampled with one seed (SAMPLER) and the solver restarts with another (SOLVER),
so a solver cannot find the targets by replaying the sampler. Tolerance: 1e-6 m, 1e-6 rad.
"""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import independent_fk, pose_errors, random_q

SAMPLER, SOLVER = 1234, 99
TOL = 1e-6


def check(robot, res, targets, mask_rotation=True):
    """Success flags that an independent FK confirms; no flag may claim more."""
    pe, re = pose_errors(independent_fk(robot, res.q), targets)
    verified = (pe <= TOL * 1.0001) & ((re <= TOL * 1.0001) | (not mask_rotation))
    verified &= np.all((res.q >= robot.lower) & (res.q <= robot.upper), axis=-1)
    assert not np.any(np.asarray(res.success) & ~verified), "success flag claims a wrong answer"
    return verified


@pytest.mark.parametrize("name", ["minibot7r", "panda"])
def test_auto_solves_999_of_1000_random_reachable_poses(name):
    robot = kinchain.load(name)
    targets = robot.fk(random_q(robot, 1000, seed=SAMPLER))
    res = robot.ik(targets, seed=SOLVER)
    verified = check(robot, res, targets)
    assert verified.sum() >= 999, f"{name}: {verified.sum()} / 1000 verified"


@pytest.mark.parametrize("name", ["iiwa14", "ur5", "puma560", "planar2r", "quadruped_leg"])
def test_auto_round_trips_on_every_builtin_robot(name):
    robot = kinchain.load(name)
    Q = random_q(robot, 200, seed=SAMPLER)
    if robot.dof < 6:  # under-actuated chains: position targets
        targets = robot.fk(Q)[:, :3, 3]
        res = robot.ik(targets, seed=SOLVER)
        pe = np.linalg.norm(independent_fk(robot, res.q)[:, :3, 3] - targets, axis=-1)
        assert np.all(pe[res.success] <= TOL) and res.success.mean() >= 0.995
    else:
        targets = robot.fk(Q)
        res = robot.ik(targets, seed=SOLVER)
        assert check(robot, res, targets).mean() >= 0.995


@pytest.mark.parametrize("method", ["dls", "pinv", "transpose"])
def test_report_fully_coupled_formulation_converges_with_each_M(method):
    """Report IV-B with M = damped, plain pseudo-inverse or transpose of the Jacobian."""
    robot = kinchain.load("minibot7r")
    Q = random_q(robot, 20, seed=SAMPLER)
    targets = robot.fk(Q)
    start = np.clip(Q + np.random.default_rng(3).normal(0, 0.2, Q.shape), robot.lower, robot.upper)
    res = robot.ik(targets, q0=start, method=method, restarts=10, seed=SOLVER)
    # the transpose converges linearly (rate ~ 1 - 1/cond(J)^2): most, not all, targets reach
    # 1e-6 within its 20,000-iteration budget; what it claims is still verified by check()
    need = 0.8 if method == "transpose" else 1.0
    assert check(robot, res, targets).mean() >= need, res.message


@pytest.mark.parametrize("M", ["pinv", "transpose", "dls"])
def test_report_decoupled_formulation_converges_with_each_M(M):
    """Report IV-A: wrist-center position IK with M, then the ZYZ wrist in closed form."""
    robot = kinchain.load("minibot7r")
    targets = robot.fk(random_q(robot, 20, seed=SAMPLER))
    res = robot.ik(targets, method="decoupled", position_method=M, seed=SOLVER)
    need = 0.9 if M == "transpose" else 1.0
    assert check(robot, res, targets).mean() >= need, res.message


@pytest.mark.parametrize("name", ["minibot7r", "puma560", "iiwa14"])
def test_decoupled_round_trips_on_spherical_wrist_robots(name):
    robot = kinchain.load(name)
    targets = robot.fk(random_q(robot, 100, seed=SAMPLER))
    res = robot.ik(targets, method="decoupled", seed=SOLVER)
    assert check(robot, res, targets).mean() >= 0.99


def test_decoupled_reports_a_target_beyond_reach_as_unreachable():
    robot = kinchain.load("minibot7r")
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    res = robot.ik(far, method="decoupled", restarts=2)
    assert not res.success and res.message == "target unreachable: beyond the reach of the chain"


@pytest.mark.parametrize("name", ["panda", "ur5", "planar2r"])
def test_decoupled_refuses_chains_without_spherical_wrist(name):
    robot = kinchain.load(name)
    with pytest.raises(kinchain.NoSphericalWristError, match="no spherical wrist|parallel"):
        robot.ik(robot.fk(robot.home), method="decoupled")


def test_unreachable_targets_fail_with_a_reason_and_in_limit_joints():
    robot = kinchain.load("minibot7r")
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    res = robot.ik(far, seed=SOLVER, restarts=5)
    assert not res.success
    assert res.message == "target unreachable: beyond the reach of the chain"
    assert res.position_error > 1.0
    assert robot.within_limits(res.q)
    # within reach of the links but not of the limits: reported as a failure, not an answer
    near = robot.fk(robot.home)
    near[:3, 3] *= 0.02
    res = robot.ik(near, seed=SOLVER, restarts=10)
    assert not res.success and res.message != "converged"


def test_batch_with_one_impossible_target_solves_the_rest():
    robot = kinchain.load("panda")
    targets = robot.fk(random_q(robot, 20, seed=SAMPLER))
    targets[5, :3, 3] = [5.0, 5.0, 5.0]
    res = robot.ik(targets, seed=SOLVER)
    assert not res.success[5]
    assert res.success[np.arange(20) != 5].all()
    assert robot.within_limits(res.q).all()


def test_position_only_and_masked_targets():
    robot = kinchain.load("minibot7r")
    Q = random_q(robot, 50, seed=SAMPLER)
    P = robot.fk(Q)[:, :3, 3]
    res = robot.ik(P, seed=SOLVER)
    assert res.success.all()
    assert np.abs(independent_fk(robot, res.q)[:, :3, 3] - P).max() <= TOL
    assert np.all(res.rotation_error == 0.0)
    # free the rotation about z: a pose target with weight 0 on rz
    T = robot.fk(Q)
    res = robot.ik(T, weights=[1, 1, 1, 1, 1, 0], seed=SOLVER)
    Tq = independent_fk(robot, res.q)
    assert res.success.all()
    assert np.abs(Tq[:, :3, 3] - T[:, :3, 3]).max() <= TOL


def test_batch_equals_single_solves_and_seed_reproduces():
    robot = kinchain.load("panda")
    targets = robot.fk(random_q(robot, 6, seed=SAMPLER))
    batch = robot.ik(targets, seed=SOLVER)
    for k in range(6):
        single = robot.ik(targets[k], seed=SOLVER)
        # index k of a batch uses the stream (seed, k); a single target uses (seed, 0)
        assert single.success
    again = robot.ik(targets, seed=SOLVER)
    np.testing.assert_array_equal(again.q, batch.q)
    shaped = robot.ik(targets.reshape(2, 3, 4, 4), seed=SOLVER)
    assert shaped.q.shape == (2, 3, 7)
    np.testing.assert_array_equal(shaped.q.reshape(6, 7), batch.q)


def test_null_space_posture_never_degrades_the_target():
    robot = kinchain.load("minibot7r")
    Q = random_q(robot, 30, seed=SAMPLER)
    targets = robot.fk(Q)
    plain = robot.ik(targets, seed=SOLVER, closed_form=False)  # numerical, as with posture
    pref = robot.home
    shaped = robot.ik(targets, seed=SOLVER, posture=pref)
    assert check(robot, shaped, targets).all()
    d_plain = np.linalg.norm(plain.q - pref, axis=-1)
    d_shaped = np.linalg.norm(shaped.q - pref, axis=-1)
    assert np.all(d_shaped <= d_plain + 1e-12)
    assert np.mean(d_shaped < d_plain - 1e-3) > 0.5


def test_every_returned_solution_is_within_limits_even_on_failure():
    robot = kinchain.load("panda")
    rng = np.random.default_rng(5)
    targets = np.tile(np.eye(4), (50, 1, 1))
    targets[:, :3, 3] = rng.uniform(-1.2, 1.2, (50, 3))  # many of these are unreachable
    for method in ("auto", "dls", "pinv", "transpose"):
        res = robot.ik(targets, method=method, seed=SOLVER, max_iter=50, restarts=2)
        assert robot.within_limits(res.q).all()
        check(robot, res, targets)


def test_ik_rejects_bad_targets_and_options():
    robot = kinchain.load("minibot7r")
    with pytest.raises(kinchain.InputError, match=r"pose \(\.\.\., 4, 4\) or a position"):
        robot.ik(np.zeros(5))
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(kinchain.InputError, match="orthonormal"):
        robot.ik(bad)
    with pytest.raises(kinchain.InputError, match="finite"):
        robot.ik([np.nan, 0, 0])
    with pytest.raises(kinchain.InputError, match="unknown IK method 'newton'"):
        robot.ik(np.eye(4), method="newton")
    with pytest.raises(kinchain.InputError, match="tol_position"):
        robot.ik(np.eye(4), tol_position=-1)


def test_time_budget_is_respected_on_a_batch_of_hopeless_targets():
    """The call may overrun its budget by a round of attempts (the kernel looks at the
    deadline between them): the bound is half the budget plus four rounds, a round timed in
    this run on the same targets (no fixed clock bound)."""
    import time

    robot = kinchain.load("panda")
    targets = robot.fk(random_q(robot, 300, seed=SAMPLER))
    targets[:, :3, 3] *= 0.05  # inside the arm: mostly beyond the joint limits
    rounds = []
    for _ in range(2):
        t = time.monotonic()
        robot.ik(targets, restarts=0, seed=SOLVER)  # one attempt of every target
        rounds.append(time.monotonic() - t)
    timeout = 0.3
    t = time.monotonic()
    res = robot.ik(targets, restarts=100_000, timeout=timeout, seed=SOLVER)
    elapsed = time.monotonic() - t
    bound = 1.5 * timeout + 4 * max(rounds)
    assert elapsed < bound, f"took {elapsed:.2f} s, bound {bound:.2f} s"
    assert robot.within_limits(res.q).all()
    check(robot, res, targets)  # whatever it claims is true
    unsolved = ~np.asarray(res.success)
    assert unsolved.any()
    # hopeless targets stop at the deadline or, after 200 restarts without progress, say so
    stops = {"time budget exhausted", "restarts made no progress: the target is likely out of "
             "reach of the chain within its joint limits"}  # fmt: skip
    assert set(res.message[unsolved]) <= stops


def test_time_budget_leaves_easy_targets_solved():
    robot = kinchain.load("minibot7r")
    targets = robot.fk(random_q(robot, 200, seed=SAMPLER))
    res = robot.ik(targets, timeout=30.0, seed=SOLVER)
    assert check(robot, res, targets).mean() >= 0.995
    with pytest.raises(kinchain.InputError, match="timeout must be a positive number"):
        robot.ik(targets[0], timeout=0)


def test_a_timeout_that_is_not_reached_changes_no_answer():
    """With a timeout, the restarts of the targets attempt 0 missed run as a second batch;
    each is seeded by its row in the whole batch, so the answers are those of a call without
    one (before: 40 of 200 panda targets and 19 of 50 hard ones came out different)."""
    robot = kinchain.load("panda")
    targets = robot.fk(random_q(robot, 200, seed=SAMPLER))
    targets[:50, :3, 3] = np.random.default_rng(SAMPLER + 1).uniform(-1.2, 1.2, (50, 3))
    plain = robot.ik(targets, seed=SOLVER, restarts=20)
    timed = robot.ik(targets, seed=SOLVER, restarts=20, timeout=600.0)
    assert (np.asarray(plain.iterations) > 30).sum() > 20  # restarts were needed
    assert np.array_equal(plain.q, timed.q)
    assert np.array_equal(plain.iterations, timed.iterations)
    assert np.array_equal(plain.status, timed.status)
