"""``kinchain jacobian``: the geometric Jacobian at Q with its rank, singular values and
dexterity; a tree's each tip (:func:`kinchain.cli.tree.jacobian`); a batch file
(:func:`kinchain.cli.batch.jacobian`)."""

from __future__ import annotations

from ...errors import InputError
from .. import batch
from .. import tree as trees
from ..arguments import DEG_HELP, Args, Subparsers, add_batch, add_command, load
from ..report import _jac_report, _print_jac
from ..util import _check_limits, _joints_or_home, _print_json, _unit, _user, _vec


def register(subparsers: Subparsers) -> None:
    h = "geometric Jacobian, rank, condition number, manipulability; a tree: each tip's chain"
    common = {"robot": True, "tree": True, "q": True, "json": True}
    p = add_command(subparsers, "jacobian", run, h, deg=DEG_HELP, **common)
    h = "express v and omega in the base (default) or end-effector frame"
    p.add_argument("--frame", choices=("base", "local"), default="base", help=h)
    h = "joint values, .csv (one configuration per line) or .npy (N, dof) (serial robots only)"
    add_batch(p, h, ".csv (6 dof numbers per line, row-major) or .npy (N, 6, dof)")


def run(args: Args) -> int:
    if (tree := trees.load(args)) is not None:
        return trees.jacobian(tree, args)
    robot = load(args)
    if args.input is not None:
        return batch.jacobian(robot, args)
    if args.output is not None:
        raise InputError("--output needs --input")
    q = _joints_or_home(robot, args.q, args.deg)
    ok = _check_limits(robot, q, args.deg)
    J = robot.jacobian(q, frame=args.frame)
    if args.json:
        _print_json(robot, q, args.deg, frame=args.frame, within_limits=ok, J=J, **_jac_report(J))
        return 0
    print(f"{robot.name}, q ({_unit(args.deg)} / m): {_vec(_user(robot, q, args.deg))}")
    print(f"Jacobian (rows [v; omega], {args.frame} frame; columns joints):")
    _print_jac(J, robot.joint_names)
    return 0
