"""The solids the viewer draws, each rigidly attached to one frame of the chain.

A :class:`Part` is a triangle mesh expressed in frame ``k`` of the chain (0 the base, n the
end effector, as :meth:`kinchain.Robot.frames` numbers them), so drawing the robot at ``q``
is setting the pose of each frame node to ``robot.frames(q)[k]``; the meshes never change.

:func:`chain_parts` builds the stand-in solids of any chain (DH tables, and URDF links
without visuals): a cylinder from frame ``i`` to the origin of joint ``i + 1`` and one from
that joint to frame ``i + 1``, a drum on each revolute joint's axis, a rail along each
prismatic joint's travel, a pedestal at the base and a ball at the end effector.

The segment from joint ``i + 1`` to frame ``i + 1`` is rigid in frame ``i + 1`` for a
revolute joint (a rotation about the joint's z axis keeps that axis' origin in place), so it
is computed once, at home; for a prismatic joint it changes length and is left out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh

    from ..robot import Robot

LINK = (150, 160, 175)
JOINT = (235, 140, 40)
BASE = (80, 80, 90)
TOOL = (60, 130, 220)


@dataclass(frozen=True)
class Part:
    """A mesh ``vertices (V, 3)``, ``faces (F, 3)`` in chain frame ``frame``, with a colour."""

    name: str
    frame: int
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple[int, int, int]


def part(name: str, frame: int, mesh: trimesh.Trimesh, color: tuple[int, int, int]) -> Part:
    v = np.asarray(mesh.vertices, dtype=np.float32)
    return Part(name, frame, v, np.asarray(mesh.faces, dtype=np.uint32), color)


def robot_size(robot: Robot) -> float:
    """The largest distance of a frame origin from the base at home, at least 0.1 m."""
    P = robot.frames(robot.home)[:, :3, 3]
    return max(float(np.linalg.norm(P - P[0], axis=1).max()), 0.1)


def link_radius(robot: Robot) -> float:
    """The radius of the drawn links: 3 % of the robot's size."""
    return 0.03 * robot_size(robot)


def _rod(p0: np.ndarray, p1: np.ndarray, r: float) -> trimesh.Trimesh | None:
    import trimesh

    if np.linalg.norm(p1 - p0) < 1e-9:
        return None
    return trimesh.creation.cylinder(radius=r, segment=np.array([p0, p1]), sections=24)


def chain_parts(robot: Robot) -> list[Part]:
    """The stand-in solids of every link and joint of ``robot`` (see the module doc)."""
    import trimesh

    r = link_radius(robot)
    Ts = robot.frames(robot.home)
    parts: list[Part] = []
    pedestal = trimesh.creation.cylinder(radius=2.2 * r, height=r)
    pedestal.apply_translation([0.0, 0.0, -0.5 * r])
    parts.append(part("base", 0, pedestal, BASE))
    for i, j in enumerate(robot.joints):
        o = j.pre[:3, 3]
        if (rod := _rod(np.zeros(3), o, r)) is not None:
            parts.append(part(f"link{i}_to_{j.name}", i, rod, LINK))
        if j.kind == "revolute":
            drum = trimesh.creation.cylinder(radius=1.35 * r, height=3.2 * r, sections=24)
            drum.apply_transform(j.pre)
            parts.append(part(f"joint_{j.name}", i, drum, JOINT))
            # the joint's origin seen from frame i + 1: constant for a revolute joint
            back = np.linalg.solve(Ts[i + 1], Ts[i] @ j.pre)[:3, 3]
            if (rod := _rod(back, np.zeros(3), r)) is not None:
                parts.append(part(f"{j.name}_to_link{i + 1}", i + 1, rod, LINK))
        else:
            lo, hi = (
                x + j.offset if np.isfinite(x) else s for x, s in ((j.lower, -1), (j.upper, 1))
            )
            rail = trimesh.creation.box(extents=[1.6 * r, 1.6 * r, max(hi - lo, r)])
            rail.apply_translation([0.0, 0.0, 0.5 * (lo + hi)])
            rail.apply_transform(j.pre)
            parts.append(part(f"joint_{j.name}", i, rail, JOINT))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=1.4 * r)
    parts.append(part("end_effector", robot.dof, ball, TOOL))
    return parts
