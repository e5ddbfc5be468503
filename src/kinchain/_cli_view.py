"""``kinchain view``: serve the robot in the browser (the ``viewer`` extra) until Ctrl-C."""

from __future__ import annotations

import argparse
import time
import webbrowser
from typing import TYPE_CHECKING

import numpy as np

from ._cli_util import _check_limits, _joints
from .errors import InputError
from .loading import builtin_tree_names, load_tree

if TYPE_CHECKING:
    from .tree import Tree
    from .viewer.app import Viewer
    from .viewer.tree_app import TreeViewer

Args = argparse.Namespace
HELP = (
    "interactive 3-D viewer in the browser: solids (URDF meshes), joint sliders, an IK target"
    " to drag; serves http://127.0.0.1:PORT until Ctrl-C (needs the viewer extra)"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    h = "show a tree file or URDF whole, every chain from the base (built-in trees always are)"
    p.add_argument("--tree", action="store_true", help=h)
    h = "with --tree: the tips (link names) of the chains to show (default: every leaf link)"
    p.add_argument("--tips", nargs="+", metavar="LINK", help=h)
    h = "port to serve on; a busy one is an error (default: a free one)"
    p.add_argument("--port", type=int, metavar="N", help=h)
    p.add_argument("--open", action="store_true", help="also open the page in a web browser")


def cmd_view(args: Args) -> int:
    from .viewer.tree_app import TreeViewer

    viewer = None
    try:  # Ctrl-C while it starts stops it as quietly as Ctrl-C later
        viewer = _start(args)
        for note in viewer.notes:
            print(f"kinchain: note: {note}")
        name = viewer.tree.name if isinstance(viewer, TreeViewer) else viewer.robot.name
        print(f"{name}: serving {viewer.url} (Ctrl-C to stop)", flush=True)
        if args.open:
            webbrowser.open(viewer.url)
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("stopped")
        return 0
    finally:
        if viewer is not None:
            viewer.close()


def _start(args: Args) -> Viewer | TreeViewer:
    """The viewer of the robot or tree the command line names, serving."""
    from .cli import _load
    from .viewer import view

    if args.tree or args.robot in builtin_tree_names():
        if args.tip_link is not None:
            raise InputError("--tip-link picks one chain; a tree is shown with all its chains")
        tree = load_tree(args.robot, base_link=args.base_link, tips=args.tips)
        return view(tree, _tree_q(tree, args.q, args.deg), port=args.port)
    if args.tips is not None:
        raise InputError("--tips picks the chains of a tree: use it with --tree")
    robot = _load(args)
    q = robot.home if not args.q else _joints(robot, args.q, args.deg)
    _check_limits(robot, q, args.deg)
    return view(robot, q, port=args.port)


def _tree_q(tree: Tree, values: list[float], deg: bool) -> np.ndarray:
    """The tree's joint values from the command line (home when none), rad and m."""
    if not values:
        return tree.home
    if len(values) != tree.dof:
        raise InputError(f"{tree.name} has {tree.dof} joints; got {len(values)} values for Q")
    kinds = {n: k for r in tree.robots for n, k in zip(r.joint_names, r.joint_kinds)}
    revolute = np.array([kinds[n] == "revolute" for n in tree.joint_names])
    return np.array(values) * np.where(revolute & deg, np.pi / 180.0, 1.0)
