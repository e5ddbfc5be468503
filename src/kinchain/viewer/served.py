"""What every viewer is as a server: its address, how it stops, how a notebook shows it."""

from __future__ import annotations

import contextlib
import io
from typing import Any


def stop(server: Any) -> None:
    """Stop a viser ``server`` without its "Server stopped" line on stdout."""
    with contextlib.redirect_stdout(io.StringIO()):
        server.stop()


class Served:
    """A viewer served by the viser ``server`` on 127.0.0.1."""

    server: Any

    @property
    def url(self) -> str:
        """The page's address, ``http://127.0.0.1:PORT``."""
        return f"http://127.0.0.1:{self.server.get_port()}"

    def close(self) -> None:
        """Stop the server (the page in the browser disconnects)."""
        stop(self.server)

    def _repr_html_(self) -> str:
        """In a notebook: the page in a frame, and its address."""
        return (
            f'<iframe src="{self.url}" width="100%" height="520" style="border:0"></iframe>'
            f'<p><a href="{self.url}" target="_blank">{self.url}</a></p>'
        )
