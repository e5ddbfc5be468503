"""The :class:`TreeViewer`: a whole :class:`kinchain.Tree` (a quadruped) standing on its feet.

The tree's base (the body) is the scene node ``/body`` at ``T_world_body``; each chain's
frame nodes hang under it (``/body/chain_k/frame_i``), drawn with their URDF visuals (the body's
once, with the first chain) or else the stand-in solids of :func:`~.parts.chain_parts` and
a box spanning the chains' first joints (the trunk). At start
the body is raised until the lowest foot touches the ground (z = 0) and the feet positions
in the world are kept: the stance. Dragging the body's gizmo moves the body and solves
``tree.ik(feet, q, base=T_world_body)`` so that the feet stay where they stand; a foot its
leg cannot reach turns red and that leg stays at its best answer.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate
from ..errors import KinchainError
from .app import MISSED, REACHED
from .guard import from_page
from .panel import JointSliders
from .parts import BASE, Part, chain_parts, link_radius, part, robot_size
from .scene import add_chain, add_ground, add_toggles, frame_camera, pose, pose_chain, pose_of
from .served import Served

if TYPE_CHECKING:
    import viser

    from ..ik.result import TreeIKResult
    from ..robot import Robot
    from ..tree import Tree


class TreeViewer(Served):
    """A running viewer of ``tree`` at ``http://127.0.0.1:port`` (see :func:`kinchain.view`)."""

    def __init__(self, tree: Tree, q: np.ndarray, server: viser.ViserServer) -> None:
        import trimesh

        self.tree, self.server, self.q = tree, server, q.copy()
        self.result: TreeIKResult | None = None
        self.notes: list[str] = []
        self._lock = threading.RLock()
        s = server.scene
        rad = min(link_radius(r) for r in tree.robots)
        feet = tree.fk(q)[:, :3, 3]
        self.body = np.eye(4)
        self.body[2, 3] = max(-float(feet[:, 2].min()), 0.0)
        self.feet = feet + self.body[:3, 3]  # the stance: feet in the world, kept
        hips = np.array([(r.frames(r.home)[0] @ r.joints[0].pre)[:3, 3] for r in tree.robots])
        points = np.vstack([self.feet, hips + self.body[:3, 3]])
        size = max(float(np.linalg.norm(np.ptp(points, axis=0))), *map(robot_size, tree.robots))
        add_ground(server, size)
        self.body_node = s.add_frame("/body", show_axes=False)
        if tree.robots[0].convention != "urdf":
            trunk = trimesh.creation.box(extents=np.ptp(hips, axis=0) + [4 * rad, 4 * rad, 3 * rad])
            trunk.apply_translation(hips.mean(axis=0))
            p = part("trunk", 0, trunk, BASE)
            s.add_mesh_simple("/body/trunk", p.vertices, p.faces, color=p.color)
        self.chains = [
            add_chain(s, f"/body/chain_{k}", r.joints, self._parts(k, r), rad)
            for k, r in enumerate(tree.robots)
        ]
        self.foot_markers = [
            s.add_icosphere(f"/feet/{tip}", radius=1.6 * rad, color=REACHED, position=f)
            for tip, f in zip(tree.tips, self.feet)
        ]
        self.target = s.add_transform_controls("/body_target", scale=0.25 * size)
        frame_camera(server, points, size)
        gui = server.gui
        self.joints = JointSliders(
            gui, tree.joint_names, self._kinds(),
            tree.lower, tree.upper, tree.home, self.set_q,
        )  # fmt: skip
        with gui.add_folder("body"):
            self.status = gui.add_markdown("drag the body: the feet stay, the legs follow by IK")
        add_toggles(gui, self.chains)
        self.set_body(self.body, solve=False)
        self.set_q(q)
        self.target.on_update(from_page(self.follow_body, "body gizmo move"))

    def _parts(self, k: int, robot: Robot) -> list[Part]:
        """Chain ``k``'s parts: its URDF visuals (the body's with the first chain only), else
        the stand-in solids without the pedestal (the trunk box stands for the body)."""
        if robot.convention == "urdf":
            from .urdf_visuals import urdf_parts

            others = set(self.tree.joint_names) - set(robot.joint_names)
            parts, notes = urdf_parts(robot, base=k == 0, others=others)
            self.notes += [n for n in notes if n not in self.notes]
            if parts or k > 0:
                return parts
        return chain_parts(robot)[1:]

    def _kinds(self) -> list[str]:
        kinds: dict[str, str] = {}
        for r in self.tree.robots:
            kinds.update(zip(r.joint_names, r.joint_kinds))
        return [kinds[n] for n in self.tree.joint_names]

    def set_q(self, q: ArrayLike) -> None:
        """Draw the tree at joint values ``q`` ``(tree.dof,)`` (rad and m), the body kept."""
        q = _validate.joints(q, self.tree.dof)
        if q.shape != (self.tree.dof,):
            raise KinchainError(f"set_q takes one configuration ({self.tree.dof},), got {q.shape}")
        with self._lock, self.server.atomic():
            self.q = q.copy()
            for nodes, robot, cols in zip(self.chains, self.tree.robots, self.tree.columns):
                pose_chain(nodes, robot.frames(q[cols]))
            self.joints.show(q)

    def set_body(self, T: ArrayLike, *, solve: bool = True) -> TreeIKResult | None:
        """Put the body at ``T_world_body`` ``(4, 4)`` (and its gizmo); with ``solve`` the legs
        follow by IK to keep the feet where they stand."""
        T = _validate.transforms(np.asarray(T, dtype=float), "body pose")
        pose(self.target, T)
        if solve:
            return self.follow_body()
        pose(self.body_node, T)
        return None

    def follow_body(self) -> TreeIKResult | None:
        """The body at its gizmo's pose; ``tree.ik`` of the feet from the current ``q``. A
        gizmo at no pose (a zero quaternion), or at one ``tree.ik`` refuses (a body at
        1e308 m), raises the :class:`~kinchain.InputError` and is put back on the body."""
        with self._lock:
            try:
                B = pose_of(self.target, "the body gizmo's")
                res = self.tree.ik(self.feet, self.q, base=B)
            except KinchainError:
                pose(self.target, self.body)
                raise
            self.body, self.result = B, res
            pose(self.body_node, B)
            for marker, ok in zip(self.foot_markers, np.asarray(res.tip_success)):
                marker.color = REACHED if ok else MISSED
            missed = [t for t, ok in zip(self.tree.tips, np.asarray(res.tip_success)) if not ok]
            self.status.content = (
                "**every foot reached**" if not missed else f"**not reached**: {', '.join(missed)}"
            ) + f"; largest foot error {float(np.max(res.position_error)):.2e} m"
            self.set_q(res.q)
        return res
