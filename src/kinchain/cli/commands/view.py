"""``kinchain view``: serve the robot in the browser (the ``viewer`` extra) until Ctrl-C."""

from __future__ import annotations

import time
import webbrowser
from typing import TYPE_CHECKING

from .. import tree as trees
from ..arguments import DEG_HELP, Args, Subparsers, add_command, load
from ..util import _check_limits, _joints_or_home

if TYPE_CHECKING:
    from ...viewer.app import Viewer
    from ...viewer.tree_app import TreeViewer

HELP = (
    "interactive 3-D viewer in the browser: solids (URDF meshes), joint sliders, an IK target"
    " to drag; serves http://127.0.0.1:PORT until Ctrl-C (needs the viewer extra)"
)


def register(subparsers: Subparsers) -> None:
    common = {"robot": True, "tree": True, "q": True}
    p = add_command(subparsers, "view", run, HELP, deg=DEG_HELP, **common)
    h = "show a URDF whole, every chain from the base, even where it does not branch (trees"
    h += " always are: built-in trees, tree files, URDFs that branch)"
    p.add_argument("--tree", action="store_true", help=h)
    h = "port to serve on; a busy one is an error (default: a free one)"
    p.add_argument("--port", type=int, metavar="N", help=h)
    p.add_argument("--open", action="store_true", help="also open the page in a web browser")


def run(args: Args) -> int:
    from ...viewer.tree_app import TreeViewer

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
    from ...viewer import view

    tree = trees.load(args, force=args.tree)
    if tree is not None:
        q = _joints_or_home(tree, args.q, args.deg)
        _check_limits(tree, q, args.deg)
        return view(tree, q, port=args.port)
    robot = load(args)
    q = _joints_or_home(robot, args.q, args.deg)
    _check_limits(robot, q, args.deg)
    return view(robot, q, port=args.port)
