"""``kinchain demo``: minibot-7R as the lecture and the report present it (home pose, the
Jacobian and why it is singular at home, an IK round trip by both formulations of the report,
a resolved-rate line) and a picture."""

from __future__ import annotations

import time

import numpy as np

from ... import rotations as rot
from ...errors import KinchainError
from ...io.loading import load
from ..arguments import PICTURE_HELP, Args, Subparsers, add_command, picture
from ..report import _ik_lines, _print_jac
from ..util import _mat, _vec

DEMO_Q_DEG = [20.0, -30.0, 40.0, 60.0, -20.0, 45.0, 10.0]
DEFAULT_PICTURE = "demo.png"


def register(subparsers: Subparsers) -> None:
    h = "minibot7r tour: home pose, Jacobian, IK round trip, picture"
    p = add_command(subparsers, "demo", run, h)
    h = PICTURE_HELP + f" (default {DEFAULT_PICTURE}; without matplotlib, the text only)"
    p.add_argument("-o", "--output", help=h)


def run(args: Args) -> int:
    """The tour; its picture needs matplotlib. Without it the text tour still runs in full
    and one line says how to get the picture; the exit code is that of the tour (0 when
    every check of it held), as the picture is optional, unless ``-o`` asked for one."""
    from ... import plot

    draw = plot.have_matplotlib()
    if not draw and args.output is not None:
        raise KinchainError(f"-o {args.output}: {plot.NEEDS_MATPLOTLIB}")
    out = picture(args.output or DEFAULT_PICTURE) if draw else None
    robot = load("minibot7r")
    T0, J0 = robot.fk(robot.home), robot.jacobian(robot.home)
    print(f"== {robot.name}: {robot.description}")
    print(f"== home q (deg): {_vec(np.rad2deg(robot.home), 1)}")
    print(f"home pose T_base_ee =\n{_mat(T0)}\nposition [m]: {_vec(T0[:3, 3])}")
    print(f"quaternion (w, x, y, z): {_vec(rot.quat_from_matrix(T0[:3, :3]))}")
    print(
        "(the end effector is below the base, z < 0: Table I gives negative d1, d3, d5, d7, so "
        "the links\n point along -z0; with z0 up the arm hangs from its base, as from a ceiling)"
    )
    print("\n== Jacobian at home (rows [v; omega], base frame):")
    _print_jac(J0, robot.joint_names)
    same = [
        f"{i + 1} and {j + 1}"
        for i in range(robot.dof)
        for j in range(i + 1, robot.dof)
        if np.allclose(J0[:, i], J0[:, j], atol=1e-12)
    ]
    print(
        f"(why home is singular: joint axes coincide ({'; '.join('joints ' + p for p in same)}),"
        "\n so those columns are equal and 7 columns span 5 dimensions; turning joint 2 or "
        "joint 6\n away from 0 separates them: rank 6)"
    )
    target = robot.fk(np.deg2rad(DEMO_Q_DEG))
    print(f"\n== IK round trip: target = FK(q), q (deg) = {DEMO_Q_DEG}")
    quat = _vec(rot.quat_from_matrix(target[:3, :3]))
    print(f"target position [m]: {_vec(target[:3, 3])}, quaternion: {quat}")
    runs = [
        ("decoupled", {"position_method": "pinv"}, "wrist center, then the wrist (report IV-A)"),
        ("dls", {}, "fully coupled, damped least squares (report IV-B)"),
        ("pinv", {}, "fully coupled, pseudo-inverse (report IV-B)"),
    ]
    answer, ok = robot.home, True
    for method, kw, what in runs:
        t0 = time.perf_counter()
        res = robot.ik(target, method=method, **kw)
        ms = 1e3 * (time.perf_counter() - t0)
        T = robot.fk(res.q)
        dp = float(np.linalg.norm(T[:3, 3] - target[:3, 3]))
        dr = float(rot.rotation_error(T[:3, :3], target[:3, :3]))
        match = dp < 1e-6 and dr < 1e-6
        ok &= bool(res.success) and match
        answer = res.q if method == "decoupled" else answer
        opts = "".join(f", {k}={v!r}" for k, v in kw.items())
        print(f"\n-- method={method!r}{opts}: {what}, {ms:.1f} ms")
        print(_ik_lines(robot, res, True, table=False))
        verdict = "matches" if match else "DOES NOT MATCH"
        print(f"FK(q) vs target: |dp| = {dp:.3g} m, angle(R^T R_t) = {dr:.3g} rad: {verdict}")
    print("\n(the joint answers differ: minibot-7R is redundant, 7 joints for a 6-D pose)")
    from ...diffkin import move_linear

    goal = target[:3, 3] + np.array([0.0, 0.0, 0.1])
    line = move_linear(robot, answer, goal, steps=100)
    ok &= line.reached
    print(
        f"\n== resolved-rate line (lecture: q_dot = J^+ x_dot, damped): 0.1 m up from the IK "
        f"answer in 100 steps (+50 to settle), orientation held\nreached: {line.reached}, "
        f"largest deviation from the line: {line.max_deviation:.3g} m, joints within limits: "
        f"{bool(robot.within_limits(line.q).all())}"
    )
    if out is None:
        print(f"\nkinchain: note: no picture ({DEFAULT_PICTURE}): {plot.NEEDS_MATPLOTLIB}")
        return 0 if ok else 1
    title = "kinchain demo: IK answer (decoupled, report IV-A) and its target"
    plot.plot_chain(robot, answer, out.path, target=target, title=title)
    print(f"\n{out.written()}: minibot7r at the decoupled IK answer, target frame dashed")
    return 0 if ok else 1
