"""Forward kinematics against the report's printed link matrices and independent products."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import dh_link, independent_fk, random_q
from kinchain import transforms as tf
from kinchain.chain import DHRow

D1, D3, D5, D7 = -0.4505, -0.3205, -0.256, -0.106  # report Table I, in metres


def report_A(i: int, t: float) -> np.ndarray:
    """The report's eq. (1), written out entry by entry (A7 completed from Table I's row 7:
    the report prints it incomplete)."""
    c, s = np.cos(t), np.sin(t)
    mats = {
        1: [[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, D1], [0, 0, 0, 1]],
        2: [[c, 0, -s, 0], [s, 0, c, 0], [0, -1, 0, 0], [0, 0, 0, 1]],
        3: [[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, D3], [0, 0, 0, 1]],
        4: [[c, 0, -s, 0], [s, 0, c, 0], [0, -1, 0, 0], [0, 0, 0, 1]],
        5: [[c, 0, -s, 0], [s, 0, c, 0], [0, -1, 0, D5], [0, 0, 0, 1]],
        6: [[c, 0, s, 0], [s, 0, -c, 0], [0, 1, 0, 0], [0, 0, 0, 1]],
        7: [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, D7], [0, 0, 0, 1]],
    }
    return np.array(mats[i], dtype=float)


def test_minibot_frames_match_report_link_matrices():
    robot = kinchain.load("minibot7r")
    for q in random_q(robot, 200, seed=1):
        Ts = robot.frames(q)
        T = np.eye(4)
        for i in range(7):
            T = T @ report_A(i + 1, q[i])
            assert np.abs(Ts[i + 1] - T).max() < 1e-12
        assert np.abs(robot.fk(q) - T).max() < 1e-12


def test_minibot_home_pose():
    robot = kinchain.load("minibot7r")
    np.testing.assert_allclose(robot.home, np.deg2rad([0, 0, 0, 90, 0, 0, 0]), atol=0)
    # By hand from eq. (1) at theta_4 = 90 deg: the forearm (d5 + d7) lies along -x of frame 0
    # ... o = (-(d5 + d7), 0, d1 + d3), R = [[0, 0, -1], [0, 1, 0], [1, 0, 0]].
    expected = np.array(
        [[0, 0, -1, -(D5 + D7)], [0, 1, 0, 0], [1, 0, 0, D1 + D3], [0, 0, 0, 1]], dtype=float
    )
    assert np.abs(robot.fk(robot.home) - expected).max() < 1e-12


def test_fk_is_last_frame(builtin):
    for q in random_q(builtin, 20, seed=2):
        assert np.abs(builtin.frames(q)[-1] - builtin.fk(q)).max() < 1e-13


def test_fk_equals_product_of_dh_matrices(builtin):
    if builtin.dh is None:
        pytest.skip("not a DH robot")
    Q = random_q(builtin, 20, seed=3)
    assert np.abs(builtin.fk(Q) - independent_fk(builtin, Q)).max() < 1e-12


@pytest.mark.parametrize("batch", [(), (5,), (2, 3)])
def test_batches_equal_single_evaluations(builtin, batch):
    rng = np.random.default_rng(4)
    Q = rng.uniform(builtin.lower, builtin.upper, size=batch + (builtin.dof,))
    T, Ts, J = builtin.fk(Q), builtin.frames(Q), builtin.jacobian(Q)
    assert T.shape == batch + (4, 4)
    assert Ts.shape == batch + (builtin.dof + 1, 4, 4)
    assert J.shape == batch + (6, builtin.dof)
    for idx in np.ndindex(*batch):
        np.testing.assert_array_equal(T[idx], builtin.fk(Q[idx]))
        np.testing.assert_array_equal(Ts[idx], builtin.frames(Q[idx]))
        np.testing.assert_array_equal(J[idx], builtin.jacobian(Q[idx]))


def test_fk_accepts_lists_ints_and_float32():
    robot = kinchain.load("planar2r")
    ref = robot.fk(np.array([1.0, 0.0]))
    np.testing.assert_array_equal(robot.fk([1, 0]), ref)
    np.testing.assert_allclose(robot.fk(np.array([1, 0], dtype=np.float32)), ref, atol=1e-7)
    # planar arm: x = L1 cos q1 + L2 cos(q1 + q2)
    np.testing.assert_allclose(ref[:3, 3], [0.9 * np.cos(1.0), 0.9 * np.sin(1.0), 0.0], atol=1e-15)


def test_empty_batch_gives_empty_result():
    robot = kinchain.load("minibot7r")
    assert robot.fk(np.zeros((0, 7))).shape == (0, 4, 4)
    assert robot.jacobian(np.zeros((0, 7))).shape == (0, 6, 7)


def stanford_like(convention: str) -> list[DHRow]:
    """A chain mixing revolute and prismatic joints and a fixed row."""
    del convention
    return [
        DHRow("j1", "revolute", 0.1, -np.pi / 2, 0.4, 0.0, -3, 3),
        DHRow("j2", "prismatic", 0.0, np.pi / 2, 0.2, 0.3, -0.5, 0.5),
        DHRow("fixed", "fixed", 0.05, 0.0, 0.0, 0.2),
        DHRow("j3", "revolute", 0.3, 0.4, 0.1, -0.2, -3, 3),
        DHRow("j4", "prismatic", 0.02, -0.7, 0.1, 1.0, -0.5, 0.5),
        DHRow("j5", "revolute", 0.0, np.pi / 2, 0.15, 0.0, -3, 3),
    ]


def test_standard_chain_reexpressed_in_modified_dh_gives_same_poses():
    rows = [r for r in stanford_like("standard") if r.kind != "fixed"]
    std = kinchain.Robot.from_dh(rows, "standard")
    # standard A_1..A_n = modified M_1..M_n (a, alpha shifted by one row) @ Tx(a_n) Rx(alpha_n)
    shifted = []
    prev_a, prev_alpha = 0.0, 0.0
    for r in rows:
        shifted.append(DHRow(r.name, r.kind, prev_a, prev_alpha, r.d, r.theta, r.lower, r.upper))
        prev_a, prev_alpha = r.a, r.alpha
    tool = tf.trans(x=prev_a) @ tf.rot_x(prev_alpha)
    mod = kinchain.Robot.from_dh(shifted, "modified", tool=tool)
    for q in random_q(std, 100, seed=5):
        assert np.abs(std.fk(q) - mod.fk(q)).max() < 1e-12
        assert np.abs(std.jacobian(q) - mod.jacobian(q)).max() < 1e-12


def test_fixed_rows_fold_into_the_chain():
    rows = stanford_like("standard")
    robot = kinchain.Robot.from_dh(rows, "standard")
    assert robot.dof == 5
    q = np.array([0.3, 0.1, -0.4, 0.2, 1.1])
    T = np.eye(4)
    k = 0
    for r in rows:
        if r.kind == "fixed":
            T = T @ dh_link("standard", r.a, r.alpha, r.d, r.theta)
        elif r.kind == "revolute":
            T = T @ dh_link("standard", r.a, r.alpha, r.d, r.theta + q[k])
            k += 1
        else:
            T = T @ dh_link("standard", r.a, r.alpha, r.d + q[k], r.theta)
            k += 1
    assert np.abs(robot.fk(q) - T).max() < 1e-12


def test_base_and_tool_wrap_the_chain():
    robot = kinchain.load("minibot7r")
    base = tf.trans(0.1, -0.2, 0.3) @ tf.rot_z(0.4)
    tool = tf.trans(z=0.05) @ tf.rot_x(0.2)
    moved = robot.with_base(base).with_tool(tool)
    for q in random_q(robot, 10, seed=6):
        assert np.abs(moved.fk(q) - base @ robot.fk(q) @ tool).max() < 1e-12
        np.testing.assert_array_equal(moved.frames(q)[0], base)


def test_robot_arrays_are_read_only():
    robot = kinchain.load("minibot7r")
    for arr in (robot.home, robot.lower, robot.upper, robot.base, robot.tool):
        with pytest.raises(ValueError):
            arr[0] = 1.0


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_dh_link_transforms_equal_the_product_of_their_elementary_transforms(convention):
    link = tf.dh_standard if convention == "standard" else tf.dh_modified
    rng = np.random.default_rng(4)
    for a, alpha, d, theta in rng.uniform(-4.0, 4.0, (200, 4)):
        expected = dh_link(convention, a, alpha, d, theta)
        assert np.abs(link(a, alpha, d, theta) - expected).max() < 1e-15
