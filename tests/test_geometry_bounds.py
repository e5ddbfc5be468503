"""Geometry whose poses would overflow is refused at load, by every route (DH rows, TOML,
URDF, Robot, with_base/with_tool), with an error naming the value and the bound; within the
bound every pose and Jacobian is finite and nothing but kinchain's messages reaches stderr."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import kinchain
from kinchain import DHRow, InputError, Robot, RobotFileError
from kinchain.chain import MAX_REACH, Joint

RULE = r"must add up to at most 1e\+100 m, so that every pose stays finite"
SRC = Path(__file__).resolve().parents[1] / "src"


def rows(a: float = 0.5, d: float = 0.0, kind: str = "revolute", upper: float = 1.0):
    return [
        DHRow("j1", "revolute", 0.3, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0),
        DHRow("j2", kind, a, 0.0, d, 0.0, -1.0, upper, 0.0),  # type: ignore[arg-type]
    ]


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"a": 1e308}, r"DH row 1 \('j2'\): a = 1e\+308 m; the lengths"),
        ({"d": -1e200}, r"DH row 1 \('j2'\): d = -1e\+200 m; the lengths"),
        ({"kind": "prismatic", "upper": 1e300}, r"DH row 1 \('j2'\): upper = 1e\+300 m"),
    ],
    ids=["a", "d", "prismatic limit"],
)
def test_from_dh_refuses_lengths_beyond_the_bound(kw, match):
    with pytest.raises(InputError, match=match + ".*" + RULE):
        Robot.from_dh(rows(**kw))


def test_lengths_that_add_up_beyond_the_bound_are_refused_at_the_row_that_passes_it():
    many = [DHRow(f"j{i}", "revolute", 0.3 * MAX_REACH, 0.0, 0.0, 0.0, -1, 1, 0) for i in range(5)]
    with pytest.raises(InputError, match=r"DH row 3 \('j3'\): a = 3e\+99 m"):
        Robot.from_dh(many)


def test_unlimited_prismatic_joint_and_lengths_at_the_bound_give_finite_poses():
    robot = Robot.from_dh(rows(a=MAX_REACH - 0.3, kind="prismatic", upper=np.inf))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isfinite(robot.fk(robot.home)).all()
        assert np.isfinite(robot.jacobian(robot.home)).all()
        assert np.isfinite(np.linalg.svd(robot.jacobian(robot.home), compute_uv=False)).all()


def test_base_and_tool_beyond_the_bound_are_refused():
    far = np.eye(4)
    far[0, 3] = 1e308
    with pytest.raises(InputError, match=r"robot 'robot': the base translates by 1e\+308 m; "):
        Robot.from_dh(rows(), base=far)
    with pytest.raises(InputError, match=r"robot 'robot': the tool translates by 1e\+308 m; "):
        Robot.from_dh(rows()).with_tool(far)


def test_robot_refuses_joint_transforms_that_are_not_rigid_or_too_long():
    eye = np.eye(4)
    with pytest.raises(InputError, match=r"joint 0 \('j'\): pre must have an orthonormal"):
        Robot("r", (Joint("j", "revolute", 1e200 * eye, eye, 0.0, -1, 1, 0),), eye, eye)
    far = eye.copy()
    far[2, 3] = 1e101
    with pytest.raises(InputError, match=r"joint 0 \('j'\): its post transform translates by"):
        Robot("r", (Joint("j", "revolute", eye, far, 0.0, -1, 1, 0),), eye, eye)


TOML = """\
name = "big"
description = ""
source = ""
convention = "standard"
[units]
length = "m"
angle = "rad"
[[joints]]
name = "j1"
type = "revolute"
a = A
alpha = 0
d = 0
theta = 0
lower = -1
upper = 1
home = 0
"""


def test_toml_file_beyond_the_bound_is_refused_with_its_line(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text(TOML.replace("A", "1e308"))
    with pytest.raises(RobotFileError, match=r"big\.toml, line 11 joint #1 key 'a': 1e\+308 is"):
        kinchain.load(path)
    path.write_text(TOML.replace("A", "1") + "[tool]\nxyz = [0, 0, 1e308]\n")
    with pytest.raises(RobotFileError, match=r"big\.toml: robot 'big': the tool translates by"):
        kinchain.load(path)


URDF = """\
<robot name="big">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="fix" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="XYZ"/></joint>
  <joint name="slide" type="prismatic"><parent link="b"/><child link="c"/>
    <limit lower="0" upper="UPPER"/></joint>
</robot>
"""


@pytest.mark.parametrize(
    "xyz, upper, match",
    [
        ("1e308 1e308 0", "1", r"line 3, joint 'fix': <origin xyz> reaches 1e\+308 m"),
        ("1 0 0", "1e300", r"line 5, joint 'slide': <limit> reaches 1e\+300 m"),
    ],
    ids=["fixed origin", "prismatic limit"],
)
def test_urdf_beyond_the_bound_is_refused_with_its_line(tmp_path, xyz, upper, match):
    path = tmp_path / "big.urdf"
    path.write_text(URDF.replace("XYZ", xyz).replace("UPPER", upper))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow in the products of the fixed joints
        with pytest.raises(RobotFileError, match=match + ".*" + RULE):
            kinchain.load(path)


def test_cli_jacobian_of_a_file_beyond_the_bound_prints_one_line(tmp_path):
    path = tmp_path / "big.toml"
    path.write_text(TOML.replace("A", "1e308"))
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    cmd = [sys.executable, "-m", "kinchain", "jacobian", str(path), "0"]
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=60)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("kinchain: error: ")
    assert "1e+308" in done.stderr and "Warning" not in done.stderr
