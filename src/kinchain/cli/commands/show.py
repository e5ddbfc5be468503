"""``kinchain show``: a robot's DH table (or joint list), limits, home, base and tool; a
tree's joints, with the tips whose chains hold each (:func:`kinchain.cli.tree.show`)."""

from __future__ import annotations

import numpy as np

from .. import tree as trees
from ..arguments import Args, Subparsers, add_command, load
from ..report import _limit_rows, _print_joint_rows
from ..util import _mat, _unit, _user, _vec


def register(subparsers: Subparsers) -> None:
    h = "show a robot's DH table (or joint list), limits and home; a tree's joints and tips"
    add_command(subparsers, "show", run, h, robot=True, tree=True, deg="print angles in degrees")


def run(args: Args) -> int:
    if (tree := trees.load(args)) is not None:
        return trees.show(tree, args)
    robot, deg = load(args), args.deg
    f = 180.0 / np.pi if deg else 1.0
    kinds = "".join("R" if k == "revolute" else "P" for k in robot.joint_kinds)
    print(f"{robot.name}: {robot.description}\nsource: {robot.source}")
    print(f"{robot.dof} joints ({kinds}), convention: {robot.convention or '-'}\n")
    cols: tuple[str, ...] = ("lower", "upper", "home")
    if robot.dh is not None:
        print(f"{robot.convention} DH table (lengths m, angles {_unit(deg)}; limits/home of q):")
        cols = ("a", "alpha", "d", "theta") + cols
        rows, i = [], 0
        for r in robot.dh:
            i += r.kind != "fixed"
            g = f if r.kind == "revolute" else 1.0
            lim = [r.lower * g, r.upper * g, r.home * g] if r.kind != "fixed" else [None] * 3
            idx = i if r.kind != "fixed" else "-"
            rows.append((idx, r.name, r.kind, r.a, r.alpha * f, r.d, r.theta * f, *lim))
    else:
        print(f"joints (limits and home in {_unit(deg)} or m):")
        rows = _limit_rows(robot, deg)
    _print_joint_rows(cols, rows)
    print(f"\nhome ({_unit(deg)} / m): {_vec(_user(robot, robot.home, deg), 4)}")
    for name, T in (("base", robot.base), ("tool", robot.tool)):
        if not np.allclose(T, np.eye(4)):
            print(f"{name} transform:\n{_mat(T)}")
    return 0
