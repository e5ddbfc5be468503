"""The ``kinchain`` subcommands, one module each (``fk.py`` is ``kinchain fk``). Each
module defines ``register(subparsers)``, which adds its parser (help, arguments and
``set_defaults(func=run)``, through :func:`kinchain.cli.arguments.add_command`), and
``run(args) -> exit code``. ``__all__`` lists them in the order of ``kinchain --help``: a new
subcommand is its module, its name here, and its test."""

from . import bench, demo, fk, ik, jacobian, plot, reachability, robots, show, view, workspace

__all__ = [
    "robots",
    "show",
    "fk",
    "jacobian",
    "ik",
    "demo",
    "plot",
    "workspace",
    "reachability",
    "view",
    "bench",
]
