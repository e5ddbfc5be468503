"""Loading is linear in the size of the description: long chains and pathological but valid
XML load in well under the bounds below (the quadratic readers took 6-57 s on these). The
bounds are generous regression guards for a shared machine, not benchmarks."""

from __future__ import annotations

import time
from pathlib import Path

import kinchain
from kinchain import DHRow, Robot

N = 20_000  # joints
BOUND = 3.0  # s


def seconds(load) -> tuple[float, Robot]:
    start = time.perf_counter()
    robot = load()
    return time.perf_counter() - start, robot


def long_urdf(path: Path, n: int) -> Path:
    links = "".join(f'<link name="l{i}"/>\n' for i in range(n + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.001"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>\n'
        for i in reversed(range(n))  # tip first: the walk to the root is the whole chain
    )
    path.write_text(f'<robot name="long">\n{links}{joints}</robot>\n')
    return path


def test_urdf_with_comment_openers_in_cdata_loads_in_linear_time(tmp_path):
    path = tmp_path / "cdata.urdf"
    path.write_text(
        '<robot name="c"><!-- <joint name="j" type="hinge"> -->\n'
        '<link name="a"/><link name="b"/>\n'
        '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>\n'
        "<gazebo><![CDATA[" + "<!--" * 16_000 + "]]></gazebo>\n</robot>\n"  # 64 KiB: 6.5 s
    )
    elapsed, robot = seconds(lambda: kinchain.load(path))
    assert robot.joint_names == ("j",)
    assert elapsed < BOUND


def test_urdf_of_20000_joints_loads_in_linear_time(tmp_path):
    path = long_urdf(tmp_path / "long.urdf", N)
    elapsed, robot = seconds(lambda: kinchain.load(path))
    assert robot.dof == N and robot.joint_names[-1] == f"j{N - 1}"
    assert elapsed < BOUND


def test_toml_of_20000_joints_loads_in_linear_time(tmp_path):
    head = (
        'name = "long"\ndescription = ""\nsource = ""\nconvention = "standard"\n'
        '[units]\nlength = "m"\nangle = "rad"\n'
    )
    row = 'name = "j{}"\ntype = "revolute"\na = 0.001\nalpha = 0\nd = 0\ntheta = 0\n'
    row += "lower = -1\nupper = 1\nhome = 0\n"
    path = tmp_path / "long.toml"
    path.write_text(head + "".join("[[joints]]\n" + row.format(i) for i in range(N)))
    elapsed, robot = seconds(lambda: kinchain.load(path))
    assert robot.dof == N
    assert elapsed < BOUND


def test_from_dh_of_20000_joints_builds_in_linear_time():
    rows = [DHRow(f"j{i}", "revolute", 0.001, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0) for i in range(N)]
    elapsed, robot = seconds(lambda: Robot.from_dh(rows))
    assert robot.dof == N
    assert elapsed < BOUND
