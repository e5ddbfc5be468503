"""The one hook of the ``kinchain`` subcommands: each module of ``kinchain.cli.commands``
is listed once in ``kinchain.cli.app.COMMANDS`` and adds exactly its own parser through
``register(subparsers)``; nothing in the command line imports ``app`` but the package."""

from __future__ import annotations

import argparse
import ast
import pkgutil
from pathlib import Path

import kinchain.cli
from kinchain.cli import app, commands


def _name(module) -> str:
    return module.__name__.rpartition(".")[2]


def test_every_command_module_is_listed_once_with_register_and_run():
    listed = [_name(m) for m in app.COMMANDS]
    on_disk = sorted(m.name for m in pkgutil.iter_modules(commands.__path__))
    assert sorted(listed) == on_disk
    assert len(set(listed)) == len(listed)
    for module in app.COMMANDS:
        assert callable(getattr(module, "register", None)), module.__name__
        assert callable(getattr(module, "run", None)), module.__name__


def test_each_register_adds_only_its_own_subcommand_which_runs_its_run():
    for module in app.COMMANDS:
        sub = argparse.ArgumentParser().add_subparsers()
        assert module.register(sub) is None
        assert list(sub.choices) == [_name(module)]
        assert sub.choices[_name(module)].get_default("func") is module.run


def test_the_parser_has_exactly_the_listed_subcommands_in_their_order():
    parser, subs = app.build_parser()
    (action,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert list(action.choices) == list(subs) == [_name(m) for m in app.COMMANDS]
    for module in app.COMMANDS:
        assert subs[_name(module)].get_default("func") is module.run


def test_only_the_package_imports_the_app_module():
    root = Path(kinchain.cli.__file__).parent
    importers = []
    for path in sorted(root.rglob("*.py")):
        package = ["kinchain", *path.relative_to(root.parent).parent.parts]
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                base = package[: len(package) - node.level + 1] if node.level else []
                where = ".".join(base + ([node.module] if node.module else []))
                names = [f"{where}.{a.name}" for a in node.names] + [where]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            if "kinchain.cli.app" in names:
                importers.append(path.relative_to(root).as_posix())
    assert importers == ["__init__.py"]
