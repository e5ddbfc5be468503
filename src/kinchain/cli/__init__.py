"""The ``kinchain`` command line: :func:`main` parses the arguments and runs one subcommand
(``kinchain --help`` lists them); :mod:`kinchain.cli.app` builds the parser."""

from .app import main

__all__ = ["main"]
