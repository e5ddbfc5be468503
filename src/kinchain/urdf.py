"""Reading URDF files: one serial chain of a URDF kinematic tree as a :class:`Robot`.

:func:`read_urdf` walks the tree from ``base_link`` to ``tip_link`` and compiles each joint
to the canonical chain form of :mod:`kinchain.chain`. A URDF joint moves its child link by
``T_origin @ M(axis, q)``; with ``R_align`` a rotation taking the local z axis to the joint
axis this is ``(T_origin @ R_align) @ J(q) @ R_align^T`` with ``J`` = Rz (revolute,
continuous) or Tz (prismatic), so ``pre = T_origin @ R_align`` and ``post = R_align^T``.
Fixed joints fold into the previous joint's ``post`` (into the first joint's ``pre`` before
the first moving joint), as :func:`kinchain.chain.joints_from_dh` folds fixed DH rows. Hence
frame 0 is ``base_link``, frame i the parent link of joint i + 1 and frame n the tip link,
all expressed in the ``base_link`` frame. Only the ``<link>`` and ``<joint>``
elements are read (no inertias, meshes or transmissions); continuous joints get infinite
limits; every home is 0 clipped into the limits. Errors are :class:`RobotFileError` and
start with the file path, then the line of the offending element where it can be found.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .chain import Joint, JointKind
from .errors import InputError, RobotFileError
from .robot import Robot
from .rotations import matrix_from_rpy

MOVING = ("revolute", "continuous", "prismatic")
UNSUPPORTED = ("floating", "planar")
JOINT_TYPES = MOVING + ("fixed",) + UNSUPPORTED
SERIAL_ONLY = "only serial chains of revolute/continuous/prismatic/fixed joints are supported"


@dataclass(frozen=True)
class _UJoint:
    name: str
    kind: str
    parent: str
    child: str
    elem: ET.Element


def _start_tags(text: str, tag: str, name: str) -> list[tuple[int, str]]:
    """(line, attributes) of every ``<tag ... name="name" ...>`` in ``text``."""
    found = []
    for m in re.finditer(rf"<{tag}\b([^>]*)>", text):
        n = re.search(r"\bname\s*=\s*(\"[^\"]*\"|'[^']*')", m.group(1))
        if n and n.group(1)[1:-1] == name:
            found.append((text.count("\n", 0, m.start()) + 1, m.group(1)))
    return found


def _floats(raw: str) -> list[float]:
    """The numbers of a whitespace-separated attribute; [] if any is not a finite number."""
    try:
        v = [float(x) for x in raw.split()]
    except ValueError:
        return []
    return v if all(math.isfinite(x) for x in v) else []


def _align(axis: np.ndarray) -> np.ndarray:
    """4x4 rotation taking local z to the unit ``axis``: the shortest rotation from +z when
    axis_z >= 0, else the shortest from -z after Rx(pi) (identity for +z, Rx(pi) for -z).
    Both branches divide by 1 + cos >= 1, so they are well conditioned for every axis."""
    flip = axis[2] < 0.0
    u = np.array([0.0, 0.0, -1.0 if flip else 1.0])
    v = np.cross(u, axis)
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    R = np.eye(3) + K + K @ K / (1.0 + float(u @ axis))
    T = np.eye(4)
    T[:3, :3] = R @ np.diag([1.0, -1.0, -1.0]) if flip else R
    return T


class _Reader:
    def __init__(self, path: str, data: bytes) -> None:
        self.path = path
        text = data.decode("utf-8", errors="replace")  # for line numbers only
        # blank out comments (keeping their newlines) so commented-out elements are not found
        self.text = re.sub(r"<!--.*?-->", lambda m: "\n" * m.group().count("\n"), text, flags=re.S)
        try:
            self.root = ET.fromstring(data)
        except ET.ParseError as exc:
            line, col = exc.position  # expat columns are 0-based; editors count from 1
            reason = re.sub(r": line \d+, column \d+$", "", str(exc))
            raise RobotFileError(
                f"{path}, line {line}, column {col + 1}: malformed XML: {reason}"
            ) from None
        if self.root.tag != "robot":
            raise RobotFileError(f"{path}: root element is <{self.root.tag}>; a URDF needs <robot>")

    def fail(self, tag: str, name: str, msg: str, nth: int = 0) -> RobotFileError:
        """The error of the ``nth`` element ``<tag name="name">``, with its line if found."""
        tags = _start_tags(self.text, tag, name)
        if tag == "joint":  # <transmission>/<gazebo> also hold <joint name=...>, without a type
            tags = [t for t in tags if re.search(r"\btype\s*=", t[1])] or tags
        where = f", line {tags[min(nth, len(tags) - 1)][0]}" if tags else ""
        return RobotFileError(f"{self.path}{where}, {tag} {name!r}: {msg}")

    # ------------------------------------------------------------------ the tree
    def tree(self) -> None:
        self.links: dict[str, ET.Element] = {}
        for e in self.root.findall("link"):
            name = e.get("name", "")
            if not name:
                raise RobotFileError(f"{self.path}: a <link> has no name attribute")
            if name in self.links:
                raise self.fail("link", name, "declared twice; link names must be unique", 1)
            self.links[name] = e
        if not self.links:
            raise RobotFileError(f"{self.path}: <robot> declares no <link>")
        self.joints: dict[str, _UJoint] = {}
        self.parent_of: dict[str, _UJoint] = {}  # child link -> the joint that moves it
        self.children: dict[str, list[_UJoint]] = {name: [] for name in self.links}
        for e in self.root.findall("joint"):
            name = e.get("name", "")
            if not name:
                raise RobotFileError(f"{self.path}: a <joint> has no name attribute")
            if name in self.joints:
                raise self.fail("joint", name, "declared twice; joint names must be unique", 1)
            kind = e.get("type", "")
            if kind not in JOINT_TYPES:
                msg = f"unknown type {kind!r}; URDF joint types are {list(JOINT_TYPES)}"
                raise self.fail("joint", name, msg)
            ends = [e.find(t) for t in ("parent", "child")]
            parent, child = (x.get("link", "") if x is not None else "" for x in ends)
            if not parent or not child:
                raise self.fail("joint", name, 'needs <parent link="..."/> and <child link="..."/>')
            for link in (parent, child):
                if link not in self.links:
                    raise self.fail(
                        "joint", name, f"references unknown link {link!r}; links: {self._known()}"
                    )
            if child in self.parent_of:
                other = self.parent_of[child].name
                msg = f"link {child!r} has two parents (joints {other!r} and {name!r})"
                raise self.fail("joint", name, msg + "; a URDF must be a tree")
            j = _UJoint(name, kind, parent, child, e)
            self.joints[name] = j
            self.parent_of[child] = j
            self.children[parent].append(j)
        reaches_root: set[str] = set()
        for start in self.links:
            walk: list[str] = []
            link = start
            while link not in reaches_root and link in self.parent_of:
                if link in walk:
                    loop = walk[walk.index(link) :]
                    raise self.fail(
                        "joint",
                        self.parent_of[link].name,
                        f"closes a loop through links {loop}; a URDF must be a tree",
                    )
                walk.append(link)
                link = self.parent_of[link].parent
            reaches_root.update(walk + [link])

    def _known(self) -> str:
        return ", ".join(sorted(self.links))

    def chain(self, base: str | None, tip: str | None) -> tuple[str, str, list[_UJoint]]:
        if base is None:
            roots = sorted(n for n in self.links if n not in self.parent_of)
            if len(roots) != 1:
                raise RobotFileError(
                    f"{self.path}: the tree has several root links {roots}; pass base_link"
                )
            base = roots[0]
        elif base not in self.links:
            raise RobotFileError(
                f"{self.path}: base_link {base!r} is not a link of the URDF; links: {self._known()}"
            )
        if tip is None:
            fork = base  # the first link below base with more than one child
            while len(self.children[fork]) == 1:
                fork = self.children[fork][0].child
            leaves, stack = [], [fork]
            while stack:
                link = stack.pop()
                below = self.children[link]
                if not below:
                    leaves.append(link)
                stack.extend(j.child for j in below)
            if len(leaves) != 1:
                raise RobotFileError(
                    f"{self.path}: the tree branches at link {fork!r} into the leaf links "
                    f"{sorted(leaves)}; pass tip_link (--tip-link on the command line), one "
                    "of them"
                )
            tip = leaves[0]
        elif tip not in self.links:
            raise RobotFileError(
                f"{self.path}: tip_link {tip!r} is not a link of the URDF; links: {self._known()}"
            )
        path: list[_UJoint] = []
        link = tip
        while link != base:
            if link not in self.parent_of:
                raise RobotFileError(
                    f"{self.path}: tip_link {tip!r} is not a descendant of base_link {base!r}"
                )
            path.append(self.parent_of[link])
            link = self.parent_of[link].parent
        path.reverse()
        if not any(j.kind != "fixed" for j in path):
            raise RobotFileError(
                f"{self.path}: the chain {base!r} -> {tip!r} has no moving joint "
                f"(joints: {[j.name for j in path]})"
            )
        return base, tip, path

    # ------------------------------------------------------------------ one joint
    def vector(self, j: _UJoint, tag: str, attr: str, default: str) -> np.ndarray:
        e = j.elem.find(tag)
        raw = default if e is None else e.get(attr, default)
        if len(v := _floats(raw)) != 3:
            raise self.fail("joint", j.name, f'<{tag} {attr}="{raw}"> must be 3 finite numbers')
        return np.array(v)

    def number(self, j: _UJoint, e: ET.Element, attr: str) -> float:
        raw = e.get(attr, "0")  # URDF: lower and upper default to 0
        if len(v := _floats(raw)) != 1:
            raise self.fail("joint", j.name, f'<limit {attr}="{raw}"> must be a finite number')
        return v[0]

    def joint(self, j: _UJoint) -> tuple[np.ndarray, Joint | None]:
        """(T_origin, canonical joint or None when fixed)."""
        T = np.eye(4)
        T[:3, :3] = matrix_from_rpy(self.vector(j, "origin", "rpy", "0 0 0"))
        T[:3, 3] = self.vector(j, "origin", "xyz", "0 0 0")
        if j.kind == "fixed":
            return T, None
        if j.kind in UNSUPPORTED:
            raise self.fail("joint", j.name, f"type {j.kind!r} is not supported; {SERIAL_ONLY}")
        if j.elem.find("mimic") is not None:
            raise self.fail("joint", j.name, "mimic joints are not supported; remove <mimic>")
        axis = self.vector(j, "axis", "xyz", "1 0 0")
        big = float(np.abs(axis).max())  # scale first: the norm of (1e300, 1e300, 0) overflows
        norm = big * float(np.linalg.norm(axis / big)) if big > 0 else 0.0
        if norm < 1e-12:
            raise self.fail("joint", j.name, "<axis xyz> is the zero vector; give a direction")
        axis, norm = axis / big, norm / big
        if j.kind == "continuous":
            lo, hi = -math.inf, math.inf
        else:
            limit = j.elem.find("limit")
            if limit is None:
                raise self.fail(
                    "joint", j.name, f"a {j.kind} joint needs <limit lower=... upper=...>"
                )
            lo, hi = self.number(j, limit, "lower"), self.number(j, limit, "upper")
            if lo > hi:
                raise self.fail("joint", j.name, f"limit lower {lo} is above upper {hi}")
        R = _align(axis / norm)
        kind: JointKind = "prismatic" if j.kind == "prismatic" else "revolute"
        home = min(max(0.0, lo), hi)
        return T, Joint(j.name, kind, T @ R, R.T.copy(), 0.0, lo, hi, home)


def read_urdf(path: str | Path, base_link: str | None = None, tip_link: str | None = None) -> Robot:
    """Read the serial chain ``base_link -> tip_link`` of a URDF file as a :class:`Robot`.

    ``base_link`` defaults to the root link (the one that is never a child), ``tip_link`` to
    the unique leaf below it; FK and Jacobians are expressed in the ``base_link`` frame.
    Joints off the chain are not compiled (they may be of any type, mimic included).
    """
    p = Path(path)
    for arg, value in (("base_link", base_link), ("tip_link", tip_link)):
        if value is not None and not isinstance(value, str):
            raise InputError(f"{p}: {arg} must be a link name (str), got {value!r}")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise RobotFileError(f"{p}: cannot read URDF file: {exc.strerror}") from None
    reader = _Reader(str(p), data)
    reader.tree()
    base, tip, path_joints = reader.chain(base_link, tip_link)
    B = np.eye(4)
    joints: list[Joint] = []
    for uj in path_joints:
        T, joint = reader.joint(uj)
        if joint is not None:
            joints.append(joint)
        elif joints:
            joints[-1] = replace(joints[-1], post=joints[-1].post @ T)
        else:
            B = B @ T
    # fixed joints before the first moving one belong to the chain, not to the base: frame 0
    # is base_link, and with_base() replaces only what the user put there
    joints[0] = replace(joints[0], pre=B @ joints[0].pre)
    return Robot(
        reader.root.get("name", p.stem),
        tuple(joints),
        np.eye(4),
        np.eye(4),
        description=f"URDF chain {base} -> {tip}",
        source=str(p),
        convention="urdf",
    )
