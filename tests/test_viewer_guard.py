"""What the viewer takes from the browser side: its websocket talks to its own page only
(raw websocket clients with a foreign, a missing and the page's Origin), and messages it
cannot use (a zero quaternion, a body at 1e308 m, a NaN slider) are dropped with one log
line, the viewer left as it was. kinchain.viewer.guard; the page itself in a real browser:
test_viewer_browser.py."""

from __future__ import annotations

import asyncio
import base64
import logging
import os
import socket
import time

import numpy as np
import pytest

import kinchain

viser = pytest.importorskip("viser")
pytest.importorskip("trimesh")
msgspec = pytest.importorskip("msgspec")  # viser's wire format
from websockets.asyncio.client import connect  # noqa: E402
from websockets.exceptions import ConnectionClosed  # noqa: E402
from websockets.frames import Frame, Opcode  # noqa: E402

from kinchain.viewer.guard import REFUSED  # noqa: E402

PROTOCOL = f"viser-v{viser.__version__}"  # what viser's page asks for
WAIT = 30.0  # seconds to wait for the server before failing (not a speed bound)


@pytest.fixture(scope="module")
def viewer():
    v = kinchain.view(kinchain.load("minibot7r"))
    yield v
    v.close()


def port_of(v) -> int:
    return int(v.server.get_port())


async def _first_frame(port: int, origin: str | None):
    """The first thing the server sends a websocket client from ``origin``: the bytes of a
    message, or the close frame (``.code``, ``.reason``) when it closes without one."""
    extra = {} if origin is None else {"origin": origin}
    async with connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTOCOL], **extra) as ws:
        try:
            return await asyncio.wait_for(ws.recv(), WAIT)
        except ConnectionClosed as exc:
            return exc.rcvd


def first_frame(port: int, origin: str | None):
    return asyncio.run(_first_frame(port, origin))


def gizmo_move(name: str, wxyz, position) -> bytes:
    """A page's message that it moved the gizmo ``name`` (viser's client -> server form)."""
    message = {"type": "TransformControlsUpdateMessage", "name": name, "owner": ""}
    return msgspec.msgpack.encode({**message, "wxyz": list(wxyz), "position": list(position)})


def send_from_page(port: int, *messages: bytes) -> None:
    """Send ``messages`` over a websocket from the viewer's own page."""

    async def go() -> None:
        origin = f"http://127.0.0.1:{port}"
        async with connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTOCOL], origin=origin) as ws:
            await asyncio.wait_for(ws.recv(), WAIT)  # the scene: the server has us
            for m in messages:
                await ws.send(m)

    asyncio.run(go())


def wait_for_records(caplog, text: str, n: int) -> list[logging.LogRecord]:
    """The records of ``kinchain.viewer`` containing ``text`` once there are ``n``."""
    deadline = time.monotonic() + WAIT
    while True:
        found = [
            r for r in caplog.records if r.name == "kinchain.viewer" and text in r.getMessage()
        ]
        if len(found) >= n or time.monotonic() > deadline:
            return found
        time.sleep(0.02)


# ---------------------------------------------------------------- the origin check
@pytest.mark.parametrize(
    "origin", ["http://evil.example", "http://127.0.0.1:1", None], ids=["site", "port", "none"]
)
def test_a_websocket_from_another_origin_is_closed_before_it_gets_the_scene(viewer, origin, caplog):
    frame = first_frame(port_of(viewer), origin)
    assert not isinstance(frame, bytes), "a foreign page received the scene"
    assert frame is not None and frame.code == REFUSED
    (record,) = wait_for_records(caplog, f"origin {origin!r}", 1)
    assert record.levelno == logging.WARNING and "\n" not in record.getMessage()


def test_a_refused_origin_is_logged_once_however_often_it_retries(caplog):
    v = kinchain.view(kinchain.load("planar2r"))
    try:
        for _ in range(3):  # viser's page reconnects every second or so
            assert first_frame(port_of(v), "http://evil.example").code == REFUSED
    finally:
        v.close()
    assert len(wait_for_records(caplog, "refused a websocket", 1)) == 1


@pytest.mark.parametrize("host", ["127.0.0.1", "localhost"])
def test_the_viewers_own_page_gets_the_scene(viewer, host):
    frame = first_frame(port_of(viewer), f"http://{host}:{port_of(viewer)}")
    assert isinstance(frame, bytes) and len(frame) > 1000  # the scene's meshes


def test_what_a_foreign_page_sends_with_its_handshake_is_dropped(viewer):
    """The upgrade request and three gizmo moves in one write, as a hostile page can: the
    server answers 101, then only a close frame, and viser never handles the moves (a spy
    on its message handlers sees only the page's own move sent after them)."""
    from viser._messages import TransformControlsUpdateMessage

    port, seen = port_of(viewer), []

    async def spy(_client_id, message) -> None:
        seen.append(tuple(message.position))

    key = base64.b64encode(os.urandom(16)).decode()
    request = (
        f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
        f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
        f"Sec-WebSocket-Protocol: {PROTOCOL}\r\nOrigin: http://evil.example:8000\r\n\r\n"
    ).encode()
    move = gizmo_move("/target", (1.0, 0.0, 0.0, 0.0), (0.3, 0.2, 0.4))
    frame = Frame(Opcode.BINARY, move).serialize(mask=True, extensions=[])
    received = b""
    viewer.server._websock_server.register_handler(TransformControlsUpdateMessage, spy)
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=WAIT) as s:
            s.sendall(request + 3 * frame)
            while chunk := s.recv(65536):  # until the server closes the TCP connection
                received += chunk
        send_from_page(port, gizmo_move("/target", (1.0, 0.0, 0.0, 0.0), (0.3, 0.0, 0.5)))
        deadline = time.monotonic() + WAIT
        while not seen and time.monotonic() < deadline:
            time.sleep(0.01)
    finally:
        viewer.server._websock_server.unregister_handler(TransformControlsUpdateMessage, spy)
    head, _, body = received.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 101")
    assert body[0] == 0x88, "the first frame is not the close"  # FIN + opcode 8 (close)
    assert seen == [(0.3, 0.0, 0.5)]


# ---------------------------------------------------------------- hostile messages
def test_a_zero_quaternion_from_the_page_is_dropped_with_one_log_line(viewer, caplog, capfd):
    viewer.set_q(viewer.robot.home)
    before, q = viewer.target_pose(), viewer.q.copy()
    send_from_page(port_of(viewer), gizmo_move("/target", (0, 0, 0, 0), (0.1, 0.2, 0.3)))
    (record,) = wait_for_records(caplog, "dropped a target gizmo move", 1)
    assert "quaternion of norm 0" in record.getMessage()
    assert "Traceback" not in capfd.readouterr().err
    np.testing.assert_array_equal(viewer.q, q)
    np.testing.assert_allclose(viewer.target_pose(), before)  # the gizmo put back


def test_a_body_pose_at_1e308_from_the_page_is_dropped_with_one_log_line(caplog, capfd):
    v = kinchain.view(kinchain.load_tree("quadruped"))
    try:
        body, q = v.body.copy(), v.q.copy()
        moves = [((1, 0, 0, 0), (1e308, 0, 0)), ((0, 0, 0, 0), (0, 0, 0.3))]
        for n, (wxyz, position) in enumerate(moves, 1):  # one at a time: each callback
            send_from_page(port_of(v), gizmo_move("/body_target", wxyz, position))
            records = wait_for_records(caplog, "dropped a body gizmo move", n)  # reads the gizmo
        assert len(records) == 2
        assert "1e+308" in records[0].getMessage()
        assert "quaternion of norm 0" in records[1].getMessage()
        assert "Traceback" not in capfd.readouterr().err
        np.testing.assert_array_equal(v.body, body)
        np.testing.assert_array_equal(v.q, q)
        np.testing.assert_allclose(v.target.position, body[:3, 3])
    finally:
        v.close()


def test_a_nan_slider_is_dropped_and_the_sliders_go_back(viewer, caplog, capfd):
    viewer.set_q(viewer.robot.home)
    shown = [s.value for s in viewer.sliders]
    viewer.sliders[2].value = float("nan")  # runs the slider's callback, as the page's does
    (record,) = wait_for_records(caplog, "dropped a slider move", 1)
    assert "finite" in record.getMessage()
    assert "Traceback" not in capfd.readouterr().err
    assert [s.value for s in viewer.sliders] == shown
    np.testing.assert_array_equal(viewer.q, viewer.robot.home)


def test_a_slider_value_beyond_its_range_is_clipped_to_it(viewer):
    viewer.set_q(viewer.robot.home)
    viewer.sliders[1].value = 1e308  # degrees: the page's slider cannot go there
    assert viewer.q[1] == pytest.approx(viewer.robot.upper[1])
    assert viewer.sliders[1].value == pytest.approx(np.rad2deg(viewer.robot.upper[1]))
