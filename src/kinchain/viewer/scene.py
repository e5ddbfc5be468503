"""Scene pieces every viewer shares: the ground grid, the camera, one chain's frame nodes
with its parts, triads and joint axes, and the checkboxes that show or hide them.

A chain under ``prefix`` is one node per frame (``{prefix}/frame_k``) with its parts as
children, so moving it is setting ``dof + 1`` poses (:func:`pose_chain`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate
from ..errors import InputError
from ..rotations import matrix_from_quat, quat_from_matrix
from .parts import Part

AXIS = (140, 60, 200)


def pose(handle: Any, T: np.ndarray) -> None:
    """Put a scene node at pose ``T`` (4, 4)."""
    handle.position = T[:3, 3]
    handle.wxyz = quat_from_matrix(T[:3, :3])


def pose_of(handle: Any, what: str) -> np.ndarray:
    """The pose (4, 4) of a scene node, the inverse of :func:`pose`; :class:`InputError` naming
    ``what`` when it holds none (the page sent a quaternion or position of the wrong shape,
    not finite, or a zero quaternion)."""
    wxyz = _validate.as_float_array(handle.wxyz, f"{what} quaternion")
    position = _validate.as_float_array(handle.position, f"{what} position")
    if wxyz.shape != (4,) or position.shape != (3,):
        raise InputError(
            f"{what} must be a quaternion (4,) and a position (3,), got shapes {wxyz.shape} "
            f"and {position.shape}"
        )
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = matrix_from_quat(wxyz), position
    return T


def add_ground(server: Any, size: float) -> None:
    """z up, and a grid four robot sizes wide in the plane z = 0."""
    server.scene.set_up_direction("+z")
    w = 4 * size
    server.scene.add_grid("/grid", width=w, height=w, cell_size=size / 10, section_size=size / 2)


def frame_camera(server: Any, P: np.ndarray, size: float) -> None:
    """Look at the middle of the points ``P`` ``(m, 3)`` from far enough to see the robot."""
    center = 0.5 * (P.min(axis=0) + P.max(axis=0))
    cam = server.initial_camera
    cam.position, cam.look_at = center + 0.8 * size * np.array([1.0, -1.4, 0.6]), center
    cam.up = (0.0, 0.0, 1.0)


@dataclass
class ChainNodes:
    """The scene nodes of one chain: ``frames`` (posed), ``triads`` and ``axes`` (toggled)."""

    frames: list[Any]
    triads: list[Any]
    axes: list[Any]


def add_chain(
    scene: Any, prefix: str, joints: Sequence[Any], parts: list[Part], r: float
) -> ChainNodes:
    """The frame nodes of a chain of ``joints`` under ``prefix``, its ``parts`` on them, a
    triad per frame and a line on each joint's axis; ``r`` is the links' radius."""
    n = len(joints) + 1
    frames = [scene.add_frame(f"{prefix}/frame_{k}", show_axes=False) for k in range(n)]
    for p in parts:
        scene.add_mesh_simple(
            f"{prefix}/frame_{p.frame}/{p.name}", p.vertices, p.faces, color=p.color
        )
    triads = [
        scene.add_frame(f"{prefix}/frame_{k}/axes", axes_length=4 * r, axes_radius=0.25 * r)
        for k in range(n)
    ]
    axes = []
    for i, j in enumerate(joints):
        o, z = j.pre[:3, 3], j.pre[:3, 2]
        pts = np.array([[o - 3 * r * z, o + 3 * r * z]], dtype=np.float32)
        axes.append(
            scene.add_line_segments(
                f"{prefix}/frame_{i}/axis_{j.name}", pts, AXIS, thickness=0.3 * r
            )
        )
    return ChainNodes(frames, triads, axes)


def pose_chain(nodes: ChainNodes, Ts: np.ndarray) -> None:
    """Put the chain's frame nodes at ``Ts`` ``(dof + 1, 4, 4)``."""
    for handle, T in zip(nodes.frames, Ts):
        pose(handle, T)


def add_toggles(gui: Any, chains: Sequence[ChainNodes]) -> None:
    """Checkboxes "frames" and "joint axes" in the folder "show"."""
    with gui.add_folder("show"):
        for label, key in (("frames", "triads"), ("joint axes", "axes")):
            box = gui.add_checkbox(label, initial_value=True)
            box.on_update(_toggle(box, [h for c in chains for h in getattr(c, key)]))


def _toggle(box: Any, handles: list[Any]) -> Any:
    """The callback of a checkbox that shows or hides ``handles``."""

    def show(_: Any) -> None:
        for h in handles:
            h.visible = box.value

    return show
