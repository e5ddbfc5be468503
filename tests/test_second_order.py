"""Second-order kinematics of Robot: hessian, jacobian_dot and manipulability_gradient.

Held to central finite differences of robot.jacobian and robot.manipulability (step 1e-6:
truncation ~1e-12 and rounding ~1e-10, so they agree to 1e-8) on every built-in robot and on
tests/data/arm.urdf (a prismatic joint, off-axis and negative joint axes), to each other
(jacobian_dot = sum_k H[k] qd_k to 1e-12), and to Pinocchio and Robotics Toolbox (to 1e-10)
on the built-in arms they can be built from (the DH tables of benchmarks/peers.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import kinchain
from conftest import benchmark_module
from kinchain.errors import InputError

H_STEP = 1e-6
FD_TOL = 1e-8
PEER_TOL = 1e-10
ARM_URDF = Path(__file__).parent / "data" / "arm.urdf"
ROBOTS = [*kinchain.builtin_names(), "arm.urdf"]


def load(name: str) -> kinchain.Robot:
    return kinchain.load(ARM_URDF if name == "arm.urdf" else name)


def configurations(robot: kinchain.Robot, count: int, seed: int = 0) -> np.ndarray:
    """Random joint values (count, dof) inside the limits (finite ones) or within +-2."""
    lo = np.maximum(robot.lower, -2.0)
    hi = np.minimum(robot.upper, 2.0)
    return np.random.default_rng(seed).uniform(lo, hi, (count, robot.dof))


def central(f, q: np.ndarray, direction: np.ndarray) -> np.ndarray:
    return (f(q + H_STEP * direction) - f(q - H_STEP * direction)) / (2 * H_STEP)


@pytest.mark.parametrize("name", ROBOTS)
def test_hessian_is_the_derivative_of_the_jacobian(name):
    robot = load(name)
    Q = configurations(robot, 3)
    H = robot.hessian(Q)
    assert H.shape == (3, robot.dof, 6, robot.dof)
    for k, e in enumerate(np.eye(robot.dof)):
        np.testing.assert_allclose(H[:, k], central(robot.jacobian, Q, e), rtol=0, atol=FD_TOL)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_dot_is_the_hessian_along_qd_and_the_time_derivative(name):
    robot = load(name)
    Q = configurations(robot, 3, seed=1)
    Qd = np.random.default_rng(2).normal(size=Q.shape)
    J_dot = robot.jacobian_dot(Q, Qd)
    assert J_dot.shape == (3, 6, robot.dof)
    np.testing.assert_allclose(
        J_dot, np.einsum("...kij,...k->...ij", robot.hessian(Q), Qd), rtol=0, atol=1e-12
    )
    for q, qd, jd in zip(Q, Qd, J_dot):  # along the path q(t) = q + t qd
        np.testing.assert_allclose(jd, central(robot.jacobian, q, qd), rtol=0, atol=FD_TOL)


@pytest.mark.parametrize("name", ROBOTS)
def test_manipulability_gradient_matches_finite_differences(name):
    robot = load(name)
    Q = configurations(robot, 3, seed=3)
    g = robot.manipulability_gradient(Q)
    assert g.shape == (3, robot.dof)
    assert np.all(robot.manipulability(Q) > 1e-4)  # away from singularities
    for k, e in enumerate(np.eye(robot.dof)):
        np.testing.assert_allclose(
            g[:, k], central(robot.manipulability, Q, e), rtol=0, atol=FD_TOL
        )


def test_manipulability_gradient_near_and_at_a_singularity():
    robot = kinchain.load("ur5")  # wrist singularity at q5 = 0: m = c(q) |q5| near it
    q = np.array([0.3, -0.8, 1.1, 0.4, 0.0, 0.7])
    assert robot.manipulability(q) < 1e-15
    np.testing.assert_array_equal(robot.manipulability_gradient(q), 0.0)  # m's minimum
    e5 = np.eye(6)[4]
    above, below, close = (q + t * e5 for t in (1e-3, -1e-3, 1e-6))
    g = robot.manipulability_gradient(np.array([above, below, close]))
    for got, at in zip(g[:2], (above, below)):
        np.testing.assert_allclose(
            got, [central(robot.manipulability, at, e) for e in np.eye(6)], rtol=0, atol=FD_TOL
        )
    assert g[0, 4] > 0.09 and g[1, 4] < -0.09  # the kink: dm/dq5 flips sign across it
    np.testing.assert_allclose(g[2, 4], g[0, 4], rtol=1e-3)  # bounded right up to it


def test_batch_shapes_and_batches_equal_single_calls():
    robot = kinchain.load("panda")
    n = robot.dof
    Q = configurations(robot, 6, seed=4).reshape(2, 3, n)
    Qd = np.random.default_rng(5).normal(size=Q.shape)
    assert robot.jacobian_dot(Q[0, 0], Qd[0, 0]).shape == (6, n)
    assert robot.hessian(Q[0, 0]).shape == (n, 6, n)
    assert robot.manipulability_gradient(Q[0, 0]).shape == (n,)
    J_dot, H, g = robot.jacobian_dot(Q, Qd), robot.hessian(Q), robot.manipulability_gradient(Q)
    assert J_dot.shape == (2, 3, 6, n) and H.shape == (2, 3, n, 6, n) and g.shape == (2, 3, n)
    for i in range(2):
        for j in range(3):
            np.testing.assert_array_equal(J_dot[i, j], robot.jacobian_dot(Q[i, j], Qd[i, j]))
            np.testing.assert_array_equal(H[i, j], robot.hessian(Q[i, j]))
            np.testing.assert_array_equal(g[i, j], robot.manipulability_gradient(Q[i, j]))
    # the slow path (lists, other dtypes, strided arrays) gives the same numbers
    np.testing.assert_array_equal(robot.hessian(Q[0, 0].tolist()), H[0, 0])
    np.testing.assert_array_equal(robot.jacobian_dot(Q[:, ::2], Qd[:, ::2]), J_dot[:, ::2])
    single = Q.astype(np.float32)
    np.testing.assert_array_equal(
        robot.manipulability_gradient(single), robot.manipulability_gradient(single.astype(float))
    )


def test_jacobian_dot_broadcasts_q_against_qd():
    robot = kinchain.load("ur5")
    Q = configurations(robot, 4, seed=6)
    qd = np.linspace(-1.0, 1.0, robot.dof)
    expected = robot.jacobian_dot(Q, np.tile(qd, (4, 1)))
    np.testing.assert_array_equal(robot.jacobian_dot(Q, qd), expected)
    Qd = np.tile(qd, (4, 1)) * np.arange(1, 5)[:, None]
    np.testing.assert_array_equal(
        robot.jacobian_dot(Q[0], Qd), robot.jacobian_dot(np.tile(Q[0], (4, 1)), Qd)
    )


def test_large_batches_on_all_threads_equal_small_ones():
    robot = kinchain.load("minibot7r")
    Q = configurations(robot, 3000, seed=7)  # beyond the kernels' 2048 parallel threshold
    Qd = np.random.default_rng(8).normal(size=Q.shape)
    np.testing.assert_array_equal(
        robot.jacobian_dot(Q, Qd)[-5:], robot.jacobian_dot(Q[-5:], Qd[-5:])
    )
    np.testing.assert_array_equal(robot.hessian(Q)[-5:], robot.hessian(Q[-5:]))
    np.testing.assert_array_equal(
        robot.manipulability_gradient(Q)[-5:], robot.manipulability_gradient(Q[-5:])
    )


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda r: r.jacobian_dot(np.zeros(7), np.zeros(6)), "qd must have shape (..., 7)"),
        (lambda r: r.jacobian_dot(np.zeros(7), np.zeros((2, 8))), "qd must have shape"),
        (lambda r: r.jacobian_dot(np.zeros(7), [0.0] * 6 + [np.nan]), "qd"),
        (lambda r: r.jacobian_dot([0.0] * 6 + [np.inf], np.zeros(7)), "q must be finite"),
        (lambda r: r.jacobian_dot(np.zeros((2, 7)), np.zeros((3, 7))), "broadcast"),
        (lambda r: r.jacobian_dot(np.zeros(7), "fast"), "qd"),
        (lambda r: r.hessian(np.zeros(6)), "q must have shape (..., 7)"),
        (lambda r: r.hessian([0.0] * 6 + [np.nan]), "q must be finite"),
        (lambda r: r.manipulability_gradient(np.zeros((3, 8))), "q must have shape"),
        (lambda r: r.manipulability_gradient([np.nan] * 7), "q must be finite"),
    ],
)
def test_bad_input_is_an_input_error_naming_it(call, needle):
    robot = kinchain.load("minibot7r")
    with pytest.raises(InputError) as err:
        call(robot)
    assert needle in str(err.value)
    if needle.startswith("qd"):
        assert str(err.value).startswith("qd")


# ---------------------------------------------------------------------- peers
PEER_ROBOTS = ["iiwa14", "minibot7r", "panda", "planar2r", "puma560", "ur5"]  # DH, revolute


@pytest.fixture(scope="module")
def bench():
    """benchmarks/second_order.py: the peers' second-order callables (peers.py's arms)."""
    return benchmark_module("second_order")


@pytest.mark.parametrize("name", PEER_ROBOTS)
def test_agrees_with_pinocchio(name, bench):
    pytest.importorskip("pinocchio")
    robot = kinchain.load(name)
    theirs = bench.pinocchio_jacobian_dot(robot)
    Q = configurations(robot, 4, seed=9)
    Qd = np.random.default_rng(10).normal(size=Q.shape)
    for q, qd, jd in zip(Q, Qd, robot.jacobian_dot(Q, Qd)):
        np.testing.assert_allclose(jd, theirs(q, qd), rtol=0, atol=PEER_TOL)


@pytest.mark.parametrize("name", PEER_ROBOTS)
def test_agrees_with_robotics_toolbox(name, bench):
    pytest.importorskip("roboticstoolbox")
    robot = kinchain.load(name)
    rtb = bench.rtb_second_order(robot)
    assert ("manipulability_gradient" in rtb) == (robot.dof >= 6)  # jacobm inverts J J^T
    Q = configurations(robot, 4, seed=11)
    Qd = np.random.default_rng(12).normal(size=Q.shape)
    H, J_dot, g = robot.hessian(Q), robot.jacobian_dot(Q, Qd), robot.manipulability_gradient(Q)
    for i, (q, qd) in enumerate(zip(Q, Qd)):
        np.testing.assert_allclose(H[i], rtb["hessian"](q), rtol=0, atol=PEER_TOL)
        np.testing.assert_allclose(H[i], rtb["dh_hessian"](q), rtol=0, atol=PEER_TOL)
        np.testing.assert_allclose(J_dot[i], rtb["jacobian_dot"](q, qd), rtol=0, atol=PEER_TOL)
        if "manipulability_gradient" in rtb:
            theirs = rtb["manipulability_gradient"](q)
            np.testing.assert_allclose(g[i], theirs, rtol=0, atol=PEER_TOL)
