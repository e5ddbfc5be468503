"""The ``kinchain`` subcommands, one module each (``fk.py`` is ``kinchain fk``). Each
module defines ``register(subparsers)``, which adds its parser (help, arguments and
``set_defaults(func=run)``, through :func:`kinchain.cli.arguments.add_command`), and
``run(args) -> exit code``; :data:`kinchain.cli.app.COMMANDS` lists them in the order of
``kinchain --help``."""
