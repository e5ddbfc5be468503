"""The ``<visual>`` elements of a URDF chain's links as :class:`~.parts.Part` meshes.

Each link of the file is attached to the chain frame it moves with: the frame of the last
chain joint above it (through fixed joints, and through joints off the chain, which stay at
0), the base for the links above or beside the chain. Its constant pose in that frame is
``C_L = inv(Ts_k(0)) @ T_base_L(0)``, both sides at q = 0 (``Ts_k`` the chain's frames,
``T_base_L`` the walk of the URDF tree from the root with every joint at 0, moved to the
robot's base frame).

Meshes (STL, OBJ, PLY; COLLADA ``.dae`` through pycollada, in the ``viewer`` extra) are
found by their ``filename``: a ``package://PKG/rest`` names the folder ``PKG`` found next to
the URDF (in the URDF's folder or one above it) or in a folder of ``ROS_PACKAGE_PATH``;
``file://`` and plain paths are taken relative to the URDF. A mesh that carries its own
colours (a COLLADA file's materials) is drawn in them, one part per colour, as RViz draws
it; other meshes and the URDF's boxes, cylinders and spheres take the ``<material>`` colour
of the ``<visual>``. A visual mesh that cannot be read falls back to the link's collision
mesh, then to a box, both grey (:data:`MISSING`); :func:`urdf_parts` says which.

Mesh reads stay inside package roots (their triangles go to the browser): ``rest`` inside
the folder ``PKG`` (a plain folder name, not ``..``), any other name inside the URDF's
package (:func:`package_root`). Names are checked as written, after ``..`` is collapsed:
``package://PKG/../x``, ``../`` above the package and absolute paths elsewhere name
nothing; a symbolic link inside a package is the package's own and is followed.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ..io.urdf import _floats, _UJoint, open_urdf
from ..rotations import matrix_from_rpy
from ..transforms import inverse
from .parts import LINK, Part, part

if TYPE_CHECKING:
    import trimesh

    from ..robot import Robot

MISSING = (120, 120, 120)
Color = tuple[int, int, int]  # RGB, 0..255


def package_root(urdf: Path) -> Path:
    """The folder the plain and ``file://`` mesh names of ``urdf`` must stay in: the nearest
    folder at or above the URDF's own that holds a ``package.xml`` (a ROS package), else the
    URDF's own folder."""
    folder = urdf.resolve().parent
    return next((f for f in (folder, *folder.parents) if (f / "package.xml").is_file()), folder)


def _package_folders(pkg: str, urdf: Path) -> list[Path]:
    """The folders a ``package://PKG`` may name: an ancestor of the URDF named ``PKG`` or a
    folder ``PKG`` in one, then in a folder of ``ROS_PACKAGE_PATH`` (or that folder itself)."""
    if pkg in ("", ".", ".."):
        return []
    roots = [*urdf.resolve().parents]
    roots += [
        Path(os.path.abspath(p))
        for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)
        if p
    ]
    return [f for root in roots for f in (root, root / pkg) if f.name == pkg]


def resolve(filename: str, urdf: Path) -> Path | None:
    """The file a URDF mesh ``filename`` names inside its package root (see the module doc),
    or None when there is none."""
    if filename.startswith("package://"):
        pkg, _, rest = filename[len("package://") :].partition("/")
        places = [(folder, folder) for folder in _package_folders(pkg, urdf)]
    else:  # a plain name starts at the URDF's folder; an absolute one anywhere
        rest = filename.removeprefix("file://")
        places = [(package_root(urdf), urdf.resolve().parent)]
    for root, start in places:
        path = Path(os.path.normpath(start / rest))
        if path.is_relative_to(root) and path.is_file():
            return path
    return None


def _pose(e: ET.Element | None) -> np.ndarray:
    """The 4x4 transform of an ``<origin xyz rpy>`` (identity when absent or malformed)."""
    T = np.eye(4)
    if e is not None:
        xyz, rpy = _floats(e.get("xyz", "0 0 0")), _floats(e.get("rpy", "0 0 0"))
        T[:3, 3] = xyz if len(xyz) == 3 else 0.0
        T[:3, :3] = matrix_from_rpy(np.array(rpy if len(rpy) == 3 else [0.0, 0.0, 0.0]))
    return T


def _color(visual: ET.Element, named: dict[str, tuple[int, int, int]]) -> tuple[int, int, int]:
    m = visual.find("material")
    if m is None:
        return LINK
    c = m.find("color")
    rgba = _floats(c.get("rgba", "")) if c is not None else []
    if len(rgba) == 4:
        return tuple(int(255 * min(max(x, 0.0), 1.0)) for x in rgba[:3])  # type: ignore[return-value]
    return named.get(m.get("name", ""), LINK)


def _mesh(geom: ET.Element, urdf: Path) -> trimesh.Trimesh | None:
    """The mesh of a ``<geometry>`` in one piece (its colours dropped), or None."""
    pieces = _pieces(geom, urdf)
    if pieces is None:
        return None
    return _joined([m for m, _ in pieces])


def _pieces(geom: ET.Element, urdf: Path) -> list[tuple[trimesh.Trimesh, Color | None]] | None:
    """The mesh of a ``<geometry>`` (box, cylinder, sphere or a mesh file) as pieces of one
    colour each, the colour None where the mesh has none of its own; None if unreadable."""
    import trimesh

    if (e := geom.find("box")) is not None and len(size := _floats(e.get("size", ""))) == 3:
        return [(trimesh.creation.box(extents=size), None)]
    if (e := geom.find("cylinder")) is not None:
        r, h = _floats(e.get("radius", "")), _floats(e.get("length", ""))
        return [(trimesh.creation.cylinder(radius=r[0], height=h[0]), None)] if r and h else None
    if (e := geom.find("sphere")) is not None and (r := _floats(e.get("radius", ""))):
        return [(trimesh.creation.icosphere(subdivisions=2, radius=r[0]), None)]
    if (e := geom.find("mesh")) is None or (path := resolve(e.get("filename", ""), urdf)) is None:
        return None
    try:
        loaded = trimesh.load(path)
    except Exception:  # trimesh raises many kinds (a DAE without pycollada, a bad file)
        return None
    if isinstance(loaded, trimesh.Scene):  # each geometry placed by the scene graph
        placed = []
        for node in loaded.graph.nodes_geometry:
            T, name = loaded.graph[node]
            placed.append((loaded.geometry[name], T))
    else:
        placed = [(loaded, np.eye(4))]
    by_color: dict[Color | None, list[trimesh.Trimesh]] = {}
    for g, T in placed:
        if isinstance(g, trimesh.Trimesh) and len(g.faces):
            plain = trimesh.Trimesh(g.vertices, g.faces, process=False)
            by_color.setdefault(_own_color(g), []).append(plain.apply_transform(T))
    if not by_color:
        return None
    scale = _floats(e.get("scale", "1 1 1"))
    pieces = []
    for color, meshes in by_color.items():
        mesh = _joined(meshes)
        if len(scale) == 3:
            mesh.apply_scale(scale)
        pieces.append((mesh, color))
    return pieces


def _joined(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """``meshes`` as one mesh (the only one, or their concatenation)."""
    import trimesh

    return (
        meshes[0] if len(meshes) == 1 else cast("trimesh.Trimesh", trimesh.util.concatenate(meshes))
    )


def _own_color(mesh: trimesh.Trimesh) -> Color | None:
    """The RGB colour a mesh file gives a mesh: its material's main colour (COLLADA), or
    its most common face colour; None when the file gives none (STL)."""
    visual: Any = mesh.visual
    material = getattr(visual, "material", None)
    rgba = getattr(material, "main_color", None)
    if rgba is None and getattr(visual, "kind", None) in ("face", "vertex"):
        rgba = visual.main_color
    if rgba is None:
        return None
    return tuple(int(c) for c in np.asarray(rgba)[:3])  # type: ignore[return-value]


def _walk(root: ET.Element, parent_of: Mapping[str, _UJoint]) -> dict[str, np.ndarray]:
    """Every link's pose in the root link's frame with every joint at 0 (a loop, not a
    recursion: a URDF may list a chain of thousands of links tip first)."""
    W: dict[str, np.ndarray] = {}
    for e in root.findall("link"):
        up, below = e.get("name", ""), []
        while up not in W and (j := parent_of.get(up)) is not None:
            below.append(j)
            up = j.parent
        W.setdefault(up, np.eye(4))
        for j in reversed(below):
            W[j.child] = W[j.parent] @ _pose(j.elem.find("origin"))
    return W


def urdf_parts(
    robot: Robot, *, base: bool = True, others: Collection[str] = ()
) -> tuple[list[Part], list[str]]:
    """The visuals of the URDF ``robot.source`` as parts, and a note per mesh not found.

    ``base=False`` leaves out the links on frame 0 (those the chain's joints do not move),
    and so do ``others``, joints of other chains, for the links they move: a tree draws
    its body once, with its first chain, and each leg with its own chain."""
    urdf = Path(robot.source)
    reader = open_urdf(urdf)
    root, parent_of = reader.root, reader.parent_of
    W = _walk(root, parent_of)
    chain_base = robot.description.removeprefix("URDF chain ").split(" -> ")[0]
    chain_base = chain_base if chain_base in W else next(iter(W))  # read_urdf names it so
    moving = {name: i + 1 for i, name in enumerate(robot.joint_names)}
    Ts0 = robot.frames(np.zeros(robot.dof))
    to_base = robot.base @ inverse(W[chain_base])
    named = {
        m.get("name", ""): _color(ET.fromstring(f"<v>{ET.tostring(m, 'unicode')}</v>"), {})
        for m in root.findall("material")
    }
    parts: list[Part] = []
    notes: list[str] = []
    for e in root.findall("link"):
        link = e.get("name", "")
        k, up, elsewhere = 0, link, False
        while up != chain_base and (j := parent_of.get(up)) is not None:
            if j.name in moving:
                k = moving[j.name]
                break
            elsewhere |= j.name in others
            up = j.parent
        if k == 0 and (elsewhere or not base):
            continue
        C = np.linalg.solve(Ts0[k], to_base @ W[link])
        for n, visual in enumerate(e.findall("visual")):
            geom = visual.find("geometry")
            pieces = None if geom is None else _pieces(geom, urdf)
            T, color = _pose(visual.find("origin")), _color(visual, named)
            if pieces is None:
                mesh, grey = _stand_in(e, urdf, n, T)
                what = "its collision mesh" if mesh.metadata.get("collision") else "a box"
                notes.append(f"link {link!r}: visual {n} not read; {what} stands in")
                pieces, T = [(mesh, grey)], np.eye(4)
            for i, (mesh, own) in enumerate(pieces):  # one part per colour
                mesh.apply_transform(C @ T)
                name = f"{link}_visual{n}" + (f"_{i}" if i else "")
                parts.append(part(name, k, mesh, color if own is None else own))
    return parts, notes


def _stand_in(
    link: ET.Element, urdf: Path, n: int, T_visual: np.ndarray
) -> tuple[trimesh.Trimesh, tuple[int, int, int]]:
    """The ``n``-th collision mesh of ``link`` (or another of its collision meshes) in the
    link's frame, else a 4 cm box at the visual's origin."""
    import trimesh

    cols = link.findall("collision")
    for c in ([cols[n]] if n < len(cols) else []) + cols:
        geom = c.find("geometry")
        if geom is not None and (mesh := _mesh(geom, urdf)) is not None:
            mesh.apply_transform(_pose(c.find("origin")))
            mesh.metadata["collision"] = True
            return mesh, MISSING
    return trimesh.creation.box(extents=[0.04] * 3, transform=T_visual), MISSING
