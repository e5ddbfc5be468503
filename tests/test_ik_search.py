"""General 6R arms: every branch by the many-start search, checked against a far larger
independent search, by FK round trips, batch against single, and out-of-reach poses."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import benchmark_module
from kinchain.ik import search

BENCH = benchmark_module("general_6r")
_general_arm = BENCH.general_arm


def _wrap(x: np.ndarray) -> np.ndarray:
    return np.pi - np.mod(np.pi - x, 2 * np.pi)


@pytest.mark.parametrize("seed", [1, 2])
def test_the_search_finds_every_branch_a_much_larger_search_finds(seed):
    robot = _general_arm(seed)
    Q = np.random.default_rng(seed + 10).uniform(-np.pi, np.pi, (6, 6))
    every = kinchain.ik.solve_all(robot, robot.fk(Q))
    assert every.geometry.startswith("general 6R")
    for k, q in enumerate(Q):
        truth = BENCH.reference(robot, robot.fk(q))  # 2,048 other starts, clustered
        got = every.q[k][np.isfinite(every.q[k]).all(axis=-1)]
        assert len(truth) == every.count[k] == len(got)
        for t in truth:
            assert np.abs(_wrap(got - t)).max(axis=-1).min() < 1e-6


def test_every_branch_round_trips_and_the_generating_one_is_among_them():
    robot = _general_arm(3)
    Q = np.random.default_rng(13).uniform(-np.pi, np.pi, (100, 6))
    T = robot.fk(Q)
    every = kinchain.ik.solve_all(robot, T)
    assert every.q.shape == (100, search.MAX_BRANCHES, 6)
    ok = np.isfinite(every.q).all(axis=-1)
    assert (ok.sum(axis=1) == every.count).all() and (every.count % 2 == 0).all()
    err = np.abs(robot.fk(np.where(ok[..., None], every.q, 0.0)) - T[:, None])[ok]
    assert err.max() <= 1e-10
    near = np.abs(_wrap(every.q - Q[:, None])).max(axis=-1)
    assert (np.nanmin(near, axis=1) < 1e-6).all()


def test_batched_search_equals_single_calls_and_out_of_reach_has_no_branch():
    robot = _general_arm(4)
    T = robot.fk(np.random.default_rng(14).uniform(-np.pi, np.pi, (4, 6)))
    T[3, :3, 3] += 10.0  # beyond reach
    batch = kinchain.ik.solve_all(robot, T)
    assert batch.count[3] == 0 and np.isnan(batch.q[3]).all()
    for k in range(4):
        one = kinchain.ik.solve_all(robot, T[k])
        np.testing.assert_array_equal(one.q, batch.q[k])
    res = robot.ik(T, method="analytic")
    assert res.success[:3].all() and not res.success[3]


def test_auto_does_not_search_a_general_arm():
    robot = _general_arm(5)
    T = robot.fk(np.full(6, 0.4))
    res = robot.ik(T)
    assert res.success and res.iterations > 0  # the iteration from q0, not ~100 solves
