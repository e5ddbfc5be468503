"""``kinchain ik --arm-angle PSI`` and ``--lock-joint K=VALUE`` (7R arms), run in-process
through ``kinchain.cli.main``: every branch printed, each reproducing the target, the
generating configuration among them; errors on other robots and malformed values."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from kinchain.ik import arm_angle
from test_cli import assert_error, run, run_json

Q = np.array([0.4, -0.6, 0.3, 1.2, -0.5, 0.8, 0.2])


def _pose_args(robot, q):
    T = robot.fk(q)
    return ["--position", *T[:3, 3], "--matrix", *T[:3, :3].ravel()]


def _check(robot, d, q, deg=False):
    """Every reachable branch's FK is the target's; q is one of them."""
    T = robot.fk(q)
    assert d["method"] == "analytic" and d["success"] is True and len(d["solutions"]) == 8
    qs = np.array([s["q"] for s in d["solutions"] if s["reachable"]], dtype=float)
    qs = np.deg2rad(qs) if deg else qs
    assert len(qs) == 8 and np.abs(robot.fk(qs) - T).max() <= 1e-10
    assert np.abs(np.angle(np.exp(1j * (qs - q)))).max(axis=-1).min() <= 1e-9
    assert robot.within_limits(np.deg2rad(d["q"]) if deg else d["q"])


@pytest.mark.parametrize("name", ["minibot7r", "iiwa14"])
def test_arm_angle_prints_every_branch(capsys, name):
    robot = kinchain.load(name)
    psi = float(arm_angle(robot, Q))
    d = run_json(capsys, "ik", name, *_pose_args(robot, Q), "--arm-angle", psi)
    _check(robot, d, Q)
    deg = run_json(capsys, "ik", name, *_pose_args(robot, Q), "--arm-angle", np.rad2deg(psi),
                   "--deg")  # fmt: skip
    _check(robot, deg, Q, deg=True)
    code, out, _ = run(capsys, "ik", name, *_pose_args(robot, Q), "--arm-angle", psi)
    assert code == 0 and "method analytic" in out
    assert all(f"branch {k}:" in out for k in range(1, 9)) and "the answer above" in out


def test_lock_joint_by_number_and_by_name(capsys):
    robot = kinchain.load("minibot7r")
    for key in ("1", robot.joint_names[0]):
        d = run_json(capsys, "ik", "minibot7r", *_pose_args(robot, Q), "--lock-joint",
                     f"{key}={Q[0]}")  # fmt: skip
        _check(robot, d, Q)
        assert all(s["q"][0] == pytest.approx(Q[0], abs=1e-15) for s in d["solutions"])
    d = run_json(capsys, "ik", "minibot7r", *_pose_args(robot, Q), "--lock-joint",
                 f"6={np.rad2deg(Q[5])}", "--deg")  # fmt: skip
    _check(robot, d, Q, deg=True)


def test_panda_locks_its_last_joint(capsys):
    robot = kinchain.load("panda")
    qp = np.array([0.2, -0.5, 0.3, -2.0, 0.4, 1.6, 0.7])
    d = run_json(capsys, "ik", "panda", *_pose_args(robot, qp), "--lock-joint", f"7={qp[6]}")
    _check(robot, d, qp)


def test_an_unreachable_target_fails_with_exit_1(capsys):
    far = ["--position", "3", "0", "0.5", "--rpy", "0", "0", "0"]
    code, out, err = run(capsys, "ik", "iiwa14", *far, "--arm-angle", "0")
    assert code == 1 and "unreachable" in out and "did not succeed" in err


@pytest.mark.parametrize(
    "argv, match",
    [
        (["ur5", "--arm-angle", "0.3"], "--arm-angle is the redundancy parameter of a 7-joint"),
        (["planar2r", "--lock-joint", "1=0.3"], "robot 'planar2r' has 2 joints"),
        (["panda", "--arm-angle", "0.3"], "robot 'panda' has no arm angle"),
        (["minibot7r", "--arm-angle", "0.3", "--method", "dls"], "--arm-angle lists"),
        (["minibot7r", "--arm-angle", "400"], "beyond 2 pi rad: degrees? add --deg"),
        (["minibot7r", "--arm-angle", "nan"], "finite"),
        (["minibot7r", "--lock-joint", "0.3"], "--lock-joint takes K=VALUE"),
        (["minibot7r", "--lock-joint", "9=0.3"], "has no joint '9'"),
        (["minibot7r", "--lock-joint", "2=abc"], "'abc' is not a number"),
        (["minibot7r", "--lock-joint", "4=0.3"], "still moves"),  # the elbow
        (["minibot7r", "--arm-angle", "0", "--lock-joint", "1=0"], "not allowed with"),
    ],
)
def test_bad_redundancy_options_exit_2_with_one_line(capsys, argv, match):
    robot = kinchain.load(argv[0])
    pose = _pose_args(robot, np.zeros(robot.dof) + 0.1)
    assert_error(capsys, "ik", argv[0], *pose, *argv[1:], match=match)


def test_input_files_take_no_redundancy(capsys, tmp_path):
    robot = kinchain.load("minibot7r")
    path = tmp_path / "T.npy"
    np.save(path, robot.fk(Q[None]))
    assert_error(capsys, "ik", "minibot7r", "--input", path, "--arm-angle", "0",
                 match="--input takes no --arm-angle")  # fmt: skip


@pytest.mark.parametrize(
    "flags",
    [
        ["--lock-joint", "7=0.1", "--lock-joint", "3=0.2"],
        ["--arm-angle", "0.1", "--arm-angle", "0.2"],
    ],
)
def test_a_redundancy_option_given_twice_is_refused_naming_both_values(flags, capsys):
    robot = kinchain.load("minibot7r")
    pose = _pose_args(robot, np.zeros(robot.dof) + 0.1)
    line = assert_error(capsys, "ik", "minibot7r", *pose, *flags, match=f"{flags[0]} given twice")
    assert flags[1] in line and flags[3] in line  # the first value was dropped without a word
