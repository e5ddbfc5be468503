"""Write docs/api.md, the public surface, from each public module's ``__all__`` and the
first sentence of each name's docstring: ``python3 tools/api_doc.py`` (tests/test_docs.py
holds the page equal to what this prints, so the page never drifts from the code)."""

from __future__ import annotations

import importlib
import inspect
import sys
from pathlib import Path

MODULES = (  # the public packages, then the public modules, in the order the page lists them
    "kinchain",
    "kinchain.ik",
    "kinchain.io",
    "kinchain.viewer",
    "kinchain.cli",
    "kinchain.cli.commands",
    "kinchain.rotations",
    "kinchain.transforms",
    "kinchain.diffkin",
    "kinchain.measures",
    "kinchain.chain",
    "kinchain.errors",
    "kinchain.reach",
    "kinchain.plot",
    "kinchain.dask",
)
HEAD = """# API

The public surface of kinchain: each module's `__all__`, with the first sentence of each
name's docstring (`help(kinchain.X)` has the rest). Everything else is private and may change
between releases. `kinchain.plot` needs matplotlib (the `plot` extra), `kinchain.dask` dask
(the `dask` extra) and `kinchain.view` viser (the `viewer` extra); `import kinchain` loads none
of them.

Modules that moved in 0.2 still import under their old names for one release, with a
DeprecationWarning: `kinchain.loading`, `kinchain.robot_file`, `kinchain.tree_file` and
`kinchain.urdf` are in `kinchain.io`; `kinchain.tree_ik` is `kinchain.ik.tree`, and
`kinchain.tree_legs` and `kinchain.tree_stacked` are in `kinchain.ik`. `Tree.chain(tip)` is
`Tree.robot_and_columns(tip)`.

This page is written by `python3 tools/api_doc.py > docs/api.md`.
"""


def first_sentence(obj: object) -> str:
    text = " ".join((inspect.getdoc(obj) or "").split("\n\n")[0].split())
    end = text.find(". ")
    return text if end < 0 else text[: end + 1]


def kind(obj: object) -> str:
    if inspect.ismodule(obj):
        return "module"
    return "class" if inspect.isclass(obj) else "function"


def page() -> str:
    parts = [HEAD]
    for name in MODULES:
        mod = importlib.import_module(name)
        parts.append(f"\n## `{name}`\n\n{first_sentence(mod)}\n\n")
        for public in mod.__all__:
            obj = getattr(mod, public)
            parts.append(f"- `{public}` ({kind(obj)}): {first_sentence(obj)}\n")
    return "".join(parts)


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).parents[1] / "src"))
    sys.stdout.write(page())
