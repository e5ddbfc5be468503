"""Modules that moved in 0.2 (issue "the house"), importable under their old names for one
release: ``import kinchain.urdf`` gives :mod:`kinchain.io.urdf` itself, with a
DeprecationWarning that names the new place."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import warnings
from types import ModuleType

MOVED = {  # old name under kinchain -> new name under kinchain
    "loading": "io.loading",
    "robot_file": "io.robot_file",
    "tree_file": "io.tree_file",
    "urdf": "io.urdf",
    "tree_ik": "ik.tree",
    "tree_legs": "ik.tree_legs",
    "tree_stacked": "ik.tree_stacked",
}


class _Alias(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``kinchain.<old>`` and loads it as the module now at ``kinchain.<new>``."""

    def __init__(self, package: str) -> None:
        self.package = package
        self.specs: dict[str, importlib.machinery.ModuleSpec | None] = {}  # new name -> own

    def find_spec(
        self, fullname: str, path: object = None, target: object = None
    ) -> importlib.machinery.ModuleSpec | None:
        package, _, old = fullname.rpartition(".")
        if package != self.package or old not in MOVED:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        new = f"{self.package}.{MOVED[spec.name.rpartition('.')[2]]}"
        warnings.warn(f"{spec.name} moved to {new}", DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        self.specs[new] = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        """Nothing to run: the module was imported at its new place. The import system
        gave it the old name's spec; it gets its own back."""
        module.__spec__ = self.specs[module.__name__]


def install(package: str) -> None:
    """Put the finder of ``package``'s moved modules on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _Alias) and f.package == package for f in sys.meta_path):
        sys.meta_path.append(_Alias(package))
