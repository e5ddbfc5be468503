"""Shared pieces of the ``kinchain`` command line: the one-line-error parser, output that
escapes control characters, unit conversion of joint values (``--deg``) with a hint where
radians look like degrees, limit warnings, and number/JSON formatting."""

from __future__ import annotations

import argparse
import json
import re
import sys
from typing import Any, NoReturn, TextIO

import numpy as np

from .._display import escaped
from ..chain import JointModel
from ..errors import InputError

NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan|infinity)$", re.I)
TWO_PI = 2.0 * np.pi


class Escaping:
    """A text stream that writes to ``stream`` with :func:`escaped` applied."""

    def __init__(self, stream: TextIO) -> None:
        self.stream = stream

    def write(self, text: str) -> int:
        self.stream.write(escaped(text))
        return len(text)

    def __getattr__(self, name: str) -> Any:  # flush, fileno, encoding, ...
        return getattr(self.stream, name)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2) and negative numbers such as -1e-3 as values."""

    def __init__(self, *a: Any, **kw: Any) -> None:
        super().__init__(*a, **kw)
        self._negative_number_matcher = NUMBER

    def error(self, message: str) -> NoReturn:
        _fail(f"{message} (see '{self.prog} --help')")


class Once(argparse.Action):
    """An option that may be given once: a second value is an error naming both (argparse
    would keep the last and drop the first without a word)."""

    def __call__(self, parser: Any, namespace: Any, values: Any, option: Any = None) -> None:
        before = getattr(namespace, self.dest, None)
        if before is not None and before != self.default:
            parser.error(f"{option} given twice ({before!r} and {values!r}); give it once")
        setattr(namespace, self.dest, values)


def _fail(message: object) -> NoReturn:
    print(f"kinchain: error: {message}", file=sys.stderr)
    raise SystemExit(2)


def _warn(message: str) -> None:
    print(f"kinchain: warning: {message}", file=sys.stderr)


# ---------------------------------------------------------------------------- helpers
def _scale(robot: JointModel, deg: bool) -> np.ndarray:
    """Per-joint factor from the user's units to SI (pi/180 on revolute joints with --deg)."""
    return np.where((np.array(robot.joint_kinds) == "revolute") & deg, np.pi / 180.0, 1.0)


def _user(robot: JointModel, q: Any, deg: bool) -> np.ndarray:
    """SI joint values in the user's units."""
    return np.asarray(q, dtype=float) / _scale(robot, deg)


def _joints(
    robot: JointModel, values: list[float] | None, deg: bool, what: str = "Q"
) -> np.ndarray:
    vals = values or []
    if len(vals) != robot.dof:
        names = ", ".join(robot.joint_names)
        raise InputError(
            f"{robot.name} has {robot.dof} joints ({names}); got {len(vals)} for {what}"
        )
    if not np.isfinite(vals).all():
        raise InputError(f"{what} must be finite numbers, got {vals}")
    q = np.array(vals, dtype=float) * _scale(robot, deg)
    if not deg:
        _degrees_hint(robot, q, what)
    return q


def _joints_or_home(robot: JointModel, values: list[float] | None, deg: bool) -> np.ndarray:
    """The joint values Q of the command line (:func:`_joints`), the robot's home when none
    are given."""
    return np.array(robot.home) if not values else _joints(robot, values, deg)


def _degrees_hint(robot: JointModel, q: np.ndarray, what: str) -> None:
    """Revolute values beyond 2 pi rad look like degrees: an error where they are also
    outside the joint limits (the robot cannot be there), else a warning."""
    revolute = np.array(robot.joint_kinds) == "revolute"
    big = np.flatnonzero(revolute & (np.abs(q) > TWO_PI))
    if not big.size:
        return
    names = ", ".join(f"{robot.joint_names[i]}={q[i]:g}" for i in big)
    outside = (q[big] < robot.lower[big]) | (q[big] > robot.upper[big])
    if outside.any():
        raise InputError(
            f"{what}: {names} rad is more than a turn and outside the joint limits: "
            "degrees? add --deg"
        )
    _warn(f"{what}: {names} rad is more than a turn: degrees? add --deg; evaluated as radians")


def _angles(values: list[float], deg: bool, what: str) -> np.ndarray:
    """Angles of an option (e.g. --rpy) in rad; beyond 2 pi without --deg is an error."""
    a = np.array(values, dtype=float)
    if deg:
        return a * (np.pi / 180.0)
    if np.any(np.abs(a) > TWO_PI):
        shown = " ".join(f"{x:g}" for x in values)
        raise InputError(f"{what} {shown}: beyond 2 pi rad: degrees? add --deg (or give radians)")
    return a


def _check_limits(robot: JointModel, q: np.ndarray, deg: bool) -> bool:
    lo, hi, v = _user(robot, robot.lower, deg), _user(robot, robot.upper, deg), _user(robot, q, deg)
    bad = np.flatnonzero((q < robot.lower) | (q > robot.upper))
    out = [f"{robot.joint_names[i]}={v[i]:.6g} (limits {lo[i]:.6g}..{hi[i]:.6g})" for i in bad]
    if out:
        _warn(f"outside the joint limits of {robot.name}: {', '.join(out)}; evaluated anyway")
    return not out


def _clean(v: Any, prec: int) -> np.ndarray:
    """Round-off below the printed precision shown as 0 (not -0.000000)."""
    a = np.asarray(v, dtype=float)
    return np.where(np.abs(a) < 0.5 * 10.0**-prec, 0.0, a)


def _vec(v: Any, prec: int = 6) -> str:
    return "[" + ", ".join(f"{x: .{prec}f}" for x in _clean(v, prec).ravel()) + "]"


def _mat(M: np.ndarray, prec: int = 6) -> str:
    return "\n".join(
        "  " + " ".join(f"{x: {prec + 5}.{prec}f}" for x in r) for r in _clean(M, prec)
    )


def _jsonable(x: Any) -> Any:
    """Arrays to lists and non-finite floats to None, so the output is always valid JSON."""
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in (x.tolist() if isinstance(x, np.ndarray) else x)]
    if isinstance(x, (float, np.floating)):
        return float(x) if np.isfinite(x) else None
    return x.item() if isinstance(x, np.integer | np.bool_) else x


def _print_json(robot: JointModel, q: np.ndarray, deg: bool, **fields: Any) -> None:
    d: dict[str, Any] = {"robot": robot.name, "joint_names": robot.joint_names}
    d.update(angle_unit=_unit(deg), q=_user(robot, q, deg), **fields)
    print(json.dumps(_jsonable(d), allow_nan=False))


def _unit(deg: bool) -> str:
    return "deg" if deg else "rad"


def _joint_table(robot: JointModel, q: np.ndarray, deg: bool) -> str:
    rows = [f"q ({_unit(deg)} / m):"]
    inside = (q >= robot.lower) & (q <= robot.upper)
    w = _name_width(robot.joint_names)
    for n, k, v, ok in zip(
        robot.joint_names, robot.joint_kinds, _clean(_user(robot, q, deg), 8), inside
    ):
        u = "m" if k == "prismatic" else _unit(deg)
        rows.append(f"  {n:<{w}} {v: 14.8f} {u:<3}  {'' if ok else '(outside limits)'}".rstrip())
    return "\n".join(rows)


def _name_width(names: Any, least: int = 16) -> int:
    """The width of a column of ``names``: the longest one, at least ``least``."""
    return max([least, *(len(n) for n in names)])
