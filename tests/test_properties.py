"""Property tests (hypothesis) on random DH chains: 1-8 joints, random a/alpha/d/theta,
mixed revolute/prismatic, both conventions, optional fixed rows, random base and tool.

FK equals the independent product of DH matrices, the last frame is FK, the Jacobian matches
finite differences (any link, any point), a batch equals its single evaluations, IK success
claims are true, and generated bad input raises nothing but KinchainError subclasses.
Reproducible: derandomized, no example database (hypothesis also mixes in constants found in
the loaded modules, so the examples depend on which test files run in the session; the same
command gives the same examples). Show the number of examples per test with
``python -m pytest tests/test_properties.py --hypothesis-show-statistics``.
"""

from __future__ import annotations

import dataclasses
import tomllib
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import kinchain
from conftest import independent_fk, numeric_jacobian, pose_errors, rodrigues, rpy_matrix, transform
from kinchain import DHRow, Robot
from kinchain.io.urdf import read_urdf
from kinchain.rotations import matrix_from_rotvec

PROFILE = settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
FINITE = {"allow_nan": False, "allow_infinity": False}


def unit(lo: float, hi: float):
    return st.floats(lo, hi, **FINITE)


@st.composite
def rigid(draw) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_rotvec(draw(hnp.arrays(float, 3, elements=unit(-3.0, 3.0))))
    T[:3, 3] = draw(hnp.arrays(float, 3, elements=unit(-1.0, 1.0)))
    return T


@st.composite
def dh_rows(draw, min_joints: int = 1, max_joints: int = 8) -> list[DHRow]:
    n = draw(st.integers(min_joints, max_joints))
    rows: list[DHRow] = []
    for i in range(n):
        if draw(st.integers(0, 5)) == 0:  # a fixed row before this joint, one time in six
            a, alpha, d, theta = (draw(unit(-0.5, 0.5)), draw(unit(-np.pi, np.pi)),
                                  draw(unit(-0.5, 0.5)), draw(unit(-np.pi, np.pi)))  # fmt: skip
            rows.append(DHRow(f"fixed{i}", "fixed", a, alpha, d, theta))
        kind = draw(st.sampled_from(["revolute", "revolute", "prismatic"]))
        span = np.pi if kind == "revolute" else 0.5
        lo, hi = -draw(unit(0.1, span)), draw(unit(0.1, span))
        rows.append(
            DHRow(
                f"j{i}",
                kind,
                draw(unit(-0.6, 0.6)),
                draw(unit(-np.pi, np.pi)),
                draw(unit(-0.6, 0.6)),
                draw(unit(-np.pi, np.pi)),
                lo,
                hi,
                0.0,
            )
        )
    return rows


@st.composite
def chains(draw, min_joints: int = 1, max_joints: int = 8) -> tuple[Robot, np.ndarray]:
    rows = draw(dh_rows(min_joints, max_joints))
    convention = draw(st.sampled_from(["standard", "modified"]))
    base = draw(st.none() | rigid())
    tool = draw(st.none() | rigid())
    robot = Robot.from_dh(rows, convention, name="random", base=base, tool=tool)
    return robot, np.eye(4) if base is None else base


@st.composite
def chain_and_q(draw, min_joints: int = 1, max_joints: int = 8, batch: int = 4):
    """(robot, reference, Q): ``reference`` is what conftest's independent_fk reads (dh,
    convention, base, tool) with the base as given to from_dh: ``robot.base`` also holds the
    DH table's leading fixed rows, which independent_fk multiplies in a second time."""
    robot, base = draw(chains(min_joints, max_joints))
    ref = SimpleNamespace(dh=robot.dh, convention=robot.convention, base=base, tool=robot.tool)
    u = draw(hnp.arrays(float, (batch, robot.dof), elements=unit(0.0, 1.0)))
    return robot, ref, np.minimum(robot.lower + u * (robot.upper - robot.lower), robot.upper)


# ------------------------------------------------------------------ forward kinematics
@PROFILE
@given(chain_and_q())
def test_fk_equals_the_independent_product_of_dh_matrices(case):
    robot, ref, Q = case
    np.testing.assert_allclose(robot.fk(Q), independent_fk(ref, Q), rtol=0, atol=1e-12)
    assert robot.within_limits(Q).all()


@PROFILE
@given(chain_and_q())
def test_last_frame_is_fk_and_frames_are_rigid(case):
    robot, ref, Q = case
    F = robot.frames(Q)
    assert F.shape == (len(Q), robot.dof + 1, 4, 4)
    np.testing.assert_allclose(F[:, -1], robot.fk(Q), rtol=0, atol=1e-12)
    np.testing.assert_allclose(F[:, 0], np.broadcast_to(F[0, 0], F[:, 0].shape), atol=0)
    R = F[..., :3, :3]
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-12)  # fmt: skip
    assert np.all(F[..., 3, :] == [0.0, 0.0, 0.0, 1.0])


@PROFILE
@given(chain_and_q(batch=2))
def test_jacobian_matches_finite_differences(case):
    robot, ref, Q = case
    for q in Q:
        assert np.abs(robot.jacobian(q) - numeric_jacobian(robot.fk, q)).max() < 1e-8


@PROFILE
@given(chain_and_q(batch=1), st.data())
def test_jacobian_of_any_link_and_point_matches_finite_differences(case, data):
    robot, ref, Q = case
    q = Q[0]
    link = data.draw(st.integers(0, robot.dof), label="link")
    point = data.draw(hnp.arrays(float, 3, elements=unit(-0.5, 0.5)), label="point")
    frame = data.draw(st.sampled_from(["base", "local"]), label="frame")

    def at_point(qq):
        T = robot.frames(qq)[link].copy()
        T[:3, 3] = T[:3, :3] @ point + T[:3, 3]
        return T

    J_num = numeric_jacobian(at_point, q)
    if frame == "local":  # rows re-expressed in frame `link`
        R = at_point(q)[:3, :3]
        J_num = np.vstack([R.T @ J_num[:3], R.T @ J_num[3:]])
    J = robot.jacobian(q, link=link, point=point, frame=frame)
    assert np.abs(J - J_num).max() < 1e-8
    assert np.all(J[:, link:] == 0.0)  # joints after the link do not move it


@PROFILE
@given(chain_and_q(batch=5))
def test_batch_equals_single(case):
    robot, ref, Q = case
    T, F, J = robot.fk(Q), robot.frames(Q), robot.jacobian(Q)
    for k, q in enumerate(Q):
        np.testing.assert_allclose(T[k], robot.fk(q), rtol=0, atol=1e-15)
        np.testing.assert_allclose(F[k], robot.frames(q), rtol=0, atol=1e-15)
        np.testing.assert_allclose(J[k], robot.jacobian(q), rtol=0, atol=1e-15)
    shaped = robot.fk(Q[:4].reshape(2, 2, robot.dof))
    np.testing.assert_allclose(shaped.reshape(4, 4, 4), T[:4], rtol=0, atol=1e-15)


# ------------------------------------------------------------------ inverse kinematics
def check_claims(robot, ref, res, targets, position_only=False, tol=1e-6):
    """Every success claim is true under the independent FK; the answer is within limits."""
    q = np.atleast_2d(res.q)
    ok = np.atleast_1d(res.success)
    assert np.isfinite(q).all() and robot.within_limits(q).all()
    T = independent_fk(ref, q)
    if position_only:
        pe = np.linalg.norm(T[:, :3, 3] - np.reshape(targets, (-1, 3)), axis=-1)
        re = np.zeros_like(pe)
    else:
        pe, re = pose_errors(T, np.reshape(targets, (-1, 4, 4)))
    lies = ok & ((pe > tol * (1 + 1e-6)) | (re > tol * (1 + 1e-6)))
    assert not lies.any(), (pe[lies], re[lies], np.atleast_1d(res.message)[lies])
    return ok


SUCCESSES = {"pose": [], "position": []}


@PROFILE
@given(chain_and_q(min_joints=6, max_joints=8, batch=3))
def test_ik_round_trip_success_claims_are_true(case):
    robot, ref, Q = case
    targets = robot.fk(Q)  # reachable by construction, within the limits
    ok = check_claims(robot, ref, robot.ik(targets, seed=0, restarts=20), targets)
    SUCCESSES["pose"].extend(ok.tolist())


@PROFILE
@given(chain_and_q(min_joints=1, max_joints=8, batch=3), st.sampled_from(["dls", "pinv"]))
def test_ik_position_round_trip_success_claims_are_true(case, method):
    robot, ref, Q = case
    P = robot.fk(Q)[:, :3, 3]
    res = robot.ik(P, method=method, restarts=5, seed=1)
    ok = check_claims(robot, ref, res, P, position_only=True)
    SUCCESSES["position"].extend(ok.tolist())


def test_ik_round_trips_mostly_succeed():
    """Summary over the two round-trip properties above (run in the same session)."""
    for kind, oks in SUCCESSES.items():
        if oks:
            print(f"{kind} round trips: {np.mean(oks):.2f} of {len(oks)} succeeded")
    if len(SUCCESSES["pose"]) >= 30:
        assert np.mean(SUCCESSES["pose"]) > 0.5


# ------------------------------------------------------------------ only our own errors
ROBOT = kinchain.load("minibot7r")
shapes = hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=9)
awkward = st.floats(allow_nan=True, allow_infinity=True, width=64)
junk = st.one_of(
    st.none(),
    st.text(max_size=12),
    st.binary(max_size=8),
    st.complex_numbers(allow_nan=False, max_magnitude=10),
    st.lists(st.one_of(st.floats(allow_nan=True), st.text(max_size=2), st.none()), max_size=9),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
    hnp.arrays(hnp.scalar_dtypes(), shapes),
)
COUNTS = {"bad inputs": 0, "raised KinchainError": 0, "accepted": 0}


def only_kinchain_errors(func, *args, **kw):
    COUNTS["bad inputs"] += 1
    try:
        func(*args, **kw)
    except kinchain.KinchainError:
        COUNTS["raised KinchainError"] += 1
    else:
        COUNTS["accepted"] += 1


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # 1e308 feet
@settings(PROFILE, max_examples=50)
@given(hnp.arrays(float, shapes, elements=awkward))
def test_random_shapes_and_nan_raise_only_kinchain_errors(q):
    for f in (ROBOT.fk, ROBOT.frames, ROBOT.jacobian, ROBOT.within_limits):
        only_kinchain_errors(f, q)
    only_kinchain_errors(ROBOT.ik, q, method="dls", max_iter=5)
    only_kinchain_errors(ROBOT.ik, ROBOT.home, q, max_iter=5, restarts=0)
    # (diffkin.joint_rates is left out: its batch-shape errors are known, see test_bad_input)
    only_kinchain_errors(kinchain.ik.quadruped_leg, q, 0.08, 0.2, 0.2)
    only_kinchain_errors(kinchain.ik.spherical_wrist_zyz, q)
    only_kinchain_errors(ROBOT.with_tool, q)
    only_kinchain_errors(ROBOT.with_limits, q)


@settings(PROFILE, max_examples=50)
@given(junk)
def test_junk_values_raise_only_kinchain_errors(x):
    for f in (ROBOT.fk, ROBOT.jacobian, ROBOT.within_limits, ROBOT.with_base, ROBOT.with_limits):
        only_kinchain_errors(f, x)
    only_kinchain_errors(ROBOT.ik, x, max_iter=5, restarts=0)
    only_kinchain_errors(ROBOT.ik, ROBOT.fk(ROBOT.home), x, max_iter=5, restarts=0)
    for key in ("tol_position", "seed", "restarts", "max_iter", "weights", "posture", "step"):
        only_kinchain_errors(ROBOT.ik, ROBOT.fk(ROBOT.home), **{"max_iter": 5, key: x})
    for key in ("link", "frame", "point"):
        only_kinchain_errors(ROBOT.jacobian, ROBOT.home, **{key: x})
    only_kinchain_errors(ROBOT.within_limits, ROBOT.home, tol=x)


@settings(PROFILE, max_examples=50)
@given(st.text(max_size=60))
def test_random_robot_names_raise_unknown_robot_errors(name):
    if name in kinchain.builtin_names():
        return
    COUNTS["bad inputs"] += 1
    with pytest.raises(kinchain.KinchainError):
        kinchain.load(name)
    COUNTS["raised KinchainError"] += 1


@settings(PROFILE, max_examples=40)
@given(dh_rows(), st.data())
def test_corrupted_dh_rows_raise_only_kinchain_errors(rows, data):
    i = data.draw(st.integers(0, len(rows) - 1), label="row")
    field = data.draw(st.sampled_from(["name", "kind", "a", "alpha", "d", "theta", "lower"]))
    value = data.draw(st.one_of(st.none(), st.text(max_size=4), awkward, st.complex_numbers()))
    rows[i] = dataclasses.replace(rows[i], **{field: value})
    only_kinchain_errors(Robot.from_dh, rows)


# ------------------------------------------------------------------ robot files
# Random files end in a right answer (FK equal to an independent product of the transforms
# the file describes) or a KinchainError, never another exception.
FILES = {"urdf": 0, "urdf loaded": 0, "toml": 0, "toml loaded": 0}  # the others raised
URDF_KINDS = ["revolute", "continuous", "prismatic", "fixed"]
URDF_JUNK = {  # attribute -> values kinchain must refuse on the chain (off it, may ignore)
    "xyz": ["nan 0 0", "1 2", "a b c", "1e400 0 0", "1e308 1e308 1e308", ""],
    "rpy": ["0 inf 0", "0 0", "x y z"],
    "axis": ["0 0 0", "1 0", "nan 1 0"],
    "type": ["hinge", "floating", "planar", ""],
    "lower": ["2", "nan", "-inf", "x", "1e400"],
    "parent": ["nowhere", ""],
    "name": ["j0"],  # a duplicate joint name
}


def vec3(lo: float, hi: float):
    return st.tuples(unit(lo, hi), unit(lo, hi), unit(lo, hi))


def text3(v) -> str:
    return " ".join(repr(float(x)) for x in v)


@st.composite
def urdf_trees(draw) -> tuple[str, list[dict], str | None, str | None]:
    """(file text, joints as written, base_link, tip_link): a random tree of 2-8 links, each
    joint of a random type, origin and axis, one attribute made invalid one time in three;
    mostly a tip and one of its ancestors, else the defaults or any two links."""
    n = draw(st.integers(2, 8))
    joints, parent = [], [0]  # parent[i]: the parent link of link i
    for child in range(1, n):
        parent.append(draw(st.integers(0, child - 1)))
        kind = draw(st.sampled_from(URDF_KINDS))
        axis = draw(vec3(-1.0, 1.0).filter(lambda v: np.linalg.norm(v) > 0.1))
        lo, hi = -draw(unit(0.1, 3.0)), draw(unit(0.1, 3.0))
        attrs = {"name": f"j{child}", "type": kind, "parent": f"l{parent[child]}",
                 "child": f"l{child}", "xyz": text3(draw(vec3(-0.5, 0.5))),
                 "rpy": text3(draw(vec3(-np.pi, np.pi))), "axis": text3(axis),
                 "lower": repr(lo), "upper": repr(hi)}  # fmt: skip
        joints.append(attrs)
    if draw(st.sampled_from([False, False, True])):  # one attribute made invalid
        j = draw(st.sampled_from(joints))
        key = draw(st.sampled_from(sorted(URDF_JUNK)))
        j[key] = draw(st.sampled_from(URDF_JUNK[key]))
    order = draw(st.permutations(range(n - 1)))  # file order is not tree order
    body = "".join(f'  <link name="l{i}"/>\n' for i in range(n))
    for j in (joints[k] for k in order):
        body += (
            f'  <joint name="{j["name"]}" type="{j["type"]}">\n'
            f'    <parent link="{j["parent"]}"/><child link="{j["child"]}"/>\n'
            f'    <origin xyz="{j["xyz"]}" rpy="{j["rpy"]}"/><axis xyz="{j["axis"]}"/>\n'
            f'    <limit lower="{j["lower"]}" upper="{j["upper"]}"/>\n  </joint>\n'
        )
    text = f'<?xml version="1.0"?>\n<robot name="tree">\n{body}</robot>\n'
    tip = draw(st.integers(1, n - 1))
    above = [tip]
    while above[-1] != 0:
        above.append(parent[above[-1]])
    choice = draw(st.sampled_from(["a chain", "a chain", "defaults", "any links"]))
    if choice == "defaults":  # the root and the unique leaf (an error where it branches)
        return text, joints, None, None
    if choice == "any links":  # tip may be above base, or equal to it
        links = st.none() | st.integers(0, n - 1).map(lambda i: f"l{i}")
        return text, joints, draw(links), draw(links)
    return text, joints, f"l{draw(st.sampled_from(above[1:]))}", f"l{tip}"


def urdf_chain(joints: list[dict], base: str, tip: str) -> list[dict]:
    """The joints from base to tip, read from the tree as generated (raises if tip is not
    below base)."""
    parent_of = {j["child"]: j for j in joints}
    path, link = [], tip
    while link != base:
        path.append(parent_of[link])
        link = parent_of[link]["parent"]
    return path[::-1]


def urdf_fk(path: list[dict], q: np.ndarray) -> np.ndarray:
    """prod (T_origin @ M(axis, q)) over the chain: URDF's joint transforms, written out."""
    T, k = np.eye(4), 0
    for j in path:
        T = T @ transform(rpy_matrix([float(x) for x in j["rpy"].split()]),
                          [float(x) for x in j["xyz"].split()])  # fmt: skip
        if j["type"] == "fixed":
            continue
        axis = np.array([float(x) for x in j["axis"].split()])
        if j["type"] == "prismatic":
            T = T @ transform(p=q[k] * axis / np.linalg.norm(axis))
        else:
            T = T @ transform(rodrigues(axis, q[k]))
        k += 1
    return T


@settings(PROFILE, max_examples=60)
@given(urdf_trees(), st.data())
def test_random_urdf_trees_load_to_the_right_chain_or_raise_kinchain_errors(
    tmp_path_factory, tree, data
):
    text, joints, base, tip = tree
    path = tmp_path_factory.mktemp("urdf") / "tree.urdf"
    path.write_text(text)
    FILES["urdf"] += 1
    try:
        robot = read_urdf(path, base_link=base, tip_link=tip)
    except kinchain.KinchainError:
        return
    FILES["urdf loaded"] += 1
    base, tip = robot.description.removeprefix("URDF chain ").split(" -> ")
    chain = urdf_chain(joints, base, tip)
    assert robot.joint_names == tuple(j["name"] for j in chain if j["type"] != "fixed")
    u = data.draw(hnp.arrays(float, (3, robot.dof), elements=unit(0.0, 1.0)), label="u")
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)
    Q = lo + u * (hi - lo)
    expected = np.array([urdf_fk(chain, q) for q in Q])
    np.testing.assert_allclose(robot.fk(Q), expected, rtol=0, atol=1e-12)


# values a robot file may hold where a number, name or unit belongs; None: the key left out
TOML_JUNK = ['"L9"', '"x"', "true", "nan", "inf", "-inf", "1e400", "1e308", "[1, 2]",
             "{a = 1}", "1979-05-27", '""', None]  # fmt: skip
TOML_UNITS = {"m": 1.0, "mm": 1e-3, "rad": 1.0, "deg": np.pi / 180}


@st.composite
def toml_files(draw) -> str:
    """A robot file of 1-6 rows in random units and convention, with a random base and
    tool; often one of its values (a number, type, name or unit) replaced by junk."""

    corrupt = draw(st.none() | st.integers(0, 70))  # the entry made junk, if any
    entries = 0

    def entry(key: str, valid: str) -> list[str]:
        nonlocal entries
        entries += 1
        v = draw(st.sampled_from(TOML_JUNK)) if entries - 1 == corrupt else valid
        return [] if v is None else [f"{key} = {v}"]

    def number(lo: float, hi: float, scale: float) -> str:
        return repr(draw(unit(lo, hi)) / scale)

    length, angle = draw(st.sampled_from(["m", "mm"])), draw(st.sampled_from(["rad", "deg"]))
    lu, au = TOML_UNITS[length], TOML_UNITS[angle]
    convention = draw(st.sampled_from(["standard", "modified"]))
    lines = ['description = ""', 'source = ""', *entry("name", '"random"')]
    lines += entry("convention", f'"{convention}"')
    lines += ["[units]", *entry("length", f'"{length}"'), *entry("angle", f'"{angle}"')]
    for i in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["revolute", "revolute", "prismatic", "fixed"]))
        lines += ["[[joints]]", *entry("name", f'"j{i}"'), *entry("type", f'"{kind}"')]
        lines += entry("a", number(-0.6, 0.6, lu)) + entry("alpha", number(-3.0, 3.0, au))
        lines += entry("d", number(-0.6, 0.6, lu)) + entry("theta", number(-3.0, 3.0, au))
        if kind != "fixed":
            scale = au if kind == "revolute" else lu
            lines += entry("lower", number(-1.0, -0.1, scale))
            lines += entry("upper", number(0.1, 1.0, scale)) + entry("home", "0.0")
    for pose in ("base", "tool"):
        if draw(st.booleans()):
            xyz = [draw(unit(-0.5, 0.5)) / lu for _ in range(3)]
            rpy = [draw(unit(-3.0, 3.0)) / au for _ in range(3)]
            lines += [f"[{pose}]", *entry("xyz", repr(xyz)), *entry("rpy", repr(rpy))]
    return "\n".join(lines) + "\n"


def toml_pose(table: dict | None, lu: float, au: float) -> np.ndarray:
    """The 4x4 pose of a file's [base] or [tool] table (identity when absent)."""
    if table is None:
        return np.eye(4)
    xyz = np.array(table.get("xyz", [0.0, 0.0, 0.0])) * lu
    return transform(rpy_matrix(np.array(table.get("rpy", [0.0, 0.0, 0.0])) * au), xyz)


@settings(PROFILE, max_examples=60)
@given(toml_files(), st.data())
def test_random_robot_files_load_to_the_right_chain_or_raise_kinchain_errors(
    tmp_path_factory, text, data
):
    path = tmp_path_factory.mktemp("toml") / "random.toml"
    path.write_text(text)
    FILES["toml"] += 1
    try:
        robot = kinchain.load(path)
    except kinchain.KinchainError:
        return
    FILES["toml loaded"] += 1
    d = tomllib.loads(text)  # the reference reads the file with tomllib alone
    lu, au = TOML_UNITS[d["units"]["length"]], TOML_UNITS[d["units"]["angle"]]
    rows = [
        DHRow(j["name"], j["type"], j["a"] * lu, j["alpha"] * au, j["d"] * lu, j["theta"] * au)
        for j in d["joints"]
    ]
    base, tool = (toml_pose(d.get(key), lu, au) for key in ("base", "tool"))
    ref = SimpleNamespace(dh=rows, convention=d["convention"], base=base, tool=tool)
    u = data.draw(hnp.arrays(float, (3, robot.dof), elements=unit(0.0, 1.0)), label="u")
    lo, hi = np.maximum(robot.lower, -np.pi), np.minimum(robot.upper, np.pi)  # limits may be inf
    Q = lo + u * (hi - lo)
    np.testing.assert_allclose(robot.fk(Q), independent_fk(ref, Q), rtol=0, atol=1e-12)


def test_count_of_generated_bad_inputs():
    print(f"generated bad inputs: {COUNTS}; random robot files: {FILES}")
    assert COUNTS["bad inputs"] == COUNTS["raised KinchainError"] + COUNTS["accepted"]
