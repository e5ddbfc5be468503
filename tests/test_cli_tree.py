"""Trees on the command line: show, fk, jacobian, ik and plot of every tip by name, on the
built-in quadruped, tree files and URDFs that branch; how a tree is told from a chain."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import kinchain
from kinchain.cli import app as cli
from test_cli import assert_error, assert_png, run, run_json

DATA = Path(__file__).parent / "data"
BRANCHING = DATA / "tree.urdf"  # torso with a camera (fixed) and two legs
FEET = ["FR_foot", "FL_foot", "RR_foot", "RL_foot"]


@pytest.fixture(scope="module")
def quad() -> kinchain.Tree:
    return kinchain.load_tree("quadruped")


def stance(tree: kinchain.Tree, seed: int) -> np.ndarray:
    """Joint values within the limits of ``tree``."""
    return np.random.default_rng(seed).uniform(tree.lower, tree.upper)


def values(q: np.ndarray) -> list[str]:
    """Joint values as command-line arguments, every digit kept."""
    return [repr(float(x)) for x in q]


def positions(tree: kinchain.Tree, q: np.ndarray) -> list[str]:
    """``--position X Y Z`` once per tip: the tips' positions at ``q``, in tip order."""
    out: list[str] = []
    for p in tree.fk(q)[:, :3, 3]:
        out += ["--position", *values(p)]
    return out


# ---------------------------------------------------------------------------- show
def test_show_tree_lists_every_joint_with_its_tips_and_every_tip(capsys, quad):
    code, out, _ = run(capsys, "show", "quadruped", "--deg")
    assert code == 0
    assert "12 joints (RRRRRRRRRRRR), base link trunk" in out
    assert "4 tips: FR_foot (3 joints), FL_foot (3 joints)" in out
    rows = {line.split()[1]: line.split() for line in out.splitlines() if "revolute" in line}
    assert list(rows) == list(quad.joint_names)
    for k, name in enumerate(quad.joint_names):
        lower, upper, home, tip = rows[name][3:]
        np.testing.assert_allclose(
            [float(lower), float(upper), float(home)],
            np.rad2deg([quad.lower[k], quad.upper[k], quad.home[k]]),
            atol=1e-4,
        )
        assert tip == FEET[k // 3]


def test_show_aligns_long_joint_names_of_chains_and_trees(capsys, tmp_path):
    long = "a_rather_long_joint_name_of_thirty_six"
    urdf = tmp_path / "long.urdf"
    urdf.write_text(
        '<robot name="long"><link name="b"/><link name="c"/><link name="d"/>'
        f'<joint name="{long}" type="revolute"><parent link="b"/><child link="c"/>'
        '<limit lower="-1" upper="1"/></joint>'
        '<joint name="j" type="revolute"><parent link="c"/><child link="d"/>'
        '<origin xyz="1 0 0"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    for argv in (["show", urdf], ["show", urdf, "--tips", "d"], ["fk", urdf]):
        code, out, _ = run(capsys, *argv)
        assert code == 0
        lines = [line for line in out.splitlines() if f" {long} " in line or " j " in line]
        assert len(lines) == 2
        kind = {line.index("revolute" if "show" in argv else "rad") for line in lines}
        assert len(kind) == 1, lines  # the next column starts at one place on both rows
        assert lines[0].index(long) + len(long) < min(kind)


# ---------------------------------------------------------------------------- fk
def test_fk_tree_prints_every_tip_by_name_as_the_api(capsys, quad):
    q = stance(quad, 1)
    d = run_json(capsys, "fk", "quadruped", *values(np.rad2deg(q)), "--deg")
    assert list(d["tips"]) == FEET and d["joint_names"] == list(quad.joint_names)
    np.testing.assert_allclose(d["q"], np.rad2deg(q), atol=1e-12)
    for k, tip in enumerate(FEET):
        np.testing.assert_allclose(d["tips"][tip]["T"], quad.fk(q)[k], atol=1e-12)
    code, out, _ = run(capsys, "fk", "quadruped", *values(q))
    assert code == 0
    for k, tip in enumerate(FEET):
        block = out.split(f"== tip {tip}\n")[1]
        assert block.startswith(f"T_trunk_{tip} =")
        x, y, z = quad.fk(q)[k, :3, 3]
        assert f"position [m]:              [{x: .6f}, {y: .6f}, {z: .6f}]" in block


def test_fk_jacobian_and_plot_default_to_home_for_trees_and_chains(capsys, quad, tmp_path):
    d = run_json(capsys, "fk", "quadruped")
    np.testing.assert_allclose(d["q"], quad.home)
    np.testing.assert_allclose(d["tips"]["RL_foot"]["T"], quad.fk(quad.home)[3], atol=1e-15)
    panda = kinchain.load("panda")
    d = run_json(capsys, "fk", "panda")
    np.testing.assert_allclose(d["q"], panda.home)
    np.testing.assert_allclose(d["T"], panda.fk(panda.home), atol=1e-15)
    d = run_json(capsys, "jacobian", "panda")
    np.testing.assert_allclose(d["J"], panda.jacobian(panda.home), atol=1e-15)
    code, out, _ = run(capsys, "plot", "panda", "-o", tmp_path / "p.png")
    assert code == 0 and "wrote" in out
    assert_png(tmp_path / "p.png")


def test_fk_tree_frames_by_link(capsys, quad):
    d = run_json(capsys, "fk", "quadruped", "--frames")
    assert list(d["frames"]) == list(quad.links)
    np.testing.assert_allclose(list(d["frames"].values()), quad.frames(quad.home), atol=1e-15)
    code, out, _ = run(capsys, "fk", "quadruped", "--frames")
    assert code == 0 and "frame 0 (trunk, the base)" in out and "frame 12 (RL_foot)" in out


# ---------------------------------------------------------------------------- jacobian
def test_jacobian_tree_gives_each_tips_chain_as_the_api(capsys, quad):
    q = stance(quad, 2)
    d = run_json(capsys, "jacobian", "quadruped", *values(q))
    J = quad.jacobian(q)
    for k, tip in enumerate(FEET):
        robot, cols = quad.robot_and_columns(tip)
        t = d["tips"][tip]
        assert t["joint_names"] == list(robot.joint_names) and t["rank"] == 3
        np.testing.assert_allclose(t["J"], J[k][:, cols], atol=1e-12)
    d = run_json(capsys, "jacobian", "quadruped", *values(q), "--frame", "local")
    robot, cols = quad.robot_and_columns("FL_foot")
    np.testing.assert_allclose(
        d["tips"]["FL_foot"]["J"], robot.jacobian(q[cols], frame="local"), atol=1e-12
    )
    code, out, _ = run(capsys, "jacobian", "quadruped")
    assert code == 0 and out.count("rank: 3 of 3") == 4 and "== tip RR_foot" in out


# ---------------------------------------------------------------------------- ik
@pytest.mark.parametrize("method", ["auto", "analytic", "dls"])
def test_ik_tree_puts_every_foot_on_its_position(capsys, quad, method):
    q = stance(quad, 3)
    targets = quad.fk(q)[:, :3, 3]
    d = run_json(capsys, "ik", "quadruped", *positions(quad, q), "--method", method)
    assert d["success"] and list(d["tips"]) == FEET and d["method"] == method
    reached = quad.fk(np.array(d["q"]))[:, :3, 3]
    np.testing.assert_allclose(reached, targets, atol=1e-6)
    assert bool(quad.within_limits(np.array(d["q"])))
    for k, tip in enumerate(FEET):
        t = d["tips"][tip]
        assert t["success"] and t["message"] == "converged" and t["position_error"] < 1e-6
        np.testing.assert_allclose(t["target"], targets[k], atol=1e-15)
        np.testing.assert_allclose(t["position"], reached[k], atol=1e-15)


def test_ik_tree_text_and_degrees(capsys, quad):
    q = stance(quad, 4)
    code, out, err = run(capsys, "ik", "quadruped", *positions(quad, q), "--deg")
    assert code == 0 and err == ""
    assert "success: True (every tip reached)" in out
    for tip in FEET:
        assert f"tip {tip}: success: True (converged)" in out
    answer = np.deg2rad([float(line.split()[1]) for line in out.splitlines()[-12:]])
    np.testing.assert_allclose(quad.fk(answer)[:, :3, 3], quad.fk(q)[:, :3, 3], atol=1e-6)


def test_ik_tree_exits_1_naming_the_tip_that_missed(capsys, quad):
    pos = positions(quad, quad.home)
    pos[5:8] = ["2.0", "0.5", "0.0"]  # FL_foot out of reach
    code, out, err = run(capsys, "ik", "quadruped", *pos)
    assert code == 1
    assert "tip FL_foot: success: False" in out and "tip FR_foot: success: True" in out
    assert err.startswith("kinchain: IK did not succeed for FL_foot (")
    d = json.loads(run(capsys, "ik", "quadruped", *pos, "--json")[1])
    assert d["success"] is False and d["tips"]["FL_foot"]["success"] is False


def test_ik_tree_tips_picks_the_chains_and_their_order(capsys, quad):
    sub = quad.select(["RL_foot", "FR_foot"])
    q = stance(sub, 5)
    d = run_json(capsys, "ik", "quadruped", "--tips", "RL_foot", "FR_foot", *positions(sub, q))
    assert d["success"] and list(d["tips"]) == ["RL_foot", "FR_foot"]
    assert d["joint_names"] == list(sub.joint_names)
    np.testing.assert_allclose(sub.fk(np.array(d["q"]))[:, :3, 3], sub.fk(q)[:, :3, 3], atol=1e-6)


@pytest.mark.parametrize(
    "extra, match",
    [
        (["--position", "0", "0", "-0.3"], "got 5"),
        (["--rpy", "0", "0", "0"], "--rpy: the IK targets of a tree are tip positions"),
        (["--all"], "--all: the IK targets"),
        (["--arm-angle", "0.3"], "--arm-angle: the IK targets"),
        (["--method", "decoupled"], "full poses"),
        (["--q0", "0", "0"], "quadruped has 12 joints"),
    ],
)
def test_ik_tree_bad_input_exits_2_with_one_line(capsys, quad, extra, match):
    assert_error(capsys, "ik", "quadruped", *positions(quad, quad.home), *extra, match=match)


def test_ik_tree_without_targets_asks_for_one_position_per_tip(capsys):
    line = assert_error(capsys, "ik", "quadruped", match="give one --position X Y Z per tip")
    assert "quadruped has 4 tips (FR_foot, FL_foot, RR_foot, RL_foot)" in line


def test_a_chain_takes_one_position(capsys):
    line = assert_error(capsys, "ik", "planar2r", "--position", "1", "0", "0", "--position",
                        "1", "0", "0", match="--position given 2 times")  # fmt: skip
    assert "one end effector" in line


# ---------------------------------------------------------------------------- batches
@pytest.mark.parametrize("command", ["fk", "jacobian", "ik"])
def test_trees_refuse_batch_files_and_help_says_so(capsys, tmp_path, command):
    q = tmp_path / "q.csv"
    q.write_text(",".join(["0"] * 12) + "\n")
    line = assert_error(capsys, command, "quadruped", "--input", q, match="--input: batch files")
    assert "is a tree" in line and "Python API" in line
    _, subs = cli.build_parser()
    (action,) = [a for a in subs[command]._actions if a.dest == "input"]
    assert "serial robots only" in action.help


# ---------------------------------------------------------------------------- plot
def test_plot_tree_draws_every_tip(capsys, quad, tmp_path):
    code, out, _ = run(capsys, "plot", "quadruped", "-o", tmp_path / "q")
    assert code == 0 and f"wrote {tmp_path / 'q.png'}" in out
    assert_png(tmp_path / "q.png")
    assert_error(capsys, "plot", "quadruped", "--ik", "-o", tmp_path / "x.png", match="kinchain ik")


def test_draw_chain_draws_a_tree_with_its_tips_and_targets(quad):
    from kinchain import plot

    q = stance(quad, 6)
    feet = quad.fk(q)[:, :3, 3]
    ax = plot.draw_chain(quad, q, target=feet)
    labels = {t.get_text().strip() for t in ax.texts}
    assert set(FEET) | {"base"} <= labels
    lines = [line for line in ax.get_lines() if line.get_label() == "links" or line.get_lw() == 3]
    assert len(lines) == 4  # one polyline per chain, from the base through its joints
    for line, foot in zip(lines, feet):
        x, y, z = line.get_data_3d()
        np.testing.assert_allclose([x[0], y[0], z[0]], [0.0, 0.0, 0.0])  # the trunk
        np.testing.assert_allclose([x[-1], y[-1], z[-1]], foot, atol=1e-12)
    with pytest.raises(kinchain.InputError, match="one per tip"):
        plot.draw_chain(quad, q, target=feet[:2])
    with pytest.raises(kinchain.InputError, match="shape"):
        plot.draw_chain(quad, q[:6])


# ---------------------------------------------------------------------------- which is a tree
def test_a_urdf_that_branches_is_a_tree_and_with_tip_link_a_chain(capsys):
    tree = kinchain.load_tree(BRANCHING)
    d = run_json(capsys, "fk", BRANCHING)
    assert list(d["tips"]) == ["foot_l", "foot_r"]
    np.testing.assert_allclose(d["tips"]["foot_r"]["T"], tree.fk(tree.home)[1], atol=1e-15)
    robot = kinchain.load(BRANCHING, tip_link="foot_r")
    d = run_json(capsys, "fk", BRANCHING, "--tip-link", "foot_r")
    assert "tips" not in d and d["joint_names"] == list(robot.joint_names)
    np.testing.assert_allclose(d["T"], robot.fk(robot.home), atol=1e-15)


def test_a_tree_file_is_a_tree(capsys, tmp_path):
    biped = tmp_path / "biped.toml"
    biped.write_text(
        'name = "biped"\nbase = "pelvis"\n[[chains]]\ntip = "right_foot"\n'
        'robot = "quadruped_leg"\nprefix = "R_"\nmount = { xyz = [0, -0.1, 0] }\n'
        '[[chains]]\ntip = "left_foot"\nrobot = "quadruped_leg"\nprefix = "L_"\n'
        "mount = { xyz = [0, 0.1, 0] }\n"
    )
    tree = kinchain.load_tree(biped)
    code, out, _ = run(capsys, "show", biped)
    assert code == 0 and "2 tips: right_foot (3 joints), left_foot (3 joints)" in out
    d = run_json(capsys, "ik", biped, *positions(tree, stance(tree, 7)), "--method", "analytic")
    assert d["success"] and list(d["tips"]) == ["right_foot", "left_foot"]


def test_tip_link_on_a_tree_and_tips_on_a_chain_are_refused(capsys):
    line = assert_error(capsys, "fk", "quadruped", "--tip-link", "FR_foot", match="--tip-link")
    assert "--tips" in line
    line = assert_error(capsys, "fk", "panda", "--tips", "x", match="--tips picks the chains")
    assert "panda is one serial robot" in line
    assert_error(capsys, "fk", BRANCHING, "--tips", "foot_l", "--tip-link", "foot_l",
                 match="--tip-link picks one chain")  # fmt: skip
    assert_error(capsys, "show", "quadruped", "--tips", "nose", match="unknown tip 'nose'")


def test_commands_without_trees_say_so(capsys, tmp_path):
    line = assert_error(capsys, "workspace", "quadruped", "-o", tmp_path / "w.png")
    assert "built-in tree" in line


# ---------------------------------------------------------------------------- real files
def test_urdf_trees_of_example_robot_data(capsys):
    from test_urdf import erd_robots_dir

    robots = erd_robots_dir()
    solo = robots / "solo_description/robots/solo12.urdf"
    tree = kinchain.load_tree(solo)
    d = run_json(capsys, "fk", solo)
    assert list(d["tips"]) == ["FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"]
    for k, tip in enumerate(tree.tips):
        np.testing.assert_allclose(d["tips"][tip]["T"], tree.fk(tree.home)[k], atol=1e-15)
    a1 = robots / "a1_description/urdf/a1.urdf"
    tree = kinchain.load_tree(a1, tips=FEET)
    q = stance(tree, 8)
    d = run_json(capsys, "ik", a1, "--tips", *FEET, *positions(tree, q), "--method", "analytic")
    assert d["success"]
    np.testing.assert_allclose(tree.fk(np.array(d["q"]))[:, :3, 3], tree.fk(q)[:, :3, 3],
                               atol=1e-9)  # fmt: skip


def test_a_branching_urdf_whose_tree_cannot_be_read_points_to_tip_link(capsys):
    from test_urdf import erd_robots_dir

    panda = erd_robots_dir() / "panda_description/urdf/panda.urdf"  # mimic fingers
    line = assert_error(capsys, "show", panda, match="mimic joints are not supported")
    assert "--tip-link LINK reads one chain" in line
    code, out, _ = run(capsys, "show", panda, "--tip-link", "panda_hand")
    assert code == 0 and "7 joints" in out
