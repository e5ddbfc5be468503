"""The compiled 6R closed forms (six_r.c) against their numpy reference (ik/six_joint.py) and
against FK: the same branches, every returned branch round-trips to 1e-10, singular and
unreachable targets flag no garbage, the limits fit equals ``fit_checked``, batches equal
single targets (bit for bit, also when split over threads)."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
import test_ik_six_general
from kinchain import _backend as B
from kinchain.ik import request, solve_all
from kinchain.ik.analytic import _SOLVER
from kinchain.ik.geometry import closed_form
from kinchain.rotations import rotvec_from_matrix
from reference import fit_checked, six_r_branches
from test_ik_six_joint import ARMS, SPHERICAL, _wrapped

PI = np.pi


def _erd_ur5():
    from test_urdf import erd_robots_dir

    path = erd_robots_dir() / "ur_description/urdf/ur5_robot.urdf"
    return kinchain.load(path, tip_link="tool0")


# random arms of the classes of subproblems 5 and 6 (test_ik_six_general's, seed 1)
GENERAL = {
    "spherical-general": test_ik_six_general.BENCH.spherical_general_arm,
    "three-skew": test_ik_six_general.BENCH.three_parallel_general_arm,
}


def _arm(name):
    if name in GENERAL:
        return GENERAL[name](1)
    return _erd_ur5() if name == "erd-ur5" else ARMS[name]


NAMES = list(ARMS) + ["erd-ur5", *GENERAL]


def _poses(robot, n, seed):
    rng = np.random.default_rng(seed)
    return robot.fk(rng.uniform(np.maximum(robot.lower, -PI), np.minimum(robot.upper, PI), (n, 6)))


def _sigma_min(robot, q):
    ok = np.isfinite(q).all(axis=-1)
    J = robot.jacobian(np.where(ok[..., None], q, 0.0))
    return np.where(ok, np.linalg.svd(J, compute_uv=False)[..., -1], np.inf)


@pytest.mark.parametrize("name", NAMES)
def test_kernel_branches_equal_the_numpy_reference(name):
    robot = _arm(name)
    T = _poses(robot, 2000, 1)
    form = closed_form(robot.chain).six_r
    got, want = form.branches(T), six_r_branches(form, T)
    assert got.shape == want.shape == (2000, 8, 6)
    # the same branches in the same slots; to 1e-12 where the arm is not near a singularity
    # (there a rounding error of the target moves a root by 1 / sigma_min of the Jacobian)
    ok = np.isfinite(want).all(axis=-1)
    assert np.array_equal(np.isfinite(got).all(axis=-1), ok)
    assert np.array_equal(np.isnan(got), ~ok[..., None] & np.isnan(got))
    diff = np.where(ok, _wrapped(got - want).max(axis=-1), 0.0)
    well = _sigma_min(robot, want) >= 1e-3
    assert diff[well].max() <= 1e-12
    assert diff.max() <= 1e-8


@pytest.mark.parametrize("name", NAMES)
def test_every_kernel_branch_round_trips_on_10k_random_poses(name):
    robot = _arm(name)
    rng = np.random.default_rng(2)
    Q = rng.uniform(np.maximum(robot.lower, -PI), np.minimum(robot.upper, PI), (10_000, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    ok = np.isfinite(b.q).all(axis=-1)
    Tq = robot.fk(np.where(ok[..., None], b.q, 0.0))
    err = np.where(ok[..., None, None], np.abs(Tq - T[:, None]), 0.0).max()
    assert err <= 1e-10
    assert np.array_equal(b.count, ok.sum(axis=-1)) and (b.count >= 1).all()
    near = np.nanmin(_wrapped(b.q - Q[:, None]).max(axis=-1), axis=-1)
    # the generating configuration is a branch (near a singularity, to sqrt(eps) / sigma_min)
    assert (near < np.where(_sigma_min(robot, Q) >= 1e-6, 1e-8, 1e-2)).all()
    inside = robot.within_limits(np.where(ok[..., None], b.q, robot.home))
    assert np.array_equal(b.within_limits, ok & inside)


def _singular_configurations(name, robot, n=200):
    """Configurations at the wrist-aligned and elbow-straight singularities (and a UR's wrist
    singular, axis 6 along axis 2)."""
    rng = np.random.default_rng(3)
    Q = rng.uniform(-PI, PI, (n, 6))
    out = []
    for joint, value in ((4, 0.0), (4, PI)):  # the wrist's middle axis: axes 4 and 6 aligned
        S = Q.copy()
        S[:, joint] = value
        out.append(S)
    if name not in (*SPHERICAL, "spherical-general"):  # UR: the elbow straight, q3 = 0 or pi
        for value in (0.0, PI):
            S = Q.copy()
            S[:, 2] = value
            out.append(S)
    else:  # the elbow straight: q3 at the extremum of the wrist centre's distance to axis 2
        q = Q.copy()
        f = []
        for t in (0.0, PI / 2, PI):
            q[:, 2] = t
            c = robot.frames(q)[:, 4, :3, 3]
            f.append(np.sum((c - robot.frames(q)[:, 2, :3, 3]) ** 2, axis=-1))
        q[:, 2] = np.arctan2(f[1] - (f[0] + f[2]) / 2, (f[0] - f[2]) / 2)
        out.append(q)
    return np.concatenate(out)


@pytest.mark.parametrize("name", NAMES)
def test_singular_targets_flag_no_garbage(name):
    robot = _arm(name)
    Q = _singular_configurations(name, robot)
    T = robot.fk(Q)
    for tol in (1e-6, 1e-12):
        b = solve_all(robot, T, tol_position=tol, tol_rotation=tol)
        ok = np.isfinite(b.q).all(axis=-1)
        Tq = robot.fk(np.where(ok[..., None], b.q, 0.0))
        pe = np.linalg.norm(Tq[..., :3, 3] - T[:, None, :3, 3], axis=-1)
        R = np.swapaxes(Tq[..., :3, :3], -1, -2) @ T[:, None, :3, :3]
        re = np.linalg.norm(rotvec_from_matrix(R), axis=-1)
        assert (pe[ok] <= tol).all() and (re[ok] <= tol).all()
        assert np.array_equal(b.count, ok.sum(axis=-1))
    assert (solve_all(robot, T).count >= 1).all()  # the reachable targets keep a branch


@pytest.mark.parametrize("name", NAMES)
def test_unreachable_and_boundary_targets(name):
    robot = _arm(name)
    T = _poses(robot, 500, 4)
    far = T.copy()
    far[:, :3, 3] *= 50.0  # far beyond the reach
    b = solve_all(robot, far)
    assert not b.within_limits.any()
    if robot.chain.revolute.all():  # (the Stanford arm's boom has no end but its limits)
        assert (b.count == 0).all() and np.isnan(b.q).all()
    # around the workspace boundary: every flagged branch is a real answer
    edge = T.copy()
    edge[:, :3, 3] *= np.random.default_rng(5).uniform(1.0, 1.6, (500, 1))
    b = solve_all(robot, edge)
    ok = np.isfinite(b.q).all(axis=-1)
    Tq = robot.fk(np.where(ok[..., None], b.q, 0.0))
    assert np.where(ok[..., None, None], np.abs(Tq - edge[:, None]), 0.0).max() <= 1e-6
    assert np.array_equal(b.count, ok.sum(axis=-1))


@pytest.mark.parametrize("name", NAMES)
def test_batched_equals_single_bit_for_bit(name):
    robot = _arm(name)
    T = _poses(robot, 600, 6)  # above the kernel's parallel threshold: split over threads
    b = solve_all(robot, T)
    res = robot.ik(T, method="analytic")
    for k in range(0, 600, 37):
        one = solve_all(robot, T[k])
        assert np.array_equal(one.q, b.q[k], equal_nan=True)
        assert one.count == b.count[k]
        assert np.array_equal(one.within_limits, b.within_limits[k])
        r = robot.ik(T[k], method="analytic")
        assert np.array_equal(r.q, res.q[k]) and np.array_equal(
            r.solutions, res.solutions[k], equal_nan=True
        )
    shaped = solve_all(robot, T[:24].reshape(2, 3, 4, 4, 4))
    assert shaped.q.shape == (2, 3, 4, 8, 6) and shaped.count.shape == (2, 3, 4)
    assert np.array_equal(shaped.q.reshape(24, 8, 6), b.q[:24], equal_nan=True)
    assert not b.q.flags.writeable


def _weighted_errors(robot, q, req):
    """The position and rotation errors ``(N, B)`` of branches ``q`` ``(N, B, 6)`` on the
    weighted axes (rotation components in the base frame, as the numerical solver's)."""
    ok = np.isfinite(q).all(axis=-1)
    T = robot.fk(np.where(ok[..., None], q, 0.0))
    W = np.broadcast_to(req.weights, (q.shape[0], 6))
    pe = np.linalg.norm((T[..., :3, 3] - req.poses[:, None, :3, 3]) * (W[:, None, :3] > 0), axis=-1)
    R = np.swapaxes(T[..., :3, :3], -1, -2) @ req.poses[:, None, :3, :3]
    v = (T[..., :3, :3] @ rotvec_from_matrix(R)[..., None])[..., 0]  # in the base frame
    return pe, np.linalg.norm(v * (W[:, None, 3:] > 0), axis=-1)


def _numpy_flags(robot, raw, req, tol_p, tol_r):
    """The reference of the kernel's fit and flags: fit_checked, FK, the errors of the
    weighted axes."""
    chain = robot.chain

    def reaches(q):
        pe, re = _weighted_errors(robot, q, req)
        return (pe <= tol_p) & (re <= tol_r)

    sols, inside = fit_checked(raw, req.q0, chain.lower, chain.upper, chain.revolute, reaches)
    ok = np.isfinite(sols).all(axis=-1)
    pe, re = _weighted_errors(robot, sols, req)
    errors = np.where(ok[..., None], np.stack([pe, re], axis=-1), np.nan)
    return sols, ok & (pe <= tol_p) & (re <= tol_r), inside & ok, errors


@pytest.mark.parametrize("name", ["puma560", "ur5", "stanford", "offset-shoulder"])
def test_kernel_fit_and_flags_equal_fit_limits(name):
    rng = np.random.default_rng(7)
    base = ARMS[name]
    span = base.upper - base.lower
    lower = base.lower + rng.uniform(0.0, 0.3, 6) * span  # narrower limits, some beyond pi
    robot = base.with_limits(lower, np.maximum(lower + 0.4 * span, base.upper - 0.2 * span))
    Q = rng.uniform(robot.lower, robot.upper, (400, 6))
    T = robot.fk(Q)
    q0 = rng.uniform(robot.lower, robot.upper, (400, 6))
    weights = np.where(rng.uniform(size=(400, 6)) < 0.2, 0.0, 1.0)
    weights[:, 0] = 1.0
    form = closed_form(robot.chain)
    raw = form.branches(T)
    for W, tol in ((None, 1e-6), (weights, 1e-9)):
        given = {"tol_position": tol, "tol_rotation": tol}
        if W is not None:
            given["weights"] = W
        req = request.make(robot.chain, _SOLVER, T, q0, given)
        q, hits, inside, count, errors, *_ = B.six_r_solve(
            form.six_r.packed, robot.chain.params, req.poses, req.q0, form.six_r.box,
            req.weights, tol, tol, False, (400,),
        )  # fmt: skip
        sols, want_hits, want_inside, want_errors = _numpy_flags(robot, raw, req, tol, tol)
        assert np.array_equal(q, sols, equal_nan=True)
        assert np.array_equal(hits, want_hits) and np.array_equal(inside, want_inside)
        assert np.array_equal(count, hits.sum(axis=-1))
        np.testing.assert_allclose(errors, want_errors, rtol=0, atol=1e-15)


def test_a_branch_beyond_a_limit_is_taken_onto_it_where_it_still_reaches():
    """The rule rests on the residual: a value within CLAMP_REACH beyond a limit is moved onto
    it when the branch there still reaches the target within the tolerances."""
    base = ARMS["puma560"]
    q = np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.1])
    for beyond, tol, taken in ((4 * np.spacing(q[0]), 1e-6, True), (1e-9, 1e-6, True),
                               (5e-7, 1e-9, False), (1e-3, 1e-2, False)):  # fmt: skip
        upper = base.upper.copy()
        upper[0] = q[0] - beyond  # the generating branch lies that far beyond
        robot = base.with_limits(base.lower, upper)
        b = solve_all(robot, robot.fk(q), tol_position=tol, tol_rotation=tol)
        k = np.nanargmin(_wrapped(b.q - q).max(axis=-1))
        assert b.within_limits[k] == taken, beyond
        assert b.q[k, 0] == upper[0] if taken else abs(b.q[k, 0] - q[0]) < 1e-12


def test_closed_form_of_a_chain_built_on_the_fly():
    robot = ARMS["ur-like"].with_limits(np.full(6, -7.0), np.full(6, 7.0))
    T = _poses(robot, 50, 8)
    got = closed_form(robot.chain).branches(np.asfortranarray(T))  # any layout of poses
    want = closed_form(ARMS["ur-like"].chain).branches(T)
    assert np.array_equal(got, want, equal_nan=True)


def test_six_r_kernels_reject_bad_arguments():
    robot = ARMS["ur5"]
    g, params = closed_form(robot.chain).six_r.packed, robot.chain.params
    T = robot.fk(np.zeros((2, 6)))
    with pytest.raises(TypeError, match="poses"):
        B.six_r_branches(g, params, T[:, :3])
    with pytest.raises(TypeError, match="geometry"):
        B.six_r_branches(g[:-1].copy(), params, T)
    with pytest.raises(ValueError, match="6-joint"):
        B.six_r_branches(g, kinchain.load("planar2r").chain.params, T)
    box = np.zeros((3, 6))
    with pytest.raises(TypeError, match="q0s"):
        B.six_r_solve(g, params, T, np.zeros((3, 6)), box, np.ones((1, 6)), 1e-6, 1e-6, True, (2,))
    with pytest.raises(ValueError, match="batch"):
        B.six_r_solve(g, params, T, np.zeros((1, 6)), box, np.ones((1, 6)), 1e-6, 1e-6, True, (3,))


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_the_kernels_choice_equals_the_compiled_check_of_its_branches(name):
    """six_r_solve's answer (method="analytic"'s choice) against check_branches (branches.c)
    run on the same branches: the same q, status and errors, within and beyond the limits."""
    from kinchain.ik.numeric import kernel_bounds

    rng = np.random.default_rng(11)
    base = ARMS[name]
    span = base.upper - base.lower
    cut = 0.25 if name == "puma560" else 0.4  # the UR5's +-2 pi: more, for some at the limits
    robot = base.with_limits(base.lower + cut * span, base.upper - cut * span)
    T = robot.fk(rng.uniform(base.lower, base.upper, (500, 6)))  # some only beyond the limits
    T[:20, :3, 3] += 5.0  # out of reach
    q0 = rng.uniform(robot.lower, robot.upper, (500, 6))
    form = closed_form(robot.chain)
    W = np.ones((500, 6))
    out = B.six_r_solve(form.six_r.packed, robot.chain.params, T, q0, form.six_r.box, W,
                        1e-6, 1e-6, False, (500,))  # fmt: skip
    box, _ = kernel_bounds(robot.chain)
    raw = np.ascontiguousarray(form.branches(T))
    want = B.check_branches(robot.chain.params, box, raw, T, W, q0, 1e-6, 1e-6)
    q, status, pe, re = out[5:]
    assert {0, 3, 4} <= set(np.unique(status))  # converged, at the limits, unreachable
    np.testing.assert_array_equal(status, want[4])
    np.testing.assert_allclose(q, want[3], atol=1e-12)
    np.testing.assert_allclose(pe, want[5], atol=1e-15)
    np.testing.assert_allclose(re, want[6], atol=1e-12)
