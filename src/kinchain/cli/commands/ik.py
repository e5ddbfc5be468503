"""``kinchain ik``: inverse kinematics to a position or a pose, by any registered method
(every closed-form branch with ``--all``, a 7R arm's ``--arm-angle`` / ``--lock-joint``:
:mod:`kinchain.cli.redundancy`); a tree's tip positions (:func:`kinchain.cli.tree.ik`); a
batch file of targets (:func:`kinchain.cli.batch.ik`). Exits with 1 when the solver did not
reach the target."""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from ...errors import InputError
from ...ik import registry
from .. import batch, redundancy
from .. import tree as trees
from ..arguments import (
    DEG_HELP,
    Args,
    Subparsers,
    add_batch,
    add_command,
    add_target,
    flag,
    load,
    target,
)
from ..report import _ik_lines
from ..util import Once, _joints, _print_json, _user, _vec

ARM_ANGLE_HELP = (
    "7R S-R-S arms (minibot7r, iiwa14): solve in closed form at this arm angle (rad; --deg), "
    "the elbow's angle about the shoulder-wrist line (see docs/closed-forms.md); prints every "
    "branch (implies --method analytic)"
)
LOCK_HELP = (
    "7R arms: solve in closed form with joint K (its number, 1 = the first, or its name) held "
    "at VALUE (rad; --deg); prints every branch (implies --method analytic)"
)


def register(subparsers: Subparsers) -> None:
    h = "inverse kinematics to a position or pose (exit code 1 if not reached); a tree: to"
    h += " tip positions, one --position per tip in the order of its tips"
    deg = DEG_HELP + " (also --q0, --rpy)"
    p = add_command(subparsers, "ik", run, h, robot=True, tree=True, deg=deg, json=True)
    add_target(p)  # --position is required without --input: run says so
    h = "targets, .csv (16 numbers of a pose, row-major, or 3 of a position, per line) or .npy"
    h += " (N, 4, 4) or (N, 3) (serial robots only; trees: the Python API, tree.ik)"
    add_batch(p, h, ".csv or .npy records: q, success, errors, iterations, status")
    h = "solver, one of: " + "; ".join(f"{s.name}: {s.summary}" for s in registry.solvers())
    p.add_argument("--method", default="auto", choices=registry.methods(), help=h)
    p.add_argument("--seed", type=int, default=0, help="seed of the random restarts (default 0)")
    h = "print every closed-form branch (2R arms, legs, 6R arms; implies --method analytic)"
    flag(p, "--all", h)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--arm-angle", type=float, metavar="PSI", help=ARM_ANGLE_HELP, action=Once)
    g.add_argument("--lock-joint", metavar="K=VALUE", help=LOCK_HELP, action=Once)


def seed_option(method: str, seed: int) -> dict[str, int]:
    """``{"seed": seed}`` for the methods that take one (the registry says which)."""
    names = [name for name, _, _ in registry.get(method).options.describe()]
    return {"seed": seed} if "seed" in names else {}


def run(args: Args) -> int:
    if (tree := trees.load(args)) is not None:
        return trees.ik(tree, args, seed_option(args.method, args.seed))
    robot, deg = load(args), args.deg
    q0 = None if args.q0 is None else _joints(robot, args.q0, deg, "--q0")
    if args.input is not None:
        given = [
            f
            for f in ("position", "quaternion", "rpy", "matrix", "all", "json")
            if getattr(args, f) not in (None, False)
        ]
        given = [f"--{f}" for f in given] + redundancy.flags(args)
        if given:
            flags = ", ".join(given)
            raise InputError(f"--input takes no {flags}: the targets are in the file")
        return batch.ik(robot, args, q0, seed_option(args.method, args.seed))
    if args.output is not None:
        raise InputError("--output needs --input")
    if args.position is None:
        raise InputError("the following arguments are required: --position (or --input FILE)")
    goal = target(args)
    red = redundancy.redundancy(robot, args)  # a 7R arm's --arm-angle or --lock-joint
    every = args.all or red is not None
    method = "analytic" if every and args.method == "auto" else args.method
    if every and method != "analytic":
        option = "--all" if args.all else redundancy.flags(args)[0]
        raise InputError(f"{option} lists the closed-form branches: use it with --method analytic")
    more = {"redundancy": red} if red is not None else {}
    res = robot.ik(goal, q0, method=method, **seed_option(method, args.seed), **more)
    branches: list[dict[str, Any]] = []
    for s in np.asarray(res.solutions) if every and res.solutions is not None else []:
        reach = bool(np.isfinite(s).all())
        inside = reach and bool(robot.within_limits(s))
        branches.append({"q": _user(robot, s, deg), "reachable": reach, "within_limits": inside})
    if args.json:
        f: dict[str, Any] = {"method": method, "success": bool(res.success)}
        f.update(message=str(res.message), iterations=int(res.iterations))
        f.update(position_error=float(res.position_error), rotation_error=res.rotation_error)
        _print_json(robot, res.q, deg, **f, **({"solutions": branches} if every else {}))
    else:
        print(f"{robot.name} IK, method {method}: {_ik_lines(robot, res, deg)}")
        for k, b in enumerate(branches, 1):
            tag = "within limits" if b["within_limits"] else "outside limits"
            tag = tag if b["reachable"] else "unreachable"
            tag += ", the answer above" if np.allclose(b["q"], _user(robot, res.q, deg)) else ""
            print(f"branch {k}: {_vec(b['q'])} ({tag})")
    if not res.success:
        print(f"kinchain: IK did not succeed: {res.message}", file=sys.stderr)
    return 0 if res.success else 1
