"""The arguments the ``kinchain`` subcommands share, declared and read in one place.

Each subcommand module (:mod:`kinchain.cli.commands`) registers its parser through
:func:`add_command`, which gives it the common arguments it asks for (ROBOT, a tree's
``--tips``, Q, ``--deg``, ``--json``), then adds its own with :func:`flag`, :func:`numbers`,
:func:`add_target` and :func:`add_batch`. :func:`load`, :func:`target` and :func:`picture`
read the robot, the IK target and the picture file those arguments name.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .. import rotations as rot
from ..errors import InputError
from ..io.loading import builtin_tree_names
from ..io.loading import load as load_robot
from ..robot import Robot
from .files import Output, output_file
from .util import _angles

Args = argparse.Namespace
Subparsers = argparse._SubParsersAction  # what build_parser hands each register()

ROBOT_HELP = "a built-in robot name (see `kinchain robots`) or a .toml / .urdf file"
TREE_HELP = (
    "a built-in robot (see `kinchain robots`) or tree ({trees}) name, or a .toml / .urdf file;"
    " a tree (a built-in one, a tree file, a URDF that branches, without --tip-link) gives"
    " every tip"
)
TIPS_HELP = (
    "trees: the tips (link names) of the chains to use, in this order (default: every tip;"
    " a URDF with --tips is read as a tree)"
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


def add_command(
    subparsers: Subparsers,
    name: str,
    run: Callable[[Args], int],
    help: str,
    *,
    robot: bool = False,
    tree: bool = False,
    q: bool = False,
    deg: str | None = None,
    json: bool = False,
) -> argparse.ArgumentParser:
    """The parser of subcommand ``name`` (``help`` is also its description), running ``run``,
    with the common arguments asked for, in this order: ``robot`` (ROBOT, ``--base-link``,
    ``--tip-link``; ``tree``: ROBOT may be a tree, and ``--tips``), ``q`` (the joint values
    Q), ``deg`` (``--deg`` with this help), ``json`` (``--json``)."""
    p: argparse.ArgumentParser = subparsers.add_parser(name, help=help, description=help)
    p.set_defaults(func=run)
    if robot:
        trees = ", ".join(builtin_tree_names())
        p.add_argument("robot", help=TREE_HELP.format(trees=trees) if tree else ROBOT_HELP)
        for end in ("base", "tip"):
            h = f"URDF files: the {end} link of the chain (default: the tree's {end})"
            p.add_argument(f"--{end}-link", metavar="LINK", help=h)
        if tree:
            p.add_argument("--tips", nargs="+", metavar="LINK", help=TIPS_HELP)
    if q:
        p.add_argument("q", nargs="*", type=float, metavar="Q", help=Q_HELP)
    if deg is not None:
        flag(p, "--deg", deg)
    if json:
        flag(p, "--json", "machine-readable JSON output (one line)")
    return p


def flag(p: Any, name: str, help: str) -> None:
    """An on/off option ``name``."""
    p.add_argument(name, action="store_true", help=help)


def numbers(p: Any, name: str, n: int | str, metavar: str, help: str, **kw: Any) -> None:
    """Option ``name`` taking ``n`` floats (an argparse ``nargs``), shown as ``metavar``."""
    names = tuple(metavar.split()) if isinstance(n, int) and n <= 4 else metavar
    p.add_argument(name, nargs=n, type=float, metavar=names, help=help, **kw)


def add_target(p: argparse.ArgumentParser) -> None:
    """The IK target (read by :func:`target`) and ``--q0``; ``--position`` is not required
    by argparse: each command says when it is."""
    h = "target position of the end effector in the base frame [m]; a tree: once per tip,"
    h += " in the order of its tips"
    numbers(p, "--position", 3, "X Y Z", h, action="append")
    g = p.add_mutually_exclusive_group()
    numbers(g, "--quaternion", 4, "W X Y Z", "target orientation, quaternion (w first; normalized)")
    numbers(g, "--rpy", 3, "R P Y", "target orientation, Rz(yaw) Ry(pitch) Rx(roll) (rad; --deg)")
    numbers(g, "--matrix", 9, "R", "target rotation matrix, 9 numbers row-major")
    numbers(p, "--q0", "+", "Q", "start configuration (default: home), one value per joint")


def add_batch(p: argparse.ArgumentParser, rows: str, out: str) -> None:
    """``--input`` / ``--output`` (:mod:`kinchain.cli.batch`) of a command whose input
    files hold ``rows`` and whose output files hold ``out``."""
    h = f"batch: {rows}; .npy files are streamed in chunks (any size)"
    p.add_argument("--input", metavar="FILE", help=h)
    h = f"batch output: {out}; default stdout (.csv);"
    h += " an existing file is replaced (and said so), a symbolic link refused"
    p.add_argument("--output", metavar="FILE", help=h)


def load(args: Args) -> Robot:
    """The robot named on the command line; --base-link / --tip-link pick a URDF's chain."""
    links = {k: v for k in ("base_link", "tip_link") if (v := getattr(args, k)) is not None}
    if links and Path(args.robot).suffix.lower() != ".urdf":
        flags = " and ".join(f"--{k.replace('_', '-')}" for k in links)
        raise InputError(
            f"{flags} pick the chain of a URDF file; {args.robot!r} is not a .urdf file "
            "(a TOML or built-in robot is one chain already)"
        )
    return load_robot(args.robot, **links)


def target(args: Args) -> np.ndarray:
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
    for name in ("quaternion", "rpy", "matrix"):  # before any trigonometry on them
        if getattr(args, name) is not None:
            vectors(getattr(args, name), len(getattr(args, name)), f"--{name}")
    T = np.eye(4)
    T[:3, 3] = p
    if args.quaternion is not None:
        T[:3, :3] = rot.matrix_from_quat(args.quaternion)
    elif args.rpy is not None:
        T[:3, :3] = rot.matrix_from_rpy(_angles(args.rpy, args.deg, "--rpy"))
    else:
        T[:3, :3] = np.reshape(args.matrix, (3, 3))
    return transforms(T, "target pose (--quaternion, --rpy or --matrix)")


def picture(path: str) -> Output:
    """The picture file to write, checked before any work: a format matplotlib writes
    (``.png`` added when the name has no suffix), a writable regular file."""
    from ..plot import _figure

    return output_file(path, _figure().canvas.get_supported_filetypes(), default="png")
