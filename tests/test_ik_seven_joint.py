"""Closed-form IK of 7R arms given a redundancy parameter (the arm angle of an S-R-S arm, or a
locked joint): every branch reaches its target, the generating configuration is among them,
the counts agree with a many-start Newton solve of the constrained problem, a sweep of the
arm angle traces the self-motion, singular targets give no garbage, batches equal single."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from conftest import benchmark_module
from kinchain import DHRow, Robot
from kinchain.ik import Redundancy, arm_angle, solve_all, srs
from kinchain.ik.decoupled import find_wrist
from kinchain.rotations import matrix_from_rpy, rotvec_from_matrix

PI = np.pi
D90 = PI / 2


def _pose(rpy, p):
    T = np.eye(4)
    T[:3, :3] = matrix_from_rpy(rpy)
    T[:3, 3] = p
    return T


# an S-R-S arm in modified DH (alpha_{i-1}, a_{i-1}, d_i), on a tilted base, with a tool
SRS_MDH = Robot.from_dh(
    [DHRow(f"j{i + 1}", "revolute", a, al, d, th, -PI, PI) for i, (a, al, d, th) in enumerate(
        [(0, 0, 0.3, 0), (0, -D90, 0, 0.2), (0, D90, 0.45, 0), (0, -D90, 0, 0), (0, D90, 0.35, 0),
         (0, -D90, 0, 0), (0, D90, 0, 0)])],
    "modified", name="srs-mdh", base=_pose([0.3, -0.2, 0.5], [0.1, 0.2, 0.3]),
    tool=_pose([0.1, 0.4, -0.2], [0.02, -0.01, 0.15]),
)  # fmt: skip
# the same with a 5 cm elbow offset (axes 3 and 4 miss): no arm angle, lockable joints
ELBOW_OFFSET = Robot.from_dh(
    [DHRow(f"j{i + 1}", "revolute", a, al, d, th, -PI, PI) for i, (a, al, d, th) in enumerate(
        [(0, 0, 0.3, 0), (0, -D90, 0, 0.2), (0, D90, 0.45, 0), (0.05, -D90, 0, 0),
         (0, D90, 0.35, 0), (0, -D90, 0, 0), (0, D90, 0, 0)])],
    "modified", name="elbow-offset", tool=_pose([0.1, 0.4, -0.2], [0.02, -0.01, 0.15]),
)  # fmt: skip
# S-R-S with a 4 cm forearm offset (axis 5 misses the elbow): reversed, it is not S-R-S
FOREARM_OFFSET = Robot.from_dh(
    [DHRow(f"j{i + 1}", "revolute", a, al, d, th, -PI, PI) for i, (a, al, d, th) in enumerate(
        [(0, 0, 0.3, 0), (0, -D90, 0, 0.2), (0, D90, 0.45, 0), (0, -D90, 0, 0),
         (0.04, D90, 0.35, 0), (0, -D90, 0, 0), (0, D90, 0, 0)])],
    "modified", name="forearm-offset", tool=_pose([0.1, 0.4, -0.2], [0.02, -0.01, 0.15]),
)  # fmt: skip
UNLIMITED = (np.full(7, -2 * PI), np.full(7, 2 * PI))
ARMS = {
    "minibot7r": kinchain.load("minibot7r"),
    "iiwa14": kinchain.load("iiwa14"),
    "srs-mdh": SRS_MDH,
}


def _wrapped(a):
    return np.abs(np.angle(np.exp(1j * a)))


def _fk_error(robot, q, T):
    """Max position (m) and rotation-entry error of branches q (..., B, 7) against T; 0 for
    NaN branches."""
    ok = np.isfinite(q).all(axis=-1)
    Tq = robot.fk(np.where(ok[..., None], q, 0.0))
    err = np.abs(Tq - T[..., None, :, :]).max(axis=(-1, -2))
    return np.where(ok, err, 0.0).max()


def _check(robot, T, red, tol=1e-10):
    b = solve_all(robot, T, redundancy=red)
    assert _fk_error(robot, b.q, T) <= tol
    finite = np.isfinite(b.q).all(axis=-1)
    assert np.array_equal(b.count, finite.sum(axis=-1))
    inside = robot.within_limits(np.where(finite[..., None], b.q, robot.home))
    assert np.array_equal(b.within_limits, finite & inside)
    return b


def _among(b, Q, tol=1e-8):
    """Whether each configuration Q (N, 7) is one of its row's branches."""
    near = _wrapped(b.q - Q[:, None]).max(axis=-1)
    return np.nanmin(np.where(np.isfinite(near), near, np.inf), axis=-1) < tol


@pytest.mark.parametrize("name", list(ARMS))
def test_arm_angle_branches_round_trip_and_hold_the_generating_configuration(name):
    robot = ARMS[name]
    Q = np.random.default_rng(sum(map(ord, name))).uniform(robot.lower, robot.upper, (500, 7))
    T = robot.fk(Q)
    psi = arm_angle(robot, Q)
    assert np.isfinite(psi).all() and (np.abs(psi) <= PI).all()
    b = _check(robot, T, Redundancy.arm_angle(psi))
    assert "S-R-S" in b.geometry and not b.singular.any()
    assert b.q.shape == (500, 8, 7) and (b.count == 8).all()
    assert _among(b, Q).all()
    # every branch has the arm angle asked for
    got = arm_angle(robot, np.where(np.isfinite(b.q), b.q, 0.0))
    assert (np.where(np.isfinite(b.q).all(-1), _wrapped(got - psi[:, None]), 0) < 1e-9).all()


def test_arm_angle_convention_is_the_plane_of_joint_3_at_zero():
    # psi = 0 or pi with joint 3 at zero (Shimizu's reference plane, on either side)
    for name in ("minibot7r", "iiwa14"):
        robot = ARMS[name]
        Q = np.random.default_rng(1).uniform(robot.lower, robot.upper, (200, 7))
        Q[:, 2] = 0.0
        psi = arm_angle(robot, Q)
        assert (np.minimum(_wrapped(psi), _wrapped(psi - PI)) < 1e-9).all()
    # and it is the elbow's side of the shoulder-wrist line that axis 1 (base z) points to
    robot = ARMS["iiwa14"]
    q = np.array([0.0, 0.5, 0.0, -1.0, 0.0, 0.3, 0.0])  # elbow bent forward, wrist ahead
    F = robot.frames(q)
    elbow, wrist = F[3, :3, 3], F[5, :3, 3]
    above = elbow[2] > np.interp(elbow[0], [0, wrist[0]], [0.36, wrist[2]])
    assert _wrapped(arm_angle(robot, q) - (0.0 if above else PI)) < 1e-12


@pytest.mark.parametrize("name", list(ARMS))
@pytest.mark.parametrize("k", [0, 1, 2, 4, 5, 6])
def test_locked_joint_branches_round_trip_and_hold_the_generating_configuration(name, k):
    robot = ARMS[name]
    Q = np.random.default_rng(k).uniform(robot.lower, robot.upper, (300, 7))
    b = _check(robot, robot.fk(Q), Redundancy.joint(k, Q[:, k]))
    assert f"joint {k + 1}" in b.geometry and not b.singular.any()
    assert np.allclose(np.where(np.isfinite(b.q[..., k]), b.q[..., k], Q[:, k, None]),
                       Q[:, k, None], atol=0)  # fmt: skip
    assert np.mean(b.count == 8) > 0.9
    assert np.mean(_among(b, Q)) > 0.99  # some Q are close to a singular lock


@pytest.mark.parametrize("k", [0, 1, 2, 4, 5, 6])
def test_locked_joints_of_an_arm_without_an_arm_angle_use_the_6r_closed_forms(k):
    robot = ELBOW_OFFSET
    with pytest.raises(kinchain.InputError, match="axes 3 and 4 miss each other by 0.05 m"):
        arm_angle(robot, robot.home)
    Q = np.random.default_rng(20 + k).uniform(robot.lower, robot.upper, (200, 7))
    b = _check(robot, robot.fk(Q), Redundancy.joint(k, Q[:, k]))  # 1-2: one 6R per value
    assert "6R with a spherical wrist" in b.geometry and ("from the tool" in b.geometry) == (k > 3)
    assert (b.count >= 2).all() and np.mean(_among(b, Q)) > 0.99  # counts: the Newton test


@pytest.mark.parametrize("k", [0, 1, 2, 4, 5, 6])
def test_srs_locked_joints_equal_the_6r_closed_form_of_the_locked_chain(k):
    # two implementations: the S-R-S subproblems, and the 6R left (direct or reversed)
    from kinchain.ik.locked_joint import locked

    robot = ARMS["iiwa14"]
    Q = np.random.default_rng(30 + k).uniform(robot.lower, robot.upper, (100, 7))
    T = robot.fk(Q)
    b = solve_all(robot, T, redundancy=Redundancy.joint(k, Q[:, k]))
    assert "S-R-S" in b.geometry
    six = locked(robot.chain, k).branches(T, Q[:, k])[0]
    assert np.array_equal(np.isfinite(six).all(-1).sum(-1), b.count)
    d = _wrapped(b.q[:, :, None] - six[:, None]).max(axis=-1)  # (N, 8, 8)
    best = np.min(np.where(np.isnan(d), np.inf, d), axis=-1)
    # the same branches (1e-5 rad: near a straight elbow joints 3 and 5 are ill-conditioned)
    assert (best[np.isfinite(b.q).all(-1)] < 1e-5).all()
    assert np.mean(best[np.isfinite(b.q).all(-1)] < 1e-9) > 0.95


def test_an_srs_arm_with_a_forearm_offset_has_an_arm_angle_and_locks_its_wrist_as_a_6r():
    robot = FOREARM_OFFSET
    Q = np.random.default_rng(40).uniform(robot.lower, robot.upper, (200, 7))
    T = robot.fk(Q)
    b = _check(robot, T, Redundancy.arm_angle(arm_angle(robot, Q)))
    assert "S-R-S" in b.geometry and (b.count == 8).all() and _among(b, Q).all()
    for k in (1, 6):  # a shoulder joint: the S-R-S subproblems; a wrist joint: the 6R left
        b = _check(robot, T, Redundancy.joint(k, Q[:, k]))
        assert ("S-R-S" in b.geometry) == (k < 3) and np.mean(_among(b, Q)) > 0.99


def test_locked_joint_by_name_equals_by_index():
    robot = ARMS["iiwa14"]
    Q = np.random.default_rng(2).uniform(robot.lower, robot.upper, (20, 7))
    T = robot.fk(Q)
    a = solve_all(robot, T, redundancy=Redundancy.joint(2, Q[:, 2]))
    b = solve_all(robot, T, redundancy=Redundancy.joint("joint3", Q[:, 2]))
    np.testing.assert_array_equal(a.q, b.q)


def test_sweeping_the_arm_angle_traces_the_self_motion():
    for name in ("minibot7r", "iiwa14"):
        robot = ARMS[name].with_limits(*UNLIMITED)
        q = np.random.default_rng(3).uniform(-1.5, 1.5, 7)
        T = robot.fk(q)
        psi = np.linspace(-PI, PI, 3601)
        b = solve_all(robot, T, redundancy=Redundancy.arm_angle(psi))  # one pose, 3601 angles
        assert b.q.shape == (3601, 8, 7) and (b.count == 8).all()
        assert _fk_error(robot, b.q, np.broadcast_to(T, (3601, 4, 4))) <= 1e-10
        steps = _wrapped(np.diff(b.q, axis=0)).max(axis=(0, 2))  # per branch, along the sweep
        assert (steps < 0.05).all(), steps  # continuous: 1.7 mrad of psi moves no joint far
        np.testing.assert_allclose(_wrapped(b.q[-1] - b.q[0]), 0, atol=1e-9)  # a closed loop
        # the generating configuration lies on one of the 8 loops
        at = np.argmin(_wrapped(psi - arm_angle(robot, q)))
        assert _wrapped(b.q[at] - q).max(axis=-1).min() < 2e-3


def _newton(robot, T, starts, constraint, target, iters=60):
    """Many-start Newton on [pose error (6); constraint(q) - target] = 0 (7 x 7, base frame),
    the constraint's gradient by central differences. Returns the converged rows."""
    q = starts.copy()
    n = len(q)
    for _ in range(iters):
        F = robot.fk(q)
        e = np.empty((n, 7))
        e[:, :3] = T[:3, 3] - F[:, :3, 3]
        e[:, 3:6] = rotvec_from_matrix(T[:3, :3] @ np.swapaxes(F[:, :3, :3], -1, -2))
        c = constraint(q)
        e[:, 6] = np.angle(np.exp(1j * (target - c)))
        J = np.empty((n, 7, 7))
        J[:, :6] = robot.jacobian(q)
        for i in range(7):
            d = np.zeros(7)
            d[i] = 1e-6
            J[:, 6, i] = np.angle(np.exp(1j * (constraint(q + d) - constraint(q - d)))) / 2e-6
        ok = np.isfinite(J).all(axis=(1, 2)) & (np.abs(np.linalg.det(J)) > 1e-12)
        step = np.zeros((n, 7))
        step[ok] = np.linalg.solve(J[ok], e[ok][..., None])[..., 0]
        q = q + np.clip(step, -0.3, 0.3)
    done = np.linalg.norm(e, axis=-1) < 1e-11
    return q[done]


def _clusters(q, tol=1e-5):
    reps = []
    for row in q:
        if not any(_wrapped(row - r).max() < tol for r in reps):
            reps.append(row)
    return reps


@pytest.mark.parametrize(
    "name, red",
    [("iiwa14", "arm"), ("minibot7r", "arm"), ("iiwa14", 0), ("iiwa14", 2), ("iiwa14", 5),
     ("panda", 6), ("elbow-offset", 2)],
)  # fmt: skip
def test_branch_counts_agree_with_a_many_start_constrained_newton_solve(name, red):
    robot = (ELBOW_OFFSET if name == "elbow-offset" else kinchain.load(name)).with_limits(
        *UNLIMITED
    )
    rng = np.random.default_rng(4)
    for _ in range(2):
        q = rng.uniform(-1.5, 1.5, 7)
        T = robot.fk(q)
        if red == "arm":
            value = float(arm_angle(robot, q))
            R = Redundancy.arm_angle(value)
            constraint = lambda Q: arm_angle(robot, Q)  # noqa: E731
        else:
            value, R = q[red], Redundancy.joint(red, q[red])
            constraint = lambda Q: Q[:, red]  # noqa: E731
        b = solve_all(robot, T, redundancy=R)
        found = _clusters(_newton(robot, T, rng.uniform(-PI, PI, (400, 7)), constraint, value))
        closed = _clusters(b.q[np.isfinite(b.q).all(axis=-1)])
        assert len(found) == len(closed) == b.count, (len(found), len(closed), b.count)
        for c in found:
            assert min(_wrapped(c - r).max() for r in closed) < 1e-6


def test_straight_arm_is_singular_and_its_branches_merge():
    for name in ("minibot7r", "iiwa14"):
        robot = ARMS[name]
        Q = np.random.default_rng(5).uniform(robot.lower, robot.upper, (100, 7))
        for eps in (0.0, 1e-12, 1e-9):
            Q[:, 3] = eps  # shoulder, elbow and wrist centre in line
            T = robot.fk(Q)
            assert np.isnan(arm_angle(robot, Q)).all()
            for psi in (0.0, 2.0):  # the arm angle moves nothing: any value
                b = _check(robot, T, Redundancy.arm_angle(psi))
                assert b.singular.all() and (b.count == 4).all()  # 2 shoulders x 2 wrists


def _wrist_on_axis_1(robot, T, off):
    """T moved so that its wrist centre is ``off`` (m) from axis 1 (the base z axis of both
    arms), at the same distance from the shoulder."""
    T = T.copy()
    W = T[:, :3, 3] + T[:, :3, :3] @ find_wrist(robot.chain).center_ee
    S = srs.find(robot.chain).S
    assert np.abs(S[:2]).max() < 1e-15
    r = np.linalg.norm(W - S, axis=-1)
    new = S + np.stack([np.full_like(r, off), 0 * r, np.sqrt(r * r - off * off)], axis=-1)
    T[:, :3, 3] += new - W
    return T


def test_wrist_centre_on_axis_1_has_no_arm_angle():
    for name in ("minibot7r", "iiwa14"):
        robot = ARMS[name].with_limits(*UNLIMITED)
        Q = np.random.default_rng(6).uniform(-1.5, 1.5, (50, 7))
        T = _wrist_on_axis_1(robot, robot.fk(Q), 0.0)
        b = solve_all(robot, T, redundancy=Redundancy.arm_angle(0.3))
        assert b.singular.all() and (b.count == 0).all() and np.isnan(b.q).all()
        res = robot.ik(T, method="analytic", redundancy=Redundancy.arm_angle(0.3))
        assert not res.success.any()
        b = solve_all(robot, T, redundancy=Redundancy.joint(0, 0.3))  # a locked joint solves it
        assert (b.count >= 1).all() and _fk_error(robot, b.q, T) <= 1e-10
        for off in (1e-9, 1e-6, 1e-3):  # near the axis: every branch exact
            b = _check(robot, _wrist_on_axis_1(robot, robot.fk(Q), off), Redundancy.arm_angle(1.0))
            assert not b.singular.any() and (b.count == 8).all()


def test_a_locked_value_that_makes_two_axes_coincide_is_singular():
    robot = ARMS["iiwa14"]
    Q = np.random.default_rng(7).uniform(robot.lower, robot.upper, (10, 7))
    b = solve_all(robot, robot.fk(Q), redundancy=Redundancy.joint(1, 0.0))  # axes 1, 3 in line
    assert b.singular.all() and (b.count == 0).all()
    Q[1::2, 1] = 0.4
    b = solve_all(robot, robot.fk(Q), redundancy=Redundancy.joint(1, [0.0, 0.4] * 5))
    assert np.array_equal(b.singular, [True, False] * 5)
    assert np.isnan(b.q[::2]).all() and _among(b, Q)[1::2].all()
    b = solve_all(robot, robot.fk(Q), redundancy=Redundancy.joint(5, 0.0))  # axes 5, 7 in line
    assert b.singular.all() and (b.count == 0).all()


def test_unreachable_target_has_no_branch():
    robot = ARMS["iiwa14"]
    for red in (Redundancy.arm_angle(0.5), Redundancy.joint(0, 0.5), Redundancy.joint(4, 0.5)):
        b = solve_all(robot, _pose([0, 0, 0], [2.0, 0.0, 0.5]), redundancy=red)
        assert b.count == 0 and np.isnan(b.q).all() and not b.singular


@pytest.mark.parametrize("red", ["arm", 2, 6])
def test_batched_equals_single(red):
    robot = ARMS["iiwa14"]
    Q = np.random.default_rng(8).uniform(robot.lower, robot.upper, (2, 3, 7))
    T = robot.fk(Q)
    v = arm_angle(robot, Q) if red == "arm" else Q[..., red]

    def make(x):
        return Redundancy.arm_angle(x) if red == "arm" else Redundancy.joint(red, x)

    b = solve_all(robot, T, redundancy=make(v))
    res = robot.ik(T, method="analytic", redundancy=make(v))
    assert b.q.shape == (2, 3, 8, 7) and b.count.shape == b.singular.shape == (2, 3)
    for i in np.ndindex(2, 3):
        one = solve_all(robot, T[i], redundancy=make(v[i]))
        np.testing.assert_allclose(one.q, b.q[i], atol=1e-12)
        assert one.count == b.count[i] and one.singular == b.singular[i]
        r = robot.ik(T[i], method="analytic", redundancy=make(v[i]))
        np.testing.assert_allclose(r.q, res.q[i], atol=1e-12)
    # values broadcast: one pose and a (3,) sweep, or poses (2, 3) and one value per row
    sweep = solve_all(robot, T[0, 0], redundancy=make(v[0]))
    assert sweep.q.shape == (3, 8, 7)
    for j in range(3):
        one = solve_all(robot, T[0, 0], redundancy=make(v[0, j]))
        np.testing.assert_allclose(one.q, sweep.q[j], atol=1e-12)
    rows = solve_all(robot, T, redundancy=make(v[:, :1]))
    assert rows.q.shape == (2, 3, 8, 7)


def test_robot_ik_takes_the_redundancy_and_picks_the_branch_nearest_q0():
    robot = ARMS["iiwa14"]
    Q = np.random.default_rng(9).uniform(robot.lower, robot.upper, (100, 7))
    T = robot.fk(Q)
    res = robot.ik(T, Q, method="analytic", redundancy=Redundancy.arm_angle(arm_angle(robot, Q)))
    assert res.success.all() and res.solutions.shape == (100, 8, 7)
    np.testing.assert_allclose(res.q, Q, atol=1e-8)  # the generating branch is nearest q0 = Q
    sweep = robot.ik(T[0], method="analytic", redundancy=Redundancy.arm_angle([-1.0, 0.0, 1.0]))
    assert sweep.q.shape == (3, 7) and sweep.solutions.shape == (3, 8, 7)
    assert np.allclose(robot.fk(sweep.q[sweep.success]), T[0], atol=1e-10)


def test_panda_has_no_arm_angle_but_a_closed_form_with_joint_7_locked():
    panda = kinchain.load("panda")
    with pytest.raises(kinchain.InputError, match=r"not an S-R-S arm .*axes 3 and 4 miss each "
                       r"other by 0\.0825 m \(an elbow offset\).*Redundancy\.joint"):  # fmt: skip
        solve_all(panda, np.eye(4), redundancy=Redundancy.arm_angle(0.0))
    with pytest.raises(kinchain.InputError, match="not an S-R-S arm"):
        arm_angle(panda, panda.home)
    Q = np.random.default_rng(10).uniform(panda.lower, panda.upper, (300, 7))
    b = _check(panda, panda.fk(Q), Redundancy.joint(6, Q[:, 6]))
    assert "solved from the tool" in b.geometry and _among(b, Q).all()
    left = r"joint 1 \('joint1'\) locked has no closed-form IK: the 6R arm left its axes 2-4"
    with pytest.raises(kinchain.InputError, match=left):
        solve_all(panda, np.eye(4), redundancy=Redundancy.joint(0, 0.0))


def test_a_7r_arm_without_a_redundancy_says_what_to_pass():
    for name, hint in (("iiwa14", "an arm angle fits"), ("panda", "")):
        with pytest.raises(
            kinchain.InputError, match="its closed form takes a redundancy parameter"
        ) as exc:
            solve_all(kinchain.load(name), np.eye(4))
        assert hint in str(exc.value) and "Redundancy.joint(k, value)" in str(exc.value)
        with pytest.raises(
            kinchain.InputError, match="its closed form takes a redundancy parameter"
        ):
            kinchain.load(name).ik(np.eye(4), method="analytic")


def test_locking_the_elbow_of_an_srs_arm_is_refused():
    with pytest.raises(kinchain.InputError, match="still moves with its target fixed"):
        solve_all(ARMS["iiwa14"], np.eye(4), redundancy=Redundancy.joint(3, 0.5))


def test_bad_redundancy_input_is_refused():
    robot, T = ARMS["iiwa14"], np.eye(4)
    cases = [
        (dict(redundancy=0.3), "redundancy must be None or kinchain.ik.Redundancy"),
        (dict(redundancy=("joint", 2, 0.1)), "got tuple"),
    ]
    for options, match in cases:
        with pytest.raises(kinchain.InputError, match=match):
            solve_all(robot, T, **options)
    with pytest.raises(kinchain.InputError, match=r"index must be an integer in \[0, 6\]"):
        Redundancy.joint(7, 0.1)
    with pytest.raises(kinchain.InputError, match="must be finite"):
        Redundancy.arm_angle([0.1, np.nan])
    with pytest.raises(kinchain.InputError, match="no joint 'elbow'; its joints"):
        solve_all(robot, T, redundancy=Redundancy.joint("elbow", 0.1))
    with pytest.raises(kinchain.InputError, match=r"shape \(4,\) do not broadcast .* \(3,\)"):
        solve_all(
            robot, np.broadcast_to(T, (3, 4, 4)), redundancy=Redundancy.arm_angle(np.zeros(4))
        )
    with pytest.raises(kinchain.InputError, match="for 7-joint arms; this robot has 6"):
        solve_all(kinchain.load("ur5"), T, redundancy=Redundancy.arm_angle(0.0))


def test_wrist_and_shoulder_singular_targets_keep_every_branch_exact():
    for name in ("minibot7r", "iiwa14"):
        robot = ARMS[name].with_limits(*UNLIMITED)
        Q = np.random.default_rng(11).uniform(-PI, PI, (200, 7))
        for joint in (5, 1):  # axes 5 and 7 in line; axes 1 and 3 in line
            for eps in (0.0, 1e-12, 1e-9, 1e-6):
                S = Q.copy()
                S[:, joint] = eps
                b = _check(robot, robot.fk(S), Redundancy.arm_angle(arm_angle(robot, S)))
                assert (b.count >= 4).all() and not b.singular.any()


def _rtb_iiwa_urdf():
    rtbdata = pytest.importorskip("rtbdata")
    from pathlib import Path

    path = Path(rtbdata.__file__).parent / "xacro/kuka_description/kuka_lbr_iiwa/urdf"
    return path / "lbr_iiwa_14_r820.urdf"


def test_srs_is_found_in_a_urdf_and_its_arm_angle_is_the_dh_models(tmp_path):
    # ROS-Industrial's iiwa 14 URDF with its two 0.44 mm offsets set to 0 is the DH table
    text = _rtb_iiwa_urdf().read_text()
    path = tmp_path / "iiwa.urdf"
    path.write_text(text.replace("-0.00043624", "0").replace("0.00043624", "0"))
    urdf, dh = kinchain.load(path, tip_link="tool0"), ARMS["iiwa14"]
    Q = np.random.default_rng(12).uniform(dh.lower, dh.upper, (200, 7))
    np.testing.assert_allclose(arm_angle(urdf, Q), arm_angle(dh, Q), atol=1e-12)
    b = _check(urdf, urdf.fk(Q), Redundancy.arm_angle(arm_angle(urdf, Q)))
    assert (b.count == 8).all() and _among(b, Q).all()


def test_the_urdf_with_its_offsets_is_not_srs_but_a_locked_joint_solves_it():
    robot = kinchain.load(_rtb_iiwa_urdf(), tip_link="tool0")
    with pytest.raises(kinchain.InputError, match=r"axes 1 and 2 miss each other by 0\.000436 m"):
        solve_all(robot, np.eye(4), redundancy=Redundancy.arm_angle(0.0))
    Q = np.random.default_rng(13).uniform(robot.lower, robot.upper, (200, 7))
    b = _check(robot, robot.fk(Q), Redundancy.joint(0, Q[:, 0]))  # axes 2, 3 meet: Pieper
    assert _among(b, Q).all()
    # joint 7 locked leaves a shoulder whose axes miss by the offset: no closed form
    with pytest.raises(kinchain.InputError, match=r"reversed \(tool to base\), .* miss a common "
                       r"point by 0\.000291 m"):  # fmt: skip
        solve_all(robot, np.eye(4), redundancy=Redundancy.joint(6, 0.0))


def test_locked_joint_branches_equal_ik_geos_on_the_6r_left():
    """IK-Geo's Rust solver (ik-geo), on the iiwa's 6R arm left with joint 1 locked, finds the
    same branches as kinchain's S-R-S subproblems."""
    pytest.importorskip("ik_geo")
    mod = benchmark_module("seven_joint_ik")
    robot = ARMS["iiwa14"]
    six, target = mod.locked_6r(robot)
    geo, R0 = mod.ik_geo_robot(six)
    Q = np.random.default_rng(14).uniform(robot.lower, robot.upper, (50, 7))
    T = robot.fk(Q)
    b = solve_all(robot, T, redundancy=Redundancy.joint(0, Q[:, 0]))
    for k in range(50):
        theirs = mod.ik_geo_all(geo, R0, target(T[k], Q[k, 0]))
        ours = b.q[k][np.isfinite(b.q[k]).all(axis=-1)]
        assert len(theirs) == b.count[k]
        for q in theirs:
            assert _wrapped(ours - np.r_[Q[k, 0], q]).max(axis=-1).min() < 1e-8
