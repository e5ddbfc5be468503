"""``kinchain plot``: a picture of the chain at Q, or at an IK answer with ``--ik`` (with
the target and the error per iteration); a tree's every chain (:func:`kinchain.cli.tree.plot`)."""

from __future__ import annotations

import numpy as np

from ...errors import InputError
from .. import tree as trees
from ..arguments import (
    DEG_HELP,
    PICTURE_HELP,
    Args,
    Subparsers,
    add_command,
    add_target,
    flag,
    load,
    picture,
    target,
)
from ..util import _check_limits, _joint_table, _joints, _joints_or_home


def register(subparsers: Subparsers) -> None:
    h = "draw the chain (or every chain of a tree) at Q, or at an IK answer with --ik, into a"
    h += " PNG file"
    deg = DEG_HELP + " (also --q0, --rpy)"
    p = add_command(subparsers, "plot", run, h, robot=True, tree=True, q=True, deg=deg)
    p.add_argument("-o", "--output", required=True, help=PICTURE_HELP)
    flag(p, "--ik", "solve IK to the target and also draw the error per iteration")
    add_target(p)
    h = "numerical IK method for --ik (default dls)"
    p.add_argument("--method", default="dls", choices=("dls", "pinv", "transpose"), help=h)
    p.add_argument("--max-iter", type=int, default=100, help="IK iteration budget for --ik (100)")


def run(args: Args) -> int:
    from ... import plot

    if (tree := trees.load(args)) is not None:
        return trees.plot(tree, args, picture(args.output))
    robot, deg = load(args), args.deg
    out = picture(args.output)
    if args.max_iter < 1:
        raise InputError(f"--max-iter must be a positive integer, got {args.max_iter}")
    if not args.ik:
        if args.position is not None:
            raise InputError("--position is used with --ik")
        q = _joints_or_home(robot, args.q, deg)
        _check_limits(robot, q, deg)
        plot.plot_chain(robot, q, out.path)
        print(f"{out.written()}: {robot.name} at q")
        return 0
    if args.q or args.position is None:
        raise InputError("--ik needs --position X Y Z (and no Q values; use --q0 for the start)")
    goal = target(args)
    q0 = None if args.q0 is None else _joints(robot, args.q0, deg, "--q0")
    q, pe, re_, res = plot.ik_trace(robot, goal, q0, method=args.method, max_iter=args.max_iter)
    done = bool(res.success)
    title = f"robot.ik(method={args.method!r}, restarts=0) from {'home' if q0 is None else 'q0'}"
    title += f"\n{'converged' if done else res.message} after {len(pe) - 1} iterations"
    plot.plot_ik(robot, q, goal, np.c_[pe, re_], out.path, title)
    print(f"{title}\n{_joint_table(robot, q, deg)}")
    print(f"{out.written()}: {robot.name} at the IK answer with the target, error per iteration")
    return 0 if done else 1
