"""URDF import: FK and Jacobians against an independent reference and against Pinocchio on
the URDFs of example-robot-data, chain selection, load() and every reader error."""

from __future__ import annotations

import importlib.metadata
import math
from pathlib import Path

import numpy as np
import pytest

import kinchain
from conftest import numeric_jacobian, rodrigues, rpy_matrix, transform
from kinchain.io.urdf import read_urdf

DATA = Path(__file__).parent / "data"
ARM = DATA / "arm.urdf"
TREE = DATA / "tree.urdf"

# tests/data/arm.urdf written out by hand: (child link, type, origin xyz, origin rpy, axis)
ARM_JOINTS = [
    ("base", "fixed", (0.1, -0.2, 0.05), (0, 0, 0.3), None),
    ("l1", "revolute", (0, 0, 0.3), (0.1, 0, 0), (0, 1, 0)),
    ("l1b", "fixed", (0.05, 0, 0.1), (0, 0.4, 0), None),
    ("l2", "revolute", (0.2, 0.01, 0), (0.2, -0.3, 0.5), (-1, 0, 0)),
    ("l3", "prismatic", (0, 0.1, 0.2), (0, 0, -0.7), (1, 1, 1)),
    ("l4", "revolute", (0.03, 0, 0.15), (3.0, 0.2, -1.2), (0, 0, -1)),
    ("l5", "continuous", (0, -0.08, 0.1), (-0.5, 1.1, 0.25), (0.3, -0.5, 0.8)),
    ("l6", "revolute", (0.12, 0, 0), (0, 0, 0), (1, 0, 0)),
    ("l7", "revolute", (0, 0, 0), (0, -0.6, 0), (0, 0, 1)),
    ("tool", "fixed", (0, 0, 0.12), (0, math.pi / 2, 0), None),
]


# ---------------------------------------------------------------------- independent reference
def reference_links(q: np.ndarray) -> dict[str, np.ndarray]:
    """Pose of every link of arm.urdf in the world link: origin then axis-angle motion."""
    T, poses, i = np.eye(4), {"world": np.eye(4)}, 0
    for child, kind, xyz, rpy, axis in ARM_JOINTS:
        T = T @ transform(rpy_matrix(rpy), xyz)
        if kind in ("revolute", "continuous"):
            T = T @ transform(rodrigues(axis, q[i]))
        elif kind == "prismatic":
            T = T @ transform(p=q[i] * np.asarray(axis) / np.linalg.norm(axis))
        i += kind != "fixed"
        poses[child] = T
    return poses


def sample(robot: kinchain.Robot, n: int, rng: np.random.Generator) -> np.ndarray:
    """Configurations within the limits; unlimited (continuous) joints in [-2 pi, 2 pi]."""
    lo = np.maximum(robot.lower, -2 * np.pi)
    hi = np.minimum(robot.upper, 2 * np.pi)
    return rng.uniform(lo, hi, size=(n, robot.dof))


# ---------------------------------------------------------------------- the hand-written arm
def test_arm_metadata_limits_and_home():
    robot = read_urdf(ARM)
    assert robot.name == "test_arm"
    assert robot.joint_names == ("j1", "j2", "j3", "j4", "j5", "j6", "j7")
    assert robot.joint_kinds == ("revolute",) * 2 + ("prismatic",) + ("revolute",) * 4
    assert robot.description == "URDF chain world -> tool"
    assert robot.source == str(ARM) and robot.convention == "urdf" and robot.dh is None
    np.testing.assert_array_equal(robot.lower, [-2, -1.5, 0.05, -3, -np.inf, -2.5, -1])
    np.testing.assert_array_equal(robot.upper, [2, 1.5, 0.4, 3, np.inf, -0.5, 1])
    np.testing.assert_array_equal(robot.home, [0, 0, 0.05, 0, 0, -0.5, 0])  # 0 clipped
    np.testing.assert_array_equal(robot.tool, np.eye(4))


def test_arm_fk_matches_independent_reference():
    robot = read_urdf(ARM)
    Q = sample(robot, 100, np.random.default_rng(0))
    worst = max(np.abs(robot.fk(q) - reference_links(q)["tool"]).max() for q in Q)
    assert worst < 1e-12
    batch = np.stack([reference_links(q)["tool"] for q in Q])
    np.testing.assert_allclose(robot.fk(Q), batch, rtol=0, atol=1e-12)


def test_arm_frames_are_base_link_then_the_parent_links_of_the_next_joints():
    robot = read_urdf(ARM)
    names = ["l1b", "l2", "l3", "l4", "l5", "l6", "tool"]  # frames 1..7
    for q in sample(robot, 10, np.random.default_rng(1)):
        ref = reference_links(q)
        frames = robot.frames(q)
        np.testing.assert_array_equal(frames[0], np.eye(4))  # base_link itself
        for i, link in enumerate(names, start=1):
            np.testing.assert_allclose(frames[i], ref[link], rtol=0, atol=1e-12)
    # the fixed joints before the first moving one stay in the chain when the base moves
    moved = robot.with_base(np.eye(4))
    np.testing.assert_allclose(moved.fk(robot.home), robot.fk(robot.home), atol=1e-15)


def test_arm_jacobian_matches_finite_differences():
    robot = read_urdf(ARM)
    for q in sample(robot, 20, np.random.default_rng(2)):
        assert np.abs(robot.jacobian(q) - numeric_jacobian(robot.fk, q)).max() < 1e-8


URDF_HEAD = '<?xml version="1.0"?>\n<robot name="bad">\n'


def write(tmp_path: Path, body: str, name: str = "bad.urdf") -> Path:
    path = tmp_path / name
    path.write_text(URDF_HEAD + body + "</robot>\n")
    return path


def one_joint(kind: str = "revolute", inner: str = "", limit: bool = True) -> str:
    lim = '    <limit lower="-1" upper="1" effort="1" velocity="1"/>\n' if limit else ""
    return (
        '  <link name="a"/>\n  <link name="b"/>\n'
        f'  <joint name="j" type="{kind}">\n'
        '    <parent link="a"/>\n    <child link="b"/>\n'
        f"{lim}{inner}  </joint>\n"
    )


@pytest.mark.parametrize(
    "axis",
    [(0, 0, 1), (0, 0, -1), (0, 0, 3.5), (1e-9, 0, 1), (1e-9, -1e-9, -1), (0, 1e-13, -1),
     (1, 0, 0), (0, -1, 0), (0.3, -0.5, -0.8), (1, 1, 1e-17), (-2, 0.1, 0)],
)  # fmt: skip
def test_any_axis_is_aligned_with_local_z(tmp_path, axis):
    xyz = " ".join(repr(float(a)) for a in axis)
    robot = read_urdf(write(tmp_path, one_joint(inner=f'    <axis xyz="{xyz}"/>\n')))
    j = robot.joints[0]
    u = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    R = j.pre[:3, :3]
    np.testing.assert_allclose(R @ R.T, np.eye(3), rtol=0, atol=1e-15)
    assert np.linalg.det(R) > 0
    np.testing.assert_allclose(R[:, 2], u, rtol=0, atol=1e-15)
    np.testing.assert_allclose(j.pre @ j.post, np.eye(4), rtol=0, atol=1e-15)
    for q in (-0.7, 0.3, 1.0):
        np.testing.assert_allclose(robot.fk([q])[:3, :3], rodrigues(u, q), rtol=0, atol=1e-15)


# ---------------------------------------------------------------------- chain selection, load()
def test_tree_chains_between_chosen_links():
    robot = read_urdf(TREE, tip_link="foot_l")
    assert robot.joint_names == ("hip_l_joint", "knee_l_joint")
    assert robot.description == "URDF chain torso -> foot_l"
    leg = read_urdf(TREE, base_link="hip_r", tip_link="foot_r")
    assert leg.joint_names == ("knee_r_joint",)
    np.testing.assert_allclose(leg.fk([0.0])[:3, 3], [0, 0, -0.6], atol=1e-15)  # fixed ankle
    q = 0.4  # about y: the foot swings towards -x
    np.testing.assert_allclose(leg.fk([q])[:3, 3], [-0.3 * np.sin(q), 0, -0.3 - 0.3 * np.cos(q)])


def test_load_reads_urdf_paths_and_passes_the_links():
    robot = kinchain.load(str(ARM))
    q = sample(robot, 1, np.random.default_rng(3))[0]
    np.testing.assert_allclose(robot.fk(q), reference_links(q)["tool"], rtol=0, atol=1e-12)
    leg = kinchain.load(TREE, base_link="hip_r", tip_link="foot_r")
    assert leg.joint_names == ("knee_r_joint",)
    with pytest.raises(kinchain.InputError, match=r"only base_link and tip_link, not \['L1'\]"):
        kinchain.load(TREE, tip_link="foot_l", L1=0.1)


# ---------------------------------------------------------------------- errors
def fails(path: Path, match: str, **kw: str) -> str:
    with pytest.raises(kinchain.RobotFileError, match=match) as info:
        read_urdf(path, **kw)
    assert str(info.value).startswith(str(path))
    return str(info.value)


def test_error_malformed_xml_gives_line_and_column(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    fails(path, r"broken.urdf, line 3, column 3: malformed XML: mismatched tag$")


def test_error_root_is_not_robot(tmp_path):
    path = tmp_path / "model.urdf"
    path.write_text('<model name="x"><link name="a"/></model>')
    fails(path, r"root element is <model>; a URDF needs <robot>")


def test_error_unknown_joint_type_names_joint_and_line(tmp_path):
    fails(write(tmp_path, one_joint("hinge")), r"line 5, joint 'j': unknown type 'hinge'; URDF")


def test_error_unknown_link(tmp_path):
    body = one_joint().replace('<child link="b"/>', '<child link="nope"/>')
    fails(write(tmp_path, body), r"line 5, joint 'j': references unknown link 'nope'; links: a, b$")


def test_error_missing_parent_or_child(tmp_path):
    body = one_joint().replace('<child link="b"/>', "")
    fails(write(tmp_path, body), r"joint 'j': needs <parent link=")


def test_error_two_parents(tmp_path):
    body = one_joint() + (
        '  <link name="c"/>\n  <joint name="j2" type="fixed">\n'
        '    <parent link="c"/>\n    <child link="b"/>\n  </joint>\n'
    )
    fails(write(tmp_path, body), r"line 11, joint 'j2': link 'b' has two parents \(joints 'j'")


def test_error_loop(tmp_path):
    body = one_joint() + "".join(
        f'  <link name="{c}"/>\n  <joint name="{n}" type="fixed">\n'
        f'    <parent link="{p}"/>\n    <child link="{c}"/>\n  </joint>\n'
        for n, p, c in (("jc", "d", "c"), ("jd", "c", "d"))
    )
    fails(write(tmp_path, body), r"joint '(jc|jd)': closes a loop through links \['[cd]', '[cd]'\]")


def test_error_duplicate_names(tmp_path):
    fails(write(tmp_path, one_joint() + '  <link name="a"/>\n'), r"link 'a': declared twice")
    body = one_joint() + one_joint().replace('<link name="a"/>\n  <link name="b"/>\n', "")
    fails(write(tmp_path, body), r"line 10, joint 'j': declared twice")


def test_error_several_roots_without_base(tmp_path):
    fails(write(tmp_path, one_joint() + '  <link name="z"/>\n'), r"several root links \['a', 'z'\]")


def test_error_branching_tree_lists_the_leaves():
    fails(TREE, r"branches at link 'torso' into the leaf links \['camera', 'foot_l', 'foot_r'\]")


def _hand(tmp_path: Path) -> Path:
    """a -> b -> hand, and the hand carries two fingers (as a Panda URDF does)."""
    joints = [("j1", "revolute", "a", "b"), ("j2", "revolute", "b", "hand")]
    joints += [("f1", "prismatic", "hand", "finger1"), ("f2", "prismatic", "hand", "finger2")]
    links = "".join(f'  <link name="{n}"/>\n' for n in ("a", "b", "hand", "finger1", "finger2"))
    body = "".join(
        f'  <joint name="{n}" type="{k}"><parent link="{p}"/><child link="{c}"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
        for n, k, p, c in joints
    )
    return write(tmp_path, links + body, "hand.urdf")


def test_error_branching_names_the_link_where_the_tree_forks(tmp_path):
    msg = fails(_hand(tmp_path), r"branches at link 'hand' into the leaf links")
    assert "['finger1', 'finger2']" in msg and "tip_link" in msg
    assert read_urdf(_hand(tmp_path), tip_link="finger2").dof == 3


def test_error_unknown_base_or_tip_lists_links():
    fails(TREE, r"base_link 'pelvis' is not a link .*; links: camera, foot_l,", base_link="pelvis")
    fails(TREE, r"tip_link 'hand' is not a link .*; links: camera, foot_l, ", tip_link="hand")


def test_error_tip_not_below_base():
    msg = r"tip_link 'foot_r' is not a descendant of base_link 'hip_l'"
    fails(TREE, msg, base_link="hip_l", tip_link="foot_r")


def test_error_chain_without_moving_joint():
    fails(TREE, r"chain 'torso' -> 'camera' has no moving joint", tip_link="camera")
    fails(
        TREE, r"chain 'hip_l' -> 'hip_l' has no moving joint", base_link="hip_l", tip_link="hip_l"
    )


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_error_floating_and_planar(tmp_path, kind):
    msg = rf"line 5, joint 'j': type '{kind}' is not supported; only serial chains of revolute/"
    fails(write(tmp_path, one_joint(kind)), msg)


def test_error_mimic(tmp_path):
    body = one_joint(inner='    <mimic joint="other"/>\n')
    fails(write(tmp_path, body), r"line 5, joint 'j': mimic joints are not supported")


@pytest.mark.parametrize("kind", ["revolute", "prismatic"])
def test_error_missing_limit(tmp_path, kind):
    fails(
        write(tmp_path, one_joint(kind, limit=False)), rf"line 5, joint 'j': a {kind} joint needs"
    )


def test_continuous_needs_no_limit_and_limit_defaults_follow_the_spec(tmp_path):
    robot = read_urdf(write(tmp_path, one_joint("continuous", limit=False)))
    assert robot.lower[0] == -np.inf and robot.upper[0] == np.inf and robot.home[0] == 0
    body = one_joint(limit=False, inner='    <limit upper="0.5" effort="1" velocity="1"/>\n')
    robot = read_urdf(write(tmp_path, body))  # URDF: a missing lower is 0
    assert (robot.lower[0], robot.upper[0]) == (0.0, 0.5)


def test_error_bad_limits_and_vectors(tmp_path):
    lim = '<limit lower="-1" upper="1"'
    fails(write(tmp_path, one_joint().replace(lim, '<limit lower="1" upper="-1"')), "above upper")
    fails(write(tmp_path, one_joint().replace(lim, '<limit lower="x" upper="1"')), 'lower="x"')
    body = one_joint(inner='    <origin xyz="1 2"/>\n')
    fails(write(tmp_path, body), r'line 5, joint \'j\': <origin xyz="1 2"> must be 3 finite')
    body = one_joint(inner='    <origin rpy="0 nan 0"/>\n')
    fails(write(tmp_path, body), r'<origin rpy="0 nan 0"> must be 3 finite numbers')


def test_error_zero_axis(tmp_path):
    body = one_joint(inner='    <axis xyz="0 0 0"/>\n')
    fails(write(tmp_path, body), r"line 5, joint 'j': <axis xyz> is the zero vector")


def test_error_line_skips_comments_and_transmissions(tmp_path):
    body = (
        '  <!-- <joint name="j" type="revolute"> -->\n'
        '  <transmission name="t">\n    <joint name="j"/>\n  </transmission>\n'
        + one_joint(limit=False)
    )
    fails(write(tmp_path, body), r"bad.urdf, line 9, joint 'j': a revolute joint needs <limit")


def test_link_arguments_must_be_names():
    with pytest.raises(kinchain.InputError, match="tip_link must be a link name"):
        read_urdf(TREE, tip_link=3)  # type: ignore[arg-type]


def test_error_unreadable_file(tmp_path):
    fails(tmp_path / "missing.urdf", r"missing.urdf: cannot read URDF file")


def test_joints_off_the_chain_are_not_compiled(tmp_path):
    body = one_joint() + (
        '  <link name="c"/>\n  <joint name="side" type="floating">\n'
        '    <parent link="a"/>\n    <child link="c"/>\n    <mimic joint="j"/>\n  </joint>\n'
    )
    assert read_urdf(write(tmp_path, body), tip_link="b").joint_names == ("j",)


# ---------------------------------------------------------------------- Pinocchio
def erd_robots_dir() -> Path:
    """The robots/ folder of example-robot-data (data-only wheels have no Python module)."""
    try:
        import example_robot_data as erd  # older releases: a Python loader

        return Path(erd.getModelPath("panda_description/urdf/panda.urdf"))
    except (ImportError, AttributeError, OSError):
        pass
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    for rel in ("cmeel.prefix/share/example-robot-data/robots", "share/example-robot-data/robots"):
        folder = Path(str(dist.locate_file(rel)))
        if folder.is_dir():
            return folder
    pytest.skip("example-robot-data is installed but its robots/ folder was not found")


def test_builtin_ur5_is_ur5_robot_urdf_turned_180_degrees_about_z(tmp_path):
    """ur5.toml's base frame is UR's, the URDF's `base` link: base_link is Rz(pi) from it."""
    urdf = erd_robots_dir() / "ur_description/urdf/ur5_robot.urdf"
    ur5 = kinchain.load("ur5")
    Q = np.random.default_rng(21).uniform(ur5.lower, ur5.upper, (20, 6))
    Rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])
    erd = kinchain.load(urdf, base_link="base_link", tip_link="tool0")
    np.testing.assert_allclose(erd.fk(Q), Rz_pi @ ur5.fk(Q), rtol=0, atol=5e-11)
    # the file writes pi/2 as 1.57079632679; with pi in full the two agree to round-off
    text = urdf.read_text().replace("1.57079632679", repr(np.pi / 2))
    full = tmp_path / "ur5_full_pi.urdf"
    full.write_text(text.replace("3.14159265359", repr(np.pi)))
    exact = kinchain.load(full, base_link="base_link", tip_link="tool0")
    np.testing.assert_allclose(exact.fk(Q), Rz_pi @ ur5.fk(Q), rtol=0, atol=1e-12)
    assert not np.allclose(exact.fk(Q), ur5.fk(Q), atol=1e-3)  # they do differ
    assert "180 deg about z" in ur5.description


# (file, base_link, tip_link, whether they are passed or left to the defaults)
PIN_CASES = [
    ("panda_description/urdf/panda.urdf", "panda_link0", "panda_link8", True),
    ("panda_description/urdf/panda.urdf", "panda_link0", "panda_hand_tcp", True),
    ("ur_description/urdf/ur5_robot.urdf", "base_link", "tool0", True),
    ("ur_description/urdf/ur5_robot.urdf", "world", "ee_link", True),
    ("ur_description/urdf/ur10_robot.urdf", "base_link", "tool0", True),
    ("xarm_description/urdf/xarm7.urdf", "world", "link_eef", False),
    ("z1_description/urdf/z1.urdf", "world", "gripperMover", False),
    ("so_arm_description/urdf/so100.urdf", "base", "jaw", False),
    ("talos_data/robots/talos_left_arm.urdf", "arm_left_1_link", "arm_left_7_link", True),
    ("kinova_description/robots/kinova.urdf", "base", "j2s6s200_end_effector", True),
]


def pinocchio_poses_and_jacobians(pin, model, data, joint_names, q, base, tips):
    """T_base_tip (len(tips), 4, 4) of every tip and its [v; omega] Jacobian in the base
    frame (len(tips), 6, len(joint_names)), columns in the order of joint_names, from
    Pinocchio."""
    qp = pin.neutral(model)
    cols = []
    for name, value in zip(joint_names, q, strict=True):
        jm = model.joints[model.getJointId(name)]
        if jm.nq == 2:  # continuous joint: (cos, sin)
            qp[jm.idx_q : jm.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            qp[jm.idx_q] = value
        cols.append(jm.idx_v)
    pin.framesForwardKinematics(model, data, qp)
    Tb = data.oMf[model.getFrameId(base, pin.BODY)].homogeneous
    Rb = Tb[:3, :3]
    Ts, Js = [], []
    for tip in tips:
        ft = model.getFrameId(tip, pin.BODY)
        J = pin.computeFrameJacobian(model, data, qp, ft, pin.LOCAL_WORLD_ALIGNED)[:, cols]
        Ts.append(np.linalg.inv(Tb) @ data.oMf[ft].homogeneous)
        Js.append(np.vstack([Rb.T @ J[:3], Rb.T @ J[3:]]))
    return np.array(Ts), np.array(Js)


@pytest.mark.parametrize("case", PIN_CASES, ids=lambda c: f"{Path(c[0]).stem}-{c[2]}")
def test_fk_and_jacobian_match_pinocchio(case):
    pin = pytest.importorskip("pinocchio")
    rel, base, tip, explicit = case
    path = erd_robots_dir() / rel
    robot = read_urdf(path, base, tip) if explicit else read_urdf(path)
    assert robot.description == f"URDF chain {base} -> {tip}"
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    rng = np.random.default_rng(sum(map(ord, rel + str(tip))))
    Q = sample(robot, 50, rng)
    Q = np.where(np.isinf(robot.upper), rng.uniform(-np.pi, np.pi, Q.shape), Q)
    fk_err = jac_err = 0.0
    for q in Q:
        Ts, Js = pinocchio_poses_and_jacobians(pin, model, data, robot.joint_names, q, base, [tip])
        T, J = Ts[0], Js[0]
        fk_err = max(fk_err, np.abs(robot.fk(q) - T).max())
        jac_err = max(jac_err, np.abs(robot.jacobian(q) - J).max())
    assert fk_err < 1e-10 and jac_err < 1e-10, (fk_err, jac_err)


def test_kinova_case_exercises_continuous_joints():
    rel, base, tip, _ = PIN_CASES[-1]
    robot = read_urdf(erd_robots_dir() / rel, base, tip)
    assert np.isinf(robot.upper).sum() == 3 and np.isinf(robot.lower).sum() == 3
