"""The ``kinchain`` command line, run in-process through ``kinchain.cli.main``."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import matplotlib
import numpy as np
import pytest

import kinchain
from kinchain.cli import app as cli
from kinchain.cli.commands import bench
from kinchain.rotations import euler_zyz_from_matrix, quat_from_matrix, rpy_from_matrix

matplotlib.use("Agg")

SRC = Path(__file__).resolve().parents[1] / "src"
Q7_DEG = [20.0, -30.0, 40.0, 60.0, -20.0, 45.0, 10.0]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """(exit code, stdout, stderr) of ``kinchain argv...``; SystemExit is caught."""
    try:
        code = cli.main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv: str) -> dict:
    code, out, err = run(capsys, *argv, "--json")
    assert code in (0, 1), err
    return json.loads(out)


def assert_error(capsys, *argv: str, match: str = "") -> str:
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("kinchain: error: ")
    assert "Traceback" not in err
    assert match.lower() in lines[0].lower()
    return lines[0]


def assert_png(path: Path) -> None:
    assert path.is_file() and path.stat().st_size > 10_000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = matplotlib.image.imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 300


# ---------------------------------------------------------------------------- robots, show
def test_robots_lists_every_builtin(capsys):
    code, out, _ = run(capsys, "robots")
    assert code == 0
    rows = {line.split()[0]: line.split()[1:3] for line in out.splitlines()[1:]}
    assert sorted(rows) == kinchain.builtin_names()
    for name, (dof, convention) in rows.items():
        robot = kinchain.load(name)
        assert int(dof) == robot.dof and convention == robot.convention
    assert kinchain.load("minibot7r").source in out


def test_show_dh_table_in_degrees(capsys):
    code, out, _ = run(capsys, "show", "minibot7r", "--deg")
    assert code == 0
    assert "standard DH table" in out and "angles deg" in out
    j1 = next(line for line in out.splitlines() if "joint1" in line).split()
    # index name kind a alpha d theta lower upper home
    assert [float(x) for x in j1[3:]] == [0.0, 90.0, -0.4505, 0.0, -170.0, 170.0, 0.0]
    assert "90.0000" in out.split("home (deg / m):")[1]


def test_show_fixed_rows_and_radians(capsys):
    code, out, _ = run(capsys, "show", "quadruped_leg")
    assert code == 0
    fixed = next(line for line in out.splitlines() if "hip_fixed" in line).split()
    assert fixed[0] == "-" and fixed[2] == "fixed" and fixed[-3:] == ["-", "-", "-"]
    assert "-1.5708" in out  # alpha of the fixed row, radians


def test_show_urdf_joint_list(capsys):
    urdf = Path(__file__).parent / "data" / "arm.urdf"
    robot = kinchain.load(urdf)
    code, out, _ = run(capsys, "show", urdf)
    assert code == 0
    assert "joints (limits and home" in out and "prismatic" in out
    for name in robot.joint_names:
        assert f" {name} " in out


# ---------------------------------------------------------------------------- fk
def test_fk_json_matches_api(capsys):
    robot = kinchain.load("minibot7r")
    q = np.deg2rad(Q7_DEG)
    d = run_json(capsys, "fk", "minibot7r", *q)
    T = robot.fk(q)
    np.testing.assert_allclose(d["position"], T[:3, 3], atol=1e-9)
    np.testing.assert_allclose(d["T"], T, atol=1e-12)
    np.testing.assert_allclose(d["quaternion_wxyz"], quat_from_matrix(T[:3, :3]), atol=1e-12)
    np.testing.assert_allclose(d["euler_zyz"], euler_zyz_from_matrix(T[:3, :3]), atol=1e-12)
    np.testing.assert_allclose(d["rpy"], rpy_from_matrix(T[:3, :3]), atol=1e-12)
    assert d["angle_unit"] == "rad" and d["within_limits"] is True
    assert "frames" not in d


def test_fk_deg_input_and_angles(capsys):
    robot = kinchain.load("minibot7r")
    d = run_json(capsys, "fk", "minibot7r", *Q7_DEG, "--deg")
    T = robot.fk(np.deg2rad(Q7_DEG))
    np.testing.assert_allclose(d["position"], T[:3, 3], atol=1e-9)
    np.testing.assert_allclose(d["q"], Q7_DEG, atol=1e-12)
    np.testing.assert_allclose(d["rpy"], np.rad2deg(rpy_from_matrix(T[:3, :3])), atol=1e-9)
    zyz = np.rad2deg(euler_zyz_from_matrix(T[:3, :3]))
    np.testing.assert_allclose(d["euler_zyz"], zyz, atol=1e-9)
    assert d["angle_unit"] == "deg"


def test_fk_deg_leaves_prismatic_joints_in_metres(capsys):
    urdf = Path(__file__).parent / "data" / "arm.urdf"
    robot = kinchain.load(urdf)
    q_user = [10.0, -20.0, 0.2, 30.0, 40.0, -60.0, 5.0]
    q = np.where(np.array(robot.joint_kinds) == "revolute", np.deg2rad(q_user), q_user)
    d = run_json(capsys, "fk", urdf, *q_user, "--deg")
    np.testing.assert_allclose(d["position"], robot.fk(q)[:3, 3], atol=1e-9)
    np.testing.assert_allclose(d["q"], q_user, atol=1e-12)


def test_fk_text_and_frames(capsys):
    robot = kinchain.load("planar2r")
    code, out, err = run(capsys, "fk", "planar2r", "0.3", "-0.5", "--frames")
    assert code == 0 and err == ""
    p = robot.fk([0.3, -0.5])[:3, 3]
    line = next(x for x in out.splitlines() if x.startswith("position [m]:"))
    vals = [float(v) for v in line.split("[")[-1].rstrip("]").split(",")]
    np.testing.assert_allclose(vals, p, atol=1e-6)
    assert "frame 0 (base)" in out and "frame 2 (after elbow, end effector)" in out
    assert "branch 2" in out and "quaternion (w, x, y, z)" in out
    d = run_json(capsys, "fk", "planar2r", "0.3", "-0.5", "--frames")
    np.testing.assert_allclose(d["frames"], robot.frames([0.3, -0.5]), atol=1e-12)


def test_fk_options_before_values_and_scientific_negatives(capsys):
    robot = kinchain.load("planar2r")
    code, out, _ = run(capsys, "fk", "planar2r", "--json", "1e-3", "-2.5e-1")
    assert code == 0
    np.testing.assert_allclose(json.loads(out)["position"], robot.fk([1e-3, -0.25])[:3, 3])


def test_fk_warns_outside_limits(capsys):
    code, out, err = run(capsys, "fk", "minibot7r", *Q7_DEG[:-1], "175", "--deg", "--json")
    assert code == 0
    assert json.loads(out)["within_limits"] is False
    assert err.startswith("kinchain: warning:") and "joint7=175" in err


@pytest.mark.parametrize("ext", ["csv", "npy"])
def test_fk_batch(capsys, tmp_path, ext):
    robot = kinchain.load("minibot7r")
    Q = np.random.default_rng(3).uniform(robot.lower, robot.upper, (500, 7))
    src = tmp_path / f"q.{ext}"
    if ext == "csv":
        np.savetxt(src, Q, delimiter=",", fmt="%.17g", header="joint values, rad")
    else:
        np.save(src, Q)
    out = tmp_path / f"poses.{ext}"
    code, stdout, _ = run(capsys, "fk", "minibot7r", "--input", src, "--output", out)
    assert code == 0 and str(out) in stdout
    if ext == "csv":
        assert out.read_text().startswith("# kinchain fk minibot7r")
        T = np.loadtxt(out, delimiter=",").reshape(-1, 4, 4)
    else:
        T = np.load(out)
    assert T.shape == (500, 4, 4)
    np.testing.assert_allclose(T, robot.fk(Q), atol=1e-12)


def test_fk_batch_csv_to_stdout_in_degrees(capsys, tmp_path):
    robot = kinchain.load("planar2r")
    src = tmp_path / "q.csv"
    src.write_text("# shoulder, elbow (deg)\n0, 90\n30, -45\n")
    code, out, _ = run(capsys, "fk", "planar2r", "--input", src, "--deg")
    assert code == 0
    T = np.loadtxt(out.splitlines(), delimiter=",").reshape(-1, 4, 4)
    np.testing.assert_allclose(T, robot.fk(np.deg2rad([[0, 90], [30, -45]])), atol=1e-12)


# ---------------------------------------------------------------------------- jacobian
def test_jacobian_json_matches_api(capsys):
    robot = kinchain.load("minibot7r")
    q = np.deg2rad(Q7_DEG)
    d = run_json(capsys, "jacobian", "minibot7r", *Q7_DEG, "--deg")
    J = robot.jacobian(q)
    np.testing.assert_allclose(d["J"], J, atol=1e-12)
    assert d["rank"] == np.linalg.matrix_rank(J, tol=1e-9) == 6
    np.testing.assert_allclose(d["manipulability"], np.sqrt(np.linalg.det(J @ J.T)), rtol=1e-9)
    np.testing.assert_allclose(d["condition_number"], np.linalg.cond(J), rtol=1e-9)
    assert d["near_singularity"] is False and d["singularity_threshold"] == 1e-3
    d = run_json(capsys, "jacobian", "minibot7r", *q, "--frame", "local")
    np.testing.assert_allclose(d["J"], robot.jacobian(q, frame="local"), atol=1e-12)


def test_jacobian_at_singular_home(capsys):
    robot = kinchain.load("minibot7r")
    code, out, _ = run(capsys, "jacobian", "minibot7r", *robot.home)
    assert code == 0
    assert "rank: 5 of 6" in out and "NEAR A SINGULARITY" in out and "threshold 0.001" in out
    d = run_json(capsys, "jacobian", "minibot7r", *robot.home)
    assert d["rank"] == 5 and d["near_singularity"] is True
    assert d["condition_number"] is None or d["condition_number"] > 1e12  # JSON stays valid


def test_jacobian_of_a_planar_arm(capsys):
    d = run_json(capsys, "jacobian", "planar2r", "0", "1.0")
    J = np.array(d["J"])
    assert J.shape == (6, 2) and d["rank"] == 2
    np.testing.assert_allclose(d["manipulability"], np.sqrt(np.linalg.det(J.T @ J)), rtol=1e-9)
    assert d["manipulability_formula"] == "sqrt(det(J^T J))"  # J J^T (6 x 6) is singular


# ---------------------------------------------------------------------------- ik
def test_ik_position(capsys):
    robot = kinchain.load("minibot7r")
    p = robot.fk(np.deg2rad(Q7_DEG))[:3, 3]
    d = run_json(capsys, "ik", "minibot7r", "--position", *p)
    assert d["success"] is True and d["message"] == "converged"
    np.testing.assert_allclose(robot.fk(d["q"])[:3, 3], p, atol=1e-6)
    assert d["position_error"] <= 1e-6 and d["iterations"] >= 1
    code, out, _ = run(capsys, "ik", "minibot7r", "--position", *p)
    assert code == 0 and "success: True" in out and "position error" in out


@pytest.mark.parametrize("method", ["auto", "dls", "pinv", "decoupled"])
def test_ik_pose_quaternion(capsys, method):
    robot = kinchain.load("minibot7r")
    T = robot.fk(np.deg2rad(Q7_DEG))
    quat = quat_from_matrix(T[:3, :3])
    d = run_json(capsys, "ik", "minibot7r", "--position", *T[:3, 3], "--quaternion", *quat,
                 "--method", method)  # fmt: skip
    assert d["success"] is True, d
    Ta = robot.fk(d["q"])
    np.testing.assert_allclose(Ta, T, atol=1e-6)


def test_ik_rpy_and_matrix_in_degrees(capsys):
    robot = kinchain.load("puma560")
    q = np.deg2rad([10, -40, 20, 30, 50, -20])
    T = robot.fk(q)
    rpy = np.rad2deg(rpy_from_matrix(T[:3, :3]))
    d = run_json(capsys, "ik", "puma560", "--position", *T[:3, 3], "--rpy", *rpy, "--deg")
    assert d["success"] and d["angle_unit"] == "deg"
    np.testing.assert_allclose(robot.fk(np.deg2rad(d["q"])), T, atol=1e-6)
    d = run_json(capsys, "ik", "puma560", "--position", *T[:3, 3], "--matrix", *T[:3, :3].ravel())
    np.testing.assert_allclose(robot.fk(d["q"]), T, atol=1e-6)


def test_ik_unreachable_exits_1(capsys):
    code, out, err = run(capsys, "ik", "minibot7r", "--position", "5", "0", "0", "--json")
    assert code == 1
    d = json.loads(out)
    assert d["success"] is False and "unreachable" in d["message"]
    assert "unreachable" in err
    code, out, err = run(capsys, "ik", "planar2r", "--position", "2", "0", "0")
    assert code == 1 and "unreachable" in out and "did not succeed" in err


def test_ik_all_branches_planar2r(capsys):
    robot = kinchain.load("planar2r")
    target = np.array([0.5, 0.4, 0.0])
    d = run_json(capsys, "ik", "planar2r", "--position", *target, "--all")
    assert d["method"] == "analytic" and d["success"] is True
    assert len(d["solutions"]) == 2
    elbows = sorted(np.sign(s["q"][1]) for s in d["solutions"])
    assert elbows == [-1.0, 1.0]  # elbow down and elbow up
    for s in d["solutions"]:
        assert s["reachable"] and s["within_limits"]
        np.testing.assert_allclose(robot.fk(s["q"])[:3, 3], target, atol=1e-12)
    code, out, _ = run(capsys, "ik", "planar2r", "--position", *target, "--all", "--deg")
    assert code == 0 and "branch 1:" in out and "branch 2:" in out and "the answer above" in out


def test_ik_all_quadruped_leg_and_unreachable(capsys):
    robot = kinchain.load("quadruped_leg")
    target = robot.fk([0.2, 0.5, -1.0])[:3, 3]
    d = run_json(capsys, "ik", "quadruped_leg", "--position", *target, "--method", "analytic",
                 "--all")  # fmt: skip
    assert len(d["solutions"]) == 4
    for s in d["solutions"]:
        np.testing.assert_allclose(robot.fk(s["q"])[:3, 3], target, atol=1e-9)
    d = run_json(capsys, "ik", "planar2r", "--position", "2", "0", "0", "--all")
    assert d["success"] is False
    assert all(s["q"] == [None, None] and not s["reachable"] for s in d["solutions"])


def test_ik_q0_and_seed(capsys):
    robot = kinchain.load("minibot7r")
    p = robot.fk(np.deg2rad(Q7_DEG))[:3, 3]
    d = run_json(capsys, "ik", "minibot7r", "--position", *p, "--method", "dls", "--q0",
                 *Q7_DEG, "--deg", "--seed", "3")  # fmt: skip
    assert d["success"] and d["iterations"] == 0  # q0 already solves it
    np.testing.assert_allclose(d["q"], Q7_DEG, atol=1e-12)


# ---------------------------------------------------------------------------- bad input
def test_error_unknown_robot_lists_builtins(capsys):
    line = assert_error(capsys, "fk", "nosuchbot", "0", match="unknown robot")
    for name in kinchain.builtin_names():
        assert name in line


@pytest.mark.parametrize(
    "argv, match",
    [
        (["fk", "planar2r", "0"], "has 2 joints"),
        (["fk", "planar2r", "0", "1", "2"], "has 2 joints"),
        (["jacobian", "minibot7r", "0"], "has 7 joints"),
        (["fk", "planar2r", "0", "abc"], "invalid float value"),
        (["fk", "planar2r", "0", "nan"], "finite"),
        (["fk", "planar2r", "inf", "0"], "finite"),
        (["ik", "planar2r", "--position", "nan", "0", "0"], "finite"),
        (["ik", "planar2r", "--position", "1", "2"], "expected 3 arguments"),
        (["ik", "minibot7r", "--position", "0.3", "0", "-0.8", "--q0", "0", "0"], "--q0"),
        (["ik", "minibot7r", "--position", "0", "0", "-1", "--matrix", *"120010001"], "matrix"),
        (["ik", "minibot7r", "--position", "0", "0", "-1", "--quaternion", *"0000"], "norm 0"),
        (["ik", "planar2r", "--position", "0.5", "0", "0", "--method", "decoupled"], "full poses"),
        (["ik", "minibot7r", "--position", "0.5", "0", "0", "--method", "analytic"], "closed"),
        (["ik", "planar2r", "--position", "0.5", "0", "0", "--method", "dls", "--all"], "--all"),
        (["ik", "planar2r", "--position", "0.5", "0", "0", "--method", "nope"], "invalid choice"),
        (["jacobian", "planar2r", "0", "0", "--frame", "tool"], "invalid choice"),
        (["fk", "planar2r", "--input", "/nonexistent/q.csv"], "no such file"),
        (["fk", "planar2r", "0", "0", "--output", "x.csv"], "--output needs --input"),
        (["frobnicate"], "invalid choice"),
        ([], "required"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, argv, match):
    assert_error(capsys, *argv, match=match)


def test_error_malformed_robot_file(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[[joints]\nname = \n')
    assert_error(capsys, "show", bad, match=str(bad))
    incomplete = tmp_path / "incomplete.toml"
    incomplete.write_text('name = "x"\n')
    assert_error(capsys, "fk", incomplete, "0", match="missing required key")
    other = tmp_path / "robot.json"
    other.write_text("{}")
    assert_error(capsys, "fk", other, "0", match="unsupported robot file type")


def test_error_bad_batch_files(capsys, tmp_path):
    wrong = tmp_path / "q.csv"
    wrong.write_text("0, 0, 0\n")
    assert_error(capsys, "fk", "planar2r", "--input", wrong, match="need 2 values")
    text = tmp_path / "t.csv"
    text.write_text("a, b\n")
    assert_error(capsys, "fk", "planar2r", "--input", text, match="cannot read")
    nan = tmp_path / "n.csv"
    nan.write_text("0, nan\n")
    assert_error(capsys, "fk", "planar2r", "--input", nan, match="finite")


def test_help_exits_0(capsys):
    for argv in (["--help"], ["fk", "--help"], ["ik", "-h"], ["workspace", "--help"]):
        code, out, _ = run(capsys, *argv)
        assert code == 0 and "usage: kinchain" in out


def test_every_option_has_help():
    parser, subs = cli.build_parser()
    for name, sub in subs.items():
        assert sub.description, name
        for action in sub._actions:
            assert action.help, (name, action.dest)


# ---------------------------------------------------------------------------- pictures
def test_plot_chain_png(capsys, tmp_path):
    out = tmp_path / "chain.png"
    code, stdout, _ = run(capsys, "plot", "minibot7r", *Q7_DEG, "--deg", "-o", out)
    assert code == 0 and str(out) in stdout
    assert_png(out)


def test_plot_ik_png(capsys, tmp_path):
    out = tmp_path / "ik.png"
    code, stdout, _ = run(capsys, "plot", "minibot7r", "--ik", "--position", "0.4", "0.3",
                          "-0.6", "--rpy", "180", "0", "0", "--deg", "-o", out)  # fmt: skip
    assert code == 0 and "converged after" in stdout
    assert_png(out)
    assert_error(capsys, "plot", "planar2r", "0", "0", "--ik", "-o", out, match="--position")


def test_workspace_png(capsys, tmp_path):
    out = tmp_path / "ws.png"
    code, stdout, _ = run(capsys, "workspace", "planar2r", "-o", out, "--samples", "2000")
    assert code == 0 and "2000 end-effector positions" in stdout
    assert_png(out)


def test_demo(capsys, tmp_path):
    out = tmp_path / "demo.png"
    code, stdout, _ = run(capsys, "demo", "-o", out)
    assert code == 0
    assert_png(out)
    assert "rank: 5 of 6" in stdout  # the home pose of minibot-7R is singular
    assert "joint axes coincide (joints 1 and 3; joints 5 and 7)" in stdout
    assert "negative d1, d3, d5, d7" in stdout  # why it hangs below its base
    for method in ("'decoupled', position_method='pinv'", "'dls'", "'pinv'"):
        assert f"method={method}" in stdout
    assert stdout.count("success: True") == 3 and stdout.count(": matches") == 3
    assert f"wrote {out}" in stdout


def test_ik_trace_follows_the_library_solver():
    from kinchain.plot import ik_trace

    robot = kinchain.load("minibot7r")
    T = robot.fk(np.deg2rad(Q7_DEG))
    for target in (T, T[:3, 3], np.array([5.0, 0.0, 0.0])):
        q, pe, re, res = ik_trace(robot, target)
        full = robot.ik(target, method="dls", restarts=0)
        assert len(pe) == len(re) == full.iterations + 1
        np.testing.assert_allclose(q, full.q, atol=1e-12)
        assert pe[-1] == pytest.approx(full.position_error, abs=1e-15)
        assert re[-1] == pytest.approx(full.rotation_error, abs=1e-15)
        assert bool(res.success) == bool(full.success)
        p_target = target[:3, 3] if target.shape == (4, 4) else target
        home = robot.fk(robot.home)[:3, 3]
        assert pe[0] == pytest.approx(np.linalg.norm(home - p_target), rel=1e-12)


def test_plot_functions(tmp_path):
    from kinchain import plot

    robot = kinchain.load("panda")
    ax = plot.draw_chain(robot, robot.home, target=robot.fk(robot.home))
    assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "z [m]"
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    np.testing.assert_allclose(spans, spans[0])  # equal axes
    pts, origins, axes = plot.chain_points(robot, robot.home)
    np.testing.assert_allclose(pts[-1], robot.fk(robot.home)[:3, 3])
    np.testing.assert_allclose(np.linalg.norm(axes, axis=1), 1.0)
    assert_png(plot.plot_chain(robot, robot.home, tmp_path / "a.png"))
    assert_png(plot.plot_convergence([1.0, 1e-3, 1e-7, 0.0], tmp_path / "b.png"))
    assert_png(plot.plot_workspace(robot, 500, tmp_path / "c.png", seed=1))


# ---------------------------------------------------------------------------- processes
def _env() -> dict[str, str]:
    return {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(SRC), os.environ.get("PYTHONPATH", "")]),
    }


def test_python_m_kinchain_robots():
    r = subprocess.run([sys.executable, "-m", "kinchain", "robots"], capture_output=True,
                       text=True, env=_env(), timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "minibot7r" in r.stdout and "quadruped_leg" in r.stdout
    r = subprocess.run([sys.executable, "-m", "kinchain", "fk", "nosuchbot", "0"],
                       capture_output=True, text=True, env=_env(), timeout=120)  # fmt: skip
    assert r.returncode == 2 and r.stderr.startswith("kinchain: error:")
    assert "Traceback" not in r.stderr


def test_import_kinchain_does_not_import_matplotlib():
    code = "import sys, kinchain, kinchain.cli; print('matplotlib' in sys.modules)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env())
    assert r.stdout.strip() == "False", r.stderr


def test_bench_runs_benchmarks_run_py(capsys, monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(bench.subprocess, "call", lambda argv: calls.append(argv) or 0)
    script = tmp_path / "benchmarks" / "run.py"
    script.parent.mkdir()
    script.write_text("")
    monkeypatch.setattr(bench, "BENCH_SCRIPTS", (tmp_path / "elsewhere.py", script))
    code, out, _ = run(capsys, "bench", "--quick")
    assert code == 0 and calls == [[sys.executable, str(script), "--quick"]]
    assert f"running {sys.executable} {script}" in out


def test_bench_with_an_unknown_robot_exits_2_with_one_line():
    if not (Path(__file__).parents[1] / "benchmarks" / "run.py").is_file():
        pytest.skip("benchmarks/ is not in this tree")
    r = subprocess.run([sys.executable, "-m", "kinchain", "bench", "--robots", "nope,ur5"],
                       capture_output=True, text=True, env=_env(), timeout=300)  # fmt: skip
    lines = [line for line in r.stderr.splitlines() if "error" in line]
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert lines == [
        "run.py: error: --robots: 'nope' is not a built-in robot; built-ins: "
        + ", ".join(kinchain.builtin_names())
    ]


def test_bench_without_the_benchmarks_says_so_and_exits_2(capsys, monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(bench.subprocess, "call", lambda argv: calls.append(argv) or 0)
    monkeypatch.setattr(bench, "BENCH_SCRIPTS", (tmp_path / "benchmarks" / "run.py",))
    line = assert_error(capsys, "bench", "--quick", match="benchmarks/run.py not found")
    assert "source checkout" in line and calls == []


def test_bench_finds_the_benchmarks_of_this_checkout_from_any_folder():
    beside = [p for p in bench.BENCH_SCRIPTS if p.is_absolute()]  # not the current folder's
    assert [p.resolve() for p in beside] == [SRC.parent / "benchmarks" / "run.py"]


# ---------------------------------------------------------------------------- small truths
def test_version_is_the_installed_one(capsys):
    from importlib import metadata

    code, out, _ = run(capsys, "--version")
    assert code == 0 and out == f"kinchain {metadata.version('kinchain')}\n"


def test_demo_without_matplotlib_prints_the_whole_tour_and_how_to_get_the_picture(
    capsys, tmp_path, tmp_path_factory
):
    code = "import sys; sys.modules['matplotlib'] = None; from kinchain.cli import main; "
    r = subprocess.run([sys.executable, "-c", code + "sys.exit(main(['demo']))"], cwd=tmp_path,
                       capture_output=True, text=True, env=_env(), timeout=300)  # fmt: skip
    assert r.returncode == 0 and r.stderr == ""
    assert "rank: 5 of 6" in r.stdout and r.stdout.count(": matches") == 3
    _, full, _ = run(capsys, "demo", "-o", tmp_path_factory.mktemp("with") / "demo.png")
    untimed = [re.sub(r"\d+\.\d ms", "ms", line) for line in full.splitlines()[:-1]]
    assert untimed == [re.sub(r"\d+\.\d ms", "ms", line) for line in r.stdout.splitlines()[:-1]]
    needs = "plotting needs matplotlib: pip install 'kinchain[plot]'"
    (note,) = [line for line in r.stdout.splitlines() if "picture" in line]
    assert note == f"kinchain: note: no picture (demo.png): {needs}"
    assert list(tmp_path.iterdir()) == []
    argv = [sys.executable, "-c", code + "sys.exit(main(['demo', '-o', 'd.png']))"]
    r = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, env=_env(), timeout=300)
    assert r.returncode == 2 and r.stdout == ""  # asked for a picture: refused before the tour
    assert r.stderr == f"kinchain: error: -o d.png: {needs}\n"


def test_picture_functions_return_the_path_they_wrote(tmp_path):
    from kinchain import plot

    robot = kinchain.load("planar2r")
    assert plot.plot_chain(robot, robot.home, tmp_path / "pc") == tmp_path / "pc.png"
    assert plot.plot_workspace(robot, 100, tmp_path / "ws") == tmp_path / "ws.png"
    assert plot.plot_convergence([1.0, 0.1], tmp_path / "cv") == tmp_path / "cv.png"
    T = robot.fk(robot.home)[:3, 3]
    assert plot.plot_ik(robot, robot.home, T, [1.0, 0.0], tmp_path / "ik", "t") == (
        tmp_path / "ik.png"
    )
    assert plot.plot_chain(robot, robot.home, tmp_path / "v.svg") == tmp_path / "v.svg"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "cv.png", "ik.png", "pc.png", "v.svg", "ws.png"
    ]  # fmt: skip
    for name in ("cv.png", "ik.png", "pc.png", "ws.png"):
        assert_png(tmp_path / name)
