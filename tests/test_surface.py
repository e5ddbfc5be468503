"""The public surface, written once: every public package's ``__all__`` resolves, the top
package's stays small, docs/api.md is the page tools/api_doc.py writes from them, and the
names that moved in 0.2 still work (the same objects, with a DeprecationWarning)."""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import kinchain

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "kinchain"


def _api_doc():
    spec = importlib.util.spec_from_file_location("api_doc", ROOT / "tools" / "api_doc.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def public_packages() -> list[str]:
    """kinchain and each of its subpackages whose name has no leading underscore."""
    found = ["kinchain"]
    for info in pkgutil.walk_packages([str(PACKAGE)], "kinchain."):
        if info.ispkg and not any(part.startswith("_") for part in info.name.split(".")):
            found.append(info.name)
    return found


def test_the_public_packages_are_those_the_api_page_lists():
    assert set(public_packages()) <= set(_api_doc().MODULES)
    assert {"kinchain", "kinchain.ik", "kinchain.io", "kinchain.cli"} <= set(public_packages())


@pytest.mark.parametrize("name", _api_doc().MODULES)
def test_every_public_module_declares_its_surface_and_each_name_resolves(name):
    module = importlib.import_module(name)
    assert isinstance(module.__all__, list) and module.__all__, name
    assert len(set(module.__all__)) == len(module.__all__), f"{name}: a name listed twice"
    for public in module.__all__:
        assert hasattr(module, public), f"{name}.__all__ names {public!r}, which it lacks"
        assert not public.startswith("_"), f"{name}.__all__ lists a private name {public!r}"


def test_the_top_package_shows_at_most_30_names_and_no_stray_module():
    assert len(kinchain.__all__) <= 30
    namespace: dict[str, object] = {}
    exec("from kinchain import *", namespace)
    shown = set(namespace) - {"__builtins__"}
    assert shown == set(kinchain.__all__)
    assert not {"annotations", "tree_legs", "tree_stacked"} & shown


def test_ik_results_are_exported_alike():
    assert kinchain.IKResult is kinchain.ik.IKResult
    assert kinchain.TreeIKResult is kinchain.ik.TreeIKResult
    assert {"IKResult", "TreeIKResult"} <= set(kinchain.__all__) & set(kinchain.ik.__all__)


def test_the_api_page_is_the_surface_as_written_by_the_tool():
    page = (ROOT / "docs" / "api.md").read_text()
    assert page == _api_doc().page(), "docs/api.md is stale: python3 tools/api_doc.py > docs/api.md"


MOVED = [
    ("kinchain.urdf", "kinchain.io.urdf"),
    ("kinchain.loading", "kinchain.io.loading"),
    ("kinchain.robot_file", "kinchain.io.robot_file"),
    ("kinchain.tree_file", "kinchain.io.tree_file"),
    ("kinchain.tree_ik", "kinchain.ik.tree"),
    ("kinchain.tree_legs", "kinchain.ik.tree_legs"),
    ("kinchain.tree_stacked", "kinchain.ik.tree_stacked"),
]


@pytest.mark.parametrize(("old", "new"), MOVED)
def test_a_moved_module_imports_under_its_old_name_as_the_same_module(old, new):
    code = (
        "import warnings, importlib, sys\n"
        "warnings.simplefilter('error')\n"
        f"new = importlib.import_module({new!r})\n"
        "try:\n"
        f"    importlib.import_module({old!r})\n"
        "except DeprecationWarning as w:\n"
        "    print(w)\n"
        "warnings.simplefilter('ignore')\n"
        f"old = importlib.import_module({old!r})\n"
        f"assert old is new and old.__spec__.name == {new!r}, (old, old.__spec__)\n"
        f"assert sys.modules[{old!r}] is new\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == f"{old} moved to {new}"


def test_the_finder_of_moved_modules_leaves_other_names_alone():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("kinchain.no_such_module")


def test_tree_chain_is_the_old_name_of_robot_and_columns():
    quad = kinchain.load_tree("quadruped")
    robot, cols = quad.robot_and_columns("FL_foot")
    with pytest.warns(DeprecationWarning, match="robot_and_columns"):
        old_robot, old_cols = quad.chain("FL_foot")
    assert old_robot is robot and np.array_equal(old_cols, cols)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quad.robot_and_columns("FR_foot")
