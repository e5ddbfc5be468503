"""The compiled S-R-S arm-angle closed form (srs.c) against its numpy reference (ik/srs.py)
and against FK: the same branches in the same slots (1e-12 away from singular targets and at
the singular targets srs.py documents), every branch round-trips to 1e-10, unreachable targets
give NaN, batches equal single targets bit for bit (also split over threads), several arm
angles in one call equal one call each, and the arm angle of a configuration equals the
reference's."""

from __future__ import annotations

import numpy as np
import pytest

from kinchain import _backend as B
from kinchain.ik import Redundancy, arm_angle, solve_all, srs
from test_ik_seven_joint import ARMS, UNLIMITED, _fk_error, _wrapped, _wrist_on_axis_1

PI = np.pi


def _kernel(robot, T, psi):
    arm = srs.find(robot.chain)
    psi = np.ascontiguousarray(np.reshape(psi, (len(T), -1)), dtype=np.float64)
    return B.srs_branches(arm.packed, robot.chain.params, np.ascontiguousarray(T), psi)


def _reference(robot, T, psi):
    arm = srs.find(robot.chain)
    with np.errstate(invalid="ignore"):
        return arm.branches(np.ascontiguousarray(T), psi), arm.singular(T)


def _same(got, want, tol=1e-12, mask=None):
    """The same NaN pattern, and the finite values within tol (wrapped) where mask."""
    ok = np.isfinite(want).all(axis=-1)
    assert np.array_equal(np.isfinite(got).all(axis=-1), ok)
    assert np.array_equal(np.isnan(got), ~ok[..., None] & np.isnan(got))
    diff = np.where(ok, _wrapped(got - want).max(axis=-1), 0.0)
    assert diff[mask if mask is not None else ...].max(initial=0.0) <= tol
    return diff


@pytest.mark.parametrize("name", list(ARMS))
def test_kernel_branches_equal_the_numpy_reference(name):
    robot = ARMS[name]
    Q = np.random.default_rng(11).uniform(robot.lower, robot.upper, (2000, 7))
    T = robot.fk(Q)
    psi = arm_angle(robot, Q) + np.random.default_rng(12).uniform(-1, 1, 2000)
    (got, bad), (want, bad_ref) = _kernel(robot, T, psi), _reference(robot, T, psi)
    assert got.shape == want.shape == (2000, 8, 7)
    assert np.array_equal(bad, bad_ref) and not bad.any()
    # away from singular branches (shoulder axes 1 and 3, the elbow, the wrist near in line:
    # there a rounding of the target moves a root by 1 / sin of that joint)
    s = np.abs(np.sin(np.where(np.isfinite(want), want, 1.0)[..., [1, 3, 5]])).min(axis=-1)
    diff = _same(got, want, 1e-12, s >= 1e-2)
    assert diff.max() <= 1e-8
    assert _fk_error(robot, got, T) <= 1e-10
    assert np.isfinite(got).all(axis=-1).sum() >= 0.9 * got.shape[0] * 8


@pytest.mark.parametrize("name", ["minibot7r", "iiwa14"])
def test_stretched_arm_equals_the_reference(name):
    robot = ARMS[name]
    Q = np.random.default_rng(5).uniform(robot.lower, robot.upper, (100, 7))
    for eps in (0.0, 1e-12, 1e-9):
        Q[:, 3] = eps  # shoulder, elbow and wrist centre in line: q3 = 0
        T = robot.fk(Q)
        for psi in (0.0, 2.0):
            got, bad = _kernel(robot, T, np.full(100, psi))
            want, bad_ref = _reference(robot, T, np.full(100, psi))
            assert bad.all() and bad_ref.all()
            _same(got, want, 1e-12)
            assert (np.isfinite(got).all(axis=-1).sum(axis=-1) == 4).all()
            assert (got[np.isfinite(got).all(axis=-1)][:, 2] == 0.0).all()
            assert _fk_error(robot, got, T) <= 1e-10


@pytest.mark.parametrize("name", ["minibot7r", "iiwa14"])
def test_wrist_centre_on_axis_1_equals_the_reference(name):
    robot = ARMS[name].with_limits(*UNLIMITED)
    Q = np.random.default_rng(6).uniform(-1.5, 1.5, (50, 7))
    T = _wrist_on_axis_1(robot, robot.fk(Q), 0.0)
    got, bad = _kernel(robot, T, np.full(50, 0.3))
    assert bad.all() and np.isnan(got).all()  # no reference plane: every branch NaN
    # near the axis: every branch exact, as the reference's; the reference plane's normal,
    # of length off, carries the rounding of the target as 1e-16 / off
    for off, tol in ((1e-9, 1e-6), (1e-6, 1e-9), (1e-3, 1e-12)):
        T = _wrist_on_axis_1(robot, robot.fk(Q), off)
        got, bad = _kernel(robot, T, np.full(50, 1.0))
        want, bad_ref = _reference(robot, T, np.full(50, 1.0))
        assert not bad.any() and not bad_ref.any()
        _same(got, want, tol)
        assert np.isfinite(got).all() and _fk_error(robot, got, T) <= 1e-10


def test_unreachable_targets_have_no_branch():
    robot = ARMS["iiwa14"]
    T = np.repeat(np.eye(4)[None], 3, axis=0)
    T[:, :3, 3] = [[2.0, 0.0, 0.5], [0.0, 5.0, 0.0], [0.3, 0.0, -3.0]]
    got, bad = _kernel(robot, T, np.zeros(3))
    assert np.isnan(got).all() and not bad.any()
    assert np.array_equal(bad, _reference(robot, T, np.zeros(3))[1])


def test_batched_equals_single_and_several_angles_equal_one_each():
    robot = ARMS["srs-mdh"]
    Q = np.random.default_rng(8).uniform(robot.lower, robot.upper, (600, 7))
    T = robot.fk(Q)  # 600 targets: above the parallel threshold, split over threads
    psi = np.random.default_rng(9).uniform(-PI, PI, (600, 3))
    q, bad = _kernel(robot, T, psi)
    assert q.shape == (600, 24, 7)
    for a in range(3):
        one, one_bad = _kernel(robot, T, psi[:, a])
        assert np.array_equal(q[:, 8 * a : 8 * a + 8], one, equal_nan=True)
        assert np.array_equal(bad, one_bad)
    for k in range(0, 600, 41):
        single, _ = _kernel(robot, T[k : k + 1], psi[k : k + 1])
        assert np.array_equal(single[0], q[k], equal_nan=True)
    threads = B.threads()
    B.set_threads(1)
    try:
        assert np.array_equal(_kernel(robot, T, psi)[0], q, equal_nan=True)
    finally:
        B.set_threads(threads)
    b = solve_all(robot, T, redundancy=Redundancy.arm_angle(psi[:, 0]))
    assert np.array_equal(np.isfinite(b.q), np.isfinite(q[:, :8]))


@pytest.mark.parametrize("name", list(ARMS))
def test_kernel_arm_angle_equals_the_reference(name):
    robot = ARMS[name]
    Q = np.random.default_rng(3).uniform(robot.lower, robot.upper, (500, 7))
    Q[:20, 3] = 0.0  # stretched: undefined
    got = B.srs_arm_angle(srs.find(robot.chain).packed, robot.chain.params, Q)
    want = arm_angle(robot, Q)
    assert np.array_equal(np.isnan(got), np.isnan(want)) and np.isnan(got[:20]).all()
    assert np.nanmax(_wrapped(got - want)) <= 1e-12


def test_srs_kernels_reject_bad_arguments():
    robot = ARMS["iiwa14"]
    arm, p = srs.find(robot.chain), robot.chain.params
    T = np.ascontiguousarray(robot.fk(np.zeros((2, 7))))
    with pytest.raises(ValueError, match="1 to 8 arm angles"):
        B.srs_branches(arm.packed, p, T, np.zeros((2, 9)))
    with pytest.raises(TypeError, match="psi must be a C-contiguous float64 array of shape"):
        B.srs_branches(arm.packed, p, T, np.zeros((3, 1)))
    with pytest.raises(TypeError, match="geometry"):
        B.srs_branches(arm.packed[:-1].copy(), p, T, np.zeros((2, 1)))
    with pytest.raises(ValueError, match="7-joint chain"):
        B.srs_branches(arm.packed, ARMS["iiwa14"].chain.params[:-38].copy(), T, np.zeros((2, 1)))
    with pytest.raises(TypeError, match="takes 3 arguments"):
        B.srs_arm_angle(arm.packed, p)
