"""``kinchain view``: serve the robot in the browser (the ``viewer`` extra) until Ctrl-C."""

from __future__ import annotations

import argparse
import time
import webbrowser

from ._cli_util import _check_limits, _joints

Args = argparse.Namespace
HELP = (
    "interactive 3-D viewer in the browser: solids (URDF meshes), joint sliders, an IK target"
    " to drag; serves http://127.0.0.1:PORT until Ctrl-C (needs the viewer extra)"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    h = "port to serve on (default: a free one)"
    p.add_argument("--port", type=int, metavar="N", help=h)
    p.add_argument("--open", action="store_true", help="also open the page in a web browser")


def cmd_view(args: Args) -> int:
    from .cli import _load
    from .viewer import view

    robot = _load(args)
    q = robot.home if not args.q else _joints(robot, args.q, args.deg)
    _check_limits(robot, q, args.deg)
    viewer = view(robot, q, port=args.port)
    try:
        for note in viewer.notes:
            print(f"kinchain: note: {note}")
        print(f"{robot.name}: serving {viewer.url} (Ctrl-C to stop)", flush=True)
        if args.open:
            webbrowser.open(viewer.url)
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("stopped")
        return 0
    finally:
        viewer.close()
