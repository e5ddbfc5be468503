"""``kinchain.load``: built-in robots by name, or robot files by path."""

from __future__ import annotations

import os
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, UnknownRobotError
from ..robot import Robot

if TYPE_CHECKING:
    from ..tree import Tree


def builtin_names() -> list[str]:
    """Names of the robots shipped with kinchain (``kinchain/robots/*.toml``)."""
    folder = resources.files("kinchain") / "robots"
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def builtin_path(name: str) -> Path:
    return Path(str(resources.files("kinchain") / "robots" / f"{name}.toml"))


def load(name_or_path: str | Path, **parameters: Any) -> Robot:
    """Return a robot: a built-in name (see ``kinchain robots``), a ``.toml`` or a ``.urdf`` path.

    For TOML files ``parameters`` override the file's ``[parameters]`` (lengths in metres),
    e.g. ``load("quadruped_leg", L1=0.06)``; for URDF files they may only be ``base_link``
    and ``tip_link`` (see :func:`kinchain.io.urdf.read_urdf`).
    """
    from . import robot_file

    key = str(name_or_path)
    if key in builtin_names():
        return robot_file.read(builtin_path(key), **parameters)
    path = Path(key)
    try:
        exists, is_dir = path.exists(), path.is_dir()
    except OSError:  # e.g. a name too long for a path
        exists = is_dir = False
    if path.suffix.lower() == ".toml" and exists:
        return robot_file.read(path, **parameters)
    if path.suffix.lower() == ".urdf" and exists:
        from .urdf import read_urdf

        unknown = sorted(set(parameters) - {"base_link", "tip_link"})
        if unknown:
            raise InputError(f"{key}: a URDF takes only base_link and tip_link, not {unknown}")
        return read_urdf(path, **parameters)
    if key in builtin_tree_names():
        raise UnknownRobotError(
            f"{key!r} is a built-in tree of several chains, not a serial robot: use "
            f"kinchain.load_tree({key!r})"
        )
    if is_dir:
        raise UnknownRobotError(f"{key!r}: is a directory, not a robot file (.toml or .urdf)")
    if exists:
        raise UnknownRobotError(
            f"{key}: unsupported robot file type {path.suffix!r}; kinchain reads .toml and .urdf"
        )
    if _looks_like_a_path(key):
        stem = Path(key).stem
        hint = f"; the built-in robot is named {stem!r}" if stem in builtin_names() else ""
        raise UnknownRobotError(f"{key}: no such file (a robot file, .toml or .urdf){hint}")
    raise UnknownRobotError(
        f"unknown robot {key!r}: not a file, and not a built-in robot; built-ins are "
        f"{', '.join(builtin_names())}"
    )


def _looks_like_a_path(key: str) -> bool:
    """Whether a name that is no file was meant as one: it ends in .toml or .urdf, or holds
    a path separator (a bare word is taken for a built-in name)."""
    seps = [s for s in (os.sep, os.altsep, "/") if s]
    return Path(key).suffix.lower() in (".toml", ".urdf") or any(s in key for s in seps)


def builtin_tree_names() -> list[str]:
    """Names of the trees shipped with kinchain (``kinchain/trees/*.toml``)."""
    folder = resources.files("kinchain") / "trees"
    return sorted(p.name[: -len(".toml")] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_tree(
    name_or_path: str | Path, *, base_link: str | None = None, tips: Sequence[str] | None = None
) -> Tree:
    """Return a :class:`kinchain.Tree`: a built-in tree name (``"quadruped"``), a tree file
    (``.toml``, docs/robot-files.md) or a URDF file (``.urdf``).

    ``tips`` (link names) chooses the chains and their order; by default every tip of a tree
    file, and every leaf link of a URDF reached through at least one moving joint.
    ``base_link`` (URDF only) is the link the chains start from, the root by default.
    """
    key = str(name_or_path)
    path = Path(key)
    try:
        exists = path.is_file()
    except OSError:  # e.g. a name too long for a path
        exists = False
    if path.suffix.lower() == ".urdf" and exists:
        from .urdf import read_urdf_tree

        return read_urdf_tree(path, base_link, tips)
    if key in builtin_tree_names() or (path.suffix.lower() == ".toml" and exists):
        from . import tree_file

        if key in builtin_tree_names():
            path = Path(str(resources.files("kinchain") / "trees" / f"{key}.toml"))
        if base_link is not None:
            raise InputError(
                f"{key}: base_link chooses the base of a URDF tree; a tree file has one base"
            )
        tree = tree_file.read(path, load)
        return tree if tips is None else tree.select(tips)
    if _looks_like_a_path(key) and not exists:
        raise UnknownRobotError(f"{key}: no such file (a tree file, .toml or .urdf)")
    raise UnknownRobotError(
        f"unknown tree {key!r}: not a .toml or .urdf file, and not a built-in tree; built-in "
        f"trees are {', '.join(builtin_tree_names())} (serial robots: kinchain.load)"
    )
