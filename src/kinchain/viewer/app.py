"""The :class:`Viewer`: a viser server showing one robot, its joint sliders and an IK target.

The scene is one node per chain frame (``/robot/frame_k``, posed at ``robot.frames(q)[k]``)
with the robot's :class:`~.parts.Part` meshes as children, so moving the robot only sends
``dof + 1`` poses. Every change of ``q`` (a slider, the home button, :meth:`Viewer.set_q`,
an IK answer) goes through :meth:`Viewer.set_q`; every move of the target gizmo through
:meth:`Viewer.follow_target`, which solves ``robot.ik`` from the current ``q``.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate as V
from ..errors import KinchainError
from ..ik import registry
from ..rotations import matrix_from_quat, quat_from_matrix
from .panel import JointSliders
from .parts import Part, chain_parts, link_radius, robot_size

if TYPE_CHECKING:
    import viser

    from ..ik.result import IKResult
    from ..robot import Robot

SINGULAR_CONDITION = 1e3  # condition numbers above this are reported as near a singularity
REACHED = (40, 180, 80)
MISSED = (220, 30, 30)


def _pose(handle: Any, T: np.ndarray) -> None:
    handle.position = T[:3, 3]
    handle.wxyz = quat_from_matrix(T[:3, :3])


def _toggle(box: Any, handles: list[Any]) -> Any:
    """The callback of a checkbox that shows or hides ``handles``."""

    def show(_: Any) -> None:
        for h in handles:
            h.visible = box.value

    return show


class Viewer:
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

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server.get_port()}"

    # ------------------------------------------------------------------ scene
    def _parts(self) -> list[Part]:
        if self.robot.convention == "urdf":
            from .urdf_visuals import urdf_parts

            parts, self.notes = urdf_parts(self.robot)
            if parts:
                return parts
        return chain_parts(self.robot)

    def _scene(self) -> None:
        s, robot = self.server.scene, self.robot
        size, r = robot_size(robot), link_radius(robot)
        s.set_up_direction("+z")
        s.add_grid(
            "/grid", width=4 * size, height=4 * size, cell_size=size / 10, section_size=size / 2
        )
        self.frames = [
            s.add_frame(f"/robot/frame_{k}", show_axes=False) for k in range(robot.dof + 1)
        ]
        for p in self._parts():
            s.add_mesh_simple(
                f"/robot/frame_{p.frame}/{p.name}", p.vertices, p.faces, color=p.color
            )
        self.triads = [
            s.add_frame(f"/robot/frame_{k}/axes", axes_length=4 * r, axes_radius=0.25 * r)
            for k in range(robot.dof + 1)
        ]
        self.axes = []
        for i, j in enumerate(robot.joints):
            o, z = j.pre[:3, 3], j.pre[:3, 2]
            pts = np.array([[o - 3 * r * z, o + 3 * r * z]], dtype=np.float32)
            self.axes.append(
                s.add_line_segments(
                    f"/robot/frame_{i}/axis_{j.name}", pts, (140, 60, 200), thickness=0.3 * r
                )
            )
        Ts = robot.frames(self.q)
        self.target = s.add_transform_controls("/target", scale=9 * r)
        _pose(self.target, Ts[-1])
        self.marker = s.add_icosphere("/target/marker", radius=0.8 * r, color=REACHED)
        self._frame_camera(Ts[:, :3, 3], size)
        self.target.on_update(lambda _: None if self.follow_target() else None)

    def _frame_camera(self, P: np.ndarray, size: float) -> None:
        """Look at the middle of the frame origins from far enough to see the whole robot."""
        center = 0.5 * (P.min(axis=0) + P.max(axis=0))
        eye = center + 0.8 * size * np.array([1.0, -1.4, 0.6])
        cam = self.server.initial_camera
        cam.position, cam.look_at = eye, center
        cam.up = (0.0, 0.0, 1.0)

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
        with gui.add_folder("show"):
            for label, handles in (("frames", self.triads), ("joint axes", self.axes)):
                box = gui.add_checkbox(label, initial_value=True)
                box.on_update(_toggle(box, handles))
        self.measures = gui.add_markdown("")

    # ------------------------------------------------------------------ state
    def set_q(self, q: ArrayLike) -> None:
        """Draw the robot at joint values ``q`` ``(dof,)`` (rad and m)."""
        q = V.joints(q, self.robot.dof)
        if q.shape != (self.robot.dof,):
            raise KinchainError(
                f"set_q takes one configuration ({self.robot.dof},), got shape {q.shape}"
            )
        with self._lock, self.server.atomic():
            self.q = q.copy()
            for handle, T in zip(self.frames, self.robot.frames(q)):
                _pose(handle, T)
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
        T = V.transforms(np.asarray(T, dtype=float), "target pose")
        _pose(self.target, T)
        return self.follow_target()

    def target_pose(self) -> np.ndarray:
        """The gizmo's pose ``T_base_target`` (4, 4)."""
        T = np.eye(4)
        T[:3, :3] = matrix_from_quat(np.asarray(self.target.wxyz, dtype=float))
        T[:3, 3] = self.target.position
        return T

    def follow_target(self) -> IKResult | None:
        """Solve ``robot.ik`` to the gizmo's pose from the current ``q`` with the method of the
        dropdown; draw the answer (its best ``res.q`` when the target is not reached, the
        marker turning red); the panel says success, errors and iterations."""
        T = self.target_pose()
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

    def close(self) -> None:
        """Stop the server (the page in the browser disconnects)."""
        self.server.stop()
