"""The ``kinchain`` commands on trees (:class:`kinchain.Tree`): ``show``, ``fk``,
``jacobian``, ``ik`` and ``plot`` of every tip, each printed by its name.

The command line reads ROBOT as a tree when it is a built-in tree name
(``kinchain.builtin_tree_names()``), a tree file (a ``.toml`` with ``[[chains]]``), or a
``.urdf`` that branches below its base (several leaf links) given without ``--tip-link``
(with it, the URDF is one chain, as before); ``--tips LINK ...`` picks a tree's chains and
their order (a URDF with ``--tips`` is a tree). Joint values are all the tree's joints, in
the order of ``tree.joint_names`` (``kinchain show TREE`` lists them), home when none are
given. IK targets are tip positions in the base frame, one ``--position X Y Z`` per tip in
the order of the tips. Batch files (``--input``) are for serial robots only: a tree's
batches go through the Python API (``tree.fk(Q)``, ``tree.ik(targets)``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from .._validate import vectors
from ..errors import InputError, KinchainError, RobotFileError
from ..io.loading import builtin_tree_names, load_tree
from ..tree import Tree
from . import redundancy as _cli_redundancy
from .arguments import Args
from .files import Output
from .report import (
    _jac_report,
    _limit_rows,
    _pose,
    _print_jac,
    _print_joint_rows,
    _print_pose,
)
from .util import (
    _check_limits,
    _joint_table,
    _joints,
    _joints_or_home,
    _mat,
    _print_json,
    _unit,
    _user,
    _vec,
)


def load(args: Args, force: bool = False) -> Tree | None:
    """The tree ROBOT names (see the module docstring), or None for a serial robot.
    ``force`` reads a URDF as a tree even where it does not branch (``view --tree``)."""
    key, tips = args.robot, getattr(args, "tips", None)
    path = Path(key)
    suffix = path.suffix.lower()
    tree = key in builtin_tree_names() or force or (tips is not None and suffix == ".urdf")
    if not tree and suffix == ".toml" and _is_file(path):
        from ..io.robot_file import _Reader, read_text

        tree = "chains" in _Reader(str(path), read_text(path), {}).data
    elif not tree and suffix == ".urdf" and args.tip_link is None and _is_file(path):
        tree = _branches(path, args.base_link)
    if not tree:
        if tips is not None:
            raise InputError(
                f"--tips picks the chains of a tree; {key} is one serial robot (one chain of "
                "a URDF: --tip-link)"
            )
        return None
    if args.tip_link is not None:
        raise InputError(
            f"--tip-link picks one chain of a URDF; {key} is read as a tree here: pick its "
            "chains with --tips"
        )
    try:
        return load_tree(key, base_link=args.base_link, tips=tips)
    except RobotFileError as exc:
        if suffix != ".urdf" or tips is not None or force:
            raise
        raise RobotFileError(
            f"{exc} (the URDF branches, so it is read as a tree of every chain; "
            "--tip-link LINK reads one chain)"
        ) from None


def _is_file(path: Path) -> bool:
    try:
        return path.is_file()
    except OSError:  # e.g. a name too long for a path
        return False


def _branches(path: Path, base_link: str | None) -> bool:
    """Whether the URDF has several leaf links below ``base_link`` (the root by default);
    False for a file it cannot read (the serial reader then says what is wrong)."""
    from ..io.urdf import open_urdf

    try:
        reader = open_urdf(path, base_link=base_link)
        return len(reader.leaves(reader.base(base_link))) > 1
    except KinchainError:
        return False


def _no_batch(args: Args) -> None:
    for flag in ("input", "output"):
        if getattr(args, flag, None) is not None:
            raise InputError(
                f"--{flag}: batch files are for serial robots; {args.robot} is a tree (use "
                "the Python API: kinchain.load_tree(...).fk(Q), .ik(targets))"
            )


# ---------------------------------------------------------------------------- commands
def show(tree: Tree, args: Args) -> int:
    deg = args.deg
    kinds = "".join("R" if k == "revolute" else "P" for k in tree.joint_kinds)
    chains = ", ".join(f"{t} ({r.dof} joints)" for t, r in zip(tree.tips, tree.robots))
    print(f"{tree.name}: {tree.description}\nsource: {tree.source}")
    print(f"{tree.dof} joints ({kinds}), base link {tree.base_link}")
    print(f"{len(tree.tips)} tips: {chains}\n")
    print(f"joints (limits and home in {_unit(deg)} or m; tips: the chains through the joint):")
    rows = _limit_rows(tree, deg)
    through = list(zip(tree.tips, tree.columns))
    tips = [", ".join(t for t, c in through if i in c) for i in range(tree.dof)]
    _print_joint_rows(("lower", "upper", "home"), rows, tips)
    print(f"\nhome ({_unit(deg)} / m): {_vec(_user(tree, tree.home, deg), 4)}")
    return 0


def fk(tree: Tree, args: Args) -> int:
    _no_batch(args)
    deg = args.deg
    q = _joints_or_home(tree, args.q, deg)
    ok = _check_limits(tree, q, deg)
    T = tree.fk(q)
    frames = tree.frames(q) if args.frames else np.empty((0, 4, 4))
    if args.json:
        extra = {"frames": dict(zip(tree.links, frames))} if args.frames else {}
        tips = {tip: _pose(Tk, deg) for tip, Tk in zip(tree.tips, T)}
        _print_json(tree, q, deg, within_limits=ok, tips=tips, **extra)
        return 0
    print(f"{tree.name}, {_joint_table(tree, q, deg)}")
    for i, (link, F) in enumerate(zip(tree.links, frames)):
        print(f"frame {i} ({link}{', the base' if i == 0 else ''}):\n{_mat(F)}")
    for tip, Tk in zip(tree.tips, T):
        print(f"\n== tip {tip}")
        _print_pose(Tk, deg, f"T_{tree.base_link}_{tip}")
    return 0


def jacobian(tree: Tree, args: Args) -> int:
    _no_batch(args)
    deg = args.deg
    q = _joints_or_home(tree, args.q, deg)
    ok = _check_limits(tree, q, deg)
    Js = [r.jacobian(q[c], frame=args.frame) for r, c in zip(tree.robots, tree.columns)]
    if args.json:
        tips = {
            tip: {"joint_names": r.joint_names, "J": J, **_jac_report(J)}
            for tip, r, J in zip(tree.tips, tree.robots, Js)
        }
        _print_json(tree, q, deg, frame=args.frame, within_limits=ok, tips=tips)
        return 0
    print(f"{tree.name}, q ({_unit(deg)} / m): {_vec(_user(tree, q, deg))}")
    for tip, r, J in zip(tree.tips, tree.robots, Js):
        print(f"\n== tip {tip}: its chain's Jacobian (rows [v; omega], {args.frame} frame;")
        print("columns its joints):")
        _print_jac(J, r.joint_names)
    return 0


def ik(tree: Tree, args: Args, options: dict[str, Any]) -> int:
    """Foot (tip) positions: one ``--position`` per tip, ``tree.ik`` with ``--method``."""
    _no_batch(args)
    deg = args.deg
    others = [f"--{f}" for f in ("quaternion", "rpy", "matrix") if getattr(args, f) is not None]
    others += ["--all"] * bool(args.all) + _cli_redundancy.flags(args)
    if others:
        raise InputError(
            f"{', '.join(others)}: the IK targets of a tree are tip positions (one --position "
            "per tip); orientations, branches and redundancy: the Python API or one chain"
        )
    n, given = len(tree.tips), args.position or []
    if len(given) != n:
        raise InputError(
            f"{tree.name} has {n} tips ({', '.join(tree.tips)}): give one --position X Y Z "
            f"per tip, in this order (or pick tips with --tips); got {len(given)}"
        )
    targets = vectors(given, 3, "--position")
    q0 = None if args.q0 is None else _joints(tree, args.q0, deg, "--q0")
    res = tree.ik(targets, q0, method=args.method, **options)
    reached = tree.fk(res.q)[:, :3, 3]
    rows = []
    for k, tip in enumerate(tree.tips):
        r = res.per_tip[k]
        rows.append(
            {
                "tip": tip,
                "success": bool(res.tip_success[k]),
                "message": str(res.message[k]),
                "iterations": int(np.asarray(r.iterations)),
                "position_error": float(res.position_error[k]),
                "target": targets[k],
                "position": reached[k],
            }
        )
    if args.json:
        tips = {row.pop("tip"): row for row in rows}
        _print_json(tree, res.q, deg, method=args.method, success=bool(res.success), tips=tips)
    else:
        verdict = "every tip reached" if res.success else "not every tip reached"
        print(f"{tree.name} IK, method {args.method}: success: {bool(res.success)} ({verdict})")
        for row in rows:
            print(
                f"tip {row['tip']}: success: {row['success']} ({row['message']}), "
                f"iterations: {row['iterations']}, position error: "
                f"{row['position_error']:.3g} m\n  target [m]:  {_vec(row['target'])}"
                f"\n  FK(q) [m]:  {_vec(row['position'])}"
            )
        print(_joint_table(tree, res.q, deg))
    failed = [f"{row['tip']} ({row['message']})" for row in rows if not row["success"]]
    if failed:
        print(f"kinchain: IK did not succeed for {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


def plot(tree: Tree, args: Args, out: Output) -> int:
    from .. import plot as drawing

    if args.ik:
        raise InputError(
            f"--ik traces one chain's IK; {args.robot} is a tree: solve with `kinchain ik` "
            "(one --position per tip) and draw its answer Q"
        )
    if args.position is not None:
        raise InputError("--position is used with --ik")
    q = _joints_or_home(tree, args.q, args.deg)
    _check_limits(tree, q, args.deg)
    drawing.plot_chain(tree, q, out.path)
    print(f"{out.written()}: {tree.name} at q, its tips {', '.join(tree.tips)}")
    return 0
