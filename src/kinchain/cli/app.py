"""The ``kinchain`` command line: robots, show, fk, jacobian, ik, demo, plot, workspace,
reachability, view, bench.

Run ``kinchain COMMAND --help`` for each command. Joint values are rad (revolute) and m
(prismatic); ``--deg`` reads and prints angles in degrees (prismatic joints stay in m);
``fk``, ``jacobian``, ``plot`` and ``view`` take the robot's home when none are given.
``show``, ``fk``, ``jacobian``, ``ik``, ``plot`` and ``view`` also take trees (a quadruped's
legs: :mod:`kinchain.cli.tree` says which names and files are trees).
Every error prints one line ``kinchain: error: ...`` on stderr and exits with code 2;
``kinchain ik`` exits with 1 when the solver did not reach the target.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path
from typing import Any, TextIO, cast

import numpy as np

from .. import rotations as rot
from ..errors import InputError, KinchainError
from ..ik import registry
from ..io.loading import builtin_names, builtin_tree_names, load
from ..robot import Robot
from . import batch as _cli_batch
from . import redundancy as _cli_redundancy
from . import tree as _cli_tree
from .files import Output, output_file
from .report import (
    _ik_lines,
    _jac_report,
    _limit_rows,
    _pose,
    _print_jac,
    _print_joint_rows,
    _print_pose,
)
from .util import (
    Escaping,
    _angles,
    _check_limits,
    _fail,
    _joint_table,
    _joints,
    _joints_or_home,
    _mat,
    _Parser,
    _print_json,
    _unit,
    _user,
    _vec,
)

Args = argparse.Namespace


def _load(args: Args) -> Robot:
    """The robot named on the command line; --base-link / --tip-link pick a URDF's chain."""
    links = {k: v for k in ("base_link", "tip_link") if (v := getattr(args, k)) is not None}
    if links and Path(args.robot).suffix.lower() != ".urdf":
        flags = " and ".join(f"--{k.replace('_', '-')}" for k in links)
        raise InputError(
            f"{flags} pick the chain of a URDF file; {args.robot!r} is not a .urdf file "
            "(a TOML or built-in robot is one chain already)"
        )
    return load(args.robot, **links)


def _seed_option(method: str, seed: int) -> dict[str, int]:
    """``{"seed": seed}`` for the methods that take one (the registry says which)."""
    names = [name for name, _, _ in registry.get(method).options.describe()]
    return {"seed": seed} if "seed" in names else {}


def cmd_robots(args: Args) -> int:
    print(f"{'name':<15} {'dof':>3}  {'convention':<10}  source")
    for r in (load(n) for n in builtin_names()):
        print(f"{r.name:<15} {r.dof:>3}  {r.convention or '-':<10}  {r.source}")
    return 0


def cmd_show(args: Args) -> int:
    if (tree := _cli_tree.load(args)) is not None:
        return _cli_tree.show(tree, args)
    robot, deg = _load(args), args.deg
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


def cmd_fk(args: Args) -> int:
    if (tree := _cli_tree.load(args)) is not None:
        return _cli_tree.fk(tree, args)
    robot, deg = _load(args), args.deg
    if args.input is not None:
        return _cli_batch.fk(robot, args)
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


def cmd_jacobian(args: Args) -> int:
    if (tree := _cli_tree.load(args)) is not None:
        return _cli_tree.jacobian(tree, args)
    robot = _load(args)
    if args.input is not None:
        return _cli_batch.jacobian(robot, args)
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


def _target(args: Args) -> np.ndarray:
    """--position with an optional orientation: a (3,) position or a (4, 4) pose."""
    from .._validate import transforms, vectors

    if len(args.position) > 1:
        raise InputError(
            f"--position given {len(args.position)} times: {args.robot} has one end effector "
            "(a tree takes one --position per tip)"
        )
    p = vectors(args.position[0], 3, "--position")
    if args.quaternion is None and args.rpy is None and args.matrix is None:
        return p
    for flag in ("quaternion", "rpy", "matrix"):  # before any trigonometry on them
        if getattr(args, flag) is not None:
            vectors(getattr(args, flag), len(getattr(args, flag)), f"--{flag}")
    T = np.eye(4)
    T[:3, 3] = p
    if args.quaternion is not None:
        T[:3, :3] = rot.matrix_from_quat(args.quaternion)
    elif args.rpy is not None:
        T[:3, :3] = rot.matrix_from_rpy(_angles(args.rpy, args.deg, "--rpy"))
    else:
        T[:3, :3] = np.reshape(args.matrix, (3, 3))
    return transforms(T, "target pose (--quaternion, --rpy or --matrix)")


def cmd_ik(args: Args) -> int:
    if (tree := _cli_tree.load(args)) is not None:
        return _cli_tree.ik(tree, args, _seed_option(args.method, args.seed))
    robot, deg = _load(args), args.deg
    q0 = None if args.q0 is None else _joints(robot, args.q0, deg, "--q0")
    if args.input is not None:
        given = [
            f
            for f in ("position", "quaternion", "rpy", "matrix", "all", "json")
            if getattr(args, f) not in (None, False)
        ]
        given = [f"--{f}" for f in given] + _cli_redundancy.flags(args)
        if given:
            flags = ", ".join(given)
            raise InputError(f"--input takes no {flags}: the targets are in the file")
        return _cli_batch.ik(robot, args, q0, _seed_option(args.method, args.seed))
    if args.output is not None:
        raise InputError("--output needs --input")
    if args.position is None:
        raise InputError("the following arguments are required: --position (or --input FILE)")
    target = _target(args)
    red = _cli_redundancy.redundancy(robot, args)  # a 7R arm's --arm-angle or --lock-joint
    every = args.all or red is not None
    method = "analytic" if every and args.method == "auto" else args.method
    if every and method != "analytic":
        flag = "--all" if args.all else _cli_redundancy.flags(args)[0]
        raise InputError(f"{flag} lists the closed-form branches: use it with --method analytic")
    more = {"redundancy": red} if red is not None else {}
    res = robot.ik(target, q0, method=method, **_seed_option(method, args.seed), **more)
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


def _picture(path: str) -> Output:
    """The picture file to write, checked before any work: a format matplotlib writes
    (``.png`` added when the name has no suffix), a writable regular file."""
    from ..plot import _figure

    return output_file(path, _figure().canvas.get_supported_filetypes(), default="png")


def cmd_plot(args: Args) -> int:
    from .. import plot

    if (tree := _cli_tree.load(args)) is not None:
        return _cli_tree.plot(tree, args, _picture(args.output))
    robot, deg = _load(args), args.deg
    out = _picture(args.output)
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
    target = _target(args)
    q0 = None if args.q0 is None else _joints(robot, args.q0, deg, "--q0")
    q, pe, re_, res = plot.ik_trace(robot, target, q0, method=args.method, max_iter=args.max_iter)
    done = bool(res.success)
    title = f"robot.ik(method={args.method!r}, restarts=0) from {'home' if q0 is None else 'q0'}"
    title += f"\n{'converged' if done else res.message} after {len(pe) - 1} iterations"
    plot.plot_ik(robot, q, target, np.c_[pe, re_], out.path, title)
    print(f"{title}\n{_joint_table(robot, q, deg)}")
    print(f"{out.written()}: {robot.name} at the IK answer with the target, error per iteration")
    return 0 if done else 1


def cmd_workspace(args: Args) -> int:
    from .. import plot

    robot = _load(args)
    if args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}")
    if args.samples < 1:
        raise InputError(f"--samples must be a positive integer, got {args.samples}")
    out = _picture(args.output)
    plot.plot_workspace(robot, args.samples, out.path, args.seed)
    n, seed = args.samples, args.seed
    print(f"{out.written()}: {n} end-effector positions of {robot.name} (seed {seed})")
    return 0


def cmd_reachability(args: Args) -> int:
    from .reach import cmd_reachability as run

    return run(args, _load(args))


# where `kinchain bench` looks for the benchmarks: the current folder, then the source
# checkout kinchain runs from (an editable install)
BENCH_SCRIPTS = (Path("benchmarks/run.py"), Path(__file__).parents[2] / "benchmarks" / "run.py")


def cmd_bench(args: Args) -> int:
    for run in BENCH_SCRIPTS:
        if run.is_file():
            print(f"running {sys.executable} {run}", flush=True)
            return subprocess.call([sys.executable, str(run), *args.extra])
    raise KinchainError(
        "benchmarks/run.py not found (looked in the current folder and beside the installed "
        "package): the benchmarks come with kinchain's source checkout; run `kinchain bench` "
        "in it"
    )


# ---------------------------------------------------------------------------- parser
ROBOT_HELP = "a built-in robot name (see `kinchain robots`) or a .toml / .urdf file"
TREE_HELP = (
    "a built-in robot (see `kinchain robots`) or tree ({trees}) name, or a .toml / .urdf file;"
    " a tree (a built-in one, a tree file, a URDF that branches, without --tip-link) gives"
    " every tip"
)
Q_HELP = (
    "joint values, one per joint (rad and m; degrees for revolute joints with --deg); a tree:"
    " all its joints, in the order `kinchain show TREE` lists them; default: the home"
)
DEG_HELP = "angles in degrees (input and output); prismatic joints stay in metres"
PICTURE_HELP = (
    "picture file: .png (added when there is no suffix) or another format matplotlib writes;"
    " an existing file is replaced (and said so), a symbolic link refused"
)
BENCH_HELP = (
    "benchmarks against the installed peers (Pinocchio, Robotics Toolbox, ikpy): runs"
    " benchmarks/run.py of a source checkout, which prints one markdown table. A full run"
    " takes several minutes (the IK rows dominate), --quick under about 3 minutes"
)


def _add_bench(p: argparse.ArgumentParser) -> None:
    """benchmarks/run.py's options, listed for --help; the command line goes to it as given."""
    h = "fewer repeats, 200 IK targets, smaller Python-loop subsets (under about 3 minutes)"
    _flag(p, "--quick", h)
    h = "comma-separated built-in robots (default minibot7r,panda,iiwa14,ur5)"
    p.add_argument("--robots", metavar="NAMES", help=h)
    h = "IK targets per robot (default 10000, 200 with --quick; Pinocchio 1000, ikpy 100)"
    p.add_argument("--ik-targets", type=int, metavar="N", help=h)
    p.add_argument("--batch", type=int, metavar="N", help="batch size of the batched rows (100000)")
    p.add_argument("--output", metavar="FILE", help="also write the report to FILE")
    h = "first wait up to SECONDS for the 1-minute load average to drop below --quiet-load"
    p.add_argument("--wait-quiet", type=float, metavar="SECONDS", help=h)
    h = "load average that counts as quiet for --wait-quiet (default 0.5)"
    p.add_argument("--quiet-load", type=float, metavar="LOAD", help=h)


def _flag(p: argparse.ArgumentParser, name: str, help: str) -> None:
    p.add_argument(name, action="store_true", help=help)


def _nums(p: Any, name: str, n: int | str, metavar: str, help: str, **kw: Any) -> None:
    names = tuple(metavar.split()) if isinstance(n, int) and n <= 4 else metavar
    p.add_argument(name, nargs=n, type=float, metavar=names, help=help, **kw)


def _add_target(p: argparse.ArgumentParser, required: bool) -> None:
    h = "target position of the end effector in the base frame [m]; a tree: once per tip,"
    h += " in the order of its tips"
    _nums(p, "--position", 3, "X Y Z", h, required=required, action="append")
    g = p.add_mutually_exclusive_group()
    _nums(g, "--quaternion", 4, "W X Y Z", "target orientation, quaternion (w first; normalized)")
    _nums(g, "--rpy", 3, "R P Y", "target orientation, Rz(yaw) Ry(pitch) Rx(roll) (rad; --deg)")
    _nums(g, "--matrix", 9, "R", "target rotation matrix, 9 numbers row-major")
    _nums(p, "--q0", "+", "Q", "start configuration (default: home), one value per joint")


def _version() -> str:
    """``kinchain X.Y.Z``, the installed distribution's version (the package's own when it
    runs from a source tree that is not installed)."""
    from importlib import metadata

    try:
        return f"kinchain {metadata.version('kinchain')}"
    except metadata.PackageNotFoundError:
        from .. import __version__

        return f"kinchain {__version__}"


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, argparse.ArgumentParser]]:
    h = "kinchain: forward and inverse kinematics of serial robots and trees of them (SI units;"
    h += " see COMMAND -h)"
    parser = _Parser(prog="kinchain", description=h)
    h = "print the installed version (kinchain X.Y.Z) and exit"
    parser.add_argument("--version", action="version", version=_version(), help=h)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    subs: dict[str, argparse.ArgumentParser] = {}

    def add(name: str, func: Any, help: str, *common: str) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help, description=help)
        p.set_defaults(func=func)
        subs[name] = p
        if "robot" in common:
            tree = "tree" in common
            trees = ", ".join(builtin_tree_names())
            p.add_argument("robot", help=TREE_HELP.format(trees=trees) if tree else ROBOT_HELP)
            for end in ("base", "tip"):
                h = f"URDF files: the {end} link of the chain (default: the tree's {end})"
                p.add_argument(f"--{end}-link", metavar="LINK", help=h)
            if tree:
                _cli_tree.add_tips(p)
        if "q" in common:
            p.add_argument("q", nargs="*", type=float, metavar="Q", help=Q_HELP)
        if "deg" in common:
            _flag(p, "--deg", DEG_HELP + (" (also --q0, --rpy)" if name in ("ik", "plot") else ""))
        if "json" in common:
            _flag(p, "--json", "machine-readable JSON output (one line)")
        return p

    add("robots", cmd_robots, "list the built-in robots: name, dof, convention, source")
    h = "show a robot's DH table (or joint list), limits and home; a tree's joints and tips"
    p = add("show", cmd_show, h, "robot", "tree")
    _flag(p, "--deg", "print angles in degrees")
    h = "forward kinematics: end-effector pose (matrix, position, quaternion, ZYZ, RPY); a"
    h += " tree: every tip's"
    p = add("fk", cmd_fk, h, "robot", "tree", "q", "deg", "json")
    _flag(p, "--frames", "also print every frame 0..n")
    h = "joint values, .csv (one configuration per line, # comments) or .npy (N, dof)"
    h += " (serial robots only)"
    _cli_batch.add_options(p, h, ".csv (16 numbers per line, row-major) or .npy (N, 4, 4)")
    h = "geometric Jacobian, rank, condition number, manipulability; a tree: each tip's chain"
    p = add("jacobian", cmd_jacobian, h, "robot", "tree", "q", "deg", "json")
    h = "express v and omega in the base (default) or end-effector frame"
    p.add_argument("--frame", choices=("base", "local"), default="base", help=h)
    h = "joint values, .csv (one configuration per line) or .npy (N, dof) (serial robots only)"
    _cli_batch.add_options(p, h, ".csv (6 dof numbers per line, row-major) or .npy (N, 6, dof)")
    h = "inverse kinematics to a position or pose (exit code 1 if not reached); a tree: to"
    h += " tip positions, one --position per tip in the order of its tips"
    p = add("ik", cmd_ik, h, "robot", "tree", "deg", "json")
    _add_target(p, required=False)  # required without --input: cmd_ik says so
    h = "targets, .csv (16 numbers of a pose, row-major, or 3 of a position, per line) or .npy"
    h += " (N, 4, 4) or (N, 3) (serial robots only; trees: the Python API, tree.ik)"
    _cli_batch.add_options(p, h, ".csv or .npy records: q, success, errors, iterations, status")
    h = "solver, one of: " + "; ".join(f"{s.name}: {s.summary}" for s in registry.solvers())
    p.add_argument("--method", default="auto", choices=registry.methods(), help=h)
    p.add_argument("--seed", type=int, default=0, help="seed of the random restarts (default 0)")
    h = "print every closed-form branch (2R arms, legs, 6R arms; implies --method analytic)"
    _flag(p, "--all", h)
    _cli_redundancy.add_options(p)
    from .demo import cmd_demo

    p = add("demo", cmd_demo, "minibot7r tour: home pose, Jacobian, IK round trip, picture")
    h = PICTURE_HELP + " (default demo.png; without matplotlib, the text only)"
    p.add_argument("-o", "--output", help=h)
    h = "draw the chain (or every chain of a tree) at Q, or at an IK answer with --ik, into a"
    h += " PNG file"
    p = add("plot", cmd_plot, h, "robot", "tree", "q", "deg")
    p.add_argument("-o", "--output", required=True, help=PICTURE_HELP)
    _flag(p, "--ik", "solve IK to the target and also draw the error per iteration")
    _add_target(p, required=False)
    h = "numerical IK method for --ik (default dls)"
    p.add_argument("--method", default="dls", choices=("dls", "pinv", "transpose"), help=h)
    p.add_argument("--max-iter", type=int, default=100, help="IK iteration budget for --ik (100)")
    h = "scatter end-effector positions sampled within the joint limits"
    p = add("workspace", cmd_workspace, h, "robot")
    p.add_argument("-o", "--output", required=True, help=PICTURE_HELP)
    p.add_argument("--samples", type=int, default=20000, help="number of samples (20000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampling (default 0)")
    from . import reach as _cli_reach

    p = add("reachability", cmd_reachability, _cli_reach.HELP, "robot")
    _cli_reach.add_options(p)

    from .view import HELP, add_arguments, cmd_view

    add_arguments(add("view", cmd_view, HELP, "robot", "tree", "q", "deg"))
    _add_bench(add("bench", cmd_bench, BENCH_HELP))
    return parser, subs


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``kinchain`` and ``python -m kinchain``; returns the exit code.

    Everything printed goes through :class:`Escaping`: names read from robot files are
    shown with their control characters escaped, never sent raw to the terminal."""
    out, err = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = cast(TextIO, Escaping(out)), cast(TextIO, Escaping(err))
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    finally:  # unless a broken pipe replaced stdout (see _main)
        sys.stdout = out if isinstance(sys.stdout, Escaping) else sys.stdout
        sys.stderr = err


def _main(argv: list[str]) -> int:
    parser, subs = build_parser()
    try:
        if argv and argv[0] == "bench":  # the options (and any others) go to benchmarks/run.py
            args, _ = subs["bench"].parse_known_args(argv[1:])
            args.extra = argv[1:]
        elif argv and argv[0] in subs:  # options may come before or after the joint values
            args = subs[argv[0]].parse_intermixed_args(argv[1:])
        else:
            args = parser.parse_args(argv)
        return int(args.func(args))
    except BrokenPipeError:  # e.g. `kinchain fk ... | head`: stop quietly
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115
        return 1
    except KinchainError as exc:
        _fail(exc)
    except OSError as exc:  # e.g. the disk filled up while writing
        _fail(f"{exc.filename}: {exc.strerror}" if exc.filename else exc)
    except MemoryError:
        _fail("out of memory; use a smaller batch (--samples, --input)")
    except Exception as exc:  # a bug: still one line, the traceback on request
        if os.environ.get("KINCHAIN_TRACEBACK"):
            raise
        _fail(
            f"internal error ({type(exc).__name__}: {exc}); please report it "
            "(set KINCHAIN_TRACEBACK=1 for the traceback)"
        )
