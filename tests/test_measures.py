"""Manipulability and condition number (kinchain.measures, Robot.manipulability /
Robot.condition), and how a Robot shows itself (repr, notebook HTML)."""

from __future__ import annotations

import numpy as np
import pytest

import kinchain
from kinchain import measures


@pytest.mark.parametrize("name", ["minibot7r", "panda", "ur5", "planar2r"])
def test_batch_equals_single_and_matches_the_definitions(name):
    robot = kinchain.load(name)
    rng = np.random.default_rng(3)
    lo, hi = np.maximum(robot.lower, -3), np.minimum(robot.upper, 3)
    Q = rng.uniform(lo, hi, size=(4, 5, robot.dof))
    w, c = robot.manipulability(Q), robot.condition(Q)
    assert w.shape == c.shape == (4, 5)
    for idx in np.ndindex(4, 5):
        J = robot.jacobian(Q[idx])
        JJ = J @ J.T if robot.dof >= 6 else J.T @ J  # Yoshikawa; J^T J below 6 joints
        np.testing.assert_allclose(w[idx], np.sqrt(np.linalg.det(JJ)), rtol=1e-8)
        np.testing.assert_allclose(c[idx], np.linalg.cond(J), rtol=1e-8)
        assert robot.manipulability(Q[idx]) == w[idx] and robot.condition(Q[idx]) == c[idx]


def test_singular_home_of_minibot7r():
    robot = kinchain.load("minibot7r")
    assert robot.manipulability(robot.home) < 1e-15
    assert robot.condition(robot.home) == np.inf


def test_the_frame_does_not_change_the_measures():
    robot = kinchain.load("ur5")
    q = np.array([0.1, -1.0, 0.7, 0.3, 0.4, -0.2])
    J = robot.jacobian(q, frame="local")
    np.testing.assert_allclose(measures.manipulability(J), robot.manipulability(q), rtol=1e-12)
    np.testing.assert_allclose(measures.condition(J), robot.condition(q), rtol=1e-12)


def test_isotropic_and_zero_jacobians():
    assert measures.condition(np.eye(6)) == 1.0 and measures.manipulability(np.eye(6)) == 1.0
    assert measures.condition(np.zeros((6, 3))) == np.inf
    assert measures.manipulability(np.zeros((6, 3))) == 0.0


def test_bad_jacobian_shape_is_an_input_error():
    with pytest.raises(kinchain.InputError, match=r"shape \(\.\.\., 6, n\).*\(3, 3\)"):
        measures.condition(np.eye(3))


def test_repr_shows_the_dh_table_and_limits():
    text = repr(kinchain.load("minibot7r"))
    lines = text.splitlines()
    assert lines[0].startswith("Robot 'minibot7r': 7 joints (RRRRRRR), standard DH")
    assert lines[1].split() == ["#", "name", "kind", "a", "alpha", "d", "theta", "lower",
                                "upper", "home"]  # fmt: skip
    assert lines[2].split() == ["1", "joint1", "revolute", "0", "1.5708", "-0.4505", "0",
                                "-2.9671", "2.9671", "0"]  # fmt: skip
    assert len(lines) == 2 + 7
    assert "a tool transform" in repr(kinchain.load("panda")).splitlines()[0]


def test_repr_of_fixed_rows_and_urdf_joints(tmp_path):
    leg = repr(kinchain.load("quadruped_leg"))
    assert any(r.split()[0] == "-" and r.split()[2] == "fixed" for r in leg.splitlines()[2:])
    from pathlib import Path

    arm = kinchain.load(Path(__file__).parent / "data" / "arm.urdf")
    lines = repr(arm).splitlines()
    assert lines[1].split() == ["#", "name", "kind", "lower", "upper", "home"]
    assert "inf" in repr(arm)  # the continuous joint


def test_repr_html_is_a_table_with_escaped_names(tmp_path):
    html = kinchain.load("panda")._repr_html_()
    assert html.startswith("<div>") and html.count("<tr>") == 1 + 7 and "<th>alpha</th>" in html
    path = tmp_path / "x.toml"
    path.write_text(
        'name = "<b>bot</b>"\nconvention = "standard"\n[[joints]]\nname = "j<1>"\n'
        'type = "revolute"\na = 1\nalpha = 0\nd = 0\ntheta = 0\n'
    )
    html = kinchain.load(path)._repr_html_()
    assert "<b>" not in html and "&lt;b&gt;bot" in html and "j&lt;1&gt;" in html
