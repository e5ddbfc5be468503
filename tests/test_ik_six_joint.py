"""Closed-form IK of 6R arms (spherical wrist; three parallel axes): every branch reaches its
target, the generating configuration is among them, the counts agree with a many-start
numerical solve, singular targets give no garbage, batches equal single targets."""

from __future__ import annotations

import re

import numpy as np
import pytest

import kinchain
from conftest import benchmark_module
from kinchain import DHRow, Robot
from kinchain.ik import solve_all
from kinchain.rotations import matrix_from_rpy

PI = np.pi
TWO_PI = 2 * np.pi
D90 = PI / 2


def _dh(name, rows, convention="standard", **kw):
    return Robot.from_dh(
        [DHRow(f"j{i + 1}", "revolute", a, al, d, th, -PI, PI) for i, (a, al, d, th) in
         enumerate(rows)],
        convention, name=name, **kw,
    )  # fmt: skip


def _pose(rpy, p):
    T = np.eye(4)
    T[:3, :3] = matrix_from_rpy(rpy)
    T[:3, 3] = p
    return T


# UR10's published table, mounted on a tilted, shifted base, with an offset tool
UR_LIKE = _dh(
    "ur-like",
    [(0, D90, 0.1273, 0), (-0.612, 0, 0, 0), (-0.5723, 0, 0, 0), (0, D90, 0.163941, 0),
     (0, -D90, 0.1157, 0), (0, 0, 0.0922, 0)],
    base=_pose([0.2, -0.1, 0.7], [0.3, -0.2, 0.5]),
    tool=_pose([0.3, 0.2, -0.4], [0.01, 0.02, 0.15]),
)  # fmt: skip
# Craig's Puma 560 in modified DH (alpha_{i-1}, a_{i-1}, d_i), with a theta offset on joint 2
PUMA_MDH = _dh(
    "puma-mdh",
    [(0, 0, 0, 0), (0, -D90, 0, 0.3), (0.4318, 0, 0.15, 0), (0.0203, -D90, 0.4318, 0),
     (0, D90, 0, 0), (0, -D90, 0, 0)],
    "modified",
    tool=_pose([0, 0, 0.5], [0, 0, 0.12]),
)  # fmt: skip
# a shoulder offset (axes 1 and 2 do not meet; axes 2 and 3 parallel), as on many industrial arms
OFFSET_SHOULDER = _dh(
    "offset-shoulder",
    [(0.15, -D90, 0.5, 0), (0.6, 0, 0, -D90), (0.12, -D90, 0, 0), (0, D90, 0.7, 0),
     (0, -D90, 0, 0), (0, 0, 0.1, 0)],
)  # fmt: skip
# axes 1 and 2 meet, axes 2 and 3 perpendicular (a Stanford arm with a revolute third joint)
CROSSED_ELBOW = _dh(
    "crossed-elbow",
    [(0, -D90, 0.4, 0), (0, D90, 0.15, 0), (0.3, -D90, 0, 0), (0, D90, 0.35, 0),
     (0, -D90, 0, 0), (0, 0, 0.1, 0)],
)  # fmt: skip
# no shoulder offset: the wrist centre can lie on axis 1
ZERO_OFFSET = _dh(
    "zero-offset",
    [(0, D90, 0.6, 0), (0.45, 0, 0, 0), (0, -D90, 0, 0), (0, D90, 0.4, 0), (0, -D90, 0, 0),
     (0, 0, 0.08, 0)],
)  # fmt: skip

# Scheinman's Stanford arm (RRPRRR; Robotics Toolbox's models.DH.Stanford, as in
# examples/custom_dh_robot.py): a prismatic joint 3, axes 1 and 2 meeting
STANFORD = Robot.from_dh(
    [DHRow("waist", "revolute", 0, -D90, 0.412, 0, -2.97, 2.97),
     DHRow("shoulder", "revolute", 0, D90, 0.154, 0, -2.97, 2.97),
     DHRow("boom", "prismatic", 0.0203, 0, 0, -D90, 0.3048, 1.27, 0.5),
     DHRow("wrist_roll", "revolute", 0, -D90, 0, 0, -2.97, 2.97),
     DHRow("wrist_pitch", "revolute", 0, D90, 0, 0, -D90, D90),
     DHRow("flange", "revolute", 0, 0, 0, 0, -2.97, 2.97)],
    name="stanford", tool=_pose([0, 0, 0], [0, 0, 0.12]),
)  # fmt: skip

ARMS = {
    "puma560": kinchain.load("puma560"),
    "ur5": kinchain.load("ur5"),
    "ur-like": UR_LIKE,
    "puma-mdh": PUMA_MDH,
    "offset-shoulder": OFFSET_SHOULDER,
    "crossed-elbow": CROSSED_ELBOW,
    "zero-offset": ZERO_OFFSET,
    "stanford": STANFORD,
}
SPHERICAL = ("puma560", "puma-mdh", "offset-shoulder", "crossed-elbow", "zero-offset", "stanford")


def _wrapped(a):
    return np.abs(np.angle(np.exp(1j * a)))


def _fk_errors(robot, q, T):
    """Position (m) and rotation (max entry) errors of branches q (..., B, 6) against T."""
    ok = np.isfinite(q).all(axis=-1)
    Tq = robot.fk(np.where(ok[..., None], q, 0.0))
    pe = np.linalg.norm(Tq[..., :3, 3] - T[..., None, :3, 3], axis=-1)
    re = np.abs(Tq[..., :3, :3] - T[..., None, :3, :3]).max(axis=(-1, -2))
    return np.where(ok, pe, 0.0), np.where(ok, re, 0.0)


def _check_branches(robot, Q, tol=1e-10):
    T = robot.fk(Q)
    b = solve_all(robot, T)
    pe, re = _fk_errors(robot, b.q, T)
    assert pe.max() <= tol and re.max() <= tol
    assert (b.count >= 1).all()
    finite = np.isfinite(b.q).all(axis=-1)
    assert (b.count == finite.sum(axis=-1)).all()
    inside = robot.within_limits(np.where(finite[..., None], b.q, robot.home))
    assert np.array_equal(b.within_limits, finite & inside)
    return b


def test_geometries_are_found_from_the_chain():
    for name, robot in ARMS.items():
        b = solve_all(robot, robot.fk(robot.home))
        want = "spherical wrist" if name in SPHERICAL else "three parallel axes"
        assert want in b.geometry, name


@pytest.mark.parametrize("name", list(ARMS))
def test_every_branch_round_trips_and_the_generating_one_is_among_them(name):
    robot = ARMS[name]
    Q = np.random.default_rng(sum(map(ord, name))).uniform(robot.lower, robot.upper, (500, 6))
    b = _check_branches(robot, Q)
    near = _wrapped(b.q - Q[:, None]).max(axis=-1)
    assert (np.nanmin(near, axis=-1) < 1e-8).all()
    assert b.q.shape == (500, 8, 6) and b.within_limits.shape == (500, 8)
    if name in ("puma560", "ur5"):  # generic poses of these two have all 8 branches mostly
        assert np.mean(b.count == 8) > 0.5


def test_ur5_of_example_robot_data_has_eight_branches():
    from test_urdf import erd_robots_dir

    robot = kinchain.load(erd_robots_dir() / "ur_description/urdf/ur5_robot.urdf", tip_link="tool0")
    Q = np.random.default_rng(3).uniform(-PI, PI, (300, 6))
    b = _check_branches(robot, Q)
    assert "three parallel axes" in b.geometry
    # the same arm as the built-in ur5 (other frames): the same number of branches
    ur5 = kinchain.load("ur5")
    assert np.array_equal(b.count, solve_all(ur5, ur5.fk(Q)).count)


def _clusters(q: np.ndarray, tol: float = 1e-4) -> list[np.ndarray]:
    """Distinct configurations (mod 2 pi) among the rows of q."""
    reps: list[np.ndarray] = []
    for row in q:
        if not any(_wrapped(row - r).max() < tol for r in reps):
            reps.append(row)
    return reps


@pytest.mark.parametrize(
    "name",
    ["puma560", "ur5", "ur-like", "puma-mdh", "crossed-elbow", "offset-shoulder", "stanford"],
)
def test_branch_counts_agree_with_a_many_start_numerical_solve(name):
    robot = ARMS[name].with_limits(np.full(6, -TWO_PI), np.full(6, TWO_PI))
    rng = np.random.default_rng(11)
    Q = rng.uniform(-PI, PI, (3, 6))
    starts = rng.uniform(-PI, PI, (3, 300, 6))
    T = robot.fk(Q)
    num = robot.ik(np.broadcast_to(T[:, None], (3, 300, 4, 4)), q0=starts, method="dls",
                   max_iter=200, tol_position=1e-10, tol_rotation=1e-10)  # fmt: skip
    b = solve_all(robot, T)
    for k in range(3):
        found = _clusters(num.q[k][num.success[k]])
        closed = _clusters(b.q[k][np.isfinite(b.q[k]).all(axis=-1)])
        assert len(found) == len(closed) == b.count[k], (k, len(found), len(closed))
        for c in found:  # each numerical answer is one of the closed-form branches
            assert min(_wrapped(c - r).max() for r in closed) < 1e-4


def _elbow_straight(robot, Q, centre, pivot):
    """Q with joint 3 moved to where the wrist centre is farthest from the pivot point (the
    elbow straight); ``centre(q)`` and ``pivot`` in the base frame."""
    Q = Q.copy()
    f = []
    for t in (0.0, D90, PI):  # |c - pivot|^2 = a + b cos q3 + c sin q3
        Q[:, 2] = t
        f.append(np.sum((centre(Q) - pivot) ** 2, axis=-1))
    Q[:, 2] = np.arctan2(f[1] - (f[0] + f[2]) / 2, (f[0] - f[2]) / 2)
    return Q


def _singular_checks(robot, Q):
    """Every branch round-trips, none is NaN where it should not be, robot.ik succeeds."""
    b = _check_branches(robot, Q, tol=1e-9)
    res = robot.with_limits(np.full(6, -TWO_PI), np.full(6, TWO_PI)).ik(
        robot.fk(Q), method="analytic"
    )
    assert res.success.all() and np.isfinite(res.q).all()
    return b


@pytest.mark.parametrize("name", SPHERICAL)
def test_spherical_wrist_arms_at_singular_targets(name):
    robot = ARMS[name]
    Q = np.random.default_rng(7).uniform(-PI, PI, (40, 6))
    aligned = Q.copy()
    aligned[:, 4] = 0.0  # axes 4 and 6 aligned
    b = _singular_checks(robot, aligned)
    assert (b.count >= 4).all()  # the arm's 4 branches, each with one wrist answer at least

    def centre(q):
        return robot.frames(q)[..., 4, :3, 3]  # DH frame 4: on the wrist centre

    if name not in ("offset-shoulder", "stanford"):  # axes 1, 2 meet, an elbow that turns:
        # the meeting point is on standard DH frame 1, modified DH frame 0
        shoulder = robot.frames(np.zeros(6))[0 if name == "puma-mdh" else 1, :3, 3]
        b = _singular_checks(robot, _elbow_straight(robot, Q, centre, shoulder))
        assert (b.count <= 4).all()  # the two elbows are one


@pytest.mark.parametrize("name", ["zero-offset", "offset-shoulder"])  # both arm solutions
def test_wrist_centre_on_the_shoulder_axis(name):
    robot = ARMS[name]
    rng = np.random.default_rng(8)
    Q = rng.uniform(-PI, PI, (20, 6))
    # move joint 3 until the wrist centre (frame 4) is on axis 1 (the base z axis): the first
    # sign change of its distance along the arm's plane on a grid, then bisection

    def radial(q3):
        q = Q.copy()
        q[:, 2] = q3
        c = robot.frames(q)[:, 4, :3, 3]
        return c[:, 0] * np.cos(Q[:, 0]) + c[:, 1] * np.sin(Q[:, 0])

    grid = np.linspace(-PI, PI, 65)
    f = np.stack([radial(np.full(20, g)) for g in grid], axis=1)  # (20, 65)
    first = np.argmax(np.sign(f[:, :-1]) != np.sign(f[:, 1:]), axis=1)
    lo, hi = grid[first], grid[first + 1]
    flo = radial(lo)
    for _ in range(80):
        mid = (lo + hi) / 2
        fm = radial(mid)
        left = np.sign(fm) == np.sign(flo)
        lo, flo = np.where(left, mid, lo), np.where(left, fm, flo)
        hi = np.where(left, hi, mid)
    Q[:, 2] = (lo + hi) / 2
    c = robot.frames(Q)[:, 4, :3, 3]
    keep = np.hypot(c[:, 0], c[:, 1]) < 1e-12
    assert keep.sum() >= 10
    _singular_checks(robot, Q[keep])


def test_ur_arms_at_singular_targets():
    # regression: with axis 6 along axis 2 the sum q2 + q3 + q4 is free; an arbitrary choice
    # left some reachable targets without any branch
    for robot in (ARMS["ur5"], UR_LIKE):
        Q = np.random.default_rng(9).uniform(-PI, PI, (300, 6))
        for joint, value in ((4, 0.0), (4, PI), (2, 0.0), (2, PI)):  # wrist aligned; elbow
            S = Q.copy()
            S[:, joint] = value
            _singular_checks(robot, S)


@pytest.mark.parametrize("name", ["puma560", "ur-like"])
def test_batched_equals_single(name):
    robot = ARMS[name]
    Q = np.random.default_rng(10).uniform(robot.lower, robot.upper, (2, 3, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    assert b.q.shape == (2, 3, 8, 6) and b.count.shape == (2, 3)
    res = robot.ik(T, method="analytic")
    for i in np.ndindex(2, 3):
        one = solve_all(robot, T[i])
        np.testing.assert_allclose(one.q, b.q[i], atol=1e-12)
        assert one.count == b.count[i]
        assert np.array_equal(one.within_limits, b.within_limits[i])
        r = robot.ik(T[i], method="analytic")
        np.testing.assert_allclose(r.q, res.q[i], atol=1e-12)
        np.testing.assert_allclose(r.solutions, res.solutions[i], atol=1e-12)


def test_analytic_ik_reaches_puma_targets_within_its_limits():
    robot = ARMS["puma560"]
    Q = np.random.default_rng(12).uniform(robot.lower, robot.upper, (300, 6))
    res = robot.ik(robot.fk(Q), method="analytic")
    assert res.success.all() and robot.within_limits(res.q).all()
    assert res.solutions.shape == (300, 8, 6)
    assert max(res.position_error.max(), res.rotation_error.max()) < 1e-10


def test_unreachable_target_has_no_branch():
    robot = ARMS["ur5"]
    b = solve_all(robot, _pose([0, 0, 0], [3.0, 0.0, 0.0]))
    assert b.count == 0 and np.isnan(b.q).all() and not b.within_limits.any()
    res = robot.ik(_pose([0, 0, 0], [3.0, 0.0, 0.0]), method="analytic")
    assert not res.success and "unreachable" in res.message


def test_six_joint_analytic_needs_full_poses():
    with pytest.raises(kinchain.InputError, match=r"needs full poses \(\.\.\., 4, 4\)"):
        solve_all(ARMS["ur5"], [0.3, 0.2, 0.1])


def test_six_joint_arm_without_a_closed_form_says_why_and_is_searched():
    rows = [(0.1, 0.4, 0.2, 0), (0.3, -0.7, 0.1, 0), (0.2, 1.1, 0.05, 0)] * 2
    every = solve_all(_dh("skew", rows), np.eye(4))
    assert every.geometry.startswith("general 6R: every branch found by a 96-start search")
    assert re.search("its axes 2-4 are not parallel, and .* miss a common point", every.geometry)
    with pytest.raises(kinchain.InputError, match="closed forms are for 2, 3 or 6 revolute"):
        solve_all(kinchain.load("panda"), np.eye(4))


@pytest.mark.parametrize("name", ["puma560", "ur5", "ur-like", "puma-mdh"])
def test_branches_equal_ik_geos(name):
    """IK-Geo's Rust solver (ik-geo), built from the same chain, finds the same branches."""
    pytest.importorskip("ik_geo")
    bench = benchmark_module("six_joint_ik")
    robot = ARMS[name]
    geo, R0 = bench.ik_geo_robot(robot)
    Q = np.random.default_rng(13).uniform(robot.lower, robot.upper, (50, 6))
    T = robot.fk(Q)
    b = solve_all(robot, T)
    for k in range(50):
        theirs = bench.ik_geo_all(geo, R0, T[k])
        ours = b.q[k][np.isfinite(b.q[k]).all(axis=-1)]
        assert len(theirs) == b.count[k]
        for q in theirs:
            assert _wrapped(ours - q).max(axis=-1).min() < 1e-8


@pytest.mark.parametrize("name", ["puma560", "ur5", "ur-like", "offset-shoulder", "stanford"])
def test_near_singular_wrists_keep_every_branch_to_full_precision(name):
    # regression: subproblem 2 computed g^2 = 1 - a^2 - ... (and q5 of the UR came from
    # subproblem 4, an acos near 1): 1e-8 rad off within 1e-8 of the singularity, so the
    # exactness check dropped the branches
    robot = ARMS[name]
    Q = np.random.default_rng(14).uniform(-PI, PI, (100, 6))
    Q[:, 4] = 1e-3  # near, and well conditioned: the branch counts to compare with
    ref = solve_all(robot, robot.fk(Q)).count
    for eps in (1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6):
        Q[:, 4] = eps
        b = _check_branches(robot, Q, tol=1e-9)
        if eps >= 1e-9:  # FREE_TOL of the UR: below it, one split of the free sum only
            assert np.mean(b.count == ref) > 0.9, eps


def test_a_spherical_shoulder_is_solved_from_the_tool():
    """The Puma reversed (tool to base): axes 1-3 meet; seen from its tool it is a Pieper
    arm, solved at the inverse targets: 8 branches, each reaching its target."""
    from kinchain.ik.reverse import reverse

    back = reverse(ARMS["puma560"].chain)
    robot = kinchain.Robot("puma-reversed", back.joints, back.base, back.tool)
    Q = np.random.default_rng(41).uniform(robot.lower, robot.upper, (300, 6))
    T = robot.fk(Q)
    every = solve_all(robot, T)
    assert every.geometry.endswith("solved from the tool (the chain reversed)")
    assert (every.count == 8).all()
    ok = np.isfinite(every.q).all(axis=-1)
    assert np.abs(robot.fk(np.where(ok[..., None], every.q, 0.0)) - T[:, None])[ok].max() < 1e-10
    assert (_wrapped(every.q - Q[:, None]).max(axis=-1).min(axis=-1) < 1e-9).all()
    res = robot.ik(T)  # auto: the closed form, exact
    assert res.success.all() and (res.iterations == 0).all()


@pytest.mark.parametrize("batch", [(), (1,), (3,), (2, 3), (1, 1, 2)])
def test_every_batch_shape_comes_back_the_shape_it_went_in(batch):
    """The targets' batch shape (read by the pose check in C) shapes every output, and each
    target's answers equal those of its own single call."""
    robot = kinchain.load("ur5")
    rng = np.random.default_rng(7)
    T = robot.fk(rng.uniform(-2, 2, batch + (6,)))
    b = solve_all(robot, T)
    assert b.q.shape == batch + (8, 6) and b.count.shape == batch
    assert b.within_limits.shape == batch + (8,)
    res = robot.ik(T)
    assert res.q.shape == batch + (6,) and np.shape(res.success) == batch
    for k in np.ndindex(batch):
        one = solve_all(robot, T[k])
        np.testing.assert_array_equal(one.q, b.q[k])
        assert one.count == b.count[k]
        assert robot.ik(T[k]).status == np.asarray(res.status)[k]


def test_the_6r_classes_are_read_from_the_registry_families_in_rank_order(monkeypatch):
    from kinchain.ik import geometry, six_joint

    ur5 = kinchain.load("ur5").chain
    axes = geometry._axes(ur5)
    assert six_joint.find(ur5, *axes, 1.0 + ur5.link_length(), 1e-9)[0] == (
        six_joint.THREE_PARALLEL
    )
    claimed = []

    def mine(arm):  # a new family: asked first, it claims the UR5, then passes it on
        claimed.append(arm.chain)
        return None if len(claimed) > 1 else "a test family's reason"

    family = six_joint.Family(5, mine, ((0, "a test class"),))
    monkeypatch.setattr(six_joint, "_FAMILIES", list(six_joint._FAMILIES))
    six_joint.register(family)
    assert six_joint._FAMILIES[0] is family
    assert six_joint.find(ur5, *axes, 1.0, 1e-9) == "a test family's reason"
    assert six_joint.find(ur5, *axes, 1.0, 1e-9)[0] == six_joint.THREE_PARALLEL  # passed on
    listed = geometry.geometries()
    assert listed[3] == "a test class" and listed[4:8] == (
        six_joint.SPHERICAL, six_joint.THREE_PARALLEL, six_joint.SPHERICAL_GENERAL,
        six_joint.THREE_PARALLEL_GENERAL,
    )  # fmt: skip
