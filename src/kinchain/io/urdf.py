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
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING
from xml.parsers import expat

import numpy as np

from .._backend import TREE_MAX_TIPS
from ..chain import REACH_RULE, Joint, JointKind, beyond_reach
from ..errors import InputError, RobotFileError
from ..robot import Robot
from ..rotations import matrix_from_rpy
from .files import read_bytes

if TYPE_CHECKING:
    from ..tree import Tree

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
    Both branches divide by 1 + cos >= 1, so they are well conditioned for every axis.

    Rodrigues with u = (0, 0, s), s = +-1: v = u x axis = (-s a_y, s a_x, 0), cos = s a_z and
    R = I + [v]x + [v]x^2 / (1 + cos), written out."""
    ax, ay, az = (float(c) for c in axis)
    s = -1.0 if az < 0.0 else 1.0
    vx, vy, h = -s * ay, s * ax, 1.0 + s * az
    R = np.array(
        [[1.0 - vy * vy / h, vx * vy / h, vy], [vx * vy / h, 1.0 - vx * vx / h, -vx],
         [-vy, vx, 1.0 - (vx * vx + vy * vy) / h]]
    )  # fmt: skip
    T = np.eye(4)
    T[:3, :3] = R * [1.0, -1.0, -1.0] if s < 0.0 else R  # R @ diag(1, -1, -1): Rx(pi) first
    return T


def _child_line(data: bytes, k: int) -> int:
    """Line of the start tag of the root's ``k``-th child element in ``data`` (a second
    parse, with expat's positions: only errors need them)."""
    parser = expat.ParserCreate()
    depth, seen, line = 0, -1, 0

    def start(tag: str, attrs: dict[str, str]) -> None:
        nonlocal depth, seen, line
        depth += 1
        if depth == 2:
            seen += 1
            if seen == k:
                line = parser.CurrentLineNumber

    def end(tag: str) -> None:
        nonlocal depth
        depth -= 1

    parser.StartElementHandler, parser.EndElementHandler = start, end
    parser.Parse(data, True)  # parsed once already: well formed
    return line


class _Reader:
    def __init__(self, path: str, data: bytes) -> None:
        self.path, self.data = path, data
        self._vectors: dict[tuple[str, str, str], np.ndarray] = {}
        self._joints: dict[str, tuple[np.ndarray, Joint | None]] = {}
        try:  # expat reads comments, CDATA and the DTD, in linear time; it resolves no
            # external entity and refuses entity expansion bombs (its amplification limit)
            self.root = ET.fromstring(data)
        except ET.ParseError as exc:
            line, col = exc.position  # expat columns are 0-based; editors count from 1
            reason = re.sub(r": line \d+, column \d+$", "", str(exc))
            raise RobotFileError(
                f"{path}, line {line}, column {col + 1}: malformed XML: {reason}"
            ) from None
        if self.root.tag != "robot":
            raise RobotFileError(f"{path}: root element is <{self.root.tag}>; a URDF needs <robot>")

    def fail(self, elem: ET.Element, msg: str) -> RobotFileError:
        """The error of the ``<link>`` or ``<joint>`` element ``elem`` (a child of the root),
        with its line."""
        k = next(i for i, e in enumerate(self.root) if e is elem)
        where = f", line {_child_line(self.data, k)}"
        return RobotFileError(f"{self.path}{where}, {elem.tag} {elem.get('name', '')!r}: {msg}")

    # ------------------------------------------------------------------ the tree
    def tree(self) -> None:
        self.links: dict[str, ET.Element] = {}
        for e in self.root.findall("link"):
            name = e.get("name", "")
            if not name:
                raise RobotFileError(f"{self.path}: a <link> has no name attribute")
            if name in self.links:
                raise self.fail(e, "declared twice; link names must be unique")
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
                raise self.fail(e, "declared twice; joint names must be unique")
            kind = e.get("type", "")
            if kind not in JOINT_TYPES:
                msg = f"unknown type {kind!r}; URDF joint types are {list(JOINT_TYPES)}"
                raise self.fail(e, msg)
            ends = [e.find(t) for t in ("parent", "child")]
            parent, child = (x.get("link", "") if x is not None else "" for x in ends)
            if not parent or not child:
                raise self.fail(e, 'needs <parent link="..."/> and <child link="..."/>')
            for link in (parent, child):
                if link not in self.links:
                    raise self.fail(e, f"references unknown link {link!r}; links: {self._known()}")
            if child in self.parent_of:
                other = self.parent_of[child].name
                msg = f"link {child!r} has two parents (joints {other!r} and {name!r})"
                raise self.fail(e, msg + "; a URDF must be a tree")
            j = _UJoint(name, kind, parent, child, e)
            self.joints[name] = j
            self.parent_of[child] = j
            self.children[parent].append(j)
        reaches_root: set[str] = set()
        for start in self.links:
            walk: dict[str, int] = {}  # link -> its place on this walk (ordered)
            link = start
            while link not in reaches_root and link in self.parent_of:
                if link in walk:
                    loop = list(walk)[walk[link] :]
                    raise self.fail(
                        self.parent_of[link].elem,
                        f"closes a loop through links {loop}; a URDF must be a tree",
                    )
                walk[link] = len(walk)
                link = self.parent_of[link].parent
            reaches_root.update(walk)
            reaches_root.add(link)

    def depths(self, base: str) -> dict[str, int]:
        """The number of joints from ``base`` to each link below it (``base``: 0), in one
        walk of the tree."""
        depth, stack = {base: 0}, [base]
        while stack:
            link = stack.pop()
            for j in self.children[link]:
                depth[j.child] = depth[link] + 1
                stack.append(j.child)
        return depth

    def leaves(self, link: str) -> list[str]:
        """The leaf links below ``link`` (itself if it has no child), depth first in the
        order of the file."""
        leaves, stack = [], [link]
        while stack:
            link = stack.pop()
            below = self.children[link]
            if not below:
                leaves.append(link)
            stack.extend(j.child for j in reversed(below))
        return leaves

    def base(self, base: str | None) -> str:
        """``base`` checked to be a link, or the root link when None."""
        if base is None:
            roots = sorted(n for n in self.links if n not in self.parent_of)
            if len(roots) != 1:
                raise RobotFileError(
                    f"{self.path}: the tree has several root links {roots}; pass base_link"
                )
            return roots[0]
        if base not in self.links:
            raise RobotFileError(
                f"{self.path}: base_link {base!r} is not a link of the URDF; links: {self._known()}"
            )
        return base

    def _known(self) -> str:
        return ", ".join(sorted(self.links))

    def chain(self, base: str | None, tip: str | None) -> tuple[str, str, list[_UJoint]]:
        base = self.base(base)
        if tip is None:
            fork = base  # the first link below base with more than one child
            while len(self.children[fork]) == 1:
                fork = self.children[fork][0].child
            leaves = self.leaves(fork)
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
        """The 3 numbers of ``<tag attr>`` of joint ``j``, parsed once per joint (the chains
        of a tree share their joints near the base)."""
        key = (j.name, tag, attr)
        if (v := self._vectors.get(key)) is None:
            e = j.elem.find(tag)
            raw = default if e is None else e.get(attr, default)
            if len(floats := _floats(raw)) != 3:
                raise self.fail(j.elem, f'<{tag} {attr}="{raw}"> must be 3 finite numbers')
            v = self._vectors[key] = np.array(floats)
        return v

    def number(self, j: _UJoint, e: ET.Element, attr: str) -> float:
        raw = e.get(attr, "0")  # URDF: lower and upper default to 0
        if len(v := _floats(raw)) != 1:
            raise self.fail(j.elem, f'<limit {attr}="{raw}"> must be a finite number')
        return v[0]

    def check_reach(self, path: list[_UJoint]) -> None:
        """The chain's lengths within MAX_REACH (:func:`kinchain.chain.beyond_reach`): of
        each origin its largest coordinate, of each prismatic joint its farthest limit.
        Checked before the origins are multiplied, which could overflow otherwise."""
        lengths: list[float] = []
        where: list[tuple[_UJoint, str]] = []
        for j in path:
            lengths.append(max(abs(x) for x in self.vector(j, "origin", "xyz", "0 0 0")))
            where.append((j, "<origin xyz>"))
            limit = j.elem.find("limit")
            if j.kind == "prismatic" and limit is not None:
                lengths.append(max(abs(self.number(j, limit, k)) for k in ("lower", "upper")))
                where.append((j, "<limit>"))
        k = beyond_reach(lengths)
        if k is not None:
            j, what = where[k]
            raise self.fail(j.elem, f"{what} reaches {lengths[k]:g} m; {REACH_RULE}")

    def joint(self, j: _UJoint, R_origin: np.ndarray) -> tuple[np.ndarray, Joint | None]:
        """(T_origin, canonical joint or None when fixed), given the rotation of its origin;
        made once per joint (the chains of a tree share their joints near the base)."""
        if (made := self._joints.get(j.name)) is None:
            made = self._joints[j.name] = self._joint(j, R_origin)
        return made

    def _joint(self, j: _UJoint, R_origin: np.ndarray) -> tuple[np.ndarray, Joint | None]:
        T = np.eye(4)
        T[:3, :3] = R_origin
        T[:3, 3] = self.vector(j, "origin", "xyz", "0 0 0")
        if j.kind == "fixed":
            return T, None
        if j.kind in UNSUPPORTED:
            raise self.fail(j.elem, f"type {j.kind!r} is not supported; {SERIAL_ONLY}")
        if j.elem.find("mimic") is not None:
            raise self.fail(j.elem, "mimic joints are not supported; remove <mimic>")
        axis = self.vector(j, "axis", "xyz", "1 0 0")
        norm = math.hypot(*axis)  # scaled: (1e300, 1e300, 0) does not overflow
        if norm < 1e-12:
            raise self.fail(j.elem, "<axis xyz> is the zero vector; give a direction")
        if j.kind == "continuous":
            lo, hi = -math.inf, math.inf
        else:
            limit = j.elem.find("limit")
            if limit is None:
                raise self.fail(j.elem, f"a {j.kind} joint needs <limit lower=... upper=...>")
            lo, hi = self.number(j, limit, "lower"), self.number(j, limit, "upper")
            if lo > hi:
                raise self.fail(j.elem, f"limit lower {lo} is above upper {hi}")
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
    reader = open_urdf(path, base_link=base_link, tip_link=tip_link)
    base, tip, path_joints = reader.chain(base_link, tip_link)
    return compile_chain(reader, base, tip, path_joints)


def open_urdf(path: str | Path, **links: str | None) -> _Reader:
    """The parsed tree of a URDF file (links and joints checked), the link names ``links``
    (``base_link=...``) checked to be str or None."""
    p = Path(path)
    for arg, value in links.items():
        if value is not None and not isinstance(value, str):
            raise InputError(f"{p}: {arg} must be a link name (str), got {value!r}")
    reader = _Reader(str(p), read_bytes(p, "URDF file"))
    reader.tree()
    return reader


def compile_chain(reader: _Reader, base: str, tip: str, path_joints: list[_UJoint]) -> Robot:
    """The :class:`Robot` of the joints ``path_joints`` from ``base`` to ``tip`` (as
    :meth:`_Reader.chain` returns them)."""
    reader.check_reach(path_joints)
    B = np.eye(4)
    joints: list[Joint] = []
    rpys = [reader.vector(uj, "origin", "rpy", "0 0 0") for uj in path_joints]
    for uj, R in zip(path_joints, matrix_from_rpy(np.array(rpys))):  # one vectorised call
        T, joint = reader.joint(uj, R)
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
        reader.root.get("name", Path(reader.path).stem),
        tuple(joints),
        np.eye(4),
        np.eye(4),
        description=f"URDF chain {base} -> {tip}",
        source=reader.path,
        convention="urdf",
    )


MAX_TREE_JOINTS = 100_000  # joints of all the chains of a URDF tree together (seconds)


def read_urdf_tree(
    path: str | Path, base_link: str | None = None, tips: Sequence[str] | None = None
) -> Tree:
    """Read the chains ``base_link -> tip`` of a URDF file, for every tip, as a :class:`Tree`.

    ``base_link`` defaults to the root link; ``tips`` to every leaf link below it reached
    through at least one moving joint, in the order of the file. Each chain is compiled as
    :func:`read_urdf` compiles one; frame i of a chain is named after its URDF link (the
    parent link of moving joint i + 1, the tip for the last).
    """
    from ..tree import Tree

    reader = open_urdf(path, base_link=base_link)
    base = reader.base(base_link)
    if tips is None:
        chosen = [t for t in reader.leaves(base) if _moves(reader, base, t)]
        if not chosen:
            raise RobotFileError(f"{reader.path}: no moving joint below base_link {base!r}")
        if len(chosen) > TREE_MAX_TIPS:  # before compiling any chain
            raise RobotFileError(
                f"{reader.path}: {len(chosen):,} leaf links below {base!r} reached through a "
                f"moving joint; a tree has at most {TREE_MAX_TIPS} tips: pass tips=[...]"
            )
    elif isinstance(tips, str) or not all(isinstance(t, str) for t in tips):
        raise InputError(f"{reader.path}: tips must be a list of link names, got {tips!r}")
    else:
        chosen = list(tips)
        if not chosen or len(set(chosen)) != len(chosen):
            raise InputError(
                f"{reader.path}: tips must be a non-empty list of distinct link names, got {chosen}"
            )
    depth = reader.depths(base)
    total = sum(depth.get(t, 0) for t in chosen)
    if total > MAX_TREE_JOINTS:  # before compiling: each tip's chain is a Robot of its own
        raise RobotFileError(
            f"{reader.path}: the chains of the {len(chosen)} tips below {base!r} hold "
            f"{total:,} joints in all (up to {max(depth.get(t, 0) for t in chosen):,} deep); "
            f"a tree compiles each tip's chain, at most {MAX_TREE_JOINTS:,} joints in all: "
            "pass fewer tips or a base_link nearer to them"
        )
    robots, names = [], []
    for tip in chosen:
        _, _, joints = reader.chain(base, tip)
        robots.append(compile_chain(reader, base, tip, joints))
        moving = [j for j in joints if j.kind != "fixed"]
        names.append(tuple(j.parent for j in moving[1:]) + (tip,))
    return Tree(
        reader.root.get("name", Path(reader.path).stem),
        base,
        tuple(chosen),
        tuple(robots),
        tuple(names),
        description=f"URDF tree {base} -> {', '.join(chosen)}",
        source=reader.path,
    )


def _moves(reader: _Reader, base: str, tip: str) -> bool:
    """Whether a moving joint lies between ``base`` and its descendant ``tip``."""
    link = tip
    while link != base:
        j = reader.parent_of[link]
        if j.kind != "fixed":
            return True
        link = j.parent
    return False
