"""An interactive 3-D viewer in the browser (optional: ``pip install 'kinchain[viewer]'``).

:func:`view` serves a robot at ``http://127.0.0.1:PORT`` with viser and returns a
:class:`~kinchain.viewer.app.Viewer` at once (the server runs in its own threads, so it works
in a notebook): links as solids (URDF visual meshes where the file has them), joint axes and
frames, a slider per joint and an IK target to drag. viser and trimesh are imported here only,
when a viewer is asked for, so ``import kinchain`` never loads them. docs/viewer.md.
"""

from __future__ import annotations

import contextlib
import io
import socket
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate as V
from ..errors import KinchainError

if TYPE_CHECKING:
    from ..robot import Robot
    from ..tree import Tree
    from .app import Viewer
    from .tree_app import TreeViewer

EXTRA = "pip install 'kinchain[viewer]'"


class ViewerUnavailableError(KinchainError, ImportError):
    """viser or trimesh, which the viewer needs, is not installed."""


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def view(
    robot: Robot | Tree, q: ArrayLike | None = None, *, port: int | None = None
) -> Viewer | TreeViewer:
    """Serve ``robot`` at joint values ``q`` ``(dof,)`` (default home) on 127.0.0.1 and return
    the running :class:`Viewer`: ``.url``, ``.set_q(q)``, ``.show_target(T)``, ``.close()``.
    A :class:`kinchain.Tree` gives a :class:`~kinchain.viewer.tree_app.TreeViewer`, standing
    on its feet: ``.set_q(q)``, ``.set_body(T_world_body)`` (the feet stay), ``.close()``.

    ``port`` defaults to a free one. Raises :class:`ViewerUnavailableError` (a
    ``KinchainError``) naming the ``viewer`` extra when viser or trimesh is missing."""
    try:
        import trimesh  # noqa: F401
        import viser
    except ImportError as exc:
        raise ViewerUnavailableError(
            f"the viewer needs viser and trimesh ({exc.name} is not installed): {EXTRA}"
        ) from None
    from ..tree import Tree
    from .app import Viewer
    from .served import stop
    from .tree_app import TreeViewer

    q0 = robot.home if q is None else V.joints(q, robot.dof)
    if q0.shape != (robot.dof,):
        raise KinchainError(f"q must have shape ({robot.dof},), got shape {q0.shape}")
    if port is not None and not (isinstance(port, int) and 0 < port < 65536):
        raise KinchainError(f"port must be an int in 1..65535, got {port!r}")
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: the caller says the URL
        server = viser.ViserServer(
            host="127.0.0.1", port=free_port() if port is None else port, verbose=False
        )
    try:
        if isinstance(robot, Tree):
            return TreeViewer(robot, np.asarray(q0, dtype=float), server)
        return Viewer(robot, np.asarray(q0, dtype=float), server)
    except BaseException:
        stop(server)
        raise
