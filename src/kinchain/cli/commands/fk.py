"""``kinchain fk``: the end-effector pose at Q (and every frame with ``--frames``); a
tree's every tip (:func:`kinchain.cli.tree.fk`); a batch file (:func:`kinchain.cli.batch.fk`)."""

from __future__ import annotations

from ...errors import InputError
from .. import batch
from .. import tree as trees
from ..arguments import DEG_HELP, Args, Subparsers, add_batch, add_command, flag, load
from ..report import _pose, _print_pose
from ..util import _check_limits, _joint_table, _joints_or_home, _mat, _print_json


def register(subparsers: Subparsers) -> None:
    h = "forward kinematics: end-effector pose (matrix, position, quaternion, ZYZ, RPY); a"
    h += " tree: every tip's"
    p = add_command(
        subparsers, "fk", run, h, robot=True, tree=True, q=True, deg=DEG_HELP, json=True
    )
    flag(p, "--frames", "also print every frame 0..n")
    h = "joint values, .csv (one configuration per line, # comments) or .npy (N, dof)"
    h += " (serial robots only)"
    add_batch(p, h, ".csv (16 numbers per line, row-major) or .npy (N, 4, 4)")


def run(args: Args) -> int:
    if (tree := trees.load(args)) is not None:
        return trees.fk(tree, args)
    robot, deg = load(args), args.deg
    if args.input is not None:
        return batch.fk(robot, args)
    if args.output is not None:
        raise InputError("--output needs --input")
    q = _joints_or_home(robot, args.q, deg)
    ok = _check_limits(robot, q, deg)
    T = robot.fk(q)
    if args.json:
        extra = {"frames": robot.frames(q)} if args.frames else {}
        _print_json(robot, q, deg, within_limits=ok, **_pose(T, deg), **extra)
        return 0
    print(f"{robot.name}, {_joint_table(robot, q, deg)}")
    for i, F in enumerate(robot.frames(q) if args.frames else []):
        what = "base" if i == 0 else f"after {robot.joint_names[i - 1]}"
        print(f"frame {i} ({what}{', end effector' if i == robot.dof else ''}):\n{_mat(F)}")
    _print_pose(T, deg)
    return 0
