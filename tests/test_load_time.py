"""Loading is linear in the size of the description: long chains and pathological but valid
XML load in time that grows like the input (the quadratic readers took 6-57 s on these).

No wall-clock bound against a fixed number (the machine is shared): each test times the same
load at n and at 4n in the same run, the best of a few repeats each, and holds the ratio
below 8 (linear work gives 4, quadratic 16). Speed figures live in benchmarks/."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import kinchain
from kinchain import DHRow, Robot

N = 20_000  # joints at the larger size
GROWTH = 4  # the larger input is GROWTH times the smaller
BOUND = 8.0  # time ratio: linear 4, quadratic 16
T = TypeVar("T")


def best_seconds(load: Callable[[], T], repeats: int) -> tuple[float, T]:
    """The shortest of ``repeats`` timed calls (the least disturbed by other processes),
    and what the last call returned."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        out = load()
        best = min(best, time.perf_counter() - start)
    return best, out


def loaded_in_linear_time(load: Callable[[int], Robot]) -> Robot:
    """``load(n)`` at n = N / GROWTH and at N: asserts that the time grows at most
    BOUND / GROWTH times faster than the input; returns the robot of size N."""
    small, _ = best_seconds(lambda: load(N // GROWTH), 3)
    large, robot = best_seconds(lambda: load(N), 2)
    assert large < BOUND * small, f"{GROWTH}x the input took {large / small:.1f}x the time"
    return robot


def long_urdf(path: Path, n: int) -> Path:
    links = "".join(f'<link name="l{i}"/>\n' for i in range(n + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.001"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>\n'
        for i in reversed(range(n))  # tip first: the walk to the root is the whole chain
    )
    path.write_text(f'<robot name="long">\n{links}{joints}</robot>\n')
    return path


def cdata_urdf(path: Path, n: int) -> Path:
    path.write_text(
        '<robot name="c"><!-- <joint name="j" type="hinge"> -->\n'
        '<link name="a"/><link name="b"/>\n'
        '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>\n'
        "<gazebo><![CDATA[" + "<!--" * n + "]]></gazebo>\n</robot>\n"  # 64 KiB: 6.5 s
    )
    return path


def long_toml(path: Path, n: int) -> Path:
    head = (
        'name = "long"\ndescription = ""\nsource = ""\nconvention = "standard"\n'
        '[units]\nlength = "m"\nangle = "rad"\n'
    )
    row = 'name = "j{}"\ntype = "revolute"\na = 0.001\nalpha = 0\nd = 0\ntheta = 0\n'
    row += "lower = -1\nupper = 1\nhome = 0\n"
    path.write_text(head + "".join("[[joints]]\n" + row.format(i) for i in range(n)))
    return path


def test_urdf_with_comment_openers_in_cdata_loads_in_linear_time(tmp_path):
    files = {n: cdata_urdf(tmp_path / f"cdata{n}.urdf", n) for n in (N // GROWTH, N)}
    robot = loaded_in_linear_time(lambda n: kinchain.load(files[n]))
    assert robot.joint_names == ("j",)


def test_urdf_of_20000_joints_loads_in_linear_time(tmp_path):
    files = {n: long_urdf(tmp_path / f"long{n}.urdf", n) for n in (N // GROWTH, N)}
    robot = loaded_in_linear_time(lambda n: kinchain.load(files[n]))
    assert robot.dof == N and robot.joint_names[-1] == f"j{N - 1}"


def test_toml_of_20000_joints_loads_in_linear_time(tmp_path):
    files = {n: long_toml(tmp_path / f"long{n}.toml", n) for n in (N // GROWTH, N)}
    assert loaded_in_linear_time(lambda n: kinchain.load(files[n])).dof == N


def test_from_dh_of_20000_joints_builds_in_linear_time():
    rows = [DHRow(f"j{i}", "revolute", 0.001, 0.0, 0.0, 0.0, -1.0, 1.0, 0.0) for i in range(N)]
    assert loaded_in_linear_time(lambda n: Robot.from_dh(rows[:n])).dof == N
