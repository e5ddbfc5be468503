"""The ``kinchain`` command line: robots, show, fk, jacobian, ik, demo, plot, workspace,
reachability, view, bench.

Run ``kinchain COMMAND --help`` for each command. Joint values are rad (revolute) and m
(prismatic); ``--deg`` reads and prints angles in degrees (prismatic joints stay in m);
``fk``, ``jacobian``, ``plot`` and ``view`` take the robot's home when none are given.
``show``, ``fk``, ``jacobian``, ``ik``, ``plot`` and ``view`` also take trees (a quadruped's
legs: :mod:`kinchain.cli.tree` says which names and files are trees).
Every error prints one line ``kinchain: error: ...`` on stderr and exits with code 2;
``kinchain ik`` exits with 1 when the solver did not reach the target.

Each command is one module of :mod:`kinchain.cli.commands` with ``register(subparsers)``;
:data:`COMMANDS` lists them in the order of ``kinchain --help`` (the ``__all__`` of
:mod:`kinchain.cli.commands`), and :func:`build_parser`
registers each in turn.
"""

from __future__ import annotations

import argparse
import os
import sys
from types import ModuleType
from typing import TextIO, cast

from ..errors import KinchainError
from . import commands
from .util import Escaping, _fail, _Parser

# the subcommands, in the order of `kinchain --help` (kinchain.cli.commands lists them)
COMMANDS: tuple[ModuleType, ...] = tuple(getattr(commands, name) for name in commands.__all__)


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
    """The ``kinchain`` parser and each subcommand's, by name, as :data:`COMMANDS` register them."""
    h = "kinchain: forward and inverse kinematics of serial robots and trees of them (SI units;"
    h += " see COMMAND -h)"
    parser = _Parser(prog="kinchain", description=h)
    h = "print the installed version (kinchain X.Y.Z) and exit"
    parser.add_argument("--version", action="version", version=_version(), help=h)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for command in COMMANDS:
        command.register(sub)
    return parser, dict(sub.choices)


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
