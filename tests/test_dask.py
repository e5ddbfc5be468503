"""kinchain.dask on a real LocalCluster of two worker processes: equal to the in-process batch."""

from __future__ import annotations

import pickle
import sys

import numpy as np
import pytest

import kinchain
from conftest import random_q

dask = pytest.importorskip("dask")
da = pytest.importorskip("dask.array")
kd = pytest.importorskip("kinchain.dask")


@pytest.fixture(scope="module")
def robot():
    return kinchain.load("minibot7r")


def test_dask_fk_and_jacobian_equal_the_batch_bit_for_bit(dask_client, robot):
    Q = random_q(robot, 1001, 0)
    dq = da.from_array(Q, chunks=250)
    T = kd.fk(robot, dq)
    assert T.shape == (1001, 4, 4) and T.chunks[0] == dq.chunks[0]
    assert np.array_equal(T.compute(), robot.fk(Q))
    assert np.array_equal(kd.jacobian(robot, dq).compute(), robot.jacobian(Q))


def test_dask_ik_equals_robot_ik_chunk_by_chunk(dask_client, robot):
    T = robot.fk(random_q(robot, 600, 1))
    res = kd.ik(robot, da.from_array(T, chunks=(200, 4, 4)), seed=5)
    assert res.q.shape == (600, robot.dof) and res.status.dtype == np.int64
    out = res.compute()
    parts = [robot.ik(T[i : i + 200], seed=5) for i in range(0, 600, 200)]
    for name in ("q", "success", "position_error", "rotation_error", "iterations", "status"):
        want = np.concatenate([getattr(p, name) for p in parts])
        assert np.array_equal(getattr(out, name), want), name
    whole = robot.ik(T, seed=5)
    assert out.success.all() and whole.success.all()
    assert (out.position_error <= 1e-6).all() and (out.rotation_error <= 1e-6).all()
    assert np.allclose(robot.fk(out.q), T, atol=1e-5)


def test_dask_ik_takes_positions_and_reports_failure(dask_client, robot):
    P = np.array([[0.3, 0.1, 0.4], [50.0, 0.0, 0.0], [0.2, -0.2, 0.5]])
    out = kd.ik(robot, da.from_array(P, chunks=2)).compute()
    ref = robot.ik(P[:2])
    assert np.array_equal(out.status[:2], ref.status)
    assert not out.success[1] and "unreachable" in out.message[1]


def test_dask_ships_the_robot_once_not_per_chunk(robot):
    """Without a client the robot is one task of the graph, whatever the chunk count."""
    Q = random_q(robot, 400, 2)
    one = len(pickle.dumps(robot))

    def size(chunks: int) -> int:
        with dask.config.set(scheduler="synchronous"):  # not the module's client
            graph = dict(kd.fk(robot, da.from_array(Q, chunks=chunks)).__dask_graph__())
        return sum(isinstance(getattr(v, "value", v), kinchain.Robot) for v in graph.values())

    assert size(400) == size(10) == 1, one


def test_dask_fk_without_a_cluster_equals_the_batch(robot):
    """Also where the joint axis was split into chunks: it is joined, the batch kept."""
    Q = random_q(robot, 100, 3)
    with dask.config.set(scheduler="synchronous"):
        T = kd.fk(robot, da.from_array(Q, chunks=(30, 3)))
        assert T.chunks[0] == (30, 30, 30, 10)
        assert np.array_equal(T.compute(), robot.fk(Q))


def test_dask_checks_shapes_and_options_before_any_work(robot):
    Q = random_q(robot, 10, 4)
    with pytest.raises(kinchain.InputError, match=r"shape \(N, 7\)"):
        kd.fk(robot, Q[:, :6])
    with pytest.raises(kinchain.InputError, match="step"):
        kd.ik(robot, robot.fk(Q), step=0.5)
    with pytest.raises(kinchain.InputError, match="kinchain Robot"):
        kd.fk("minibot7r", Q)


def test_dask_missing_names_the_extra(monkeypatch, robot):
    monkeypatch.setitem(sys.modules, "dask.array", None)
    with pytest.raises(kinchain.KinchainError, match=r"kinchain\[dask\]"):
        kd.fk(robot, random_q(robot, 3, 5))
