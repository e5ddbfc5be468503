"""Bad input at every public boundary: each case pins a distinctive part of the message,
which must name the problem and the allowed values. Every bad input is one test case (one
parametrize id), so ``pytest --collect-only -q tests/test_bad_input.py`` counts them.

Inputs that must WORK are here too (lists, ints, float32, empty batches, one joint, 25
joints, zero-length links): they give the float64 answer.

Cases marked ``xfail(strict=True)`` are problems in files this suite's author may not edit
(``kinchain/ik/analytic.py``, ``kinchain/diffkin.py``); they were reported, and the strict
marker turns into a failure as soon as they are fixed, so the marker gets removed.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinchain
from conftest import independent_fk
from kinchain import DHRow, InputError, Robot, RobotFileError, UnknownRobotError, diffkin
from kinchain import ik as kik
from kinchain.cli import main as cli_main
from kinchain.io.urdf import read_urdf

MINI = kinchain.load("minibot7r")
P2R = kinchain.load("planar2r")
LEG = kinchain.load("quadruped_leg")
HOME_POSE = MINI.fk(MINI.home)
REACH_P = MINI.fk(np.r_[0.3, -0.5, 0.2, 1.0, 0.4, 0.3, -0.7])


def raises(exc, match, func, *args, **kw):
    """Call func, expect exc with match; return the message (for extra checks)."""
    with pytest.raises(exc, match=match) as info:
        func(*args, **kw)
    assert isinstance(info.value, kinchain.KinchainError)
    return str(info.value)


def with_nan(shape, index, value=np.nan):
    a = np.zeros(shape)
    a[index] = value
    return a


def pose(R=None, p=(0.3, 0.1, -0.6), last=(0.0, 0.0, 0.0, 1.0)):
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = p
    T[3] = last
    return T


NOT_NUMERIC = r"must be a real number or an array of real numbers \(float, int or bool\)"

# ------------------------------------------------------------------ joint arrays: q
# (label, bad q for the 7-joint minibot7r, message)
BAD_Q = [
    ("scalar", 0.0, r"q must have shape \(\.\.\., 7\) for this 7-joint robot, got shape \(\)"),
    ("dof+1", np.zeros(8), r"shape \(\.\.\., 7\) for this 7-joint robot, got shape \(8,\)"),
    ("dof-1", np.zeros(6), r"got shape \(6,\)"),
    ("(dof, 1)", np.zeros((7, 1)), r"got shape \(7, 1\)"),
    ("(2, dof+1)", np.zeros((2, 8)), r"got shape \(2, 8\)"),
    ("empty (0,)", np.zeros(0), r"got shape \(0,\)"),
    ("str", "abc", NOT_NUMERIC + ", got str 'abc'"),
    ("str list", ["0"] * 7, NOT_NUMERIC + r", got an array of dtype <U1"),
    ("bytes", b"1234567", NOT_NUMERIC + ", got bytes"),
    ("None", None, NOT_NUMERIC + ", got None$"),
    ("None inside", [0, 0, None, 0, 0, 0, 0], r"got None at index \(2,\)"),
    ("object array", np.array([object()] * 7), r"got object <object object .*> at index \(0,\)"),
    ("complex", np.zeros(7, complex), r"q must be real, got complex values \(dtype complex128\)"),
    ("complex list", [1j, 0, 0, 0, 0, 0, 0], r"must be real, got complex values"),
    ("datetime", np.array(["2020-01-01"] * 7, "datetime64[D]"), r"dtype datetime64\[D\]"),
    ("ragged", [[0.0] * 7, [0.0] * 6], NOT_NUMERIC + r", got list: .*inhomogeneous"),
    ("dict", {"q": 0}, NOT_NUMERIC + ", got dict"),
    ("nan", with_nan(7, 2), r"q must be finite, got nan at index \(2,\)"),
    ("inf", with_nan(7, 6, np.inf), r"q must be finite, got inf at index \(6,\)"),
    ("-inf list", [0, 0, 0, -np.inf, 0, 0, 0], r"got -inf at index \(3,\)"),
    ("batch nan", with_nan((5, 7), (3, 4)), r"q must be finite, got nan at index \(3, 4\)"),
    ("batch 3-d inf", with_nan((2, 3, 7), (1, 2, 0), np.inf), r"got inf at index \(1, 2, 0\)"),
    ("63 dims", np.zeros((1,) * 62 + (7,)), r"q must have at most 61 batch dimensions \(numpy "
     r"arrays have at most 64 and the outputs add 2: frames \(\.\.\., 8, 4, 4\)\), got 62$"),
    ("64 dims", np.zeros((1,) * 63 + (7,)), r"q must have at most 61 batch dimensions"),
]  # fmt: skip
Q_FUNCS = {
    "fk": MINI.fk,
    "frames": MINI.frames,
    "jacobian": MINI.jacobian,
    "jacobian_local": lambda q: MINI.jacobian(q, frame="local", link=3),
    "within_limits": MINI.within_limits,
    "joint_rates": lambda q: diffkin.joint_rates(MINI, q, np.zeros(6)),
}


@pytest.mark.parametrize("func", list(Q_FUNCS))
@pytest.mark.parametrize("label, q, match", BAD_Q, ids=[c[0] for c in BAD_Q])
def test_bad_joint_values(func, label, q, match):
    raises(InputError, match, Q_FUNCS[func], q)


@pytest.mark.parametrize("func", ["fk", "frames", "jacobian", "within_limits"])
def test_lists_ints_float32_bool_and_object_numbers_give_the_float64_answer(func):
    f = getattr(MINI, func)
    q32 = np.array([0.1, -0.2, 0.3, 1.0, 0.5, -0.6, 0.7], dtype=np.float32)
    ref = f(q32.astype(np.float64))
    for q in (q32, q32.tolist(), q32.astype(np.float64).tolist(), np.array(q32, dtype=object)):
        np.testing.assert_array_equal(f(q), ref)
    ints = [0, 1, 0, 1, 0, 1, 0]
    np.testing.assert_array_equal(f(ints), f(np.array(ints, dtype=float)))
    np.testing.assert_array_equal(f(np.array(ints, dtype=np.int8)), f(np.array(ints, float)))
    np.testing.assert_array_equal(f(np.array(ints, dtype=bool)), f(np.array(ints, float)))
    big_endian = np.array(q32, dtype=">f8")
    np.testing.assert_array_equal(f(big_endian), ref)
    strided = np.repeat(q32.astype(np.float64), 2)[::2]  # not contiguous
    np.testing.assert_array_equal(f(strided), ref)
    assert f([q32, q32]).shape[0] == 2


@pytest.mark.parametrize(
    "func, shape",
    [("fk", (0, 4, 4)), ("frames", (0, 8, 4, 4)), ("jacobian", (0, 6, 7)), ("within_limits", (0,))],
)
def test_joint_values_of_62_dimensions_are_the_most_accepted(func, shape):
    out = getattr(MINI, func)(np.zeros((1,) * 61 + (7,)))
    assert out.shape == (1,) * 61 + shape[1:]


@pytest.mark.parametrize(
    "func, shape",
    [("fk", (0, 4, 4)), ("frames", (0, 8, 4, 4)), ("jacobian", (0, 6, 7)), ("within_limits", (0,))],
)
def test_empty_batch_gives_empty_result(func, shape):
    assert getattr(MINI, func)(np.zeros((0, 7))).shape == shape
    assert getattr(MINI, func)(np.zeros((3, 0, 7))).shape == (3,) + shape


@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "transpose", "decoupled"])
def test_empty_batch_of_ik_targets(method):
    res = MINI.ik(np.zeros((0, 4, 4)), method=method)
    assert res.q.shape == (0, 7) and res.success.shape == (0,)
    assert res.message.shape == (0,)
    if method != "decoupled":
        assert MINI.ik(np.zeros((0, 3)), method=method).q.shape == (0, 7)


def test_empty_batch_of_analytic_targets_and_joint_rates():
    assert P2R.ik(np.zeros((0, 3)), method="analytic").q.shape == (0, 2)
    assert P2R.ik(np.zeros((0, 4, 4)), method="analytic").solutions.shape == (0, 2, 2)
    assert kik.planar_2r([], [], 0.5, 0.4).shape == (0, 2, 2)
    assert kik.quadruped_leg(np.zeros((0, 3)), 0.08, 0.2, 0.2).shape == (0, 2, 3)
    assert diffkin.joint_rates(MINI, np.zeros((0, 7)), np.zeros((0, 6))).shape == (0, 7)


# ------------------------------------------------------------------ one, 25 and zero-length
ONE = Robot.from_dh([DHRow("j", "revolute", 0.3, 0.0, 0.1, 0.0, -3.0, 3.0)], name="one")
_rng = np.random.default_rng(25)
BIG = Robot.from_dh(
    [
        DHRow(f"j{i}", ("revolute", "prismatic")[i % 3 == 2], *_rng.uniform(-0.3, 0.3, 4), -1, 1)
        for i in range(25)
    ],
    name="big25",
)
ZERO = Robot.from_dh(
    [DHRow(f"j{i}", "revolute", 0.0, 0.5 * i, 0.0, 0.0, -3, 3) for i in range(3)], name="zero"
)


@pytest.mark.parametrize(
    "q, match",
    [
        (0.2, r"shape \(\.\.\., 1\) for this 1-joint robot, got shape \(\)"),
        ([0.2, 0.1], r"got shape \(2,\)"),
        ([[0.2, 0.1]], r"got shape \(1, 2\)"),
        ([np.nan], r"finite, got nan at index \(0,\)"),
    ],
)
def test_one_joint_robot_bad_q(q, match):
    raises(InputError, match, ONE.fk, q)


def test_one_joint_robot_works():
    T = ONE.fk([0.2])
    np.testing.assert_allclose(T, independent_fk(ONE, [0.2])[0], atol=1e-15)
    assert ONE.fk([[0.2]]).shape == (1, 4, 4)  # (batch 1, dof 1)
    assert ONE.frames([0.2]).shape == (2, 4, 4)
    assert ONE.jacobian([0.2]).shape == (6, 1)
    res = ONE.ik(T[:3, 3])
    assert res.success and abs(res.q[0] - 0.2) < 1e-6
    res = ONE.ik(ONE.fk([[0.2], [-0.4]]))
    assert res.success.all() and res.q.shape == (2, 1)
    raises(kinchain.NoSphericalWristError, "at least 4 joints", ONE.ik, T, method="decoupled")
    raises(InputError, "no closed-form IK", ONE.ik, T, method="analytic")


@pytest.mark.parametrize(
    "q, match",
    [(np.zeros(26), r"25-joint robot, got shape \(26,\)"), (np.zeros((25, 1)), r"\(25, 1\)")],
)
def test_25_joint_robot_bad_q(q, match):
    raises(InputError, match, BIG.fk, q)


def test_25_joint_robot_works():
    q = _rng.uniform(-1, 1, 25)
    np.testing.assert_allclose(BIG.fk(q), independent_fk(BIG, q)[0], atol=1e-12)
    assert BIG.jacobian(q).shape == (6, 25) and BIG.frames(q).shape == (26, 4, 4)
    res = BIG.ik(BIG.fk(q), seed=1)
    assert res.success
    np.testing.assert_allclose(independent_fk(BIG, res.q)[0], BIG.fk(q), atol=3e-6)


def test_zero_length_links():
    np.testing.assert_allclose(ZERO.fk([1.0, 2.0, 3.0])[:3, 3], 0.0, atol=0)
    J = ZERO.jacobian([1.0, 2.0, 3.0])
    assert np.all(J[:3] == 0.0)  # no lever arm: no linear velocity
    far = ZERO.ik([0.1, 0.0, 0.0])
    assert not far.success and far.message == "target unreachable: beyond the reach of the chain"
    target = ZERO.fk([0.3, -0.2, 0.5])
    res = ZERO.ik(target, seed=2)
    assert res.success
    np.testing.assert_allclose(ZERO.fk(res.q), target, atol=2e-6)


# ------------------------------------------------------------------ transforms
BAD_T = [
    ("non-orthonormal", pose(np.diag([2.0, 1, 1])), r"orthonormal rotation block with det \+1"
     r" \(tolerance 1e-06\); max \|R\^T R - I\| = 3"),
    ("det -1", pose(np.diag([1.0, 1, -1])), r"det \+1 .*max \|R\^T R - I\| = 0 and det R = -1$"),
    ("zero rotation", pose(np.zeros((3, 3))), r"det R = 0"),
    ("shear", pose(np.array([[1, 0.01, 0], [0, 1, 0], [0, 0, 1.0]])), r"max \|R\^T R - I\| = 0.01"),
    ("last row", pose(last=(1, 0, 0, 1)), r"last row \[0, 0, 0, 1\], got \[1.0, 0.0, 0.0, 1.0\]"),
    ("last row 2", pose(last=(0, 0, 0, 2)), r"last row \[0, 0, 0, 1\], got \[0.0, 0.0, 0.0, 2.0\]"),
    ("nan", with_nan((4, 4), (0, 3)) + np.eye(4), r"must be finite, got nan at index \(0, 3\)"),
    ("inf", with_nan((4, 4), (1, 1), np.inf) + np.eye(4), r"got inf at index \(1, 1\)"),
    ("3x3", np.eye(3), r"got shape \(3, 3\)"),
    ("str", "eye", NOT_NUMERIC),
    ("None", None, NOT_NUMERIC + ", got None"),
    ("complex", np.eye(4) * (1 + 0j), "must be real, got complex values"),
]  # fmt: skip


@pytest.mark.parametrize("label, T, match", BAD_T, ids=[c[0] for c in BAD_T])
@pytest.mark.parametrize("where", ["with_tool", "with_base", "from_dh tool", "from_dh base"])
def test_bad_base_and_tool(where, label, T, match):
    if where.startswith("from_dh"):
        if T is None:
            pytest.skip("from_dh(base=None, tool=None) means the identity")
        key = where.split()[1]
        raises(InputError, rf"{key} .*{match}", Robot.from_dh, P2R.dh, **{key: T})
    else:
        raises(InputError, f"{where[5:]} .*{match}", getattr(MINI, where), T)


@pytest.mark.parametrize("T", [np.tile(np.eye(4), (2, 1, 1)), np.zeros((0, 4, 4))])
@pytest.mark.parametrize("where", ["with_tool", "with_base"])
def test_base_and_tool_are_one_transform(where, T):
    msg = rf"must be one 4x4 transform of shape \(4, 4\), got shape \({T.shape[0]}, 4, 4\)"
    raises(InputError, msg, getattr(MINI, where), T)


def test_transforms_accept_rounding_and_lists():
    T = pose(last=(0, 0, 0, 1 + 1e-12))
    T[0, 0] += 1e-9
    tool = MINI.with_tool(T).tool
    assert tool[3].tolist() == [0.0, 0.0, 0.0, 1.0]  # snapped exactly
    assert MINI.with_base(np.eye(4).tolist()).base.dtype == np.float64
    assert MINI.with_tool(np.eye(4, dtype=np.float32)).fk(MINI.home).shape == (4, 4)


BAD_TARGETS = BAD_T[:8] + [
    ("pose batch index", np.stack([HOME_POSE, REACH_P, pose(np.diag([1.0, -1, 1]))]),
     r"det R = -1 at index \(2,\)"),
    ("last row batch index", np.stack([HOME_POSE, pose(last=(0, 1, 0, 1))]),
     r"last row .* at index \(1,\)"),
    ("position nan", [0.3, np.nan, 0.2], r"target must be finite, got nan at index \(1,\)"),
    ("position batch inf", with_nan((5, 3), (4, 1), np.inf), r"got inf at index \(4, 1\)"),
    ("pose batch nan", np.stack([HOME_POSE, with_nan((4, 4), (2, 3)) + np.eye(4)]),
     r"target must be finite, got nan at index \(1, 2, 3\)"),
    ("shape (5,)", np.zeros(5),
     r"target must be a pose \(\.\.\., 4, 4\) or a position \(\.\.\., 3\), got shape \(5,\)"),
    ("shape (2, 4)", np.zeros((2, 4)), r"or a position \(\.\.\., 3\), got shape \(2, 4\)"),
    ("scalar", 1.0, r"got shape \(\)"),
    ("str", "home", "target " + NOT_NUMERIC),
    ("None", None, "target " + NOT_NUMERIC + ", got None"),
    ("complex position", np.array([0.3, 0, 0.2j]), "target must be real, got complex"),
]  # fmt: skip


@pytest.mark.parametrize("label, T, match", BAD_TARGETS, ids=[c[0] for c in BAD_TARGETS])
@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "transpose", "decoupled"])
def test_bad_ik_targets(method, label, T, match):
    raises(InputError, match, MINI.ik, T, method=method)


@pytest.mark.parametrize("label, T, match", BAD_TARGETS[:9], ids=[c[0] for c in BAD_TARGETS[:9]])
def test_bad_analytic_targets(label, T, match):
    raises(InputError, match, P2R.ik, T, method="analytic")


# ------------------------------------------------------------------ jacobian options
BAD_JAC = [
    ("link -1", {"link": -1}, r"link must be a frame index 0\.\.7 \(an int\), got -1"),
    ("link 8", {"link": 8}, r"frame index 0\.\.7 \(an int\), got 8"),
    ("link 1.5", {"link": 1.5}, r"frame index 0\.\.7 \(an int\), got 1\.5"),
    ("link 7.0", {"link": 7.0}, r"got 7\.0"),
    ("link str", {"link": "3"}, r"frame index 0\.\.7 \(an int\), got '3'"),
    ("link bool", {"link": True}, r"got True"),
    ("link list", {"link": [3]}, r"got \[3\]"),
    ("frame tool", {"frame": "tool"}, r"frame must be 'base' or 'local', got 'tool'"),
    ("frame None", {"frame": None}, r"frame must be 'base' or 'local', got None"),
    ("frame array", {"frame": np.array(["base"])}, r"frame must be 'base' or 'local'"),
    ("point (2,)", {"point": [0, 0]}, r"point must have shape \(3,\) \(x, y, z in frame 7\)"),
    ("point (1, 3)", {"point": [[0, 0, 0]]}, r"point must have shape \(3,\).*got shape \(1, 3\)"),
    ("point scalar", {"point": 0.1}, r"got shape \(\)"),
    ("point nan", {"point": [0, np.nan, 0]}, r"point must be finite, got nan at index \(1,\)"),
    ("point str", {"point": "xyz"}, "point " + NOT_NUMERIC),
    ("point link 3", {"point": [0, 0], "link": 3}, r"x, y, z in frame 3"),
]


@pytest.mark.parametrize("label, kw, match", BAD_JAC, ids=[c[0] for c in BAD_JAC])
def test_bad_jacobian_options(label, kw, match):
    raises(InputError, match, MINI.jacobian, MINI.home, **kw)


def test_jacobian_accepts_numpy_integer_link():
    np.testing.assert_array_equal(
        MINI.jacobian(MINI.home, link=np.int64(5)), MINI.jacobian(MINI.home, link=5)
    )


# ------------------------------------------------------------------ ik options
BAD_OPTIONS = [
    ("tol_position -1", {"tol_position": -1}, r"tol_position must be a positive number"),
    ("tol_position 0", {"tol_position": 0}, r"tol_position must be a positive number .*got 0"),
    ("tol_position nan", {"tol_position": np.nan}, r"tol_position must be a positive .*nan"),
    ("tol_position inf", {"tol_position": np.inf}, r"positive number \(finite, > 0\), got inf"),
    ("tol_position str", {"tol_position": "1e-6"}, r"tol_position .*got str '1e-6'"),
    ("tol_position None", {"tol_position": None}, r"tol_position .*got None"),
    ("tol_position list", {"tol_position": [1e-6]}, r"tol_position .*got list"),
    ("tol_rotation 0", {"tol_rotation": 0.0}, r"tol_rotation must be a positive number"),
    ("tol_rotation -inf", {"tol_rotation": -np.inf}, r"tol_rotation must be a positive"),
    ("tol bool", {"tol_rotation": True}, r"tol_rotation .*got bool True"),
    ("seed -1", {"seed": -1}, r"seed must be an integer in \[0, 2\*\*62\], got -1"),
    ("seed 1.5", {"seed": 1.5}, r"seed must be an integer .*got float 1\.5"),
    ("seed str", {"seed": "7"}, r"seed must be an integer .*got str '7'"),
    ("seed None", {"seed": None}, r"seed must be an integer .*got None"),
    ("seed 2**64", {"seed": 2**64}, r"seed must be an integer in \[0, 2\*\*62\], got 1844"),
    ("max_iter 0", {"max_iter": 0}, r"max_iter must be an integer in \[1, 1000000000\], got 0"),
    ("max_iter -5", {"max_iter": -5}, r"max_iter must be an integer .*got -5"),
    ("max_iter 2.5", {"max_iter": 2.5}, r"max_iter must be an integer .*got float 2\.5"),
    ("max_iter str", {"max_iter": "10"}, r"max_iter must be an integer .*got str '10'"),
    ("max_iter huge", {"max_iter": 2**70}, r"max_iter must be an integer in \[1, 1000000000\]"),
]
NUMERIC_ONLY = [
    ("restarts -1", {"restarts": -1}, r"restarts must be an integer in \[0, 1000000000\], got -1"),
    ("restarts 1.5", {"restarts": 1.5}, r"restarts must be an integer .*got float 1\.5"),
    ("restarts nan", {"restarts": np.nan}, r"restarts must be an integer .*got float nan"),
    ("restarts bool", {"restarts": True}, r"restarts must be an integer .*got bool True"),
    ("posture shape", {"posture": np.zeros(6)}, r"posture must have shape \(\.\.\., 7\)"),
    ("posture batch", {"posture": np.zeros((2, 7))}, r"posture must be one configuration of sh"),
    ("posture nan", {"posture": with_nan(7, 3)}, r"posture must be finite, got nan at index"),
    ("posture_gain nan", {"posture": MINI.home, "posture_gain": np.nan}, r"posture_gain must be"),
    ("posture_gain -1", {"posture": MINI.home, "posture_gain": -1}, r"posture_gain must be a pos"),
    ("timeout 0", {"timeout": 0}, r"timeout must be a positive number"),
    ("timeout str", {"timeout": "1s"}, r"timeout must be a positive number .*got str '1s'"),
    ("weights negative", {"weights": [-1, 1, 1, 1, 1, 1]}, r"entries \[x, y, z, rx, ry, rz\] >= "
     r"0 and not all 0; got a negative weight -1"),
    ("weights zero", {"weights": [0] * 6}, r"weights must have shape \(6,\) .*; got all 0$"),
    ("weights (5,)", {"weights": [1] * 5}, r"weights must have shape \(6,\) or the targets' batch "
     r"shape \+ \(6,\) = \(6,\).*got shape \(5,\)"),
    ("weights batch on single", {"weights": np.ones((2, 6))}, r"= \(6,\).*got shape \(2, 6\)"),
    ("weights nan", {"weights": [np.nan, 1, 1, 1, 1, 1]}, r"weights must be finite, got nan"),
    ("weights str", {"weights": "xyz"}, "weights " + NOT_NUMERIC),
    ("unknown option", {"tolerance": 1e-6}, r"unknown IK option\(s\) \['tolerance'\] for method "
     r"'(auto|dls|pinv|transpose)'; its options are \[.*'tol_position'"),
    ("decoupled option", {"position_method": "dls"}, r"unknown IK option\(s\) \['position_method"),
]  # fmt: skip
DECOUPLED_ONLY = [
    ("restarts -1", {"restarts": -1}, r"restarts must be an integer in \[0, 1000000000\], got -1"),
    ("restarts None", {"restarts": None}, r"restarts must be an integer .*got None"),
    ("restarts 2.0", {"restarts": 2.0}, r"restarts must be an integer .*got float 2\.0"),
    ("position_method", {"position_method": "newton"}, r"position_method must be one of \['auto',"
     r" 'dls', 'pinv', 'transpose'\], got str 'newton'"),
    ("weights", {"weights": [1] * 6}, r"unknown IK option\(s\) \['weights'\] for method "
     r"'decoupled'; its options are \["),
    ("posture", {"posture": MINI.home}, r"unknown IK option\(s\) \['posture'\]"),
]  # fmt: skip


@pytest.mark.parametrize("label, kw, match", BAD_OPTIONS + NUMERIC_ONLY,
                         ids=[c[0] for c in BAD_OPTIONS + NUMERIC_ONLY])  # fmt: skip
@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "transpose"])
def test_bad_numerical_ik_options(method, label, kw, match):
    raises(InputError, match, MINI.ik, HOME_POSE, method=method, **kw)


PINV_ONLY = [
    ("step 0", {"step": 0}, r"step must be a positive number"),
    ("step nan", {"step": np.nan}, r"step must be a positive number"),
]


@pytest.mark.parametrize("label, kw, match", PINV_ONLY, ids=[c[0] for c in PINV_ONLY])
def test_bad_pinv_step(label, kw, match):
    raises(InputError, match, MINI.ik, HOME_POSE, method="pinv", **kw)


@pytest.mark.parametrize("method", ["auto", "dls", "transpose"])
def test_step_is_an_option_of_pinv_only(method):
    raises(InputError, r"unknown IK option\(s\) \['step'\]", MINI.ik, HOME_POSE, method=method,
           step=0.5)  # fmt: skip


@pytest.mark.parametrize("label, kw, match", BAD_OPTIONS + DECOUPLED_ONLY,
                         ids=[c[0] for c in BAD_OPTIONS + DECOUPLED_ONLY])  # fmt: skip
def test_bad_decoupled_ik_options(label, kw, match):
    raises(InputError, match, MINI.ik, HOME_POSE, method="decoupled", **kw)


ANALYTIC_BAD = BAD_OPTIONS[:10] + [
    ("seed", {"seed": 1}, r"unknown IK option\(s\) \['seed'\] for method 'analytic'; its options"
     r" are \['redundancy', 'tol_position', 'tol_rotation', 'weights'\]"),
    ("restarts", {"restarts": 3}, r"unknown IK option\(s\) \['restarts'\]"),
    ("weights zero", {"weights": [0] * 6}, r"got all 0"),
]  # fmt: skip


@pytest.mark.parametrize("label, kw, match", ANALYTIC_BAD, ids=[c[0] for c in ANALYTIC_BAD])
def test_bad_analytic_ik_options(label, kw, match):
    raises(InputError, match, P2R.ik, [0.5, 0.3, 0.0], method="analytic", **kw)


BAD_METHODS = [
    ("newton", r"unknown IK method 'newton'; choose one of \['auto', 'dls', 'pinv', 'transpose', "
     r"'decoupled', 'analytic'\]"),
    ("DLS", r"unknown IK method 'DLS'"),
    ("", r"unknown IK method ''"),
    (None, r"unknown IK method None; choose one of"),
    (1, r"unknown IK method 1; choose"),
    (["dls"], r"unknown IK method \['dls'\]; choose"),
]  # fmt: skip


@pytest.mark.parametrize("method, match", BAD_METHODS, ids=[repr(m[0]) for m in BAD_METHODS])
def test_unknown_ik_method(method, match):
    raises(InputError, match, MINI.ik, HOME_POSE, method=method)


BAD_Q0 = [
    ("short", [0] * 6, r"q0 must have shape \(\.\.\., 7\) for this 7-joint robot, got shape "
     r"\(6,\)"),
    ("nan", with_nan(7, 1), r"q0 must be finite, got nan at index \(1,\)"),
    ("str", "home", "q0 " + NOT_NUMERIC),
    ("complex", np.zeros(7) * 1j, "q0 must be real, got complex"),
    ("batch for one target", np.zeros((2, 7)), r"q0 must have shape \(7,\) or the targets' batch "
     r"shape \+ \(7,\) = \(7,\), got shape \(2, 7\)"),
]  # fmt: skip


@pytest.mark.parametrize("label, q0, match", BAD_Q0, ids=[c[0] for c in BAD_Q0])
@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "transpose", "decoupled"])
def test_bad_ik_start(method, label, q0, match):
    raises(InputError, match, MINI.ik, HOME_POSE, q0, method=method)


def test_batch_shapes_of_q0_and_weights():
    targets = np.stack([HOME_POSE, REACH_P, HOME_POSE])
    msg = r"q0 must have shape \(7,\) or the targets' batch shape \+ \(7,\) = \(3, 7\), got"
    raises(InputError, msg + r" shape \(2, 7\)", MINI.ik, targets, np.zeros((2, 7)))
    raises(InputError, r"= \(3, 6\).*got shape \(2, 6\)", MINI.ik, targets, weights=np.ones((2, 6)))
    w = np.ones((3, 6))
    w[1] = 0  # one target with no constrained axis would "converge" to anything
    raises(InputError, r"got all 0 at index \(1,\)", MINI.ik, targets, weights=w)
    res = MINI.ik(targets, np.tile(MINI.home, (3, 1)), weights=np.ones((3, 6)), seed=3)
    assert res.success.all()


def test_position_target_with_rotation_weights_is_refused():
    p = REACH_P[:3, 3]
    msg = r"a position target \(\.\.\., 3\) fixes no orientation: the rotation weights rx, ry, rz"
    raises(InputError, msg, MINI.ik, p, weights=[1, 1, 1, 1, 1, 1])
    raises(InputError, msg, P2R.ik, [0.5, 0.3, 0], method="analytic", weights=[1, 1, 1, 0, 0, 1])
    res = MINI.ik(p, weights=[1, 1, 0.5, 0, 0, 0], seed=1)  # rotation weights 0: fine
    assert res.success


# ------------------------------------------------------------------ with_limits, within_limits
BAD_LIMITS = [
    ("lower > upper", {"lower": np.full(7, 1.0), "upper": np.zeros(7)},
     r"need lower <= upper for every joint; lower limit above upper limit for joints joint1 "
     r"\(1 > 0\), joint2"),
    ("lower above old upper", {"lower": np.full(7, 3.0)}, r"joint1 \(3 > 2\.96706\)"),
    ("shape", {"lower": np.zeros(6)}, r"lower must have shape \(7,\), one limit per joint of this "
     r"7-joint robot, got shape \(6,\)"),
    ("batch", {"upper": np.zeros((2, 7))}, r"upper must have shape \(7,\).*got shape \(2, 7\)"),
    ("scalar", {"lower": -1.0}, r"lower must have shape \(7,\).*got shape \(\)"),
    ("nan", {"lower": with_nan(7, 0) - 1}, r"lower must not be NaN, got \[nan, -1\.0"),
    ("lower +inf", {"lower": np.full(7, np.inf), "upper": np.full(7, np.inf)},
     r"a lower limit cannot be \+inf, nor an upper limit -inf"),
    ("upper -inf", {"lower": np.full(7, -np.inf), "upper": np.full(7, -np.inf)},
     r"a lower limit cannot be \+inf"),
    ("str", {"lower": "low"}, "lower " + NOT_NUMERIC),
    ("complex", {"upper": np.ones(7) * 1j}, "upper must be real, got complex"),
]  # fmt: skip


@pytest.mark.parametrize("label, kw, match", BAD_LIMITS, ids=[c[0] for c in BAD_LIMITS])
def test_bad_limits(label, kw, match):
    raises(InputError, match, MINI.with_limits, **kw)


def test_with_limits_accepts_lists_and_unlimited_joints():
    r = MINI.with_limits([-1] * 7, [1] * 7)
    assert r.lower.tolist() == [-1.0] * 7 and np.all(r.home <= 1)
    free = MINI.with_limits(np.full(7, -np.inf), np.full(7, np.inf))
    assert np.isinf(free.lower).all() and free.within_limits(np.full(7, 100.0))
    again = free.with_limits(free.lower, free.upper)  # a robot's own limits are valid
    assert np.isinf(again.upper).all()
    assert free.ik(REACH_P, seed=0).success


@pytest.mark.parametrize(
    "tol, match",
    [(-1.0, r"tol must be a non-negative number \(finite, >= 0\), got -1\.0"),
     (np.nan, r"tol must be a non-negative number .*got nan"), ("0", r"tol .*got str '0'"),
     ([0.1, 0.2], r"tol .*got list \[0\.1, 0\.2\]"), (None, r"tol .*got None")],
)  # fmt: skip
def test_bad_within_limits_tolerance(tol, match):
    raises(InputError, match, MINI.within_limits, MINI.home, tol=tol)


# ------------------------------------------------------------------ from_dh and Robot
def row(**kw):
    d = dict(name="j", kind="revolute", a=0.1, alpha=0.0, d=0.0, theta=0.0, lower=-1, upper=1)
    d.update(kw)
    return DHRow(**d)


BAD_ROWS = [
    ("empty", [], r"robot 'robot' has no joints; a chain needs at least one"),
    ("all fixed", [row(kind="fixed")], r"has no joints"),
    ("kind", [row(kind="rotary")], r"DH row 0 \('j'\): kind must be one of \['revolute', "
     r"'prismatic', 'fixed'\], got 'rotary'"),
    ("a nan", [row(a=np.nan)], r"DH row 0 \('j'\): a must be a finite real number, got nan"),
    ("d inf", [row(), row(name="k", d=np.inf)], r"DH row 1 \('k'\): d must be a finite"),
    ("theta str", [row(theta="0")], r"theta must be a finite real number, got str '0'"),
    ("alpha None", [row(alpha=None)], r"alpha must be a finite real number, got None"),
    ("a array", [row(a=np.array([0.1]))], r"a must be a finite real number, got ndarray"),
    ("a complex", [row(a=1j)], r"a must be a finite real number, got complex"),
    ("lower nan", [row(lower=np.nan)], r"lower must be a real number \(not NaN\), got nan"),
    ("home inf", [row(lower=-np.inf, upper=np.inf, home=np.inf)], r"home must be a finite real"),
    ("lower > upper", [row(lower=1, upper=-1)], r"joint 'j': need lower <= home <= upper, got "
     r"lower=1, home=0.0, upper=-1"),
    ("home outside", [row(home=2)], r"need lower <= home <= upper, got lower=-1, home=2"),
    ("duplicate", [row(), row()], r"duplicate joint names \['j'\]"),
    ("empty name", [row(name="")], r"DH row 0: name must be a non-empty str, got ''"),
    ("name int", [row(name=3)], r"DH row 0: name must be a non-empty str, got 3"),
    ("not a row", [("j", "revolute", 0, 0, 0, 0)], r"DH row 0 must be a kinchain\.DHRow, got tup"),
    ("str", "rows", r"rows must be a sequence of kinchain\.DHRow, got str"),
    ("None", None, r"rows must be a sequence of kinchain\.DHRow, got NoneType"),
]  # fmt: skip


@pytest.mark.parametrize("label, rows, match", BAD_ROWS, ids=[c[0] for c in BAD_ROWS])
def test_bad_dh_rows(label, rows, match):
    raises(InputError, match, Robot.from_dh, rows)


@pytest.mark.parametrize(
    "kw, match",
    [({"convention": "craig"}, r"convention must be 'standard' or 'modified', got 'craig'"),
     ({"convention": None}, r"convention must be 'standard' or 'modified', got None"),
     ({"name": 5}, r"name must be a str, got int 5"),
     ({"description": 5}, r"robot description must be a str, got int")],
)  # fmt: skip
def test_bad_from_dh_arguments(kw, match):
    raises(InputError, match, Robot.from_dh, [row()], **kw)


def test_dh_rows_accept_numpy_and_int_values():
    r = Robot.from_dh([row(a=np.float32(0.5), d=1, lower=np.int64(-1))])
    np.testing.assert_allclose(r.fk([0.0])[:3, 3], [0.5, 0.0, 1.0], atol=1e-7)


# ------------------------------------------------------------------ kinchain.ik closed forms
@pytest.mark.parametrize(
    "args, exc, match",
    [
        ((np.nan, 0.3), InputError, r"x must be finite, got nan"),
        (([0.5, np.nan], 0.3), InputError, r"x must be finite, got nan at index \(1,\)"),
        ((0.5, [0.1, np.inf]), InputError, r"y must be finite, got inf at index \(1,\)"),
        (("a", 0.3), InputError, "x " + NOT_NUMERIC),
        ((None, 0.3), InputError, "x " + NOT_NUMERIC + ", got None"),
        ((0.5j, 0.3), InputError, "x must be real, got complex"),
    ],
)  # fmt: skip
def test_bad_planar_2r_targets(args, exc, match):
    raises(exc, match, kik.planar_2r, *args, 0.5, 0.4)


@pytest.mark.parametrize(
    "l1, match", [(0, "l1 must be a positive finite length, got 0"), (-1, "got -1"),
                  (np.nan, "got nan"), (np.inf, "got inf")],
)  # fmt: skip
def test_bad_planar_2r_lengths(l1, match):
    raises(InputError, match, kik.planar_2r, 0.5, 0.3, l1, 0.4)


@pytest.mark.parametrize("l1", ["0.5", None, [0.5, 0.5], 0.5j])
def test_planar_2r_length_of_wrong_type_is_an_input_error(l1):
    raises(InputError, "l1 must be a positive finite length", kik.planar_2r, 0.5, 0.3, l1, 0.4)


def test_planar_2r_x_and_y_of_different_shapes_is_an_input_error():
    raises(InputError, "x and y", kik.planar_2r, [0.1, 0.2], [0.1, 0.2, 0.3], 0.5, 0.4)


@pytest.mark.parametrize(
    "p, exc, match",
    [([0, 0], InputError, r"p must have shape \(\.\.\., 3\), got shape \(2,\)"),
     ([0, 0, np.nan], InputError, r"p must be finite, got nan at index \(2,\)"),
     ("foot", InputError, "p " + NOT_NUMERIC),
     ],
)  # fmt: skip
def test_bad_quadruped_leg_targets(p, exc, match):
    raises(exc, match, kik.quadruped_leg, p, 0.0838, 0.2, 0.2)


@pytest.mark.parametrize(
    "R, match",
    [(np.eye(4), r"R must have shape \(\.\.\., 3, 3\), got \(4, 4\)"), (1.0, r"got \(\)"),
     (np.full((3, 3), np.nan), r"R must be finite, got nan at index \(0, 0\)")],
)  # fmt: skip
def test_bad_spherical_wrist_input(R, match):
    raises(InputError, match, kik.spherical_wrist_zyz, R)


@pytest.mark.parametrize("R", [2 * np.eye(3), np.diag([1.0, 1.0, -1.0]), np.zeros((3, 3))])
def test_spherical_wrist_refuses_a_matrix_that_is_not_a_rotation(R):
    raises(InputError, "rotation", kik.spherical_wrist_zyz, R)


# ------------------------------------------------------------------ diffkin
@pytest.mark.parametrize(
    "args, kw, match",
    [((MINI.home, np.ones(5)), {}, r"twist must have shape \(\.\.\., 6\), got shape \(5,\)"),
     ((MINI.home, [np.nan] * 6), {}, r"twist must be finite, got nan at index \(0,\)"),
     ((MINI.home, "abc"), {}, "twist " + NOT_NUMERIC),
     ((MINI.home, np.ones(6) * 1j), {}, "twist must be real, got complex"),
     ((MINI.home, np.ones(6)), {"damping": -1}, r"damping must be a finite number >= 0, got -1"),
     ((MINI.home, np.ones(6)), {"damping": np.nan}, r"damping must be a finite number >= 0, got n"),
     (([0] * 6, np.ones(6)), {}, r"q must have shape \(\.\.\., 7\) for this 7-joint robot")],
)  # fmt: skip
def test_bad_joint_rates(args, kw, match):
    raises(InputError, match, diffkin.joint_rates, MINI, *args, **kw)


@pytest.mark.parametrize("damping", ["0.1", None])
def test_joint_rates_damping_of_wrong_type_is_an_input_error(damping):
    raises(InputError, "damping", diffkin.joint_rates, MINI, MINI.home, np.ones(6), damping=damping)


def test_joint_rates_batches_that_do_not_broadcast_are_an_input_error():
    q, twist = np.tile(MINI.home, (3, 1)), np.ones((2, 6))
    raises(InputError, "twist", diffkin.joint_rates, MINI, q, twist)
    # one configuration with a batch of twists broadcasts, the numpy way
    assert diffkin.joint_rates(MINI, MINI.home, np.ones((3, 6))).shape == (3, 7)


@pytest.mark.parametrize(
    "args, kw, match",
    [((np.tile(MINI.home, (2, 1)), [0, 0, 0]), {}, r"q0 must be one configuration of shape \(7,\),"
      r" got \(2, 7\)"),
     ((MINI.home, [0, 0]), {}, r"goal must have shape \(\.\.\., 3\), got shape \(2,\)"),
     ((MINI.home, [np.nan, 0, 0]), {}, r"goal must be finite, got nan at index \(0,\)"),
     ((MINI.home, [0, 0, 0]), {"steps": 0}, r"steps must be >= 1, got 0"),
     ((MINI.home, [0, 0, 0]), {"damping": -1}, r"damping must be a finite number >= 0"),
     ((MINI.home, [0, 0, 0]), {"gain": np.nan}, r"gain must be a positive number")],
)  # fmt: skip
def test_bad_move_linear(args, kw, match):
    raises(InputError, match, diffkin.move_linear, MINI, *args, **kw)


@pytest.mark.parametrize(
    "kw",
    [{"goal": np.zeros((2, 3))}, {"steps": 1.5}, {"steps": "10"}, {"settle": 1.5}],
    ids=["goal batch", "steps 1.5", "steps str", "settle 1.5"],
)
def test_move_linear_options_of_wrong_type_are_input_errors(kw):
    args = {"goal": [0.0, 0.0, 0.0], **kw}
    raises(InputError, "goal|steps|settle", diffkin.move_linear, MINI, MINI.home, **args)


# ------------------------------------------------------------------ load(): names
@pytest.mark.parametrize("name", ["nosuchbot", "PLANAR2R", " planar2r"])
def test_unknown_robot_names_list_the_builtins(name):
    msg = raises(UnknownRobotError, rf"unknown robot '{name}': not a file, and not a built-in "
                 r"robot; built-ins are ", kinchain.load, name)  # fmt: skip
    for builtin in kinchain.builtin_names():
        assert builtin in msg
    assert isinstance(UnknownRobotError("x"), KeyError) and str(UnknownRobotError("x")) == "x"


@pytest.mark.parametrize("name", ["minibot7r.toml", "x.urdf", "robots/x"])
def test_missing_robot_files_say_no_such_file(name):
    msg = raises(UnknownRobotError, rf"^{name}: no such file", kinchain.load, name)
    assert "built-ins are" not in msg
    hint = "the built-in robot is named 'minibot7r'"
    assert (hint in msg) == (name == "minibot7r.toml")


@pytest.mark.parametrize("name", [None, 3, ["planar2r"]])
def test_robot_names_of_wrong_type_are_kinchain_errors(name):
    msg = r"not a built-in robot; built-ins are iiwa14, minibot7r"
    raises(UnknownRobotError, msg, kinchain.load, name)


@pytest.mark.parametrize(
    "kw, exc, match",
    [({"L3": 1.0}, RobotFileError, r"cannot override \['L3'\]; this robot's parameters are "
      r"\['L1', 'L2'\]"),
     ({"L1": "0.5"}, InputError, r"parameter override L1='0\.5' must be a finite number"),
     ({"L1": None}, InputError, r"override L1=None must be a finite number \(SI units: metres, "
      r"or radians where "),
     ({"L1": np.nan}, InputError, r"override L1=nan must be a finite number"),
     ({"L1": [0.5]}, InputError, r"override L1=\[0\.5\] must be a finite number")],
)  # fmt: skip
def test_bad_parameter_overrides(kw, exc, match):
    raises(exc, match, kinchain.load, "planar2r", **kw)


def test_a_robot_name_too_long_for_a_path_is_a_kinchain_error():
    raises(UnknownRobotError, "unknown robot", kinchain.load, "x" * 5000)


def test_parameter_overrides_are_si_for_lengths_and_angles(tmp_path):
    """An override is SI whatever the parameter is used for: metres for a length, radians
    for an angle (it used to be divided by the file's length unit in both cases)."""
    path = tmp_path / "p.toml"
    path.write_text(
        GOOD_TOML.replace("[units]", "[parameters]\nL = 500\nTWIST = 90\n\n[units]")
        .replace("a = 500", 'a = "L"')
        .replace("alpha = 0", 'alpha = "TWIST"', 1)
        .replace("theta = 0", 'theta = "-TWIST"', 1)
    )
    robot = kinchain.load(path)
    assert (robot.dh[0].a, robot.dh[0].alpha, robot.dh[0].theta) == (0.5, np.pi / 2, -np.pi / 2)
    robot = kinchain.load(path, L=0.3, TWIST=0.25)
    assert (robot.dh[0].a, robot.dh[0].alpha, robot.dh[0].theta) == (0.3, 0.25, -0.25)
    assert kinchain.load("quadruped_leg", L1=0.06).dh[0].a == 0.06


# ------------------------------------------------------------------ robot files (TOML)
GOOD_TOML = """\
name = "arm2"
description = "two joints"
source = "test"
convention = "standard"

[units]
length = "mm"
angle = "deg"

[[joints]]
name = "shoulder"
type = "revolute"
a = 500
alpha = 0
d = 0
theta = 0
lower = -180
upper = 180
home = 0

[[joints]]
name = "elbow"
type = "revolute"
a = 400
alpha = 0
d = 0
theta = 0
lower = -170
upper = 170
home = 90
"""
# line numbers in GOOD_TOML: 1 name, 7 length, 8 angle, 10 [[joints]] #1, 11 its name,
# 13 a, 14 alpha, 17 lower, 19 home, 21 [[joints]] #2, 22 its name, 30 home


def edit(old: str, new: str, count: int = 1) -> str:
    assert old in GOOD_TOML, old
    return GOOD_TOML.replace(old, new, count)


BAD_TOML = [
    ("typo alpah", edit("alpha = 0\n", "alpah = 0\n"),
     r"r\.toml, line 14 joint #1 key 'alpah': unknown key; allowed keys are \['a', 'alpha', 'd', "
     r"'home', 'lower', 'name', 'theta', 'type', 'upper'\]"),
    ("typo in joint 2", edit("home = 90", "hmoe = 90"), r"line 30 joint #2 key 'hmoe': unknown "
     r"key"),
    ("quoted typo", edit("alpha = 0\n", '"alpah" = 0\n'), r"line 14 joint #1 key 'alpah': unknown"),
    ("top-level typo", edit("convention =", "conventoin ="), r"line 4 key 'conventoin': unknown "
     r"key;"
     r" allowed keys are \['base', 'convention', 'description', 'joints', 'name', 'parameters'"),
    ("units typo", edit('length = "mm"', 'lenght = "mm"'), r"line 7 \[units\] key 'lenght': unknown"
     r" key; allowed keys are \['angle', 'length'\]"),
    ("missing alpha", edit("alpha = 0\n", ""), r"line 10 joint #1: missing required key 'alpha'"),
    ("missing type", edit('type = "revolute"\n', ""), r"joint #1 key 'type': must be one of "
     r"\['revolute', 'prismatic', 'fixed'\], got None"),
    ("empty joint name", edit('name = "shoulder"\n', 'name = ""\n'), r"line 11 joint #1 key "
     r"'name': empty; every joint needs a unique name"),
    ("missing convention", edit('convention = "standard"\n', ""), r"r\.toml, top level: missing "
     r"required key 'convention'"),
    ("no joints", GOOD_TOML.split("[[joints]]")[0], r"top level: missing required key 'joints'"),
    ("inch", edit('length = "mm"', 'length = "inch"'), r"line 7 \[units\] key 'length': unknown "
     r"unit"
     r" 'inch'; allowed: \['m', 'mm'\]"),
    ("grad", edit('angle = "deg"', 'angle = "grad"'), r"line 8 \[units\] key 'angle': unknown unit "
     r"'grad'; allowed: \['deg', 'rad'\]"),
    ("unit list", edit('length = "mm"', 'length = ["mm"]'), r"unknown unit \['mm'\]; allowed: "
     r"\['m'"),
    ("unit number", edit('length = "mm"', "length = 0.001"), r"unknown unit 0.001; allowed"),
    ("convention", edit('"standard"', '"craig"'), r"line 4 key 'convention': must be 'standard' or "
     r"'modified', got 'craig'"),
    ("joint type", edit('type = "revolute"', 'type = "hinge"'), r"line 12 joint #1 key 'type': must"
     r" be one of \['revolute', 'prismatic', 'fixed'\], got 'hinge'"),
    ("lower > upper", edit("lower = -180\nupper = 180", "lower = 180\nupper = -180"),
     r"line 17 joint #1 key 'lower': lower 180 is above upper -180"),
    ("home outside", edit("home = 90", "home = 175"), r"line 30 joint #2 key 'home': home 175 is "
     r"outside \[-170, 170\]"),
    ("duplicate names", edit('name = "elbow"', 'name = "shoulder"'), r"line 22 joint #2 key 'name':"
     r" duplicate joint name 'shoulder'; names must be unique"),
    ("malformed value", edit("alpha = 0\n", "alpha = = 0\n"), r"r\.toml, line 14, column 9: "
     r"malformed TOML: Invalid value$"),
    ("unclosed header", GOOD_TOML + "[[joints]\n", r"line 31, column 9: malformed TOML: Expected "
     r"'\]\]'"),
    ("string for number", edit("a = 500", 'a = "500"'), r"line 13 joint #1 key 'a': '500' is "
     r"neither a number nor a parameter \[\]"),
    ("bool for number", edit("a = 500", "a = true"), r"line 13 joint #1 key 'a': must be a number, "
     r"got True"),
    ("list for number", edit("a = 500", "a = [500]"), r"key 'a': must be a number, got \[500\]"),
    ("date for number", edit("a = 500", "a = 1979-05-27"), r"must be a number, got datetime\.date"),
    ("nan", edit("alpha = 0\n", "alpha = nan\n"), r"line 14 joint #1 key 'alpha': must be finite, "
     r"got nan"),
    ("inf", edit("lower = -180", "lower = -inf"), r"line 17 joint #1 key 'lower': must be finite, "
     r"got -inf"),
    ("name not string", edit('name = "arm2"', "name = 2"), r"line 1 key 'name': must be a string, "
     r"got 2"),
    ("name empty", edit('name = "arm2"', 'name = ""'), r"line 1 key 'name': must be a non-empty "
     r"str"),
    ("joints not tables", GOOD_TOML.split("[units]")[0] + "joints = 3\n[units]"
     + GOOD_TOML.split("[units]")[1].split("[[joints]]")[0], r"key 'joints': need at least one "
     r"\[\[joints\]\] table"),
    ("fixed row with limits", edit('type = "revolute"', 'type = "fixed"'), r"line 17 joint #1 key "
     r"'lower': a fixed row has no joint variable; remove it"),
    ("base not table", edit("[units]", "base = 1\n[units]"), r"line 6 key 'base': must be a table "
     r"with 'xyz' and/or 'rpy'"),
    ("base short", GOOD_TOML + "[base]\nxyz = [0, 0]\n", r"line 32 \[base\] key 'xyz': must be a "
     r"list of 3 numbers, got \[0, 0\]"),
    ("base nan", GOOD_TOML + "[base]\nxyz = [0, 0, nan]\n", r"line 32 \[base\] key 'xyz': must be a"
     r" list of 3 finite numbers, got \[0, 0, nan\]"),
    ("tool inf", GOOD_TOML + "[tool]\nrpy = [0, inf, 0]\n", r"line 32 \[tool\] key 'rpy': must be a"
     r" list of 3 finite numbers"),
    ("tool typo", GOOD_TOML + "[tool]\nxzy = [0, 0, 1]\n", r"line 32 \[tool\] key 'xzy': unknown "
     r"key; allowed keys are \['rpy', 'xyz'\]"),
    ("parameter not number", edit("[units]", '[parameters]\nL1 = "long"\n\n[units]'),
     r"line 7 \[parameters\] key 'L1': must be a number, got 'long'"),
    ("unknown parameter", edit("a = 500", 'a = "L9"'), r"line 13 joint #1 key 'a': 'L9' is neither"
     r" a number nor a parameter \[\]"),
    ("empty file", "", r"top level: missing required key 'convention'"),
    ("not toml", "robot: arm\n", r"line 1, column 6: malformed TOML"),
    ("nested 2000 deep", "x = " + "[" * 2000 + "]" * 2000 + "\n" + GOOD_TOML,
     r"r\.toml: malformed TOML: nested more than 32 levels deep \(arrays, tables\)$"),
    ("name nested 900 deep", edit('name = "arm2"', "name = " + "[" * 900 + "]" * 900),
     r"r\.toml: malformed TOML: nested more than 32 levels deep"),
]  # fmt: skip


@pytest.mark.parametrize("label, text, match", BAD_TOML, ids=[c[0] for c in BAD_TOML])
def test_bad_robot_files(tmp_path, label, text, match):
    path = tmp_path / "r.toml"
    path.write_text(text, encoding="utf-8")
    msg = raises(RobotFileError, match, kinchain.load, path)
    assert msg.startswith(str(path))


def test_good_robot_file_and_byte_order_mark(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text(GOOD_TOML, encoding="utf-8")
    robot = kinchain.load(path)
    np.testing.assert_allclose(robot.fk([0.0, 0.0])[:3, 3], [0.9, 0, 0], atol=1e-15)
    path.write_text("\ufeff" + GOOD_TOML, encoding="utf-8")  # Windows editors add one
    assert kinchain.load(path).dof == 2


@pytest.mark.parametrize(
    "data, match",
    [(b"\xff\xfe\x00n", r"r\.toml, line 1: not a UTF-8 text file \(byte 0xff at offset 0\); robot "
      r"files are UTF-8 TOML"),
     (GOOD_TOML.encode().replace(b"two joints", b"two \xe9 joints"), r"line 2: not a UTF-8 text")],
)  # fmt: skip
def test_robot_file_that_is_not_utf8(tmp_path, data, match):
    path = tmp_path / "r.toml"
    path.write_bytes(data)
    raises(RobotFileError, match, kinchain.load, path)


def test_robot_file_paths_that_cannot_be_read(tmp_path):
    (tmp_path / "dir.toml").mkdir()
    raises(RobotFileError, r"dir\.toml: is a directory, not a robot file", kinchain.load,
           tmp_path / "dir.toml")  # fmt: skip
    other = tmp_path / "robot.json"
    other.write_text("{}")
    raises(UnknownRobotError, r"unsupported robot file type '\.json'; kinchain reads \.toml and "
           r"\.urdf", kinchain.load, other)  # fmt: skip


# ------------------------------------------------------------------ URDF (cases missing from
# tests/test_urdf.py: its malformed-XML, unknown-type, loop and unknown-tip tests are not repeated)
URDF = """<?xml version="1.0"?>
<robot name="u">
  <link name="a"/>
  <link name="b"/>
  <joint name="j" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="AXIS"/>
    <limit lower="LOWER" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def urdf(tmp_path, text, name="u.urdf"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def one_urdf(axis="0 0 1", lower="-1"):
    return URDF.replace("AXIS", axis).replace("LOWER", lower)


BAD_URDF = [
    ("unclosed at end of file", one_urdf().replace("</robot>\n", ""),
     r"u\.urdf, line 11, column 1: malformed XML: no element found"),
    ("unclosed joint", one_urdf().replace("  </joint>\n", ""), r"line 10, column 3: malformed XML: "
     r"mismatched tag"),
    ("empty file", "", r"line 1, column 1: malformed XML: no element found"),
    ("not xml", "robot: arm", r"line 1, column 1: malformed XML: syntax error"),
    ("self loop", one_urdf().replace('<child link="b"/>', '<child link="a"/>'),
     r"line 5, joint 'j': closes a loop through links \['a'\]; a URDF must be a tree"),
    ("empty joint type", one_urdf().replace('type="revolute"', 'type=""'), r"joint 'j': unknown "
     r"type ''; URDF joint types are \['revolute', 'continuous', 'prismatic', 'fixed'"),
    ("axis nan", one_urdf(axis="nan 0 1"), r'line 5, joint \'j\': <axis xyz="nan 0 1"> must be 3 '
     r"finite numbers"),
    ("axis 4 numbers", one_urdf(axis="0 0 1 0"), r'<axis xyz="0 0 1 0"> must be 3 finite numbers'),
    ("limit -inf", one_urdf(lower="-inf"), r'<limit lower="-inf"> must be a finite number'),
    ("limit empty", one_urdf(lower=""), r'<limit lower=""> must be a finite number'),
    ("limit overflow", one_urdf(lower="-1e400"), r'<limit lower="-1e400"> must be a finite number'),
    ("no links", '<robot name="x"><joint name="j" type="fixed"/></robot>', r"<robot> declares no "
     r"<link>"),
    ("namespaced root", '<r:robot xmlns:r="x"><link name="a"/></r:robot>', r"root element is "
     r"<\{x\}robot>; a URDF needs <robot>"),
    ("entity expansion bomb", '<?xml version="1.0"?>\n<!DOCTYPE r [<!ENTITY a "aaaaaaaaaa">'
     + "".join(f'<!ENTITY {chr(98 + i)} "' + f"&{chr(97 + i)};" * 10 + '">' for i in range(9))
     + ']>\n<robot name="&j;"><link name="a"/></robot>', r"line 3, column 1: malformed XML: limit "
     r"on input amplification factor"),
]  # fmt: skip


@pytest.mark.parametrize("label, text, match", BAD_URDF, ids=[c[0] for c in BAD_URDF])
def test_bad_urdf_files(tmp_path, label, text, match):
    path = urdf(tmp_path, text)
    msg = raises(RobotFileError, match, read_urdf, path)
    assert msg.startswith(str(path))


def test_urdf_tip_above_base_and_non_utf8(tmp_path):
    path = urdf(tmp_path, one_urdf())
    raises(RobotFileError, r"tip_link 'a' is not a descendant of base_link 'b'", read_urdf, path,
           base_link="b", tip_link="a")  # fmt: skip
    raises(
        InputError, r"base_link must be a link name \(str\), got 3", read_urdf, path, base_link=3
    )
    binary = tmp_path / "bin.urdf"
    binary.write_bytes(b'<robot name="\xff"><link name="a"/></robot>')
    msg = r"bin\.urdf, line 1, column 14: malformed XML: not well-formed \(invalid token\)"
    raises(RobotFileError, msg, read_urdf, binary)


def test_urdf_huge_axis_is_normalized_without_overflow(tmp_path):
    robot = read_urdf(urdf(tmp_path, one_urdf(axis="1e300 1e300 0")))
    np.testing.assert_allclose(robot.joints[0].pre[:3, 2], [2**-0.5, 2**-0.5, 0], atol=1e-15)
    robot = read_urdf(urdf(tmp_path, one_urdf(axis="1e-10 0 0")))
    np.testing.assert_allclose(robot.joints[0].pre[:3, 2], [1, 0, 0], atol=1e-15)


# ------------------------------------------------------------------ the command line
def cli_error(capsys, *argv, match: str, code: int = 2) -> str:
    """Run the CLI in-process: one line `kinchain: error: ...` on stderr, exit code 2."""
    with pytest.raises(SystemExit) as info:
        cli_main([str(a) for a in argv])
    assert info.value.code == code
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert len(lines) == 1, out.err
    assert lines[0].startswith("kinchain: error: "), lines[0]
    assert "Traceback" not in out.err
    assert pytest.importorskip("re").search(match, lines[0]), (match, lines[0])
    return lines[0]


POS = ["--position", "0.3", "0", "-0.8"]
BAD_CLI = [
    ("fk no robot", ["fk"], r"the following arguments are required: robot, Q \(see 'kinchain fk "
     r"--help'\)"),
    ("fk too few", ["fk", "planar2r", "0"], r"planar2r has 2 joints \(shoulder, elbow\); got 1 for "
     r"Q"),  # none: the home
    ("fk overflow", ["fk", "planar2r", "1e400", "0"], r"Q must be finite numbers, got \[inf, "
     r"0.0\]"),
    ("fk hex", ["fk", "planar2r", "0x10", "0"], r"argument Q: invalid float value: '0x10'"),
    ("fk unknown robot", ["fk", "nosuchbot", "0"], r"unknown robot 'nosuchbot': .*built-ins are "
     r"iiwa14, minibot7r, panda, planar2r, puma560, quadruped_leg, ur5"),
    ("fk directory", ["fk", "DIR", "0"], r"is a directory, not a robot file"),
    ("fk input and q", ["fk", "planar2r", "0", "0", "--input", "x.csv"], r"--input takes no Q "
     r"values, --json or --frames"),
    ("fk empty csv", ["fk", "planar2r", "--input", "EMPTY"], r"empty\.csv: contains no joint "
     r"values; need 2 per line"),
    ("fk complex npy", ["fk", "planar2r", "--input", "COMPLEX"], r"c\.npy: joint values must be "
     r"real, got complex values"),
    ("fk string npy", ["fk", "planar2r", "--input", "STRINGS"], r"s\.npy: joint values must be a "
     r"real number or an array"),
    ("fk nan npy", ["fk", "planar2r", "--input", "NAN"], r"n\.npy: joint values must be finite|"
     r"q must be finite, got nan at index \(1, 0\)"),
    ("fk ragged csv", ["fk", "planar2r", "--input", "RAGGED"], r"cannot read joint values \(the "
     r"number of columns changed"),
    ("fk binary robot", ["fk", "BINARY", "0"], r"bin\.toml, line 1: not a UTF-8 text file"),
    ("fk output dir", ["fk", "planar2r", "--input", "GOOD", "--output", "/nonexistent/o.csv"],
     r"/nonexistent/o\.csv: folder '/nonexistent' does not exist"),
    ("jacobian nan", ["jacobian", "planar2r", "0", "nan"], r"Q must be finite numbers"),
    ("jacobian frame", ["jacobian", "planar2r", "0", "0", "--frame", "tool"], r"argument --frame: "
     r"invalid choice: 'tool' \(choose from '?base'?, '?local'?\)"),
    ("jacobian bad file", ["jacobian", "BADTOML", "0"], r"bad\.toml, line 2, column 10: malformed "
     r"TOML"),
    ("ik no position", ["ik", "planar2r"], r"the following arguments are required: --position"),
    ("ik position words", ["ik", "planar2r", "--position", "a", "b", "c"], r"argument --position: "
     r"invalid float value: 'a'"),
    ("ik position inf", ["ik", "planar2r", "--position", "0", "0", "inf"], r"--position must be "
     r"finite, got inf at index \(2,\)"),
    ("ik rpy inf", ["ik", "minibot7r", *POS, "--rpy", "inf", "0", "0"], r"--rpy must be finite, "
     r"got inf at index \(0,\)"),
    ("ik quaternion nan", ["ik", "minibot7r", *POS, "--quaternion", "nan", "0", "0", "1"],
     r"--quaternion must be finite, got nan"),
    ("ik quaternion 0", ["ik", "minibot7r", *POS, "--quaternion", "0", "0", "0", "0"], r"norm 0"),
    ("ik matrix det -1", ["ik", "minibot7r", *POS, "--matrix", *"10001000", "-1"],
     r"orthonormal rotation block with det \+1 .*det R = -1"),
    ("ik two orientations", ["ik", "minibot7r", *POS, "--rpy", "0", "0", "0", "--quaternion",
     "1", "0", "0", "0"], r"argument --quaternion: not allowed with argument --rpy"),
    ("ik seed negative", ["ik", "minibot7r", *POS, "--seed", "-1"], r"seed must be an integer in "
     r"\[0, 2\*\*62\], got -1"),
    ("ik seed huge", ["ik", "minibot7r", *POS, "--seed", str(2**70)], r"seed must be an integer in "
     r"\[0, 2\*\*62\], got 1180591620717411303424"),
    ("ik seed float", ["ik", "minibot7r", *POS, "--seed", "1.5"], r"invalid int value: '1.5'"),
    ("ik q0 short", ["ik", "minibot7r", *POS, "--q0", "0", "0"], r"got 2 for --q0"),
    ("ik q0 nan", ["ik", "minibot7r", *POS, "--q0", *["0"] * 6, "nan"], r"--q0 must be finite"),
    ("ik method", ["ik", "planar2r", *POS, "--method", "newton"], r"argument --method: invalid "
     r"choice: 'newton'"),
    ("ik decoupled planar", ["ik", "planar2r", *POS, "--method", "decoupled"], r"method "
     r"'decoupled' needs full poses"),
    ("ik analytic minibot", ["ik", "minibot7r", *POS, "--method", "analytic"], r"has no "
     r"closed-form IK: it has 7 joints \(RRRRRRR\).*Closed forms exist for: planar 2R"),
    ("ik all dls", ["ik", "planar2r", *POS, "--method", "dls", "--all"], r"--all lists the "
     r"closed-form branches: use it with --method analytic"),
    ("show no robot", ["show"], r"the following arguments are required: robot"),
    ("show unknown", ["show", "nosuchbot"], r"unknown robot 'nosuchbot'"),
    ("show binary", ["show", "BINARY"], r"not a UTF-8 text file"),
    ("robots extra", ["robots", "extra"], r"unrecognized arguments: extra"),
    ("plot no output", ["plot", "planar2r", "0", "0"], r"required: -o/--output"),
    ("plot q count", ["plot", "planar2r", "0", "-o", "OUT.png"], r"got 1 for Q"),
    ("plot format", ["plot", "planar2r", "0", "0", "-o", "OUT.xyz"], r".*out\.xyz: unknown "
     r"format 'xyz'; use one of .*\.pdf, .*\.png, .*\.svg"),
    ("plot max-iter 0", ["plot", "planar2r", "--ik", *POS, "--max-iter", "0", "-o", "OUT.png"],
     r"--max-iter must be a positive integer, got 0"),
    ("plot ik no position", ["plot", "planar2r", "--ik", "-o", "OUT.png"], r"--ik needs "
     r"--position"),
    ("plot position without ik", ["plot", "planar2r", "0", "0", *POS, "-o", "OUT.png"],
     r"--position is used with --ik"),
    ("plot missing dir", ["plot", "planar2r", "0", "0", "-o", "/nonexistent/x.png"], r"folder "
     r"'/nonexistent' does not exist"),
    ("workspace samples 0", ["workspace", "planar2r", "-o", "OUT.png", "--samples", "0"],
     r"--samples must be a positive integer, got 0"),
    ("workspace seed", ["workspace", "planar2r", "-o", "OUT.png", "--seed", "-1"], r"--seed must be"
     r" a non-negative integer, got -1"),
    ("workspace samples word", ["workspace", "planar2r", "-o", "OUT.png", "--samples", "many"],
     r"argument --samples: invalid int value: 'many'"),
    ("demo format", ["demo", "-o", "OUT.doc"], r"unknown format 'doc'"),
    ("unknown command", ["frobnicate"], r"invalid choice: 'frobnicate'"),
    ("no command", [], r"the following arguments are required: COMMAND"),
]  # fmt: skip


@pytest.fixture
def cli_files(tmp_path):
    files = {"DIR": tmp_path, "OUT": tmp_path / "out"}
    (tmp_path / "empty.csv").write_text("")
    files["EMPTY"] = tmp_path / "empty.csv"
    np.save(tmp_path / "c.npy", np.ones((2, 2)) * 1j)
    files["COMPLEX"] = tmp_path / "c.npy"
    np.save(tmp_path / "s.npy", np.array([["a", "b"]]))
    files["STRINGS"] = tmp_path / "s.npy"
    np.save(tmp_path / "n.npy", np.array([[0.0, 0.0], [np.nan, 0.0]]))
    files["NAN"] = tmp_path / "n.npy"
    (tmp_path / "r.csv").write_text("0, 0\n0, 0, 0\n")
    files["RAGGED"] = tmp_path / "r.csv"
    (tmp_path / "g.csv").write_text("0, 0\n")
    files["GOOD"] = tmp_path / "g.csv"
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe")
    files["BINARY"] = tmp_path / "bin.toml"
    (tmp_path / "bad.toml").write_text('name = "x"\nbroken = \n')
    files["BADTOML"] = tmp_path / "bad.toml"
    return files


@pytest.mark.parametrize("label, argv, match", BAD_CLI, ids=[c[0] for c in BAD_CLI])
def test_cli_bad_arguments_print_one_error_line(capsys, cli_files, label, argv, match):
    def sub(a: str) -> str:
        for key, value in cli_files.items():
            if a == key or a.startswith(key + "."):
                return str(value) + a[len(key) :]
        return a

    cli_error(capsys, *[sub(a) for a in argv], match=match)


def test_cli_internal_errors_are_one_line_too(capsys, monkeypatch):
    from kinchain.cli.commands import robots

    def boom(args):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(robots, "run", boom)
    monkeypatch.delenv("KINCHAIN_TRACEBACK", raising=False)
    cli_error(capsys, "robots", match=r"internal error \(ZeroDivisionError: a bug\); please report "
              r"it \(set KINCHAIN_TRACEBACK=1 for the traceback\)")  # fmt: skip
    monkeypatch.setenv("KINCHAIN_TRACEBACK", "1")
    with pytest.raises(ZeroDivisionError):
        cli_main(["robots"])


def test_cli_unreachable_ik_exits_1_with_a_reason(capsys):
    assert cli_main(["ik", "planar2r", "--position", "5", "0", "0"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "kinchain: IK did not succeed: target unreachable: beyond the reach of the chain"
    ]


def test_cli_subprocess_error_is_one_line_without_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "kinchain", "ik", "minibot7r", *POS, "--seed", str(2**70)],
        capture_output=True,
        text=True,
        timeout=120,
        env={**__import__("os").environ, "PYTHONPATH": str(Path(kinchain.__file__).parents[1])},
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.splitlines() == [
        "kinchain: error: seed must be an integer in [0, 2**62], got 1180591620717411303424"
    ]


def strict_json(text: str):
    def refuse(constant):
        raise ValueError(f"not JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize(
    "argv, code, keys",
    [
        (["fk", "minibot7r", *["0.1"] * 7, "--json", "--frames"], 0, {"T", "frames", "rpy"}),
        (["jacobian", "minibot7r", *["0"] * 7, "--json"], 0, {"J", "rank", "condition_number"}),
        (["jacobian", "planar2r", "0", "0", "--json", "--frame", "local"], 0, {"singular_values"}),
        (["ik", "minibot7r", *POS, "--json"], 0, {"success", "message", "position_error"}),
        (["ik", "planar2r", "--position", "5", "0", "0", "--json"], 1, {"success", "message"}),
        (["ik", "planar2r", "--position", "0.5", "0.3", "0", "--all", "--json"], 0, {"solutions"}),
        (["ik", "quadruped_leg", "--position", "1", "1", "1", "--all", "--json"], 1, {"solutions"}),
    ],
)  # fmt: skip
def test_cli_json_output_is_valid_json(capsys, argv, code, keys):
    assert cli_main(argv) == code
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    d = strict_json(out)
    assert keys <= set(d) and d["robot"] in argv
    if argv[0] == "jacobian" and argv[1] == "minibot7r":  # singular home: cond = inf -> null
        assert d["condition_number"] is None and d["rank"] < 6


# ------------------------------------------------ robot files that are not regular files
def _load_in_a_subprocess(path: Path) -> subprocess.CompletedProcess:
    """``kinchain show PATH`` in a child with a time limit: a read that blocks or never
    ends fails the test instead of hanging it."""
    return subprocess.run(
        [sys.executable, "-m", "kinchain", "show", str(path)],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
@pytest.mark.parametrize("name", ["x.toml", "x.urdf"])
def test_a_named_pipe_called_like_a_robot_file_is_refused_without_blocking(tmp_path, name):
    os.mkfifo(tmp_path / name)
    done = _load_in_a_subprocess(tmp_path / name)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert f"{name}: is a named pipe, not a" in done.stderr


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="needs /dev/zero")
@pytest.mark.parametrize("name", ["z.toml", "z.urdf"])
def test_a_robot_file_linked_to_an_endless_device_is_refused_before_reading(tmp_path, name):
    (tmp_path / name).symlink_to("/dev/zero")
    done = _load_in_a_subprocess(tmp_path / name)
    assert done.returncode == 2 and "is a character device, not a" in done.stderr
    with pytest.raises(kinchain.RobotFileError, match="is a character device"):
        kinchain.load(tmp_path / name)


def test_a_robot_file_over_the_size_limit_is_refused_by_its_size(tmp_path, monkeypatch):
    from kinchain.io import files as _files

    path = tmp_path / "big.urdf"
    path.write_text("<robot name='b'>" + " " * 5000 + "</robot>")
    monkeypatch.setattr(_files, "MAX_ROBOT_FILE", 4096)
    with pytest.raises(kinchain.RobotFileError, match=r"big.urdf: larger than 4,096 bytes"):
        kinchain.load(path)


@pytest.mark.parametrize(
    ("call", "where"),
    [(lambda: kik.solve_all(None, np.eye(4)), "solve_all"),
     (lambda: kik.solve_all("ur5", np.eye(4)), "solve_all"),
     (lambda: kik.arm_angle(None, np.zeros(7)), "arm_angle")],
)  # fmt: skip
def test_a_robot_that_is_not_one_is_an_input_error(call, where):
    with pytest.raises(InputError, match=rf"{where}: robot must be a kinchain.Robot"):
        call()


def test_redundancy_values_that_broadcast_to_too_many_targets_are_refused_first():
    """(100000, 1) arm angles against 1,000 poses: 1e8 targets (11.9 GiB before), refused
    before anything that size is allocated, naming the size."""
    import tracemalloc

    iiwa = kinchain.load("iiwa14")
    T = iiwa.fk(np.random.default_rng(0).uniform(-1, 1, (1000, 7)))
    psi = kik.Redundancy.arm_angle(np.zeros((100000, 1)))
    tracemalloc.start()
    try:
        for call in (lambda: kik.solve_all(iiwa, T, redundancy=psi),
                     lambda: iiwa.ik(T, method="analytic", redundancy=psi)):  # fmt: skip
            with pytest.raises(InputError, match=r"\(100000, 1000\): 100,000,000 targets, about"):
                call()
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 * 2**20
