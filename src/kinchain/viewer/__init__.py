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
import os
import socket
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _validate
from ..errors import InputError, ViewerUnavailableError

if TYPE_CHECKING:
    from ..robot import Robot
    from ..tree import Tree
    from .app import Viewer
    from .tree_app import TreeViewer

__all__ = ["ViewerUnavailableError", "view"]

EXTRA = "pip install 'kinchain[viewer]'"
HOST = "127.0.0.1"


def view(
    robot: Robot | Tree | str | os.PathLike[str],
    q: ArrayLike | None = None,
    *,
    port: int | None = None,
) -> Viewer | TreeViewer:
    """Serve ``robot`` at joint values ``q`` ``(dof,)`` (default home) on 127.0.0.1 and return
    the running :class:`Viewer`: ``.url``, ``.set_q(q)``, ``.show_target(T)``, ``.close()``.
    A :class:`kinchain.Tree` gives a :class:`~kinchain.viewer.tree_app.TreeViewer`, standing
    on its feet: ``.set_q(q)``, ``.set_body(T_world_body)`` (the feet stay), ``.close()``.
    ``robot`` may also be a name or path as ``kinchain view`` takes it: a built-in tree name
    (``"quadruped"``) gives its tree, any other goes to :func:`kinchain.load`.

    ``port`` (an int in 1..65535) must be free: a busy one raises :class:`InputError`; None
    (the default) picks a free one. Only the viewer's own page may use its websocket
    (:mod:`kinchain.viewer.guard`). Raises :class:`ViewerUnavailableError` (a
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
    from .guard import guard_origin
    from .served import stop
    from .tree_app import TreeViewer

    model = _model(robot)
    q0 = model.home if q is None else _validate.joints(q, model.dof)
    if q0.shape != (model.dof,):
        raise InputError(f"q must have shape ({model.dof},), got shape {q0.shape}")
    if port is not None:
        port = _validate.integer(port, "port", 1, 65535)
        _check_free(port)
    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: the caller says the URL
        server = viser.ViserServer(host=HOST, port=0 if port is None else port, verbose=False)
    try:
        if port is not None and server.get_port() != port:  # taken since _check_free
            raise _busy(port, "taken while the viewer started")
        guard_origin(server)
        if isinstance(model, Tree):
            return TreeViewer(model, np.asarray(q0, dtype=float), server)
        return Viewer(model, np.asarray(q0, dtype=float), server)
    except BaseException:
        stop(server)
        raise


def _model(robot: Any) -> Robot | Tree:
    """``robot`` itself, or the robot or tree its name or path names."""
    from ..io.loading import builtin_tree_names, load, load_tree
    from ..robot import Robot
    from ..tree import Tree

    if isinstance(robot, (Robot, Tree)):
        return robot
    if isinstance(robot, (str, os.PathLike)):
        key = os.fspath(robot)
        return load_tree(key) if key in builtin_tree_names() else load(key)
    raise InputError(
        "view takes a kinchain.Robot, a kinchain.Tree, or a robot or tree name or path "
        f"(str or os.PathLike), got {_validate._describe(robot)}"
    )


def _check_free(port: int) -> None:
    """Raise :class:`InputError` naming ``port`` when nothing may listen on it now (viser
    would quietly take the next one)."""
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as asyncio's server does
        try:
            s.bind((HOST, port))
        except OSError as exc:
            raise _busy(port, exc.strerror or str(exc)) from None


def _busy(port: int, why: str) -> InputError:
    return InputError(
        f"port {port} is not free on {HOST} ({why}): pick another, or give no port for a free one"
    )
