"""Trees of serial chains: FK, frames, Jacobians and IK of every tip, the floating base, the
built-in quadruped against a1.urdf, tree files, and every foot against Pinocchio."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

import kinchain
from conftest import numeric_jacobian
from kinchain import InputError, RobotFileError, UnknownRobotError
from kinchain.rotations import matrix_from_rpy
from test_urdf import erd_robots_dir, pinocchio_poses_and_jacobians

QUADRUPEDS = {  # example-robot-data file -> its four feet
    "solo12": ("solo_description/robots/solo12.urdf", ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]),
    "a1": ("a1_description/urdf/a1.urdf", ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]),
    "go1": ("go1_description/urdf/go1.urdf", ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]),
    "anymal_c": (
        "anymal_c_simple_description/urdf/anymal.urdf",
        ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"],
    ),
}


@pytest.fixture(scope="module")
def quad() -> kinchain.Tree:
    return kinchain.load_tree("quadruped")


def sample(tree: kinchain.Tree, n: int, seed: int) -> np.ndarray:
    lo, hi = np.maximum(tree.lower, -2 * np.pi), np.minimum(tree.upper, 2 * np.pi)
    return np.random.default_rng(seed).uniform(lo, hi, (n, tree.dof))


def pose(rpy, xyz) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = matrix_from_rpy(np.asarray(rpy, dtype=float)), xyz
    return T


def urdf_tree(name: str) -> tuple[kinchain.Tree, Path]:
    rel, feet = QUADRUPEDS[name]
    path = erd_robots_dir() / rel
    return kinchain.load_tree(path, tips=feet), path


# ---------------------------------------------------------------------- the built-in quadruped
def test_quadruped_has_four_legs_with_a1_names_and_read_only_arrays(quad):
    assert quad.tips == ("FR_foot", "FL_foot", "RR_foot", "RL_foot")
    assert quad.dof == 12 and quad.base_link == "trunk"
    assert quad.joint_names[:3] == ("FR_hip_abduction", "FR_hip", "FR_knee")
    assert quad.links == ("trunk", "FR_hip", "FR_knee", "FR_foot", "FL_hip", "FL_knee",
                          "FL_foot", "RR_hip", "RR_knee", "RR_foot", "RL_hip", "RL_knee",
                          "RL_foot")  # fmt: skip
    for arr in (quad.lower, quad.upper, quad.home, *quad.columns):
        with pytest.raises(ValueError):
            arr[0] = 0
    with pytest.raises(AttributeError):
        quad.name = "other"  # type: ignore[misc]


def test_right_front_leg_is_the_lecture_leg_mounted_at_its_hip(quad):
    leg = kinchain.load("quadruped_leg")
    fr, cols = quad.robot_and_columns("FR_foot")
    assert cols.tolist() == [0, 1, 2]
    assert np.allclose(fr.base, pose(np.deg2rad([90, 0, -90]), [0.1805, -0.047, 0]))
    Q = np.random.default_rng(1).uniform(-1, 1, (20, 3))
    assert np.allclose(fr.fk(Q), fr.base @ leg.fk(Q), atol=1e-15)


def test_left_legs_mirror_the_right_ones_at_opposite_hip_and_knee(quad):
    q = np.random.default_rng(2).uniform(quad.lower[:3], quad.upper[:3], (30, 3))
    mirror = q * [1, -1, -1]
    P = quad.fk(np.concatenate([q, mirror, q, mirror], axis=-1))[..., :3, 3]
    assert np.allclose(P[:, 1], P[:, 0] * [1, -1, 1], atol=1e-15)  # FL = FR mirrored in y
    assert np.allclose(P[:, 3], P[:, 2] * [1, -1, 1], atol=1e-15)
    assert np.allclose(P[:, 2], P[:, 0] - [0.361, 0, 0], atol=1e-15)  # hind = front moved


def a1_limits() -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) of a1.urdf's 12 joints in the quadruped's leg order, read from the file."""
    text = (erd_robots_dir() / QUADRUPEDS["a1"][0]).read_text()
    lo, hi = [], []
    for leg in ("FR", "FL", "RR", "RL"):
        for joint in ("hip", "thigh", "calf"):
            body = re.search(rf'<joint name="{leg}_{joint}_joint".*?</joint>', text, re.S)
            m = re.search(r'lower="([^"]+)" upper="([^"]+)"', body.group(0))
            lo.append(float(m.group(1)))
            hi.append(float(m.group(2)))
    return np.array(lo), np.array(hi)


def test_quadruped_limits_are_a1s_in_the_lecture_leg_convention(quad):
    lo, hi = a1_limits()
    right = np.tile(np.array([True] * 3 + [False] * 3), 2)  # FR, FL, RR, RL
    assert np.allclose(np.where(right, -hi, lo), quad.lower, atol=1e-9)
    assert np.allclose(np.where(right, -lo, hi), quad.upper, atol=1e-9)
    assert np.allclose(np.rad2deg(quad.upper[3:6]), [46, 240, -52.5])


def test_quadruped_reaches_the_stances_a1_reaches_by_the_closed_form(quad):
    a1, _ = urdf_tree("a1")
    lo, hi = a1_limits()
    Q = np.random.default_rng(3).uniform(lo, hi, (2000, 12))
    feet = a1.fk(Q)[..., :3, 3]  # a1's base is "base"; its trunk coincides with it
    res = quad.ik(feet, method="analytic")
    assert res.success_rate == 1.0 and quad.within_limits(res.q).all()
    assert np.abs(quad.fk(res.q)[..., :3, 3] - feet).max() < 1e-12
    right = np.tile(np.array([True] * 3 + [False] * 3), 2)
    same = np.where(right, -Q, Q)  # a1's stance in the lecture leg's joint angles
    near = quad.ik(feet, same, method="analytic")  # the branch nearest q0: a1's
    assert np.allclose(near.q, same, atol=1e-9)


def test_quadruped_home_stands_with_feet_under_the_hips(quad):
    P = quad.fk(quad.home)[:, :3, 3]
    assert np.allclose(P[:, 2], -0.2 * np.sqrt(2)) and np.allclose(np.abs(P[:, 0]), 0.1805)
    assert np.allclose(np.abs(P[:, 1]), 0.047 + 0.0838)


# ---------------------------------------------------------------------- FK, frames, Jacobian
def test_fk_is_each_chain_on_its_columns_batch_equals_single(quad):
    Q = sample(quad, 7, 4).reshape(7, 1, 12)
    T = quad.fk(Q)
    assert T.shape == (7, 1, 4, 4, 4)
    for k, tip in enumerate(quad.tips):
        robot, cols = quad.robot_and_columns(tip)
        assert np.array_equal(T[..., k, :, :], robot.fk(Q[..., cols]))
    assert np.array_equal(quad.fk(Q[3, 0]), T[3, 0])


def test_frames_list_the_base_then_each_chains_frames_ending_at_the_tips(quad):
    Q = sample(quad, 5, 5)
    F, T = quad.frames(Q), quad.fk(Q)
    assert F.shape == (5, len(quad.links), 4, 4)
    assert np.array_equal(F[:, 0], np.broadcast_to(np.eye(4), (5, 4, 4)))
    for k, tip in enumerate(quad.tips):
        assert np.array_equal(F[:, quad.links.index(tip)], T[:, k])
        robot, cols = quad.robot_and_columns(tip)
        knee = quad.links.index(f"{tip[:2]}_knee")
        assert np.allclose(F[:, knee], robot.frames(Q[:, cols])[:, 2])


def test_jacobian_has_zeros_off_each_chain_and_matches_finite_differences(quad):
    q = sample(quad, 1, 6)[0]
    J = quad.jacobian(q)
    assert J.shape == (4, 6, 12)
    for k, tip in enumerate(quad.tips):
        _, cols = quad.robot_and_columns(tip)
        off = np.setdiff1d(np.arange(12), cols)
        assert np.all(J[k][:, off] == 0)
        Jn = numeric_jacobian(lambda x, k=k: quad.fk(x)[k], q)
        assert np.abs(J[k] - Jn).max() < 1e-8
    Q = sample(quad, 3, 7)
    assert np.array_equal(quad.jacobian(Q)[1], quad.jacobian(Q[1]))


def test_floating_base_poses_the_feet_in_the_world(quad):
    Q = sample(quad, 6, 8)
    bodies = np.array([pose([0.1 * i, -0.05, 0.2], [i, 0.3, 0.5]) for i in range(6)])
    W = quad.fk(Q, base=bodies)
    assert np.allclose(W, bodies[:, None] @ quad.fk(Q))
    assert np.allclose(quad.fk(Q, base=bodies[0]), bodies[0] @ quad.fk(Q))
    F = quad.frames(Q, base=bodies)
    assert np.allclose(F[:, 0], bodies)
    assert quad.fk(quad.home, base=bodies).shape == (6, 4, 4, 4)  # one q, many bodies


# ---------------------------------------------------------------------- IK
def test_ik_moves_the_body_and_keeps_the_feet(quad):
    feet = quad.fk(quad.home, base=np.eye(4))[:, :3, 3]  # feet on the ground, world frame
    n = 50
    t = np.linspace(0, 1, n)
    bodies = np.array([pose([0.1 * np.sin(6 * s), 0.08 * s, 0.2 * s], [0.05 * s, 0.02, -0.03 * s])
                       for s in t])  # fmt: skip
    res = quad.ik(feet, base=bodies, method="analytic")
    assert res.q.shape == (n, 12) and res.tip_success.shape == (n, 4)
    assert res.success_rate == 1.0
    assert np.abs(quad.fk(res.q, base=bodies)[..., :3, 3] - feet).max() < 1e-12


def test_ik_returns_every_knee_branch_and_per_tip_results(quad):
    Q = sample(quad, 40, 9)
    res = quad.ik(quad.fk(Q)[..., :3, 3], method="analytic")
    assert isinstance(res, kinchain.TreeIKResult)
    assert all(s.shape == (40, 4, 3) for s in res.solutions)
    assert res.message.shape == (40, 4) and res.status.shape == (40, 4)
    assert np.array_equal(res.success, res.tip_success.all(axis=-1))
    for k, tip in enumerate(quad.tips):
        robot, cols = quad.robot_and_columns(tip)
        alone = robot.ik(quad.fk(Q)[:, k, :3, 3], method="analytic")
        assert np.array_equal(res.q[:, cols], alone.q)
        hits = np.isfinite(res.solutions[k]).all(axis=-1)
        assert hits.sum(axis=-1).min() >= 2  # both knees of the in-limit hip branch


def test_ik_of_poses_by_the_numerical_default(quad):
    Q = sample(quad, 5, 10)
    res = quad.ik(quad.fk(Q), weights=[1, 1, 1, 0, 0, 0])
    assert res.success_rate == 1.0
    one = quad.ik(quad.fk(Q[0])[:, :3, 3], method="analytic")
    assert one.success is True and one.q.shape == (12,) and "FR_foot: True" in repr(one)


def test_ik_unreachable_foot_fails_that_tip_only(quad):
    feet = quad.fk(quad.home)[:, :3, 3].copy()
    feet[2, 2] = -1.0  # RR foot 1 m below the trunk: beyond L2 + L3
    res = quad.ik(feet, method="analytic")
    assert res.success is False and res.tip_success.tolist() == [True, True, False, True]
    assert res.message[2] == "target unreachable: beyond the reach of the chain"


# ---------------------------------------------------------------------- errors
@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda t: t.fk(np.zeros(11)), r"q must have shape \(\.\.\., 12\) for this 12-joint"),
        (lambda t: t.fk(np.full(12, np.nan)), r"q must be finite, got nan at index \(0,\)"),
        (lambda t: t.fk(np.zeros(12), base=np.ones((4, 4))), r"base must have an orthonormal"),
        (lambda t: t.fk(np.zeros((3, 12)), base=np.tile(np.eye(4), (2, 1, 1))),
         r"base must be a pose T_world_base \(4, 4\) or a batch .* with the batch shape \(3,\)"),
        (lambda t: t.robot_and_columns("FR"),
         r"unknown tip 'FR' of tree 'quadruped'; tips are \['FR_foot'"),
        (lambda t: t.ik(np.zeros((3, 3))), r"targets must be poses \(\.\.\., 4, 4, 4\) or "
         r"positions \(\.\.\., 4, 3\), one per tip \['FR_foot', .*got shape \(3, 3\)"),
        (lambda t: t.ik(np.full((4, 3), np.nan)), r"targets must be finite"),
        (lambda t: t.ik(np.zeros((4, 3)), method="nope"), r"unknown IK method 'nope'"),
        (lambda t: t.ik(np.zeros((4, 3)), q0=np.zeros(3)), r"q0 must have shape \(\.\.\., 12\)"),
        (lambda t: t.select(["FR_foot", "FR_foot"]), r"tips must be distinct"),
    ],
)  # fmt: skip
def test_errors_name_what_was_received_and_what_is_allowed(quad, call, match):
    with pytest.raises(InputError, match=match):
        call(quad)


def test_load_tree_errors():
    with pytest.raises(UnknownRobotError, match=r"'quadruped' is a built-in tree .*load_tree"):
        kinchain.load("quadruped")
    with pytest.raises(UnknownRobotError, match=r"unknown tree 'quadrupod'.*trees are quadruped"):
        kinchain.load_tree("quadrupod")
    with pytest.raises(InputError, match=r"base_link chooses the base of a URDF tree"):
        kinchain.load_tree("quadruped", base_link="trunk")
    with pytest.raises(InputError, match=r"unknown tip 'foot'.*tips are \['FR_foot'"):
        kinchain.load_tree("quadruped", tips=["foot"])
    assert kinchain.load_tree("quadruped", tips=["RL_foot", "FR_foot"]).dof == 6


def test_chains_that_share_joints_are_solved_stacked_by_auto_and_dls_only():
    path = erd_robots_dir() / QUADRUPEDS["a1"][0]
    every = kinchain.load_tree(path)  # the shoulder links are leaves too, fixed to the hips
    assert "FR_thigh_shoulder" in every.tips and every.dof == 12
    Q = sample(every, 20, 16)
    res = every.ik(every.fk(Q)[..., :3, 3])  # 8 tips, 12 joints: the stacked solve
    assert res.success_rate == 1.0 and res.q.shape == (20, 12)
    assert np.abs(every.fk(res.q)[..., :3, 3] - every.fk(Q)[..., :3, 3]).max() < 1e-6
    msg = r"tips 'FR_thigh_shoulder' and 'FR_foot' .* share the joints \['FR_hip_joint'\]: their"
    with pytest.raises(InputError, match=msg + r" IK is one stacked .* 'auto' or 'dls', not 'an"):
        every.ik(every.fk(every.home)[..., :3, 3], method="analytic")


# ---------------------------------------------------------------------- tree files
LEG_TREE = """
name = "biped"
base = "pelvis"
[units]
angle = "deg"
[[chains]]
tip = "right"
robot = "quadruped_leg"
prefix = "R_"
mount = { xyz = [0, -0.1, 0], rpy = [90, 0, -90] }
lower = [-30, -90, 0]
[[chains]]
tip = "left"
robot = "leg.toml"
prefix = "L_"
"""


def test_tree_file_with_a_local_robot_file(tmp_path):
    (tmp_path / "leg.toml").write_text(
        kinchain.io.loading.builtin_path("quadruped_leg").read_text()
    )
    (tmp_path / "biped.toml").write_text(LEG_TREE)
    tree = kinchain.load_tree(tmp_path / "biped.toml")
    assert tree.tips == ("right", "left") and tree.base_link == "pelvis"
    right, _ = tree.robot_and_columns("right")
    assert np.allclose(np.rad2deg(right.lower), [-30, -90, 0])
    assert np.isclose(np.rad2deg(right.home[1]), 45) and right.name == "biped:right"
    assert right.dh[0].name == "R_hip_abduction" and np.allclose(right.base[:3, 3], [0, -0.1, 0])
    left, cols = tree.robot_and_columns("left")
    assert np.array_equal(left.base, np.eye(4)) and cols.tolist() == [3, 4, 5]


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (("prefix = \"L_\"", "prefix = \"R_\""), r"line 15 chain #2 key 'prefix': joint "
         r"'R_hip_abduction' is also in the chain of 'right'; give the chains prefixes"),
        (("tip = \"left\"", "tip = \"right\""), r"chain #2 key 'tip': duplicate tip 'right'"),
        (("tip = \"left\"", "tip = \"pelvis\""), r"chain #2 key 'tip': a frame of this chain is "
         r"named 'pelvis', as the base is"),
        (("robot = \"leg.toml\"", "robot = \"nope\""), r"chain #2 key 'robot': unknown robot"),
        (("lower = [-30, -90, 0]", "lower = [-30, -90]"),
         r"line 11 chain #1 key 'lower': must be a list of 3 numbers, got \[-30, -90\]"),
        (("lower = [-30, -90, 0]", "lower = [-30, -90, 0]\nhome = [0, 0, -10]"),
         r"chain #1: robot 'biped:right', joint 'R_knee': need lower <= home <= upper"),
        (("mount = {", "mount = { z = 1, "), r"chain #1 key 'mount': must be a table"),
        (("prefix = \"R_\"", "prefx = \"R_\""), r"chain #1 key 'prefx': unknown key"),
        (("base = \"pelvis\"", "joints = []"), r"has \[\[joints\]\]: a serial robot file"),
    ],
)  # fmt: skip
def test_tree_file_errors_name_the_line_chain_and_key(tmp_path, edit, match):
    (tmp_path / "leg.toml").write_text(
        kinchain.io.loading.builtin_path("quadruped_leg").read_text()
    )
    (tmp_path / "biped.toml").write_text(LEG_TREE.replace(*edit))
    with pytest.raises(RobotFileError, match=match):
        kinchain.load_tree(tmp_path / "biped.toml")


# ---------------------------------------------------------------------- URDF trees
@pytest.mark.parametrize("name", list(QUADRUPEDS))
def test_every_urdf_foot_has_a_closed_form_with_all_branches(name):
    tree, _ = urdf_tree(name)
    Q = sample(tree, 300, 11)
    feet = tree.fk(Q)[..., :3, 3]
    res = tree.ik(feet, method="analytic")
    assert res.success_rate == 1.0
    assert all(s.shape == (300, 4, 3) for s in res.solutions)
    assert np.abs(tree.fk(res.q)[..., :3, 3] - feet).max() < 1e-10


@pytest.mark.parametrize("name", list(QUADRUPEDS))
def test_every_foot_fk_and_jacobian_match_pinocchio(name):
    pin = pytest.importorskip("pinocchio")
    tree, path = urdf_tree(name)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    fk_err = jac_err = 0.0
    for q in sample(tree, 20, 12):
        T, J = pinocchio_poses_and_jacobians(
            pin, model, data, tree.joint_names, q, tree.base_link, tree.tips
        )
        fk_err = max(fk_err, np.abs(tree.fk(q) - T).max())
        jac_err = max(jac_err, np.abs(tree.jacobian(q) - J).max())
    assert fk_err < 1e-12 and jac_err < 1e-12, (fk_err, jac_err)


def test_talos_two_arms_load_as_a_tree_sharing_the_torso():
    pin = pytest.importorskip("pinocchio")
    path = erd_robots_dir() / "talos_data/robots/talos_reduced.urdf"
    tips = ["arm_left_7_link", "arm_right_7_link"]
    tree = kinchain.load_tree(path, tips=tips)
    assert tree.dof == 16 and tree.joint_names[:2] == ("torso_1_joint", "torso_2_joint")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = sample(tree, 1, 13)[0]
    T, J = pinocchio_poses_and_jacobians(pin, model, data, tree.joint_names, q, "base_link", tips)
    assert np.abs(tree.fk(q) - T).max() < 1e-12 and np.abs(tree.jacobian(q) - J).max() < 1e-12
    with pytest.raises(InputError, match=r"share the joints \['torso_1_joint', 'torso_2_joint'\]"):
        tree.ik(tree.fk(q), method="pinv")


def talos_arms() -> kinchain.Tree:
    path = erd_robots_dir() / "talos_data/robots/talos_reduced.urdf"
    return kinchain.load_tree(path, tips=["arm_left_7_link", "arm_right_7_link"])


def test_stacked_ik_reaches_both_hands_with_the_shared_torso():
    tree = talos_arms()
    Q = sample(tree, 40, 17)
    T = tree.fk(Q)
    res = tree.ik(T, seed=3)
    assert res.success_rate >= 0.95, res.success_rate
    assert tree.within_limits(res.q).all()
    got = tree.fk(res.q)[res.success]
    pe = np.linalg.norm(got[..., :3, 3] - T[res.success][..., :3, 3], axis=-1)
    assert pe.max() <= 1e-6
    assert np.array_equal(res.tip_success.all(axis=-1), res.success)
    again = tree.ik(T, seed=3)
    assert np.array_equal(again.q, res.q)  # seeded restarts: reproducible
    near = tree.ik(T, np.clip(Q + 0.05, tree.lower, tree.upper), method="dls", max_iter=50)
    assert near.success_rate >= 0.95 and np.median(near.per_tip[0].iterations) <= 10
    one = tree.ik(T[0, :, :3, 3])
    assert one.success is True and one.q.shape == (16,) and one.position_error.shape == (2,)


def test_stacked_ik_options_are_checked_once():
    tree = talos_arms()
    T = tree.fk(tree.home)
    with pytest.raises(
        InputError, match=r"unknown IK option\(s\) \['weights'\] for method 'stacked'"
    ):
        tree.ik(T, weights=[1, 1, 1, 0, 0, 0])
    with pytest.raises(InputError, match=r"q0 must have shape \(16,\) or the targets' batch"):
        tree.ik(np.stack([T, T]), q0=np.zeros((3, 16)))
    with pytest.raises(InputError, match=r"max_iter"):
        tree.ik(T, max_iter=0)


@pytest.mark.parametrize("name", ["a1", "solo12"])
def test_every_frame_is_the_pinocchio_pose_of_the_link_it_is_named_after(name):
    pin = pytest.importorskip("pinocchio")
    path = erd_robots_dir() / QUADRUPEDS[name][0]
    tree = kinchain.load_tree(path)  # every leaf: a1's shoulder links too
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    for q in sample(tree, 5, 14):
        Ts, _ = pinocchio_poses_and_jacobians(
            pin, model, data, tree.joint_names, q, tree.base_link, tree.links
        )
        assert np.abs(tree.frames(q) - Ts).max() < 1e-12


def test_floating_base_broadcasts_like_numpy_and_takes_pose_targets(quad):
    Q = sample(quad, 5, 15).reshape(5, 1, 12)
    bodies = np.array([pose([0.1, 0.2 * i, -0.3], [i, -1.0, 0.4]) for i in range(3)])
    W = quad.fk(Q, base=bodies)
    assert W.shape == (5, 3, 4, 4, 4)
    assert np.allclose(W[2, 1], bodies[1] @ quad.fk(Q[2, 0]))
    assert quad.frames(Q, base=bodies).shape == (5, 3, len(quad.links), 4, 4)
    res = quad.ik(W, base=bodies, weights=[1, 1, 1, 0, 0, 0])  # world poses, body per column
    assert res.q.shape == (5, 3, 12) and res.success_rate == 1.0
    assert np.allclose(quad.fk(res.q, base=bodies)[..., :3, 3], W[..., :3, 3], atol=1e-6)


# ------------------------------------------------------- URDF trees: work bounded up front
def spine_urdf(path: Path, depth: int, tips: int) -> Path:
    """A chain of ``depth`` revolute joints with ``tips - 1`` one-joint leaves off its end."""
    joint = (
        '<joint name="{}" type="revolute"><parent link="{}"/><child link="{}"/><origin '
        'xyz="0 0 0.001"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>'
    )
    links = [f'<link name="l{i}"/>' for i in range(depth + 1)]
    joints = [joint.format(f"j{i}", f"l{i}", f"l{i + 1}") for i in range(depth)]
    for t in range(tips - 1):
        links.append(f'<link name="t{t}"/>')
        joints.append(joint.format(f"tj{t}", f"l{depth - 1 - t % depth}", f"t{t}"))
    path.write_text('<robot name="spine">' + "\n".join(links + joints) + "</robot>")
    return path


def test_each_urdf_joint_is_parsed_once_however_many_chains_share_it(tmp_path, monkeypatch):
    from kinchain.io import urdf

    made = []
    original = urdf._Reader._joint

    def spy(reader, j, R):
        made.append(j.name)
        return original(reader, j, R)

    monkeypatch.setattr(urdf._Reader, "_joint", spy)
    tree = kinchain.load_tree(spine_urdf(tmp_path / "s.urdf", 300, 40))
    assert len(tree.tips) == 40 and sum(r.dof for r in tree.robots) > 40 * 280
    assert sorted(made) == sorted(set(made)) and len(made) == 300 + 39  # each joint once


@pytest.mark.parametrize(
    ("depth", "tips", "match"),
    [(3, 40_000, r"40,000 leaf links below 'l0' reached through a moving joint; a tree has at "
      r"most 256 tips"),
     (4_000, 256, r"the chains of the 256 tips below 'l0' hold [\d,]+ joints in all \(up to "
      r"4,000 deep\); a tree compiles each tip's chain, at most 100,000 joints")],
)  # fmt: skip
def test_a_urdf_tree_too_large_to_compile_is_refused_before_any_chain_is(
    tmp_path, monkeypatch, depth, tips, match
):
    from kinchain.io import urdf

    def never(*args):
        raise AssertionError("a chain was compiled before the refusal")

    monkeypatch.setattr(urdf, "compile_chain", never)
    with pytest.raises(RobotFileError, match=match):
        kinchain.load_tree(spine_urdf(tmp_path / "s.urdf", depth, tips))
