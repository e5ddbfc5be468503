"""Reading robot files: kinchain's TOML DH format (see docs/robot-files.md).

Only what the kinematics needs is required: ``convention`` and, per ``[[joints]]`` row,
``type``, ``a``, ``alpha``, ``d`` and ``theta``. The rest has defaults: the name is the
file's stem, description and source are empty, units are m and rad, joints are named
``joint<row>`` (``fixed<row>``), limits are infinite and home is 0, or the limit nearest
to 0 (the middle of finite limits) where 0 is outside them. A file may declare its units
(``[units] length = "m" | "mm"``, ``angle = "rad" | "deg"``); everything is converted to SI
on load. Every error names the file, the line and the fix.
Numeric DH fields may also name a parameter of the file's ``[parameters]`` table (``"L1"``
or ``"-L1"``), which :func:`load` lets the caller override.
"""

from __future__ import annotations

import functools
import math
import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from ..chain import REACH_RULE, DHRow, beyond_reach, dh_lengths
from ..errors import InputError, RobotFileError
from ..robot import Robot
from ..rotations import matrix_from_rpy
from .files import read_bytes

LENGTH = {"m": 1.0, "mm": 1e-3}
ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}
TOP_KEYS = {
    "name",
    "description",
    "source",
    "convention",
    "units",
    "parameters",
    "joints",
    "base",
    "tool",
}
REQUIRED_TOP = ("convention", "joints")
DEFAULT_UNITS = {"length": "m", "angle": "rad"}
JOINT_KEYS = {"name", "type", "a", "alpha", "d", "theta", "lower", "upper", "home"}
JOINT_TYPES = ("revolute", "prismatic", "fixed")
POSE_KEYS = {"xyz", "rpy"}
MAX_DEPTH = 32  # levels of arrays and tables; robot files use 3


def _depth(value: Any) -> int:
    """Levels of nesting of tables (dicts) and arrays (lists) in ``value``, without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        v, level = stack.pop()
        deepest = max(deepest, level)
        if isinstance(v, dict):
            stack.extend((x, level + 1) for x in v.values())
        elif isinstance(v, list):
            stack.extend((x, level + 1) for x in v)
    return deepest


class _Lines:
    """Maps (table, index, key) to the 1-based line where the key is written."""

    def __init__(self, text: str) -> None:
        self.where: dict[tuple[str, int, str], int] = {}
        self.headers: dict[tuple[str, int], int] = {}
        table, index, counts = "", 0, {}  # type: ignore[var-annotated]
        for no, line in enumerate(text.splitlines(), 1):
            s = line.strip()
            m = re.match(r"^\[\[\s*([\w.-]+)\s*\]\]", s) or re.match(r"^\[\s*([\w.-]+)\s*\]", s)
            if m:
                table = m.group(1)
                index = counts.get(table, 0)
                counts[table] = index + 1
                self.headers[(table, index)] = no
                continue
            m = re.match(r"^([\w-]+)\s*=", s) or re.match(r"^[\"']([^\"']*)[\"']\s*=", s)
            if m:
                self.where.setdefault((table, index, m.group(1)), no)

    def line(self, table: str, index: int, key: str | None = None) -> str:
        no = self.where.get((table, index, key or "")) if key else None
        no = no or self.headers.get((table, index))
        return f"line {no}" if no else "top level"


class _Reader:
    def __init__(self, path: str, text: str, overrides: dict[str, float]) -> None:
        self.path, self.text = path, text
        too_deep = (
            f"{path}: malformed TOML: nested more than {MAX_DEPTH} levels deep (arrays, tables)"
        )
        try:
            self.data = tomllib.loads(text)
        except RecursionError:  # tomllib's parser recurses once per level
            raise RobotFileError(too_deep) from None
        except tomllib.TOMLDecodeError as exc:
            m = re.search(r"\(at line (\d+), column (\d+)\)$", str(exc))
            if m:  # "path, line L, column C: malformed TOML: reason", as for URDF files
                reason = str(exc)[: m.start()].rstrip()
                where = f", line {m.group(1)}, column {m.group(2)}"
            else:
                reason, where = str(exc), ""
            raise RobotFileError(f"{path}{where}: malformed TOML: {reason}") from None
        if _depth(self.data) > MAX_DEPTH:  # before any message shows (repr) a value
            raise RobotFileError(too_deep)
        self.overrides = overrides
        self.si: dict[str, float] = {}

    @functools.cached_property
    def lines(self) -> _Lines:
        """Where each key is written; only errors need it (a scan of the whole text)."""
        return _Lines(self.text)

    def fail(self, table: str, index: int, key: str | None, msg: str) -> RobotFileError:
        where = self.lines.line(table, index, key)
        what = f"[{table}]" if table else ""
        if table == "joints":
            what = f"joint #{index + 1}"
        label = f" {what}" if what else ""
        field = f" key {key!r}" if key else ""
        return RobotFileError(f"{self.path}, {where}{label}{field}: {msg}")

    def check_keys(self, d: dict[str, Any], allowed: set[str], table: str, index: int) -> None:
        for key in d:
            if key not in allowed:
                raise self.fail(
                    table, index, key, f"unknown key; allowed keys are {sorted(allowed)}"
                )

    def robot(self) -> Robot:
        d = self.data
        self.check_keys(d, TOP_KEYS, "", 0)
        for key in REQUIRED_TOP:
            if key not in d:
                raise self.fail("", 0, None, f"missing required key {key!r}")
        units = d.get("units", DEFAULT_UNITS)
        if not isinstance(units, dict):
            raise self.fail("", 0, "units", "must be a table with keys 'length' and 'angle'")
        self.check_keys(units, {"length", "angle"}, "units", 0)
        self.lu = self.unit(units, "length", LENGTH)
        self.au = self.unit(units, "angle", ANGLE)
        conv = d["convention"]
        if conv not in ("standard", "modified"):
            raise self.fail("", 0, "convention", f"must be 'standard' or 'modified', got {conv!r}")
        self.params = self.parameters(d.get("parameters", {}))
        if not isinstance(d["joints"], list) or not d["joints"]:
            raise self.fail("", 0, "joints", "need at least one [[joints]] table")
        rows = [self.row(i, j) for i, j in enumerate(d["joints"])]
        if all(r.kind == "fixed" for r in rows):
            raise self.fail("joints", 0, None, "every row is fixed; a robot needs a moving joint")
        seen: set[str] = set()
        for i, r in enumerate(rows):
            if r.name in seen:
                raise self.fail(
                    "joints", i, "name", f"duplicate joint name {r.name!r}; names must be unique"
                )
            seen.add(r.name)
        lengths = dh_lengths(rows)
        k = beyond_reach(length for _, _, length in lengths)
        if k is not None:
            i, key, value = lengths[k]
            msg = f"{d['joints'][i][key]!r} is {value:g} m; {REACH_RULE}"
            raise self.fail("joints", i, key, msg)
        text = {"name": Path(self.path).stem, "description": "", "source": ""}
        for key in text:
            text[key] = d.get(key, text[key])
            if not isinstance(text[key], str):
                raise self.fail("", 0, key, f"must be a string, got {text[key]!r}")
        if not text["name"].strip():
            raise self.fail("", 0, "name", "must be a non-empty string (the robot's name)")
        base, tool = self.pose(d, "base"), self.pose(d, "tool")
        try:
            return Robot.from_dh(
                rows,
                conv,
                name=text["name"],
                base=base,
                tool=tool,
                description=text["description"],
                source=text["source"],
            )
        except InputError as exc:  # what only the whole chain shows (its reach with base, tool)
            raise RobotFileError(f"{self.path}: {exc}") from None

    def unit(self, units: dict[str, Any], key: str, table: dict[str, float]) -> float:
        unit = units.get(key, DEFAULT_UNITS[key])
        if not isinstance(unit, str) or unit not in table:
            raise self.fail("units", 0, key, f"unknown unit {unit!r}; allowed: {sorted(table)}")
        return table[unit]

    def parameters(self, p: Any) -> dict[str, float]:
        if not isinstance(p, dict):
            raise self.fail("", 0, "parameters", "must be a table of name = number")
        out = {}
        for k, v in p.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise self.fail("parameters", 0, k, f"must be a number, got {v!r}")
            out[k] = float(v)
        unknown = sorted(set(self.overrides) - set(out))
        if unknown:
            raise RobotFileError(
                f"{self.path}: cannot override {unknown}; this robot's parameters are {sorted(out)}"
            )
        for k, v in self.overrides.items():
            ok = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
            if not ok or not math.isfinite(v):
                raise InputError(
                    f"{self.path}: parameter override {k}={v!r} must be a finite number "
                    "(SI units: metres, or radians where the parameter is an angle)"
                )
        # overrides are SI: used as they are, not scaled by the file's units (so a parameter
        # used for an angle takes radians, one used for a length metres)
        self.si = {k: float(v) for k, v in self.overrides.items()}
        return out

    def number(
        self, j: dict[str, Any], key: str, i: int, scale: float, default: float | None = None
    ) -> float:
        """``j[key]`` in SI; ``default`` (SI) where the key is absent, or an error if None."""
        if key not in j and default is not None:
            return default
        if key not in j:
            raise self.fail("joints", i, None, f"missing required key {key!r}")
        v = j[key]
        if isinstance(v, str):
            name = v[1:] if v.startswith("-") else v
            if name not in self.params:
                raise self.fail(
                    "joints",
                    i,
                    key,
                    f"{v!r} is neither a number nor a parameter {sorted(self.params)}",
                )
            sign = -1.0 if v.startswith("-") else 1.0
            if name in self.si:
                return sign * self.si[name]  # already SI (checked finite)
            v = sign * self.params[name]
        elif isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail("joints", i, key, f"must be a number, got {v!r}")
        if not math.isfinite(v):
            raise self.fail("joints", i, key, f"must be finite, got {v!r}")
        return float(v) * scale

    def row(self, i: int, j: Any) -> DHRow:
        if not isinstance(j, dict):
            raise self.fail("joints", i, None, "must be a table")
        self.check_keys(j, JOINT_KEYS, "joints", i)
        kind = j.get("type")
        if kind not in JOINT_TYPES:
            raise self.fail(
                "joints", i, "type", f"must be one of {list(JOINT_TYPES)}, got {kind!r}"
            )
        name = j.get("name", f"{'fixed' if kind == 'fixed' else 'joint'}{i + 1}")
        if not isinstance(name, str) or not name:
            raise self.fail("joints", i, "name", "empty; every joint needs a unique name")
        a = self.number(j, "a", i, self.lu)
        alpha = self.number(j, "alpha", i, self.au)
        d = self.number(j, "d", i, self.lu)
        theta = self.number(j, "theta", i, self.au)
        if kind == "fixed":
            for key in ("lower", "upper", "home"):
                if key in j:
                    raise self.fail(
                        "joints", i, key, "a fixed row has no joint variable; remove it"
                    )
            return DHRow(name, "fixed", a, alpha, d, theta)
        s = self.au if kind == "revolute" else self.lu
        lo = self.number(j, "lower", i, s, -math.inf)
        hi = self.number(j, "upper", i, s, math.inf)
        shown = [j.get(k, f"{sign}inf") for k, sign in (("lower", "-"), ("upper", ""))]
        if lo > hi:
            raise self.fail("joints", i, "lower", f"lower {shown[0]} is above upper {shown[1]}")
        home = self.number(j, "home", i, s, _default_home(lo, hi))
        if not lo <= home <= hi:
            raise self.fail(
                "joints", i, "home", f"home {j['home']} is outside [{shown[0]}, {shown[1]}]"
            )
        return DHRow(name, kind, a, alpha, d, theta, lo, hi, home)

    def pose(self, d: dict[str, Any], key: str) -> np.ndarray | None:
        if key not in d:
            return None
        p = d[key]
        if not isinstance(p, dict):
            raise self.fail("", 0, key, "must be a table with 'xyz' and/or 'rpy'")
        self.check_keys(p, POSE_KEYS, key, 0)
        T = np.eye(4)
        for k, scale in (("xyz", self.lu), ("rpy", self.au)):
            v = p.get(k, [0.0, 0.0, 0.0])
            ok = isinstance(v, list) and len(v) == 3
            if not ok or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v
            ):
                raise self.fail(key, 0, k, f"must be a list of 3 numbers, got {v!r}")
            if not all(math.isfinite(x) for x in v):
                raise self.fail(key, 0, k, f"must be a list of 3 finite numbers, got {v!r}")
            vec = np.array(v, dtype=float) * scale
            if k == "xyz":
                T[:3, 3] = vec
            else:
                T[:3, :3] = matrix_from_rpy(vec)
        return T


def _default_home(lo: float, hi: float) -> float:
    """0 where the limits allow it, else the middle of finite limits, else the finite one."""
    if lo <= 0.0 <= hi:
        return 0.0
    if math.isfinite(lo) and math.isfinite(hi):
        return 0.5 * (lo + hi)
    return lo if math.isfinite(lo) else hi


def read(path: str | Path, **overrides: float) -> Robot:
    """Read a TOML robot file; ``overrides`` replace ``[parameters]`` values (SI units)."""
    p = Path(path)
    return _Reader(str(p), read_text(p), overrides).robot()


def read_text(p: Path) -> str:
    """The text of a UTF-8 robot file (a byte-order mark is allowed); a RobotFileError
    naming the file otherwise."""
    data = read_bytes(p, "robot file")
    try:
        return data.decode("utf-8-sig")  # a byte-order mark is not an error
    except UnicodeDecodeError as exc:
        line = exc.object[: exc.start].count(b"\n") + 1
        raise RobotFileError(
            f"{p}, line {line}: not a UTF-8 text file (byte 0x{exc.object[exc.start]:02x} at "
            f"offset {exc.start}); robot files are UTF-8 TOML"
        ) from None
