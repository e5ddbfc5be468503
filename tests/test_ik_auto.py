"""The default method: the chain's closed form where it has one, the numerical solver for
the rest; and the compiled check of closed-form branches against its numpy reference."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
import reference as ref
from conftest import random_q
from kinchain import _backend as B
from kinchain.ik.numeric import kernel_bounds
from kinchain.rotations import rotvec_from_matrix

CLOSED = [("ur5", True), ("puma560", True), ("planar2r", False), ("quadruped_leg", False)]


def _targets(robot, n, seed, poses):
    T = robot.fk(random_q(robot, n, seed=seed))
    return T if poses else T[:, :3, 3]


@pytest.mark.parametrize("name, poses", CLOSED)
def test_auto_answers_with_the_nearest_in_limit_branch_of_the_closed_form(name, poses):
    robot = kinchain.load(name)
    targets = _targets(robot, 300, 31, poses)
    q0 = random_q(robot, 300, seed=32)
    res = robot.ik(targets, q0)
    assert res.success.all() and (res.iterations == 0).all()  # no numerical iteration
    assert res.position_error.max() < 1e-12 and res.rotation_error.max() < 1e-12
    assert np.all((res.q >= robot.lower) & (res.q <= robot.upper))
    every = kinchain.ik.solve_all(robot, targets, q0)
    inside = np.where(every.within_limits[..., None], every.q, np.inf)
    d = np.linalg.norm(inside - q0[:, None], axis=-1)
    best = np.take_along_axis(every.q, np.nanargmin(d, axis=1)[:, None, None], axis=1)[:, 0]
    np.testing.assert_allclose(res.q, best, atol=1e-14)  # the nearest in-limit branch to q0


@pytest.mark.parametrize("name, poses", CLOSED)
def test_auto_batched_equals_single_calls(name, poses):
    robot = kinchain.load(name)
    targets = _targets(robot, 20, 33, poses)
    batch = robot.ik(targets)
    for k in range(len(targets)):
        one = robot.ik(targets[k])
        np.testing.assert_array_equal(one.q, batch.q[k])
        assert one.status == batch.status[k] and one.iterations == batch.iterations[k]


def test_auto_without_the_closed_form_iterates():
    robot = kinchain.load("ur5")
    T = _targets(robot, 50, 34, True)
    res = robot.ik(T, closed_form=False)
    assert res.success.all() and (res.iterations > 0).all()
    with pytest.raises(kinchain.InputError, match="closed_form must be True or False, got 1"):
        robot.ik(T, closed_form=1)


def test_targets_the_closed_form_does_not_take_go_to_the_numerical_solver():
    robot = kinchain.load("ur5")
    T = _targets(robot, 40, 35, True)
    W = np.ones((40, 6))
    W[::2, 3:] = 0.0  # position-only rows: the 6R closed form needs every axis
    res = robot.ik(T, weights=W)
    assert res.success.all()
    assert (res.iterations[::2] > 0).all() and (res.iterations[1::2] == 0).all()
    assert robot.ik(T[:, :3, 3]).iterations.min() > 0  # positions alone: numerical
    for k in (0, 1):
        one = robot.ik(T[k], weights=W[k])
        np.testing.assert_array_equal(one.q, res.q[k])


def test_a_target_no_branch_reaches_within_the_limits_falls_back_and_fails_honestly():
    robot = kinchain.load("ur5")
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.8, 0.1])
    T = robot.fk(q)
    every = kinchain.ik.solve_all(robot, T)
    assert every.count == 8
    narrow = robot.with_limits(q - 1e-3, q + 1e-3)  # only the generating branch fits
    res = narrow.ik(T)
    assert res.success and res.iterations == 0
    np.testing.assert_allclose(res.q, q, atol=1e-12)
    elsewhere = robot.with_limits(q + 0.5, q + 0.6)  # no branch within these limits
    res = elsewhere.ik(T, restarts=5)
    assert not res.success and res.iterations > 0  # the kernel tried, and says why not
    assert np.all((res.q >= elsewhere.lower) & (res.q <= elsewhere.upper))


def test_an_unreachable_target_is_a_failure_not_an_answer():
    robot = kinchain.load("ur5")
    T = robot.fk(robot.home)
    T[:3, 3] = [5.0, 0.0, 0.0]
    res = robot.ik(T)
    assert not res.success and "unreachable" in res.message
    leg = kinchain.load("quadruped_leg")
    res = leg.ik(np.array([[0.0, 0.0, -2.0], [0.05, 0.08, -0.3]]))
    assert res.success.tolist() == [False, True]


# ----------------------------------------------------------- the compiled branch check
def _limits_case(rng, n, N, nb):
    lower = rng.uniform(-4.0, 0.0, n)
    upper = lower + rng.uniform(0.5, 8.0, n)
    lower[0], upper[0] = -np.inf, np.inf  # unlimited
    upper[1] = lower[1] + 3 * np.pi  # a window wider than a turn
    q0 = rng.uniform(np.maximum(lower, -5), np.minimum(upper, 5), (N, n))
    raw = rng.uniform(-np.pi, np.pi, (N, nb, n))
    raw[0, 0, 2] = np.nextafter(lower[2] - 4 * np.spacing(max(abs(lower[2]), 1.0)), 0)
    raw[0, 1, 2] = upper[2] + 20 * np.spacing(max(abs(upper[2]), 1.0))
    raw[1, 2] = np.nan  # a branch that does not exist
    return lower, upper, q0, raw


def _reaching(robot, T, lower, upper, raw):
    """Branches of target 2 that reach it (raw[2, :3] = its configuration), with joint 3
    put 1e-9, 5e-7 and 1e-5 beyond its upper limit: the first two within CLAMP_REACH."""
    Q = np.clip(robot.ik(T[2]).q, lower, upper)
    T[2] = robot.fk(Q)
    raw[2, :3] = Q
    raw[2, :3, 3] = upper[3] + np.array([1e-9, 5e-7, 1e-5])


def test_the_compiled_fit_into_the_limits_equals_the_numpy_reference():
    rng = np.random.default_rng(36)
    robot = kinchain.load("ur5")
    n, N, nb = 6, 400, 8
    lower, upper, q0, raw = _limits_case(rng, n, N, nb)
    limited = robot.with_limits(lower, upper)
    chain = limited.chain
    box, _ = kernel_bounds(chain)
    T = robot.fk(random_q(robot, N, seed=37))
    _reaching(limited, T, lower, upper, raw)
    W = np.ones((N, 6))
    sols, hits, inside, *_ = B.check_branches(chain.params, box, raw, T, W, q0, 1e-6, 1e-6)

    def reaches(q):
        ok = np.isfinite(q).all(axis=-1)
        F = robot.fk(np.where(ok[..., None], q, 0.0))
        pe = np.linalg.norm(F[..., :3, 3] - T[:, None, :3, 3], axis=-1)
        R = np.swapaxes(F[..., :3, :3], -1, -2) @ T[:, None, :3, :3]
        return ok & (pe <= 1e-6) & (np.linalg.norm(rotvec_from_matrix(R), axis=-1) <= 1e-6)

    want, want_inside = ref.fit_checked(raw, q0, lower, upper, chain.revolute, reaches)
    finite = np.isfinite(raw).all(axis=-1)
    np.testing.assert_array_equal(sols, want)  # NaN where raw is NaN, as numpy
    np.testing.assert_array_equal(inside, want_inside & finite)
    assert not hits[1, 2] and not inside[1, 2]
    assert inside[2, :3].tolist() == [True, True, False] and hits[2, :2].all()
    assert (sols[2, :2, 3] == upper[3]).all() and not inside[0, :2].any()  # random: no reach


def test_the_compiled_check_flags_exactly_the_branches_whose_fk_reaches():
    robot = kinchain.load("ur5")
    Q = random_q(robot, 200, seed=38)
    T = robot.fk(Q)
    raw = np.stack([Q, Q + 1e-3, Q + 2 * np.pi], axis=1)  # exact, off, exact a turn away
    box, _ = kernel_bounds(robot.chain)
    W = np.ones((200, 6))
    sols, hits, inside, q, status, pe, re = B.check_branches(
        robot.chain.params, box, raw, T, W, Q + 0.01, 1e-9, 1e-9
    )
    assert hits[:, 0].all() and not hits[:, 1].any() and hits[:, 2].all()
    np.testing.assert_allclose(sols[:, 2], Q, atol=1e-12)  # moved back by a turn
    assert (status == B.IK_CONVERGED).all() and pe.max() < 1e-12 and re.max() < 1e-12
    np.testing.assert_allclose(q, Q, atol=1e-12)


def test_a_deadline_spent_by_the_closed_form_leaves_no_garbage(monkeypatch):
    """When the closed form has used up the time budget, the numerical solver is not called:
    the targets the closed form did not take are reported not attempted (their start,
    infinite errors), those it tried and missed as out of time; what succeeds is true."""
    from kinchain.ik import auto, numeric
    from kinchain.ik.result import CONVERGED, NOT_ATTEMPTED, TIMEOUT

    robot = kinchain.load("minibot7r")
    rng = np.random.default_rng(11)
    T = robot.fk(rng.uniform(robot.lower, robot.upper, (2000, 7)))
    T[::7, :3, 3] += 10.0  # out of reach: the closed form misses these
    weights = np.ones((len(T), 6))
    weights[1::5, 5] = 0.0  # not for the closed form: the numerical solver's
    later = type("Clock", (), {"monotonic": staticmethod(lambda: float("inf"))})
    monkeypatch.setattr(auto, "time", later)  # the deadline passes once the closed form is done
    monkeypatch.setattr(numeric, "run", lambda *a: pytest.fail("the solver had no time left"))
    res = robot.ik(T, weights=weights, timeout=60.0)
    status = np.asarray(res.status)
    taken = np.all(weights > 0, axis=1)
    assert (status[~taken] == NOT_ATTEMPTED).all() and np.isinf(res.position_error[~taken]).all()
    np.testing.assert_array_equal(res.q[~taken], np.broadcast_to(robot.home, (np.sum(~taken), 7)))
    assert (np.asarray(res.iterations) == 0).all()
    far = np.zeros(len(T), dtype=bool)
    far[::7] = True
    assert (status[far & taken] == TIMEOUT).all() and not res.success[far].any()
    assert (status[~far & taken] == CONVERGED).mean() > 0.99
    ok = res.success
    assert np.abs(robot.fk(res.q[ok])[:, :3, 3] - T[ok][:, :3, 3]).max() <= 1e-9
