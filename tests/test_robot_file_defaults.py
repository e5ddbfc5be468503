"""A robot file asks only for what the kinematics needs: ``convention`` and each row's
``type``, ``a``, ``alpha``, ``d``, ``theta``; everything else has a documented default."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import kinchain

MINIMAL = """convention = "standard"

[[joints]]
type = "revolute"
a = 0.5
alpha = 0
d = 0
theta = 0

[[joints]]
type = "revolute"
a = 0.4
alpha = 0
d = 0
theta = 0
"""


def write(tmp_path: Path, text: str, name: str = "my_arm.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_minimal_file_loads_with_defaults(tmp_path):
    robot = kinchain.load(write(tmp_path, MINIMAL))
    assert robot.name == "my_arm"  # the file's stem
    assert robot.description == "" and robot.source == ""
    assert robot.joint_names == ("joint1", "joint2")
    assert np.all(np.isinf(robot.lower)) and np.all(np.isinf(robot.upper))
    np.testing.assert_array_equal(robot.home, [0.0, 0.0])
    # units default to m and rad: the arm stretched out reaches 0.9 m
    np.testing.assert_allclose(robot.fk(robot.home)[:3, 3], [0.9, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(robot.fk([math.pi / 2, 0])[:3, 3], [0, 0.9, 0], atol=1e-15)


def test_units_default_per_key(tmp_path):
    mm = MINIMAL.replace('"standard"\n', '"standard"\n[units]\nlength = "mm"\n', 1)
    robot = kinchain.load(write(tmp_path, mm.replace("0.5", "500").replace("0.4", "400")))
    np.testing.assert_allclose(robot.fk(robot.home)[0, 3], 0.9)
    np.testing.assert_allclose(robot.fk([1.0, 0.0])[1, 3], 0.9 * math.sin(1.0))  # rad


@pytest.mark.parametrize(
    "limits, home",
    [
        ("lower = -1\nupper = 2\n", 0.0),  # 0 within the limits
        ("lower = 0.5\nupper = 1.5\n", 1.0),  # 0 outside: the middle
        ("lower = -3\nupper = -1\n", -2.0),
        ("lower = 0.25\n", 0.25),  # one finite limit: the one nearest to 0
        ("upper = -0.75\n", -0.75),
        ("lower = -1\n", 0.0),
    ],
)
def test_home_defaults_to_zero_else_within_the_limits(tmp_path, limits, home):
    text = MINIMAL.replace("theta = 0\n", "theta = 0\n" + limits, 1)
    robot = kinchain.load(write(tmp_path, text))
    assert robot.home[0] == home and robot.home[1] == 0.0
    assert robot.within_limits(robot.home)


def test_given_values_still_win(tmp_path):
    text = 'name = "arm"\ndescription = "d"\nsource = "s"\n' + MINIMAL.replace(
        "theta = 0\n", 'theta = 0\nname = "shoulder"\nlower = -1\nupper = 1\nhome = 0.5\n', 1
    )
    robot = kinchain.load(write(tmp_path, text))
    assert (robot.name, robot.description, robot.source) == ("arm", "d", "s")
    assert robot.joint_names == ("shoulder", "joint2") and robot.home[0] == 0.5


@pytest.mark.parametrize("key", ["type", "a", "alpha", "d", "theta"])
def test_kinematic_keys_stay_required(tmp_path, key):
    text = MINIMAL.replace(f"{key} = ", f"#{key} = ", 1)
    with pytest.raises(kinchain.RobotFileError, match=f"joint #1.*'{key}'"):
        kinchain.load(write(tmp_path, text))


def test_convention_stays_required(tmp_path):
    with pytest.raises(kinchain.RobotFileError, match="missing required key 'convention'"):
        kinchain.load(write(tmp_path, MINIMAL.replace('convention = "standard"\n', "")))


def test_default_joint_name_that_collides_is_reported(tmp_path):
    text = MINIMAL.replace("a = 0.4\n", 'a = 0.4\nname = "joint1"\n')
    with pytest.raises(kinchain.RobotFileError, match="duplicate joint name 'joint1'"):
        kinchain.load(write(tmp_path, text))
