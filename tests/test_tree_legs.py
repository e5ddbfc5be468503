"""The compiled 3-joint leg (``_c/leg.c``) and the tree kernels (``_c/tree.c``): the C leg
against geometry.py's numpy reference, the one-call tree IK against each tip's
``method="analytic"``, round trips, limits, batches and the whole-call timeout."""

from __future__ import annotations

import time

import numpy as np
import pytest

import kinchain
import reference
from kinchain import _backend as B
from kinchain.ik import geometry as G
from kinchain.ik.result import AT_LIMIT, CONVERGED, NOT_ATTEMPTED, TIMEOUT, UNREACHABLE
from kinchain.ik.tree_legs import packed_legs
from test_tree import QUADRUPEDS, sample, urdf_tree

TREES = ["quadruped", *QUADRUPEDS]


def load(name: str) -> kinchain.Tree:
    return kinchain.load_tree("quadruped") if name == "quadruped" else urdf_tree(name)[0]


@pytest.fixture(scope="module", params=TREES)
def tree(request) -> kinchain.Tree:
    return load(request.param)


def feet_targets(tree: kinchain.Tree, n: int, seed: int) -> np.ndarray:
    """Foot positions (n, K, 3): FK of joints sampled around the limits (some beyond them),
    every 5th stance with one foot moved out of reach."""
    rng = np.random.default_rng(seed)
    lo, hi = np.maximum(tree.lower, -2 * np.pi), np.minimum(tree.upper, 2 * np.pi)
    Q = rng.uniform(lo - 0.3, hi + 0.3, (n, tree.dof))
    feet = tree.fk(Q)[..., :3, 3].copy()
    feet[::5, rng.integers(len(tree.tips))] *= 4.0  # beyond every leg's span
    return feet


def wrapped(a: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * a)))


# ---------------------------------------------------------------------- the C leg
def test_c_leg_branches_equal_the_numpy_reference_as_sets(tree):
    feet = feet_targets(tree, 400, 1)
    missing = 0
    for k, robot in enumerate(tree.robots):
        form = G.closed_form(robot.chain)
        assert form.leg is not None and form.leg.shape == (B.LEG_NC,)
        poses = np.tile(np.eye(4), (400, 1, 1))
        poses[:, :3, 3] = feet[:, k]
        got = form.branches(poses)
        ref = reference.leg_branches(*G.leg_parts(robot.chain), poses)
        assert got.shape == ref.shape == (400, 4, 3)
        ok_got, ok_ref = np.isfinite(got).all(-1), np.isfinite(ref).all(-1)
        assert np.array_equal(ok_got.sum(-1), ok_ref.sum(-1))
        missing += int((~ok_got).all(-1).sum())
        for i in np.flatnonzero(ok_got.any(-1)):  # each C branch is a reference one, and back
            a, b = got[i][ok_got[i]], ref[i][ok_ref[i]]
            gap = wrapped(a[:, None, :] - b[None, :, :]).max(-1)  # (branches, branches)
            assert gap.min(1).max() < 1e-9 and gap.min(0).max() < 1e-9
    assert missing >= 40  # the feet moved out of reach have no branch


def test_c_leg_branches_round_trip_within_1e_12_m(tree):
    Q = sample(tree, 500, 2)
    feet = tree.fk(Q)[..., :3, 3]
    for k, robot in enumerate(tree.robots):
        poses = np.tile(np.eye(4), (500, 1, 1))
        poses[:, :3, 3] = feet[:, k]
        br = G.closed_form(robot.chain).branches(poses)
        ok = np.isfinite(br).all(-1)
        assert ok.sum(-1).min() >= 2  # the sampled configuration's hip, both knees
        P = robot.fk(np.where(ok[..., None], br, 0.0))[..., :3, 3]
        assert np.abs(P - feet[:, None, k])[ok].max() < 1e-12


def test_c_leg_gives_nan_branches_out_of_reach():
    quad = kinchain.load_tree("quadruped")
    robot = quad.robots[0]
    far = np.tile(np.eye(4), (2, 1, 1))
    far[:, :3, 3] = [[0.0, 0.0, -1.0], [5.0, 5.0, 5.0]]
    br = G.closed_form(robot.chain).branches(far)
    assert np.isnan(br).any(-1).all()  # no branch exists


# ---------------------------------------------------------------------- the tree in one call
def test_tree_ik_in_one_call_equals_each_tips_analytic_solve(tree):
    assert packed_legs(tree) is not None
    feet = feet_targets(tree, 300, 3)
    q0 = sample(tree, 300, 4)
    res = tree.ik(feet, q0, method="analytic")
    assert {CONVERGED, UNREACHABLE} <= set(np.unique(res.status))
    for k, (robot, cols) in enumerate(zip(tree.robots, tree.columns)):
        alone = robot.ik(feet[:, k], q0[:, cols], method="analytic")
        assert np.array_equal(res.status[:, k], alone.status)
        assert np.abs(res.q[:, cols] - alone.q).max() < 1e-12
        assert np.allclose(res.position_error[:, k], alone.position_error, rtol=1e-9, atol=1e-15)
        same = np.isnan(res.per_tip[k].solutions) == np.isnan(alone.solutions)
        assert same.all()
        assert np.nanmax(np.abs(res.per_tip[k].solutions - alone.solutions)) < 1e-12
        assert np.array_equal(res.per_tip[k].success, alone.success)
    assert np.array_equal(res.success, (res.status == CONVERGED).all(-1))
    assert tree.within_limits(res.q).all()
    good = res.success
    gap = np.abs(tree.fk(res.q)[..., :3, 3] - feet)[good].max()
    assert gap < 1e-12


def test_unreachable_feet_fail_with_nan_branches_and_the_start_clamped():
    quad = kinchain.load_tree("quadruped")
    feet = quad.fk(quad.home)[:, :3, 3].copy()
    feet[1] = [0.0, 5.0, 0.0]
    q0 = quad.upper + 1.0  # outside the limits: clamped onto them where nothing reaches
    res = quad.ik(feet, q0, method="analytic")
    assert res.tip_success.tolist() == [True, False, True, True] and res.success is False
    assert res.status[1] == UNREACHABLE and np.isnan(res.solutions[1]).any(-1).all()
    assert np.array_equal(res.q[quad.columns[1]], quad.upper[quad.columns[1]])
    assert res.position_error[1] > 1.0 and res.position_error[0] < 1e-12


def test_knee_at_its_limit_is_reached_and_beyond_it_is_at_limit():
    quad = kinchain.load_tree("quadruped")
    knee = np.array([2, 5, 8, 11])
    for bound in (quad.lower, quad.upper):
        q = quad.home.copy()
        q[knee] = bound[knee]
        res = quad.ik(quad.fk(q)[:, :3, 3], method="analytic")
        assert res.success is True
        assert np.abs(res.q[knee] - bound[knee]).max() < 1e-9
    q = quad.home.copy()
    q[knee] = quad.upper[knee] + 0.3  # the knee bent past its limit: only outside the limits
    q[knee[:2]] = quad.lower[knee[:2]] - 0.3
    feet = quad.fk(q)[:, :3, 3]
    res = quad.ik(feet, method="analytic")
    for k, robot in enumerate(quad.robots):
        assert res.status[k] == robot.ik(feet[k], method="analytic").status
    assert AT_LIMIT in res.status.tolist()


def test_batched_equals_single(tree):
    feet = feet_targets(tree, 12, 5)
    q0 = sample(tree, 12, 6)
    batch = tree.ik(feet.reshape(3, 4, *feet.shape[1:]), q0.reshape(3, 4, -1), method="analytic")
    assert batch.q.shape == (3, 4, tree.dof) and batch.status.shape == (3, 4, len(tree.tips))
    flat = batch.q.reshape(12, -1)
    for i in range(12):
        one = tree.ik(feet[i], q0[i], method="analytic")
        assert np.array_equal(one.q, flat[i])
        assert np.array_equal(one.status, batch.status.reshape(12, -1)[i])
        assert isinstance(one.success, bool) and one.per_tip[0].q.shape == (3,)
    shared = tree.ik(feet, q0[0], method="analytic")  # one start for every stance
    assert np.array_equal(shared.q, tree.ik(feet, np.tile(q0[0], (12, 1)), method="analytic").q)


def test_large_batches_on_all_threads_equal_one_thread():
    quad = kinchain.load_tree("quadruped")
    feet = feet_targets(quad, 3000, 10)  # 12,000 leg solves: shared among the threads
    q0 = sample(quad, 3000, 11)
    threads = B.threads()
    try:
        B.set_threads(1)
        one = quad.ik(feet, q0, method="analytic")
        B.set_threads(max(threads, 2))
        many = quad.ik(feet, q0, method="analytic")
    finally:
        B.set_threads(threads)
    assert np.array_equal(one.q, many.q) and np.array_equal(one.status, many.status)
    assert np.array_equal(one.position_error, many.position_error)
    assert np.array_equal(one.per_tip[2].solutions, many.per_tip[2].solutions, equal_nan=True)


def test_tree_fk_single_stance_equals_the_batch_bit_for_bit(tree):
    Q = sample(tree, 40, 7)
    F = tree.fk(Q)
    assert F.flags.c_contiguous and F.shape == (40, len(tree.tips), 4, 4)
    for q, f in zip(Q, F):
        assert np.array_equal(tree.fk(q), f)
    for k, (robot, cols) in enumerate(zip(tree.robots, tree.columns)):
        assert np.array_equal(F[:, k], robot.fk(Q[:, cols]))
    big = np.tile(Q, (60, 1))  # 2400 stances: the parallel path
    assert np.array_equal(tree.fk(big), np.tile(F, (60, 1, 1, 1)))
    assert np.array_equal(tree.fk(Q.T.copy().T), F)  # not C-contiguous: converted


def test_tree_kernels_check_their_arguments():
    quad = kinchain.load_tree("quadruped")
    with pytest.raises(ValueError, match="not a packed tree"):
        B.tree_fk(quad._params[:-1], quad.home)
    bad = quad._params.copy()
    bad[3] = 12.0  # tip 0's first column, beyond the 12 joints
    with pytest.raises(ValueError, match="not a packed tree"):
        B.tree_fk(bad, quad.home)
    assert B.tree_fk(quad._params, np.zeros(11)) is None
    assert B.tree_fk(quad._params, np.full(12, np.inf)) is None
    with pytest.raises(ValueError, match="out must be"):
        B.tree_fk(quad._params, quad.home, np.empty((4, 4)))


# ---------------------------------------------------------------------- the other paths
def test_pose_targets_and_other_methods_take_each_tips_solver():
    quad = kinchain.load_tree("quadruped")
    Q = sample(quad, 6, 8)
    T = quad.fk(Q)
    res = quad.ik(T[..., :3, 3], method="dls", restarts=20)
    assert res.success_rate == 1.0 and res.per_tip[0].iterations.max() > 0
    res = quad.ik(T[..., :3, 3], method="auto")  # each tip's closed form, no iteration
    assert res.success_rate == 1.0 and res.per_tip[0].iterations.max() == 0
    with pytest.raises(kinchain.InputError, match="unknown IK option"):
        quad.ik(T[..., :3, 3], method="analytic", max_iter=3)


def test_timeout_bounds_the_whole_call_not_each_tip():
    quad = kinchain.load_tree("quadruped")
    feet = quad.fk(sample(quad, 3000, 9))[..., :3, 3]
    timeout = 0.25  # a tolerance never met: every tip would spend the whole budget
    options = dict(tol_position=1e-300, restarts=10**6, timeout=timeout, closed_form=False)
    leg, _ = quad.robot_and_columns(
        quad.tips[0]
    )  # one tip alone, timed in the same run: no fixed bound
    t0 = time.monotonic()
    leg.ik(feet[:, 0], method="auto", **options)
    one_tip = time.monotonic() - t0
    t0 = time.monotonic()
    res = quad.ik(feet, method="auto", **options)  # the closed form may hit 1e-300 exactly
    elapsed = time.monotonic() - t0
    assert elapsed < 2.5 * one_tip  # four tips each with its own timeout take >= 4 x one
    late = np.isin(res.status[:, -1], (TIMEOUT, NOT_ATTEMPTED))
    assert late.all()  # the last tip began after the deadline, or ran into it


def test_stances_with_knees_at_their_limits_are_solved_within_them():
    """16 of 40,000 stances (half the knees at a limit) were "stalled at a joint limit"."""
    tree = kinchain.load_tree("quadruped")
    rng = np.random.default_rng(5)
    Q = rng.uniform(tree.lower, tree.upper, (40000, tree.dof))
    knees = np.array([i for i, n in enumerate(tree.joint_names) if n.endswith("knee")])
    at = rng.uniform(size=(40000, len(knees))) < 0.5
    Q[:, knees] = np.where(at, np.where(rng.uniform(size=at.shape) < 0.5, tree.lower[knees],
                                        tree.upper[knees]), Q[:, knees])  # fmt: skip
    res = tree.ik(tree.fk(Q)[..., :3, 3], method="analytic")
    assert (np.asarray(res.status) == CONVERGED).all()
    assert ((res.q >= tree.lower) & (res.q <= tree.upper)).all()
