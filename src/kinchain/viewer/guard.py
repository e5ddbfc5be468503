"""What a viewer takes from the browser side: websockets from its own page only, and only
the messages kinchain can use.

**Origin.** viser serves its page and the websocket that carries the scene (meshes, poses,
the panel) and the page's moves (sliders, gizmos) from one HTTP server, and would accept a
websocket from any page: a site open in the same browser could connect to
``ws://127.0.0.1:PORT``, read the scene and move the robot. :func:`guard_origin` closes
every websocket whose ``Origin`` header is not the viewer's own page, ``http://127.0.0.1:PORT``
or ``http://localhost:PORT`` (browsers always send it; a client without one is refused
too), with close code :data:`REFUSED`, before viser sends it anything, and discards what it
sent; one warning per refused origin goes to the ``kinchain.viewer`` logger.

**Messages.** :func:`from_page` wraps the callback of a slider or gizmo: a value the page
sent that kinchain refuses (a zero quaternion, a body pose at 1e308, a NaN slider) raises a
:class:`~kinchain.KinchainError` there; the message is dropped with one warning line on the
``kinchain.viewer`` logger (no traceback), and the viewer is left as it was.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..errors import KinchainError, ViewerUnavailableError

if TYPE_CHECKING:
    import viser

log = logging.getLogger("kinchain.viewer")
REFUSED = 1008  # the websocket close code "policy violation"


def page_origins(port: int) -> frozenset[str]:
    """The ``Origin`` values of the viewer's own page on ``port``."""
    return frozenset({f"http://127.0.0.1:{port}", f"http://localhost:{port}"})


def guard_origin(server: viser.ViserServer) -> None:
    """Let only the viewer's own page use the websocket of ``server`` (see the module doc).

    Called before the scene is built: a client that connected before it is disconnected
    (the page reconnects by itself, through the guard). It hooks viser's websocket server
    (``ViserServer._websock_server``, its connect callbacks and ``_live_connections``, the
    raw connections, whose handshake request carries the header): a viser without them
    raises :class:`~kinchain.viewer.ViewerUnavailableError` rather than serve unguarded."""
    import viser
    import websockets.exceptions

    ws = getattr(server, "_websock_server", None)
    live = getattr(ws, "_live_connections", None)
    if ws is None or not isinstance(live, dict) or not hasattr(ws, "disconnect_all_clients"):
        raise ViewerUnavailableError(
            f"viser {viser.__version__} has no hook for the viewer's origin check "
            "(ViserServer._websock_server._live_connections): install the viser the viewer "
            "extra names (pip install 'kinchain[viewer]')"
        )
    allowed = page_origins(server.get_port())
    refused: set[str | None] = set()

    async def check(client: Any) -> None:
        connection = live[client.client_id]  # a KeyError closes it too (code 1011)
        request = connection.request
        origin = None if request is None else request.headers.get("Origin")
        if origin in allowed:
            return
        if origin not in refused:
            refused.add(origin)
            log.warning(
                "kinchain viewer: refused a websocket from origin %r: only the viewer's page "
                "(%s) may connect",
                origin,
                " or ".join(sorted(allowed)),
            )
        await connection.close(REFUSED, "origin not allowed")
        with contextlib.suppress(websockets.exceptions.ConnectionClosed):
            while True:  # what it sent before the close is read here and dropped
                await connection.recv()

    ws.on_client_connect(check)
    ws.disconnect_all_clients()


def from_page(callback: Callable[[], object], what: str) -> Callable[[Any], None]:
    """A viser update callback running ``callback()`` for a ``what`` (e.g. "gizmo move")
    from the page; a :class:`~kinchain.KinchainError` drops it with one warning line."""

    def run(_event: Any) -> None:
        try:
            callback()
        except KinchainError as exc:
            log.warning("kinchain viewer: dropped a %s from the page: %s", what, exc)

    return run
