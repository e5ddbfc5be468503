"""The command line on real files: URDF chains, degrees given as radians, output and input
paths, names holding control characters, ``bench --help``."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import kinchain
from kinchain.cli import app as cli
from test_cli import Q7_DEG, assert_error, assert_png, run

DATA = Path(__file__).parent / "data"
TREE = DATA / "tree.urdf"  # torso with a camera and two legs


# ---------------------------------------------------------------------------- URDF chains
def test_tip_link_picks_a_chain_of_a_branching_urdf(capsys):
    code, out, _ = run(capsys, "show", TREE)  # without it: the tree (test_cli_tree.py)
    assert code == 0 and "2 tips: foot_l (2 joints), foot_r (2 joints)" in out
    code, out, _ = run(capsys, "show", TREE, "--tip-link", "foot_r")
    assert code == 0 and "hip_r_joint" in out and "knee_l_joint" not in out
    code, out, _ = run(capsys, "fk", TREE, "0", "0", "--base-link", "torso", "--tip-link", "foot_l")
    robot = kinchain.load(TREE, base_link="torso", tip_link="foot_l")
    assert code == 0 and f"{robot.fk([0, 0])[0, 3]: .6f}" in out


@pytest.mark.parametrize("command", ["show", "fk", "jacobian", "ik", "plot", "workspace"])
def test_every_robot_command_takes_base_and_tip_links(command):
    _, subs = cli.build_parser()
    flags = {s for a in subs[command]._actions for s in a.option_strings}
    assert {"--base-link", "--tip-link"} <= flags


def test_links_on_a_toml_robot_are_refused(capsys):
    line = assert_error(capsys, "fk", "planar2r", "0", "0", "--tip-link", "x", match="--tip-link")
    assert "not a .urdf file" in line
    assert_error(capsys, "show", "panda", "--base-link", "a", match="--base-link pick")


def test_unknown_tip_link_lists_the_links(capsys):
    assert_error(capsys, "show", TREE, "--tip-link", "nose", match="'nose' is not a link")


# ---------------------------------------------------------------------------- degrees
def test_degrees_without_deg_outside_the_limits_are_an_error(capsys):
    line = assert_error(capsys, "fk", "minibot7r", "0", "0", "0", "90", "0", "0", "0")
    assert "joint4=90 rad" in line and "--deg" in line
    assert_error(capsys, "ik", "minibot7r", "--position", "0.3", "0", "-0.8",
                 "--q0", "0", "0", "0", "90", "0", "0", "0", match="--q0: joint4=90")  # fmt: skip


def test_degrees_without_deg_within_wide_limits_warn(capsys, tmp_path):
    wide = tmp_path / "wide.toml"
    wide.write_text(
        'convention = "standard"\n[[joints]]\ntype = "revolute"\na = 1\nalpha = 0\nd = 0\n'
        "theta = 0\nlower = -100\nupper = 100\n"
    )
    code, out, err = run(capsys, "fk", wide, "45")
    assert code == 0 and "45 rad is more than a turn" in err and "--deg" in err
    assert "kinchain: warning:" in err
    code, _, err = run(capsys, "fk", wide, "45", "--deg")
    assert code == 0 and err == ""


def test_rpy_beyond_two_pi_needs_deg(capsys):
    ik = ["ik", "minibot7r", "--position", "0.3", "0", "-0.8"]
    line = assert_error(capsys, *ik, "--rpy", "180", "0", "0", match="--rpy 180 0 0")
    assert "--deg" in line
    code, _, err = run(capsys, *ik, "--rpy", "180", "0", "0", "--deg")
    assert code in (0, 1) and "error" not in err
    plot = ["plot", "minibot7r", "--ik", "--position", "0.3", "0", "-0.8", "-o", "x.png"]
    assert_error(capsys, *plot, "--rpy", "0", "-7", "0", match="--deg")


# ---------------------------------------------------------------------------- output paths
def test_output_into_a_missing_folder(capsys, tmp_path):
    out = tmp_path / "nope" / "arm.png"
    assert_error(capsys, "plot", "planar2r", "0", "0", "-o", out, match="does not exist")
    assert not out.parent.exists()


def test_output_that_is_a_directory_writes_nothing(capsys, tmp_path):
    assert_error(capsys, "plot", "planar2r", "0", "0", "-o", tmp_path, match="is a directory")
    assert not Path(f"{tmp_path}.png").exists()
    assert_error(capsys, "workspace", "planar2r", "-o", tmp_path, match="is a directory")


def test_output_in_an_unwritable_folder(capsys, tmp_path, monkeypatch):
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m: False if Path(p) == tmp_path else real(p, m))
    out = tmp_path / "arm.png"
    assert_error(capsys, "plot", "planar2r", "0", "0", "-o", out, match="permission denied")
    assert not out.exists()


def test_output_symlink_is_refused_and_not_followed(capsys, tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me")
    link = tmp_path / "arm.png"
    link.symlink_to(victim)
    assert_error(capsys, "plot", "planar2r", "0", "0", "-o", link, match="symbolic link")
    assert victim.read_text() == "keep me"
    dangling = tmp_path / "T.npy"
    dangling.symlink_to(tmp_path / "nowhere.npy")
    q = tmp_path / "q.csv"
    q.write_text("0, 0\n")
    assert_error(capsys, "fk", "planar2r", "--input", q, "--output", dangling, match="link")
    assert not (tmp_path / "nowhere.npy").exists()


def test_existing_output_is_replaced_and_said_so(capsys, tmp_path):
    out = tmp_path / "arm.png"
    out.write_bytes(b"old")
    code, stdout, _ = run(capsys, "plot", "planar2r", "0", "0", "-o", out)
    assert code == 0 and f"replaced {out}" in stdout
    assert_png(out)


def test_output_without_suffix_gets_png_and_says_so(capsys, tmp_path):
    code, stdout, _ = run(capsys, "plot", "minibot7r", *Q7_DEG, "--deg", "-o", tmp_path / "arm")
    assert code == 0 and f"wrote {tmp_path / 'arm.png'}" in stdout
    assert_png(tmp_path / "arm.png")
    assert not (tmp_path / "arm").exists()


def test_output_suffix_not_understood_is_refused(capsys, tmp_path):
    assert_error(capsys, "plot", "planar2r", "0", "0", "-o", tmp_path / "a.xyz", match="'xyz'")
    q = tmp_path / "q.csv"
    q.write_text("0, 0\n")
    for bad in ("T.txt", "T"):
        assert_error(capsys, "fk", "planar2r", "--input", q, "--output", tmp_path / bad,
                     match=".csv, .npy")  # fmt: skip
    assert list(tmp_path.iterdir()) == [q]


def test_batch_output_replaced_and_said_so(capsys, tmp_path):
    q = tmp_path / "q.csv"
    q.write_text("0, 0\n0, 1\n")
    out = tmp_path / "T.npy"
    code, stdout, _ = run(capsys, "fk", "planar2r", "--input", q, "--output", out)
    assert code == 0 and stdout.startswith(f"wrote {out}") and np.load(out).shape == (2, 4, 4)
    code, stdout, _ = run(capsys, "fk", "planar2r", "--input", q, "--output", out)
    assert code == 0 and stdout.startswith(f"replaced {out}")


# ---------------------------------------------------------------------------- input paths
@pytest.mark.parametrize(
    "path, what",
    [("/etc", "is a directory"), ("/dev/null", "is a character device")],
)
def test_input_that_is_not_a_file_says_what_it_is(capsys, path, what):
    line = assert_error(capsys, "fk", "planar2r", "--input", path, match=what)
    assert "no such file" not in line


@pytest.mark.parametrize("path", ["./nope.urdf", "nope.toml", "NOPE.URDF", "robots/arm"])
def test_a_missing_robot_file_says_no_such_file(capsys, tmp_path, monkeypatch, path):
    monkeypatch.chdir(tmp_path)
    for command in ("show", "fk", "jacobian", "ik"):
        line = assert_error(capsys, command, path, match=f"{path}: no such file")
        assert "unknown robot" not in line and "built-ins are" not in line
    with pytest.raises(kinchain.UnknownRobotError, match=f"^{path}: no such file"):
        kinchain.load(path)
    with pytest.raises(kinchain.UnknownRobotError, match=f"^{path}: no such file"):
        kinchain.load_tree(path)


def test_a_bare_unknown_name_is_an_unknown_robot(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    line = assert_error(capsys, "show", "nope", match="unknown robot 'nope'")
    assert "built-ins are" in line
    with pytest.raises(kinchain.UnknownRobotError, match="unknown tree 'nope'"):
        kinchain.load_tree("nope")


# ---------------------------------------------------------------------------- names
def test_control_characters_in_names_are_printed_escaped(capsys, tmp_path):
    evil = tmp_path / "evil.toml"
    evil.write_text(
        'name = "bot\\u001b[2J\\u001b[31m"\ndescription = "x\\u0007"\nconvention = "standard"\n'
        '[[joints]]\nname = "j\\u001b]0;owned\\u0007"\ntype = "revolute"\n'
        "a = 1\nalpha = 0\nd = 0\ntheta = 0\n"
    )
    for argv in (["show", evil], ["fk", evil, "0"], ["jacobian", evil, "0"]):
        code, out, err = run(capsys, *argv)
        assert code == 0, err
        assert "\x1b" not in out + err and "\x07" not in out + err
        assert "\\x1b[2J" in out
    code, out, err = run(capsys, "fk", evil, "0", "--json")
    assert "\x1b" not in out and "\\u001b" in out  # JSON escapes, still valid JSON
    assert "\x1b" not in repr(kinchain.load(evil))


# ---------------------------------------------------------------------------- bench
def test_bench_help_lists_options_and_run_time(capsys):
    code, out, _ = run(capsys, "bench", "--help")
    assert code == 0
    for option in ("--quick", "--robots", "--ik-targets", "--batch", "--output"):
        assert option in out
    assert "minutes" in out
