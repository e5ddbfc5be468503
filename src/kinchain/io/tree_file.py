"""Reading tree files: serial robot files mounted on one base (see docs/robot-files.md).

A tree file is a TOML document whose ``[[chains]]`` each name a serial robot (a built-in
name, or a robot file relative to the tree file), the tip it ends at, a prefix for its joint
names, its mount on the base (``T_base_chain``, applied before the robot's own ``[base]``)
and, optionally, its own limits and home. Lengths and angles are in the file's ``[units]``,
converted to SI on load; every error names the file, the line, the chain and the key.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..chain import DHRow
from ..errors import InputError, KinchainError, RobotFileError
from ..robot import Robot
from ..rotations import matrix_from_rpy
from ..tree import Tree
from .robot_file import ANGLE, DEFAULT_UNITS, LENGTH, _Reader, read_text

TOP_KEYS = {"name", "description", "source", "base", "units", "chains"}
CHAIN_KEYS = {"tip", "robot", "prefix", "mount", "lower", "upper", "home"}
MOUNT_KEYS = {"xyz", "rpy"}


class _TreeFileReader(_Reader):
    """The TOML parsing, line lookup and unit checks of robot files, for tree files;
    ``load`` reads each chain's robot (a built-in name or a file)."""

    def __init__(self, path: str, text: str, load: Callable[[str | Path], Robot]) -> None:
        super().__init__(path, text, {})
        self.load = load

    def fail(self, table: str, index: int, key: str | None, msg: str) -> RobotFileError:
        if table != "chains":
            return super().fail(table, index, key, msg)
        where = self.lines.line(table, index, key)
        field = f" key {key!r}" if key else ""
        return RobotFileError(f"{self.path}, {where} chain #{index + 1}{field}: {msg}")

    def tree(self) -> Tree:
        d = self.data
        if "joints" in d:
            raise self.fail("", 0, None, "has [[joints]]: a serial robot file; use kinchain.load")
        self.check_keys(d, TOP_KEYS, "", 0)
        units = d.get("units", DEFAULT_UNITS)
        if not isinstance(units, dict):
            raise self.fail("", 0, "units", "must be a table with keys 'length' and 'angle'")
        self.check_keys(units, {"length", "angle"}, "units", 0)
        self.lu, self.au = self.unit(units, "length", LENGTH), self.unit(units, "angle", ANGLE)
        text = {"name": Path(self.path).stem, "description": "", "source": "", "base": "base"}
        for key in text:
            text[key] = d.get(key, text[key])
            if not isinstance(text[key], str) or (
                key in ("name", "base") and not text[key].strip()
            ):
                raise self.fail("", 0, key, f"must be a non-empty string, got {text[key]!r}")
        chains = d.get("chains")
        if not isinstance(chains, list) or not chains:
            raise self.fail("", 0, "chains", "need at least one [[chains]] table")
        built = [self.chain(text["name"], i, c) for i, c in enumerate(chains)]
        tips = [tip for tip, _, _ in built]
        seen: dict[str, str] = {}
        for i, (tip, robot, frames) in enumerate(built):
            if tips.index(tip) != i:
                raise self.fail("chains", i, "tip", f"duplicate tip {tip!r}; tips must be unique")
            if text["base"] in frames:
                key = "tip" if tip == text["base"] else "prefix"
                raise self.fail(
                    "chains", i, key,
                    f"a frame of this chain is named {text['base']!r}, as the base is; the "
                    "frames below the base need names of their own",
                )  # fmt: skip
            for name in robot.joint_names:
                if name in seen:
                    raise self.fail(
                        "chains", i, "prefix",
                        f"joint {name!r} is also in the chain of {seen[name]!r}; give the chains "
                        "prefixes that make their joint names unique",
                    )  # fmt: skip
                seen[name] = tip
        return Tree(
            text["name"], text["base"], tuple(tips), tuple(r for _, r, _ in built),
            tuple(n for _, _, n in built), text["description"], text["source"],
        )  # fmt: skip

    def chain(self, tree: str, i: int, c: Any) -> tuple[str, Robot, tuple[str, ...]]:
        """(tip, robot, frame names) of ``[[chains]]`` table ``i``."""
        if not isinstance(c, dict):
            raise self.fail("chains", i, None, "must be a table")
        self.check_keys(c, CHAIN_KEYS, "chains", i)
        for key in ("tip", "robot"):
            if key not in c:
                raise self.fail("chains", i, None, f"missing required key {key!r}")
        tip, source, prefix = c["tip"], c["robot"], c.get("prefix", "")
        for key, v in (("tip", tip), ("robot", source), ("prefix", prefix)):
            if not isinstance(v, str) or (key != "prefix" and not v.strip()):
                raise self.fail("chains", i, key, f"must be a non-empty string, got {v!r}")
        here = Path(self.path).parent / source
        try:
            robot = self.load(here if here.suffix and here.exists() else source)
        except KinchainError as exc:
            raise self.fail("chains", i, "robot", str(exc)) from None
        s = np.where([k == "revolute" for k in robot.joint_kinds], self.au, self.lu)
        limits = {key: self.numbers(c, i, key, robot.dof, s) for key in ("lower", "upper", "home")}
        joints = []
        for k, j in enumerate(robot.joints):
            lo = _pick(limits["lower"], k, j.lower)
            hi = _pick(limits["upper"], k, j.upper)
            home = _pick(limits["home"], k, min(max(j.home, lo), hi))
            joints.append(
                dataclasses.replace(j, name=prefix + j.name, lower=lo, upper=hi, home=home)
            )
        rows = None if robot.dh is None else tuple(_row(r, prefix, joints) for r in robot.dh)
        try:
            chain = dataclasses.replace(
                robot,
                name=f"{tree}:{tip}",
                joints=tuple(joints),
                base=self.mount(c, i) @ robot.base,
                dh=rows,
            )
        except InputError as exc:
            raise self.fail("chains", i, None, str(exc)) from None
        return tip, chain, tuple(j.name for j in joints[1:]) + (tip,)

    def numbers(self, c: dict[str, Any], i: int, key: str, n: int, scale: np.ndarray) -> Any:
        """``c[key]``, a list of ``n`` finite numbers, in SI; None when absent."""
        if key not in c:
            return None
        v = c[key]
        ok = isinstance(v, list) and len(v) == n
        if not ok or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise self.fail("chains", i, key, f"must be a list of {n} numbers, got {v!r}")
        if not all(math.isfinite(x) for x in v):
            raise self.fail("chains", i, key, f"must be {n} finite numbers, got {v!r}")
        return np.array(v, dtype=float) * scale

    def mount(self, c: dict[str, Any], i: int) -> np.ndarray:
        """``T_base_chain`` of the chain's ``mount = {xyz, rpy}`` (identity by default)."""
        m = c.get("mount", {})
        if not isinstance(m, dict) or set(m) - MOUNT_KEYS:
            raise self.fail("chains", i, "mount", f"must be a table {{xyz, rpy}}, got {m!r}")
        T = np.eye(4)
        xyz = self.numbers(m, i, "xyz", 3, np.full(3, self.lu))
        rpy = self.numbers(m, i, "rpy", 3, np.full(3, self.au))
        if xyz is not None:
            T[:3, 3] = xyz
        if rpy is not None:
            T[:3, :3] = matrix_from_rpy(rpy)
        return T


def _pick(values: np.ndarray | None, k: int, default: float) -> float:
    return default if values is None else float(values[k])


def _row(r: DHRow, prefix: str, joints: list[Any]) -> DHRow:
    """A DH row renamed, with the limits and home of its joint (fixed rows: renamed only)."""
    if r.kind == "fixed":
        return dataclasses.replace(r, name=prefix + r.name)
    j = next(j for j in joints if j.name == prefix + r.name)
    return dataclasses.replace(r, name=j.name, lower=j.lower, upper=j.upper, home=j.home)


def read(path: str | Path, load: Callable[[str | Path], Robot]) -> Tree:
    """Read a TOML tree file; ``load`` reads the robot each chain names
    (:func:`kinchain.load`, relative paths from the file's folder)."""
    p = Path(path)
    return _TreeFileReader(str(p), read_text(p), load).tree()
