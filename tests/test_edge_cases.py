"""Numerical edge cases: singular configurations, workspace boundaries, rotations of exactly pi,
quaternion signs, near-identity rotations, micrometre and 100-metre robots, hopeless batches.

The rule checked everywhere: an answer is accurate, or its failure is reported. ``success``
is never True for a wrong answer, which is checked with the tests' independent FK (plain
numpy DH products, not kinchain's kernels).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

import kinchain
from conftest import independent_fk, numeric_jacobian, pose_errors, random_q
from kinchain import rotations as rot
from kinchain.ik import numeric, registry
from kinchain.ik.request import ALL_AXES, IKRequest

MINI = kinchain.load("minibot7r")
P2R = kinchain.load("planar2r")
LEG = kinchain.load("quadruped_leg")
NUMERIC = ("auto", "dls", "pinv", "transpose")
TOL = 1e-6


def assert_no_lies(robot, res, targets, tol_p=TOL, tol_r=TOL, position_only=False):
    """Every success claim holds under the independent FK; returns the success mask."""
    targets = np.asarray(targets)
    q = np.asarray(res.q).reshape(-1, robot.dof)
    ok = np.asarray(res.success).reshape(-1)
    assert np.isfinite(q).all()
    assert robot.within_limits(q).all()
    if position_only:
        P = targets.reshape(-1, 3)
        pe = np.linalg.norm(independent_fk(robot, q)[:, :3, 3] - P, axis=-1)
        re = np.zeros_like(pe)
    else:
        pe, re = pose_errors(independent_fk(robot, q), targets.reshape(-1, 4, 4))
    slack = 1.0 + 1e-6  # the solver and the reference differ by rounding
    lies = ok & ((pe > tol_p * slack + 1e-15) | (re > tol_r * slack + 1e-15))
    assert not lies.any(), (np.flatnonzero(lies), pe[lies], re[lies])
    # the errors reported are the true ones
    np.testing.assert_allclose(np.reshape(res.position_error, -1), pe, rtol=1e-6, atol=1e-12)
    if not position_only:
        np.testing.assert_allclose(np.reshape(res.rotation_error, -1), re, rtol=1e-6, atol=1e-9)
    return ok


# ------------------------------------------------------------------ singular configurations
def singular_configurations() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(11)
    wrist = rng.uniform(-1.5, 1.5, (4, 7))
    wrist[:, 5] = 0.0  # q6 = 0: axes 5 and 7 aligned
    elbow = rng.uniform(-1.5, 1.5, (4, 7))
    elbow[:, 3] = 0.0  # q4 = 0: the arm stretched at the elbow
    return {"stretched q=0": np.zeros((1, 7)), "wrist q6=0": wrist, "elbow q4=0": elbow}


@pytest.mark.parametrize("case", list(singular_configurations()))
def test_fk_and_jacobian_stay_exact_at_singularities(case):
    Q = singular_configurations()[case]
    np.testing.assert_allclose(MINI.fk(Q), independent_fk(MINI, Q), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(MINI.frames(Q)[:, -1], MINI.fk(Q))
    for q in Q:
        J = MINI.jacobian(q)
        assert np.abs(J - numeric_jacobian(MINI.fk, q)).max() < 1e-8
        np.testing.assert_array_equal(MINI.jacobian(q[None])[0], J)
        # singular indeed: the whole arm, the wrist's angular block, the wrist-center block
        rank = np.linalg.matrix_rank
        if case.startswith("stretched"):
            assert rank(J, tol=1e-9) == 3
        elif case.startswith("wrist"):
            assert rank(J[3:, 4:], tol=1e-9) == 2  # axes 5 and 7 parallel
        else:
            assert rank(MINI.jacobian(q, link=5)[:3, :4], tol=1e-9) == 2  # J_w of the report


@pytest.mark.parametrize("method", NUMERIC + ("decoupled",))
def test_ik_at_singular_targets_never_claims_a_wrong_answer(method):
    Q = np.concatenate(list(singular_configurations().values()))
    targets = MINI.fk(Q)
    res = MINI.ik(targets, method=method, seed=4)
    ok = assert_no_lies(MINI, res, targets)
    if method in ("auto", "decoupled"):
        assert ok.all(), res.message[~ok]


# ------------------------------------------------------------------ workspace boundary
def test_planar2r_fully_stretched_analytic_is_exact():
    q = np.array([0.3, 0.0])
    p = P2R.fk(q)[:3, 3]
    res = P2R.ik(p, method="analytic")
    assert res.success and res.position_error < 1e-12
    np.testing.assert_allclose(res.solutions[0], res.solutions[1], atol=1e-7)  # branches meet
    np.testing.assert_allclose(res.q, q, atol=1e-7)
    sols = kinchain.ik.planar_2r(p[0], p[1], 0.5, 0.4)
    np.testing.assert_allclose(P2R.fk(sols)[..., :3, 3], [p, p], atol=1e-12)


@pytest.mark.parametrize("method", NUMERIC)
def test_planar2r_fully_stretched_numerical(method):
    targets = P2R.fk(np.c_[np.linspace(-3, 3, 7), np.zeros(7)])[:, :3, 3]
    res = P2R.ik(targets, method=method, seed=1)
    ok = assert_no_lies(P2R, res, targets, position_only=True)
    if method == "auto":  # one start may stall at the singular boundary: restarts help
        assert ok.all()


@pytest.mark.parametrize("method", ("analytic",) + NUMERIC)
def test_targets_just_outside_the_workspace(method):
    p = P2R.fk([0.3, 0.0])[:3, 3]
    inside_tol = p * (1 + 1e-9)  # 0.9 nm outside: within tol_position of the boundary
    beyond = p * (1 + 1e-4)  # 90 um outside: unreachable
    kw = {} if method == "analytic" else {"seed": 2}
    res = P2R.ik(np.stack([inside_tol, beyond]), method=method, **kw)
    ok = assert_no_lies(P2R, res, np.stack([inside_tol, beyond]), position_only=True)
    assert not ok[1]
    assert res.message[1] == "target unreachable: beyond the reach of the chain"
    if method in ("auto", "dls", "pinv"):
        assert ok[0]


def test_quadruped_leg_stretched_knee():
    q = np.array([0.2, -0.4, 0.0])  # knee straight: the foot at the edge of its reach
    p = LEG.fk(q)[:3, 3]
    res = LEG.ik(p, q, method="analytic")
    assert res.success and res.position_error < 1e-12
    for method in ("auto", "dls"):
        assert_no_lies(LEG, LEG.ik(p, method=method), p, position_only=True)


# ------------------------------------------------------------------ rotations of exactly pi
def pi_apart(robot, n, seed):
    """Targets fk(q1) and starts q0 = q1 with the last joint turned by pi: the start's
    rotation differs from the target's by exactly pi (about the flange axis)."""
    rng = np.random.default_rng(seed)
    Q1 = rng.uniform(robot.lower, robot.upper, (n, robot.dof)) * 0.8
    Q1[:, -1] = np.pi / 2 * rng.choice([-1.0, 1.0], n)
    Q0 = Q1.copy()
    Q0[:, -1] -= np.sign(Q1[:, -1]) * np.pi
    return robot.fk(Q1), Q0


@pytest.mark.parametrize("method", NUMERIC + ("decoupled",))
def test_start_rotated_by_exactly_pi_from_the_target(method):
    targets, Q0 = pi_apart(MINI, 20, seed=7)
    gap = rot.rotation_error(MINI.fk(Q0)[:, :3, :3], targets[:, :3, :3])
    np.testing.assert_allclose(gap, np.pi, atol=1e-12)
    res = MINI.ik(targets, Q0, method=method, seed=3)
    ok = assert_no_lies(MINI, res, targets)
    if method in ("auto", "decoupled"):
        assert ok.all(), res.message[~ok]


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda"])
def test_pi_apart_on_six_and_seven_joint_arms(name):
    robot = kinchain.load(name)
    Q1 = random_q(robot, 20, seed=3)
    Q0 = Q1.copy()
    Q0[:, -1] += np.where(Q1[:, -1] > 0, -np.pi, np.pi)
    Q0 = np.clip(Q0, robot.lower, robot.upper)
    targets = robot.fk(Q1)
    for method in ("auto", "dls", "pinv"):
        ok = assert_no_lies(robot, robot.ik(targets, Q0, method=method, seed=5), targets)
        if method == "auto":
            assert ok.all()


def test_targets_rotated_by_pi_in_place_fail_honestly_or_succeed():
    rng = np.random.default_rng(1)
    Q = rng.uniform(MINI.lower, MINI.upper, (10, 7)) * 0.5
    targets = MINI.fk(Q)
    axes = rng.normal(size=(10, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    targets[:, :3, :3] = targets[:, :3, :3] @ rot.matrix_from_rotvec(np.pi * axes)
    for method in NUMERIC + ("decoupled",):
        assert_no_lies(MINI, MINI.ik(targets, Q, method=method, restarts=3), targets)


# ------------------------------------------------------------------ quaternions and tiny angles
def random_quaternions(n, seed):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    q[:10, 0] = 0.0  # w = 0: rotations by exactly pi
    q[10:15] = [[0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [-1, 0, 0, 0]]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_q_and_minus_q_are_the_same_rotation():
    q = random_quaternions(1000, 2)
    R = rot.matrix_from_quat(q)
    np.testing.assert_array_equal(R, rot.matrix_from_quat(-q))
    assert np.all(rot.rotation_error(R, rot.matrix_from_quat(-q)) == 0.0)
    w0 = q[:, 0] == 0.0
    np.testing.assert_allclose(rot.quat_log(q[~w0]), rot.quat_log(-q[~w0]), atol=1e-15)
    # w = 0 (a rotation by pi): the logs may differ in sign, both are the same rotation
    np.testing.assert_allclose(np.abs(rot.quat_log(q[w0])), np.abs(rot.quat_log(-q[w0])))
    np.testing.assert_allclose(rot.matrix_from_rotvec(2 * rot.quat_log(q[w0])), R[w0], atol=1e-15)
    back = rot.quat_from_matrix(R)
    assert np.all(back[:, 0] >= 0)
    sign = np.where(np.sum(back * q, axis=1) < 0, -1.0, 1.0)[:, None]
    np.testing.assert_allclose(back, sign * q, atol=1e-15)
    assert rot.is_rotation_matrix(R).all()


@pytest.mark.parametrize(
    "q", [[0.0, 0.6, 0.0, 0.8], [0.0, 0.0, -1.0, 0.0], [-0.0, 0.0, 0.0, 1.0], [0.0, -0.6, 0.8, 0.0]]
)
def test_quat_log_of_q_and_minus_q_agree_at_w_0(q):
    q = np.array(q)
    np.testing.assert_array_equal(rot.quat_log(q), rot.quat_log(-q))
    canonical = q * np.sign(q[np.flatnonzero(q)[0]])  # w = 0: first non-zero of (x, y, z) > 0
    np.testing.assert_allclose(rot.quat_exp(rot.quat_log(q)), canonical, rtol=0, atol=1e-15)


@pytest.mark.parametrize("angle", [1e-9, 1e-12, 1e-15, 1e-300, 0.0])
def test_near_identity_rotation_error_is_accurate(angle):
    rng = np.random.default_rng(3)
    axes = rng.normal(size=(50, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    R = rot.matrix_from_rotvec(angle * axes)
    err = rot.rotation_error(np.eye(3), R)
    assert np.all(np.abs(err - angle) <= 1e-9 * angle + 1e-300)
    np.testing.assert_allclose(rot.rotvec_from_matrix(R), angle * axes, rtol=1e-9, atol=1e-300)
    # relative to any base rotation, not only the identity
    B = rot.matrix_from_rotvec(rng.normal(size=(50, 3)))
    err = rot.rotation_error(B, B @ R)
    assert np.all(np.abs(err - angle) <= 1e-9 * angle + 4e-16)


@pytest.mark.parametrize("gap", [1e-9, 1e-12])
def test_near_pi_rotation_error_is_accurate(gap):
    axes = np.eye(3)[[0, 1, 2]] + [[0, 0.3, 0.1], [0.2, 0, -0.5], [0.1, 0.1, 0]]
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    R = rot.matrix_from_rotvec((np.pi - gap) * axes)
    np.testing.assert_allclose(rot.rotation_angle(R), np.pi - gap, rtol=0, atol=1e-12)


def test_ik_reports_a_tiny_rotation_error_exactly():
    q = np.array([0.3, -0.5, 0.2, 1.0, 0.4, 0.3, -0.7])
    target = MINI.fk(q)
    target[:3, :3] = target[:3, :3] @ rot.matrix_from_rotvec([1e-9, 0, 0])
    res = MINI.ik(target, q, method="dls")
    assert res.success and res.iterations == 0
    assert abs(res.rotation_error - 1e-9) < 1e-15
    target[:3, :3] = target[:3, :3] @ rot.matrix_from_rotvec([0, 5e-6, 0])  # above tol_rotation
    res = MINI.ik(target, q, method="dls")
    assert res.success and res.iterations > 0
    assert_no_lies(MINI, res, target)


# ------------------------------------------------------------------ tiny and huge robots
def scaled(robot: kinchain.Robot, s: float) -> kinchain.Robot:
    """The robot with every DH length (and prismatic limit, base/tool offset) times s."""
    rows = []
    for r in robot.dh:
        kw = {"a": r.a * s, "d": r.d * s}
        if r.kind == "prismatic":
            kw.update(lower=r.lower * s, upper=r.upper * s, home=r.home * s)
        rows.append(dataclasses.replace(r, **kw))
    B, T = robot.base.copy(), robot.tool.copy()
    B[:3, 3] *= s
    T[:3, 3] *= s
    return kinchain.Robot.from_dh(
        rows, robot.convention, name=f"{robot.name}x{s:g}", base=B, tool=T
    )


SCALES = [1e-6, 100.0]
ARMS = ["minibot7r", "puma560", "ur5", "panda"]


@pytest.mark.parametrize("s", SCALES)
@pytest.mark.parametrize("name", ARMS + ["planar2r", "quadruped_leg"])
def test_scaled_robots_fk_and_jacobian_are_exact(name, s):
    robot = scaled(kinchain.load(name), s)
    Q = random_q(robot, 50, seed=8)
    T, ref = robot.fk(Q), independent_fk(robot, Q)
    np.testing.assert_allclose(T[:, :3, :3], ref[:, :3, :3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(T[:, :3, 3] / s, ref[:, :3, 3] / s, rtol=0, atol=1e-12)
    for q in Q[:5]:
        J, Jn = robot.jacobian(q), numeric_jacobian(robot.fk, q)
        assert np.abs(J[:3] - Jn[:3]).max() / s < 1e-8
        assert np.abs(J[3:] - Jn[3:]).max() < 1e-8


@pytest.mark.parametrize("s", SCALES)
@pytest.mark.parametrize("name", ARMS)
def test_scaled_robots_ik_is_accurate_or_fails_honestly(name, s):
    robot = scaled(kinchain.load(name), s)
    targets = robot.fk(random_q(robot, 30, seed=9))
    for method in ("auto", "dls", "pinv"):
        res = robot.ik(targets, method=method, tol_position=TOL * s, seed=1, restarts=20)
        ok = assert_no_lies(robot, res, targets, tol_p=TOL * s)
        if s > 1 and method == "auto":
            assert ok.mean() >= 0.9


@pytest.mark.parametrize("s", [1e-6, 1e-3])
def test_scaled_robot_ik_succeeds_with_position_weights_scaled(s):
    """The workaround for the scale dependence below: weight the position rows by 1/s."""
    robot = scaled(kinchain.load("puma560"), s)
    targets = robot.fk(random_q(robot, 30, seed=9))
    res = robot.ik(targets, tol_position=TOL * s, weights=[1 / s] * 3 + [1] * 3, seed=1)
    ok = assert_no_lies(robot, res, targets, tol_p=TOL * s)
    assert ok.mean() >= 0.9


@pytest.mark.parametrize("s", [1e-6, 1e-3])
def test_scaled_robot_ik_succeeds_with_default_weights(s):
    robot = scaled(kinchain.load("puma560"), s)
    targets = robot.fk(random_q(robot, 30, seed=9))
    res = robot.ik(targets, tol_position=TOL * s, seed=1)
    assert np.mean(res.success) >= 0.9


# ------------------------------------------------------------------ hopeless batches
@pytest.mark.parametrize(
    "robot, method, kw",
    [(MINI, "auto", {}), (MINI, "dls", {"restarts": 10}), (MINI, "pinv", {"restarts": 10}),
     (MINI, "decoupled", {}), (kinchain.load("ur5"), "auto", {})],
    ids=["minibot-auto", "minibot-dls", "minibot-pinv", "minibot-decoupled", "ur5-auto"],
)  # fmt: skip
def test_batch_with_one_impossible_target_solves_the_rest(robot, method, kw):
    targets = robot.fk(random_q(robot, 12, seed=12))
    targets[4, :3, 3] = [4.0, -4.0, 4.0]
    res = robot.ik(targets, method=method, seed=6, **kw)
    ok = assert_no_lies(robot, res, targets)
    assert not ok[4]
    assert ok[np.arange(12) != 4].mean() >= (1.0 if method in ("auto", "decoupled") else 0.8)


def test_analytic_batch_with_impossible_targets_solves_the_rest():
    P = P2R.fk(random_q(P2R, 10, seed=13))[:, :3, 3]
    P[[2, 7]] = [[2.0, 0, 0], [0.01, 0.0, 0.0]]  # too far, too close (inside |l1 - l2|)
    res = P2R.ik(P, method="analytic")
    ok = assert_no_lies(P2R, res, P, position_only=True)
    assert ok.tolist() == [i not in (2, 7) for i in range(10)]
    assert res.message[2] == res.message[7] == "target unreachable: beyond the reach of the chain"
    lecture = kinchain.ik.planar_2r(P[:, 0], P[:, 1], 0.5, 0.4)  # NaN where out of reach
    assert np.isnan(lecture).all(axis=(1, 2)).tolist() == [i in (2, 7) for i in range(10)]


def unreachable_targets(n, seed):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, :3, 3] = d * rng.uniform(1.5, 3.0, (n, 1))  # minibot7r reaches about 1.1 m
    return T


@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "decoupled"])
def test_ik_never_hangs_on_200_unreachable_targets_with_50_restarts(method):
    targets = unreachable_targets(200, seed=14)
    t0 = time.perf_counter()
    res = MINI.ik(targets, method=method, restarts=50, seed=0)
    elapsed = time.perf_counter() - t0
    print(f"{method}: 200 unreachable targets, restarts=50: {elapsed:.2f} s")
    assert res.q.shape == (200, 7) and not np.any(res.success)
    assert np.isfinite(res.q).all() and MINI.within_limits(res.q).all()
    assert np.all(res.position_error > 0.3)
    if method != "decoupled":
        assert set(res.message) == {"target unreachable: beyond the reach of the chain"}


# ------------------------------------------------------------------ overflow: never a lie
HUGE = [1e200, 1e300, 1.7e308]


@pytest.mark.parametrize("x", HUGE)
def test_targets_too_far_to_square_are_refused(x):
    T = np.eye(4)
    T[:3, 3] = [x, 0.0, 0.0]
    with pytest.raises(kinchain.InputError, match=r"target positions must be within \+-1e\+100 m"):
        MINI.ik(T)
    with pytest.raises(kinchain.InputError, match=r"at index \(1, 2\)"):
        MINI.ik(np.array([[0.3, 0.0, 0.2], [0.0, 0.0, -x]]))
    with pytest.raises(kinchain.InputError, match=r"weights .*at most 1e\+100"):
        MINI.ik(MINI.fk(MINI.home), weights=[x] * 6)
    far = MINI.ik([1e100, 0.0, 0.0])  # the largest accepted: an honest failure
    assert not far.success and far.message == "target unreachable: beyond the reach of the chain"


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@pytest.mark.parametrize("method", NUMERIC)
def test_solver_kernel_never_reports_success_when_the_residual_overflows(method):
    T = np.eye(4)
    T[:3, 3] = [1e200, 0.0, 0.0]  # bypasses Robot.ik's guard
    opts = registry.get(method).options(restarts=0)
    req = IKRequest(T[None], ALL_AXES, MINI.home[None], (), False, opts)
    res = numeric.solve(MINI.chain, req)
    assert not res.success
    assert MINI.within_limits(res.q)


# ------------------------------------------------------------------ base and leading fixed rows
def test_with_base_keeps_the_leading_fixed_rows():
    rows = [kinchain.DHRow("mount", "fixed", 0.0, 0.0, 0.2, np.pi / 2),
            kinchain.DHRow("j1", "revolute", 0.3, 0.0, 0.0, 0.0, -3.0, 3.0)]  # fmt: skip
    robot = kinchain.Robot.from_dh(rows)
    np.testing.assert_allclose(robot.fk([0.0])[:3, 3], [0.0, 0.3, 0.2], atol=1e-15)
    np.testing.assert_allclose(robot.with_base(np.eye(4)).fk([0.0]), robot.fk([0.0]), atol=1e-15)
