"""The :class:`Viewer`: a viser server showing one robot, its joint sliders and an IK target.

The scene is one node per chain frame (``/robot/frame_k``, posed at ``robot.frames(q)[k]``)
with the robot's :class:`~.parts.Part` meshes as children, so moving the robot only sends
``dof + 1`` poses. Every change of ``q`` (a slider, the home button, :meth:`Viewer.set_q`,
an IK answer) goes through :meth:`Viewer.set_q`; every move of the target gizmo through
:meth:`Viewer.follow_target`, which solves ``robot.ik`` from the current ``q``.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate
from ..errors import KinchainError
from ..ik import registry
from .guard import from_page
from .panel import JointSliders
from .parts import Part, chain_parts, link_radius, robot_size
from .scene import add_chain, add_ground, add_toggles, frame_camera, pose, pose_chain, pose_of
from .served import Served

if TYPE_CHECKING:
    import viser

    from ..ik.result import IKResult
    from ..robot import Robot

SINGULAR_CONDITION = 1e3  # condition numbers above this are reported as near a singularity
REACHED = (40, 180, 80)
MISSED = (220, 30, 30)


class Viewer(Served):
    """A running viewer of ``robot`` at ``http://127.0.0.1:port`` (see :func:`kinchain.view`)."""

    def __init__(self, robot: Robot, q: np.ndarray, server: viser.ViserServer) -> None:
        self.robot, self.server = robot, server
        self.q = q.copy()
        self.result: IKResult | None = None
        self._lock = threading.RLock()
        self.notes: list[str] = []
        self._scene()
        self._panel()
        self.set_q(q)

    # ------------------------------------------------------------------ scene
    def _parts(self) -> list[Part]:
        if self.robot.convention == "urdf":
            from .urdf_visuals import urdf_parts

            parts, self.notes = urdf_parts(self.robot)
            if parts:
                return parts
        return chain_parts(self.robot)

    def _scene(self) -> None:
        robot, s = self.robot, self.server.scene
        size, r = robot_size(robot), link_radius(robot)
        add_ground(self.server, size)
        self.chain = add_chain(s, "/robot", robot.joints, self._parts(), r)
        self.frames = self.chain.frames
        Ts = robot.frames(self.q)
        self.target = s.add_transform_controls("/target", scale=9 * r)
        self._target = Ts[-1]  # the gizmo's last valid pose, where a refused move puts it back
        pose(self.target, self._target)
        self.marker = s.add_icosphere("/target/marker", radius=0.8 * r, color=REACHED)
        frame_camera(self.server, Ts[:, :3, 3], size)
        self.target.on_update(from_page(self.follow_target, "target gizmo move"))

    # ------------------------------------------------------------------ panel
    def _panel(self) -> None:
        gui, robot = self.server.gui, self.robot
        self.joints = JointSliders(
            gui, robot.joint_names, robot.joint_kinds, robot.lower, robot.upper, robot.home,
            self.set_q,
        )  # fmt: skip
        self.sliders = self.joints.sliders
        with gui.add_folder("IK target"):
            self.method = gui.add_dropdown("method", registry.methods(), initial_value="auto")
            self.position_only = gui.add_checkbox("position only", initial_value=robot.dof < 6)
            self.ik_status = gui.add_markdown("drag the gizmo: the arm follows by robot.ik")
        add_toggles(gui, [self.chain])
        self.measures = gui.add_markdown("")

    # ------------------------------------------------------------------ state
    def set_q(self, q: ArrayLike) -> None:
        """Draw the robot at joint values ``q`` ``(dof,)`` (rad and m)."""
        q = _validate.joints(q, self.robot.dof)
        if q.shape != (self.robot.dof,):
            raise KinchainError(
                f"set_q takes one configuration ({self.robot.dof},), got shape {q.shape}"
            )
        with self._lock, self.server.atomic():
            self.q = q.copy()
            pose_chain(self.chain, self.robot.frames(q))
            self.joints.show(q)
            self.measures.content = self._measures_text()

    def _measures_text(self) -> str:
        w, c = float(self.robot.manipulability(self.q)), float(self.robot.condition(self.q))
        text = f"manipulability {w:.4g}, condition {c:.4g}"
        if not np.isfinite(c) or c > SINGULAR_CONDITION:
            text += "  \n**near a singularity**: the Jacobian loses rank"
        return text

    def show_target(self, T: ArrayLike) -> IKResult | None:
        """Put the target gizmo at pose ``T`` ``(4, 4)`` and let the arm follow it."""
        T = _validate.transforms(np.asarray(T, dtype=float), "target pose")
        pose(self.target, T)
        return self.follow_target()

    def target_pose(self) -> np.ndarray:
        """The gizmo's pose ``T_base_target`` (4, 4); :class:`~kinchain.InputError` when it
        holds none (the page sent a zero or non-finite quaternion, or a non-finite position)."""
        return pose_of(self.target, "the target gizmo's")

    def follow_target(self) -> IKResult | None:
        """Solve ``robot.ik`` to the gizmo's pose from the current ``q`` with the method of the
        dropdown; draw the answer (its best ``res.q`` when the target is not reached, the
        marker turning red); the panel says success, errors and iterations. A gizmo at no
        pose (:meth:`target_pose` raises) is put back where it was."""
        try:
            T = self.target_pose()
        except KinchainError:
            pose(self.target, self._target)
            raise
        self._target = T
        goal = T[:3, 3] if self.position_only.value else T
        with self._lock:
            try:
                res = self.robot.ik(goal, self.q, method=self.method.value)
            except KinchainError as exc:
                self.ik_status.content = f"**error**: {exc}"
                self.marker.color = MISSED
                return None
            self.result = res
            self.marker.color = REACHED if res.success else MISSED
            rot = (
                ""
                if self.position_only.value
                else f", rotation error {float(res.rotation_error):.2e} rad"
            )
            self.ik_status.content = (
                f"{'**reached**' if res.success else '**not reached**'} ({res.message}): "
                f"{int(res.iterations)} iterations, position error "
                f"{float(res.position_error):.2e} m{rot}"
            )
            self.set_q(res.q)
        return res
