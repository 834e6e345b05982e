"""A scene kept in this process, for a page written to a file: meshcat's bridge without its sockets.

meshcat keeps the scene in its server (``ZMQWebSocketBridge.tree``) and builds the static page
from it (``get_scene``); :class:`Viewer(serve=False) <kinfk.view.viewer.Viewer>` (``kinfk view
--html``) needs that page but no server. :class:`OfflineWindow` hands each command straight to
the bridge's own handler, so the tree and the page are meshcat's, and binds no port, starts no
thread and prints nothing (meshcat's bridge binds a ZeroMQ and a web port in its ``__init__``,
saying ``Port: 7000 in use, trying another...`` on a busy machine).
"""

from __future__ import annotations

from typing import Any

import umsgpack
from meshcat.servers import tree, zmqserver


class _Reply:
    """Stands for the bridge's ZeroMQ reply socket: keeps the last reply."""

    def __init__(self) -> None:
        self.last = b""

    def send(self, data: bytes) -> None:
        self.last = data


class _Bridge(zmqserver.ZMQWebSocketBridge):  # meshcat has no types: pyproject.toml allows the subclass
    """The bridge's scene tree and command handler, without its web server, ZeroMQ socket and loop."""

    def __init__(self) -> None:  # not the base class's: that one binds the ports
        self.tree = tree.SceneTree()
        self.websocket_pool: set[Any] = set()  # no page to forward to
        self.zmq_socket = _Reply()


class OfflineWindow:
    """What :class:`meshcat.Visualizer` needs of its window (``send``, ``get_scene``), in process."""

    def __init__(self) -> None:
        self._bridge = _Bridge()

    def _request(self, frames: list[bytes]) -> bytes:
        self._bridge.handle_zmq(frames)
        reply = self._bridge.zmq_socket.last
        assert not reply.startswith(b"error"), reply
        return reply

    def send(self, command: Any) -> None:
        """Apply a meshcat command to the scene (as ``ViewerWindow.send`` sends it to the server)."""
        data = command.lower()
        self._request([data["type"].encode("utf-8"), data["path"].encode("utf-8"), umsgpack.packb(data)])

    def get_scene(self) -> str:
        """meshcat's self-contained page of the scene (as its server answers ``get_scene``)."""
        return self._request([b"get_scene"]).decode("utf-8")
