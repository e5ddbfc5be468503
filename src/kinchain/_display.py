"""How a :class:`~kinchain.robot.Robot` shows itself: ``repr`` text and notebook HTML.

One table either way: the DH rows (``a``, ``alpha``, ``d``, ``theta``; fixed rows with
``-`` for the joint columns) when the robot was built from a DH table, else its joints;
then the limits and home of each joint. SI units, as everywhere in the library. Names
read from files are escaped (:func:`escaped` in text, HTML escaping in HTML).
"""

from __future__ import annotations

import html
import re
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from .chain import DHRow, JointModel

# C0 and C1 control characters but newline and tab, and the Unicode bidirectional overrides
CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")
Row = tuple[str, ...]
I4 = np.eye(4)


class Shown(JointModel, Protocol):
    """What a table reads of a :class:`kinchain.Robot` (which has these members): its joints
    and how they were described."""

    @property
    def convention(self) -> str | None: ...
    @property
    def dh(self) -> Sequence[DHRow] | None: ...
    @property
    def base(self) -> np.ndarray: ...
    @property
    def tool(self) -> np.ndarray: ...


def escaped(text: str) -> str:
    """``text`` with control characters as ``\\xNN`` / ``\\uNNNN`` escapes, so that a name
    read from a file cannot move the cursor, recolour or hide what a terminal shows."""
    return CONTROL.sub(
        lambda m: f"\\x{ord(m[0]):02x}" if ord(m[0]) < 0x100 else f"\\u{ord(m[0]):04x}", text
    )


def _num(x: float | None) -> str:
    if x is None:
        return "-"
    s = f"{x:.4f}".rstrip("0").rstrip(".") if "." in f"{x:.4f}" else f"{x:.4f}"
    return "0" if s == "-0" else s


def summary(robot: Shown) -> str:
    """One line: name, dof and joint kinds, convention, units."""
    kinds = "".join("R" if k == "revolute" else "P" for k in robot.joint_kinds)
    conv = f", {robot.convention} DH" if robot.convention else ""
    extra = [f"a {k} transform" for k in ("base", "tool") if not np.allclose(getattr(robot, k), I4)]
    more = f", {' and '.join(extra)}" if extra else ""
    return f"Robot {robot.name!r}: {robot.dof} joints ({kinds}){conv}{more}; lengths m, angles rad"


def table(robot: Shown) -> tuple[Row, list[Row]]:
    """(header, rows) of the robot's DH table or joint list, with limits and home."""
    limits = ("lower", "upper", "home")
    if robot.dh is None:
        rows = [
            (str(i), n, k, *map(_num, v))
            for i, (n, k, *v) in enumerate(
                zip(robot.joint_names, robot.joint_kinds, robot.lower, robot.upper, robot.home),
                1,
            )
        ]
        return ("#", "name", "kind", *limits), rows
    rows, i = [], 0
    for r in robot.dh:
        moving = r.kind != "fixed"
        i += moving
        lim = (r.lower, r.upper, r.home) if moving else (None, None, None)
        dh = (r.a, r.alpha, r.d, r.theta)
        rows.append((str(i) if moving else "-", r.name, r.kind, *map(_num, dh + lim)))
    return ("#", "name", "kind", "a", "alpha", "d", "theta", *limits), rows


def text(robot: Shown) -> str:
    """``repr(robot)``: the summary line and the table, aligned in columns."""
    head, rows = table(robot)
    cells = [head, *[tuple(escaped(c) for c in r) for r in rows]]
    widths = [max(len(r[c]) for r in cells) for c in range(len(head))]
    left = {1, 2}  # name and kind read better left-aligned
    lines = [
        "  ".join(
            c.ljust(w) if k in left else c.rjust(w) for k, (c, w) in enumerate(zip(r, widths))
        )
        for r in cells
    ]
    return "\n".join([escaped(summary(robot)), *("  " + ln.rstrip() for ln in lines)])


def html_table(robot: Shown) -> str:
    """``robot._repr_html_()``: the summary line and the table as HTML (for notebooks)."""
    head, rows = table(robot)
    th = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows
    )
    return (
        f"<div><p>{html.escape(summary(robot))}</p><table><thead><tr>{th}</tr></thead>"
        f"<tbody>{body}</tbody></table></div>"
    )
